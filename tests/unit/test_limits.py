"""The resource estimator (`modal_tbi._limits`): requests beyond the limits are refused before
the work starts with one line naming the quantity, the estimate, the limit and the override; a
request just below passes; the estimates follow the real allocations; nothing the tests,
notebooks and benchmarks do is refused."""

from __future__ import annotations

import time
import tracemalloc
import warnings

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi import _limits
from modal_tbi._limits import ENV_EVALUATIONS, ENV_MEMORY, GIB, Limits
from modal_tbi.analysis import parse_speeds
from modal_tbi.analysis.setup import setup
from modal_tbi.analysis.solve import coupled_problem
from modal_tbi.analysis.sweep import _check_resources
from modal_tbi.bridges.beams import mode_resources
from modal_tbi.solvers.interaction.fixed_step import fixed_step, fixed_step_resources
from modal_tbi.solvers.moving_forces import mf_resources, solve_modal
from modal_tbi.solvers.vehicle_models import get_vehicle_model
from modal_tbi.trains.formations import AXLE_BYTES, regular_train

KMH = mt.units.KMH


def _one_line(exc: BaseException, *phrases: str) -> str:
    msg = str(exc)
    assert "\n" not in msg and msg
    for p in phrases:
        assert p in msg, (p, msg)
    return msg


def short_ice2(n: int = 3) -> mt.Train:
    return mt.Train(name=f"ICE2-{n}", vehicles=mt.ice2().vehicles[:n])


# ------------------------------------------------------------------------------------------
# the estimator itself
# ------------------------------------------------------------------------------------------


def test_check_message_names_quantity_estimate_limit_and_override():
    with pytest.raises(mt.InvalidModelError) as e:
        _limits.check("n_modes", 2000, memory_bytes=8 * GIB, fix="use fewer modes")
    msg = _one_line(e.value, "n_modes=2000", "~8 GiB", "limit 4 GiB", "use fewer modes", ENV_MEMORY)
    assert "Limits(memory_gib=16)" in msg
    with pytest.raises(mt.InvalidModelError) as e:
        _limits.check("n_speeds", 5, evaluations=3e9, fix="fewer speeds")
    _one_line(e.value, "n_speeds=5", "~3e+09 evaluations", "limit 2e+09", ENV_EVALUATIONS)


def test_just_below_the_limits_passes_and_explicit_limits_win():
    _limits.check("x", 1, memory_bytes=4 * GIB, evaluations=2e9, fix="-")  # at the limit
    with pytest.raises(mt.InvalidModelError):
        _limits.check("x", 1, memory_bytes=4 * GIB * 1.001, fix="-")
    _limits.check("x", 1, memory_bytes=40 * GIB, fix="-", limits=Limits(memory_gib=64))
    _limits.check("x", 1, evaluations=1e12, fix="-", limits=Limits(evaluations=float("inf")))
    with pytest.raises(mt.InvalidModelError, match="limits.memory_gib"):
        Limits(memory_gib=0)


def test_environment_override(monkeypatch):
    monkeypatch.setenv(ENV_MEMORY, "64")
    assert Limits.from_env().memory_gib == 64
    _limits.check("x", 1, memory_bytes=40 * GIB, fix="-")
    monkeypatch.setenv(ENV_MEMORY, "lots")
    with pytest.raises(mt.InvalidModelError) as e:
        Limits.from_env()
    _one_line(e.value, ENV_MEMORY, "'lots'")
    monkeypatch.setenv(ENV_MEMORY, "1e-9")
    with pytest.raises(mt.InvalidModelError, match="limit 1e-09 GiB"):
        mt.SimplySupportedBeam(10.0, 1e10, 1e4, 0.01).modes(n_modes=7)


# ------------------------------------------------------------------------------------------
# mode count
# ------------------------------------------------------------------------------------------


def test_mode_count_refused_before_work():
    b = mt.load_bridge("orrvik")
    t0 = time.perf_counter()
    with pytest.raises(mt.InvalidModelError) as e:
        b.modes(n_modes=2000)
    assert time.perf_counter() - t0 < 2.0
    _one_line(e.value, "n_modes=2000", "GiB", "limit 4 GiB", "fewer modes", ENV_MEMORY)
    # the same through fmax (the count follows from the cut-off) and for the closed form
    with pytest.raises(mt.InvalidModelError, match="fmax=.*GiB"):
        b.modes(fmax=5e6)
    with pytest.raises(mt.InvalidModelError, match="n_modes=1000000000 .*GiB"):
        mt.SimplySupportedBeam(10.0, 1e10, 1e4, 0.01).modes(n_modes=10**9)


def test_mode_count_just_below_explicit_limit_passes():
    b = mt.load_bridge("orrvik")
    need = mode_resources(b, 6)[0] / GIB
    assert b.modes(n_modes=6, limits=Limits(memory_gib=need * 1.01)).n_modes == 6
    with pytest.raises(mt.InvalidModelError, match="n_modes=6"):
        b.modes(n_modes=6, limits=Limits(memory_gib=need * 0.99))


def test_mode_memory_estimate_follows_the_allocation():
    """The chain estimate (130 B per mode, grid point and segment) against tracemalloc (measured 37, 151,
    602 MB for 50, 100, 200 modes of orrvik): within a factor 0.5-1.5 at 40 modes (one segment and three)."""
    one = mt.SpringSupportedBeam(12.0, 5e9, 1.2e4, 0.02, left=mt.Support(k_phi=1e9))
    for b in (one, mt.load_bridge("orrvik")):
        tracemalloc.start()
        b.modes(n_modes=40)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        assert 0.5 < peak / mode_resources(b, 40)[0] < 1.5, (b.name, peak)


# ------------------------------------------------------------------------------------------
# axles, speeds, sweeps
# ------------------------------------------------------------------------------------------


def test_huge_regular_train_refused_at_once():
    t0 = time.perf_counter()
    with pytest.raises(mt.InvalidModelError) as e:
        mt.load_train("regular:1e12,3,200")
    assert time.perf_counter() - t0 < 1.0
    _one_line(e.value, "n_axles=1000000000000", "GiB", "fewer axles", ENV_MEMORY)
    lim = Limits(memory_gib=AXLE_BYTES * 1000 / GIB)
    assert regular_train(1000, 3.0, 2e5, limits=lim).axle_positions.size == 1000
    with pytest.raises(mt.InvalidModelError, match="n_axles=1001"):
        regular_train(1001, 3.0, 2e5, limits=lim)


def test_speed_text_of_too_many_values_refused():
    with pytest.raises(mt.InvalidModelError) as e:
        parse_speeds("100:400:1e-9")
    _one_line(e.value, "--speeds='100:400:1e-9'", "GiB", "larger STEP")
    with pytest.raises(mt.InvalidModelError, match="too many values"):
        parse_speeds("1:1e308:1e-308")
    assert parse_speeds("100:400:0.003").size == 100_001  # parsing is cheap: the sweep decides


def test_fine_speed_step_sweep_refused_before_work():
    """0.0003 km/h over 100-400 km/h on orrvik under ICE 2: ~100 GiB of amplitudes, solved in
    chunks of speeds (`analysis.solve.MF_CHUNK_BYTES`), so the work (1.9e10 evaluations) is
    what refuses it (0.003 km/h, 1.9e9 evaluations since the terms of one exponent are
    merged, now runs: about a minute)."""
    v = parse_speeds("100:400:0.0003")
    t0 = time.perf_counter()
    with pytest.raises(mt.InvalidModelError) as e:
        mt.sweep("orrvik", "ICE2", v)
    assert time.perf_counter() - t0 < 5.0
    _one_line(e.value, "n_speeds=1000001", "evaluations", "coarser speed step", ENV_EVALUATIONS)
    with pytest.raises(mt.InvalidModelError, match="n_speeds=1000000"):
        mt.sweep("erri-d214-10m", "ICE2", np.linspace(40, 100, 10**6))


def test_mf_speeds_are_chunked_to_a_memory_bound(monkeypatch):
    """A long viaduct's amplitudes (n_ev x n_v x n_m x n_k) are solved a chunk of speeds at a
    time: each chunk's estimate stays below MF_CHUNK_BYTES (here lowered to 16 MiB: the
    10-span viaduct needs ~60 MiB at 281 speeds) and the chunks cover the speeds once, in
    order; one span at 281 speeds is one chunk."""
    from modal_tbi.analysis import solve as solve_mod
    from modal_tbi.analysis.solve import mf_speed_chunks

    monkeypatch.setattr(solve_mod, "MF_CHUNK_BYTES", 16 * 2**20)
    MF_CHUNK_BYTES = solve_mod.MF_CHUNK_BYTES

    long = mt.ContinuousBeam([20.0] * 10, 5e10, 1.8e4, 0.01)
    s = setup(long, mt.AnalysisOptions(fmax=30.0))
    tr = mt.load_train("HSLM-A1")
    chunks = mf_speed_chunks(s, tr, 281)
    assert len(chunks) > 1 and chunks[0].start == 0 and chunks[-1].stop == 281
    assert all(a.stop == b.start for a, b in zip(chunks[:-1], chunks[1:], strict=True))
    width = chunks[0].stop
    mem = mf_resources(s.modes, tr.axle_positions.size, width, s.phi_obs.shape[0])[0]
    assert (
        mem
        <= MF_CHUNK_BYTES
        < mf_resources(s.modes, tr.axle_positions.size, width + 1, s.phi_obs.shape[0])[0]
    )
    one = setup("erri-d214-10m", mt.AnalysisOptions())
    assert mf_speed_chunks(one, tr, 281) == [slice(0, 281)]


def test_sweep_estimate_counts_the_concurrent_trains():
    """The HSLM-A trains run in threads: their memory adds up (4 workers: the 4 largest)."""
    s = setup("erri-d214-10m", mt.AnalysisOptions())
    trains = list(mt.load_train("HSLM-A").trains)
    v = np.arange(100, 400, 0.02) * KMH
    per = sorted(mf_resources(s.modes, t.axle_positions.size, v.size, 1)[0] for t in trains)
    lm = [get_vehicle_model("MF")]
    between = (per[-1] + sum(per[-4:])) / 2 / GIB  # above one train, below four
    _check_resources(s, lm, trains, v, 1, 10.0, Limits(memory_gib=between), (True, True))
    with pytest.raises(mt.InvalidModelError, match="n_speeds=15000"):
        _check_resources(s, lm, trains, v, 4, 10.0, Limits(memory_gib=between), (True, True))


def test_mf_estimate_covers_the_amplitude_arrays():
    """A (n_ev, n_v, n_m) and B (n_ev, n_v, n_m, n_k) of `solve_modal`: the estimate is at
    least their size and at most 4 times it (the moduli and bounds of the peak search)."""
    for name in ("erri-d214-10m", "orrvik"):
        ms = mt.load_bridge(name).modes()
        tr = mt.ice2()
        v = np.linspace(150, 350, 40) * KMH
        sol = solve_modal(ms, tr.axle_positions, tr.axle_loads, v, ms.damping_ratio)
        ab = sol.A.nbytes + sol.B.nbytes
        est = mf_resources(ms, tr.axle_positions.size, v.size, 1)[0]
        assert ab <= est <= 4 * ab, (name, ab, est)


# ------------------------------------------------------------------------------------------
# fixed-step interaction
# ------------------------------------------------------------------------------------------


def test_huge_steps_per_period_refused_before_allocation():
    t0 = time.perf_counter()
    with pytest.raises(mt.InvalidModelError) as e:
        mt.simulate("erri-d214-10m", short_ice2(), 80.0, model="SIM", steps_per_period=1e7)
    assert time.perf_counter() - t0 < 5.0
    _one_line(e.value, "steps_per_period=10000000.0", "GiB", "fewer steps per period", ENV_MEMORY)
    with pytest.raises(mt.InvalidModelError, match="steps_per_period=1000000.0 would need"):
        mt.sweep("erri-d214-10m", short_ice2(), [70.0, 80.0], models=("SIM",), n_modes=3,
                 steps_per_period=1e6)  # fmt: skip


def test_fixed_step_work_limit_and_just_below():
    s = setup("erri-d214-10m", mt.AnalysisOptions(n_modes=3))
    pb = coupled_problem(s, short_ice2(2), get_vehicle_model("SIM"), True, True)
    v = np.array([70.0, 80.0])
    _, ev, _ = fixed_step_resources(pb, v, 1, 10.0)
    fixed_step(pb, v, s.phi_obs, limits=Limits(evaluations=ev * 1.01))
    with pytest.raises(mt.InvalidModelError) as e:
        fixed_step(pb, v, s.phi_obs, limits=Limits(evaluations=ev * 0.99))
    _one_line(e.value, "steps_per_period=10.0", "evaluations", ENV_EVALUATIONS)


@pytest.mark.parametrize(
    "bridge, n_v, record",
    [("erri-d214-10m", 8, False), ("erri-d214-10m", 1, True), ("erri-d214-10m", 64, False),
     ("orrvik", 40, False)],
)  # fmt: skip
def test_fixed_step_memory_estimate_follows_the_allocation(bridge, n_v, record):
    """Estimate vs tracemalloc of `fixed_step` (3-car ICE 2): within a factor 0.4-4, on the
    numpy path (the compiled kernels allocate less, outside tracemalloc's view: the estimate
    is an upper bound there)."""
    s = setup(bridge, mt.AnalysisOptions())
    pb = coupled_problem(s, short_ice2(), get_vehicle_model("SIM"), True, True)
    v = np.linspace(150, 350, n_v) * KMH
    est = fixed_step_resources(pb, v, 1, 10.0, record=record)[0]
    tracemalloc.start()
    fixed_step(pb, v, s.phi_obs, record=record, compiled=False)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert 0.4 < est / peak < 4.0, (est, peak)


# ------------------------------------------------------------------------------------------
# what the tests, notebooks and benchmarks do is not refused
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "bridge, train, speeds_kmh, models, options",
    [
        ("erri-d214-10m", "HSLM-A", np.arange(140, 421, 1.0), ("MF",), {}),  # envelope
        ("orrvik", "HSLM-A", np.arange(140, 421, 1.0), ("MF",), {"deck_max": True}),
        ("bryngean", "HSLM-A", np.arange(140, 421, 1.0), ("MF",), {"deck_max": True}),
        ("orrvik", "ICE2", np.arange(150, 351, 1.0), ("MF", "SIM", "RB2"), {}),
        ("erri-d214-10m", "ICE2", np.arange(150, 351, 1.0), ("MF", "SIM", "RB2"), {}),
        ("ava", "HSLM-A", np.arange(140, 421, 1.0), ("MF",), {}),
        ("norra-kungsvagen", "HSLM-A", np.arange(140, 421, 1.0), ("MF",), {}),
        ("yang-wu-2001", "HSLM-A", np.arange(140, 421, 1.0), ("MF",), {"deck_max": True}),
    ],
)
def test_usual_requests_are_within_the_limits(bridge, train, speeds_kmh, models, options):
    """The benchmarks' and notebooks' sweeps (HSLM-A 140:420:1 km/h on every bridge, deck-max
    sweeps, ICE 2 with the interaction models over 150:350:1 km/h) pass the estimator."""
    s = setup(
        bridge,
        mt.AnalysisOptions(n_modes=options.get("n_modes"), deck_max=options.get("deck_max", False)),
    )
    trains = list(mt.load_train(train).trains) if train == "HSLM-A" else [mt.load_train(train)]
    lms = [get_vehicle_model(m) for m in models]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _check_resources(s, lms, trains, speeds_kmh * KMH, 4, 10.0, Limits(), (True, True))
    for name in ("ava", "bryngean", "erri-d214-10m", "norra-kungsvagen", "orrvik"):
        assert mode_resources(mt.load_bridge(name), 200)[0] < 0.2 * Limits().memory_gib * GIB


def test_chunked_mf_sweep_equals_one_pass(monkeypatch):
    """Speeds solved in chunks give the same peaks as one pass (each speed's solution is
    independent of the others: to rounding)."""
    from modal_tbi.analysis import solve as solve_mod

    v = np.linspace(150, 350, 23) * KMH
    one = mt.sweep("sbd-three-span", "HSLM-A1", v).results["MF"]
    monkeypatch.setattr(solve_mod, "MF_CHUNK_BYTES", 1.0)  # one speed per chunk
    s = setup("sbd-three-span", mt.AnalysisOptions())
    assert len(solve_mod.mf_speed_chunks(s, mt.load_train("HSLM-A1"), v.size)) == v.size
    many = mt.sweep("sbd-three-span", "HSLM-A1", v).results["MF"]
    np.testing.assert_allclose(many.acceleration, one.acceleration, rtol=1e-12)
    np.testing.assert_allclose(many.displacement, one.displacement, rtol=1e-12)
