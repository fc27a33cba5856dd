"""The deck maximum (``deck_max="envelope"``), where on the deck it is, the interaction models'
time histories after the last axle (and ``t_end``), and the run metadata of CSV and NetCDF.

References: the point-by-point peak search (every grid point searched, itself checked against
closed forms in tests/verification), a dense sampling of the exact moving-force solution at
every grid point, and an independent `solve_ivp` integration of the free modal equations.
"""

from __future__ import annotations

import csv
import json
import warnings

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import modal_tbi as mt
from modal_tbi.analysis.setup import setup
from modal_tbi.solvers.moving_forces import solve_modal, time_history
from modal_tbi.solvers.peaks import _group_max, peaks
from modal_tbi.trains import load_train
from modal_tbi.units import KMH

BRIDGE, TRAIN = "erri-d214-10m", "ICE2"

pytestmark = pytest.mark.filterwarnings("ignore::modal_tbi.errors.SpeedRangeEdgeWarning")


def _search(bridge: str, train: str, kmh):
    s = setup(bridge, mt.AnalysisOptions(deck_max=True))
    tr = load_train(train)
    sol = solve_modal(s.modes, tr.axle_positions, tr.axle_loads, np.asarray(kmh) * KMH, s.zeta)
    return s, sol, peaks(sol, s.phi_obs), peaks(sol, s.phi_obs, envelope=True)


@pytest.mark.parametrize(
    "bridge, train, kmh",
    [
        # portal frame with beating modes 2 and 3 (maximum off midspan)
        ("orrvik", "HSLM-A5", [180.0, 250.0, 330.0, 400.0]),
        # simply supported, 3 modes: the maximum wanders around midspan with speed
        ("erri-d214-10m", "HSLM-A6", [300.0, 330.0, 375.0, 420.0]),
    ],
)
def test_envelope_search_equals_point_by_point(bridge, train, kmh):
    """The maximum over the 51 deck points and its point are those of the point-by-point search
    (the same exact solution, so equal to rounding: rtol 1e-12); the points kept (not NaN) hold
    their point-by-point maxima, and every point within the band of the maximum is kept."""
    s, sol, full, env = _search(bridge, train, kmh)
    for p in (0, 2):
        f, e = full[p].value, env[p].value
        np.testing.assert_allclose(np.nanmax(e, axis=1), f.max(axis=1), rtol=1e-12)
        assert np.array_equal(np.nanargmax(e, axis=1), np.argmax(f, axis=1))
        kept = np.isfinite(e)
        np.testing.assert_allclose(e[kept], f[kept], rtol=1e-12)
        band = (1 - 1.5 * (1 - np.cos(np.pi / 8))) / np.cos(np.pi / 8)
        assert np.all(kept[f >= band * f.max(axis=1, keepdims=True) * (1 + 1e-9)])
        assert not kept.all()  # points far below the maximum were pruned


def test_envelope_against_dense_sampling():
    """Against a dense sampling (1/200 of the shortest period) of the exact solution at all 51
    points: the envelope is never below the sampled maximum and at most 1e-4 above it (the
    sampling's own shortfall, 1 - cos(pi/200) = 1.2e-4, bounds the gap)."""
    s, sol, _, env = _search("orrvik", "HSLM-A5", [250.0, 330.0])
    h = 1.0 / (200 * s.modes.f.max())
    for iv in range(2):
        t_end = float(sol.event_times()[iv, -1]) + 4.0 / s.modes.f[0]
        t = np.arange(0.0, t_end, h)
        _, qdd = time_history(sol, iv, t, (0, 2))
        dense = np.abs(s.phi_obs @ qdd).max()
        top = np.nanmax(env[2].value[iv])
        assert dense <= top * (1 + 1e-12)
        assert top <= dense * (1 + 1.3e-4)


def test_group_max_equals_ufunc_at():
    """`_group_max` (sort + reduceat) against ``np.maximum.at`` / first occurrence by hand,
    with ties and a row without samples."""
    rng = np.random.default_rng(3)
    rows = rng.integers(0, 5, 200)
    rows[rows == 3] = 4  # row 3 has no sample
    y = rng.integers(0, 6, (200, 3)).astype(float)  # many ties
    value, first = _group_max(rows, y, 5)
    ref = np.full((5, 3), -1.0)
    np.maximum.at(ref, (np.repeat(rows, 3), np.tile(np.arange(3), 200)), y.ravel())
    np.testing.assert_array_equal(value, ref)
    for r in range(5):
        for o in range(3):
            idx = np.flatnonzero((rows == r) & (y[:, o] == ref[r, o]))
            assert first[r, o] == (idx[0] if idx.size else 200)


def test_sweep_deck_max_envelope_and_position(tmp_path):
    """`sweep(deck_max="envelope")`: the same envelope and positions as ``deck_max=True``,
    the JSON says where on the deck the maximum is, the CSV and NetCDF carry it as NaN-safe
    values."""
    v = np.array([250.0, 330.0, 400.0]) * KMH
    full = mt.sweep("orrvik", "HSLM-A5", v, deck_max=True)
    env = mt.sweep("orrvik", "HSLM-A5", v, deck_max="envelope")
    np.testing.assert_allclose(env.envelope(), full.envelope(), rtol=1e-12)
    np.testing.assert_array_equal(env.envelope_x(), full.envelope_x())
    doc = env.to_dict()
    res = doc["results"]["MF"]
    assert res["x_max_acc_m"] == pytest.approx(full.envelope_x().tolist())
    i = int(np.argmax(full.envelope()))
    assert res["x_peak_acc_m"] == pytest.approx(float(full.envelope_x()[i]))
    assert doc["info"]["deck_max"] == "envelope"
    assert 0.0 < res["x_peak_acc_m"] < 15.0  # orrvik: span 15.2 m, maximum inside
    with pytest.raises(mt.InvalidModelError, match="deck_max"):
        mt.sweep("orrvik", "HSLM-A5", v, deck_max="yes")


def test_cli_deck_max_reports_position(capsys):
    from modal_tbi.cli import main

    assert (
        main(["sweep", "orrvik", "HSLM-A5", "--speeds", "250:400:75", "--deck-max", "--json"]) == 0
    )
    doc = json.loads(capsys.readouterr().out)
    ref = mt.sweep("orrvik", "HSLM-A5", np.array([250.0, 325.0, 400.0]) * KMH, deck_max=True)
    assert len(doc["points_m"]) == 51
    assert doc["results"]["MF"]["peak_acc_ms2"] == pytest.approx(ref.peak(), rel=1e-12)
    assert doc["results"]["MF"]["x_max_acc_m"] == pytest.approx(ref.envelope_x().tolist())


def _free_ivp(s, q0, qd0, tau):
    """The free modal equations q'' + 2 zeta w q' + w^2 q = 0 integrated by solve_ivp."""
    w, z = s.modes.omega, s.zeta
    n = w.size

    def rhs(_t, y):
        q, qd = y[:n], y[n:]
        return np.concatenate([qd, -2 * z * w * qd - w**2 * q])

    sol = solve_ivp(
        rhs, (0, tau[-1]), np.concatenate([q0, qd0]), t_eval=tau, rtol=1e-11, atol=1e-16
    )
    q, qd = sol.y[:n], sol.y[n:]
    return q, -2 * z[:, None] * w[:, None] * qd - (w**2)[:, None] * q


@pytest.mark.filterwarnings("ignore::modal_tbi.errors.AccuracyWarning")  # 2 modes < EN's 3
@pytest.mark.parametrize(
    "method, train, model",
    [("fixed-step", "ICE2", "SIM"), ("ivp", "yang-wu-2001-vehicle", "QC")],  # ivp: a short one
)
def test_interaction_history_continues_after_exit(method, train, model):
    """Interaction history: goes on after the last wheel leaves to the default end (as MF: 3 periods of
    f1, at least 0.5 s), the tail equals an independent solve_ivp integration of the free modal
    equations from the exit state (rtol 1e-7 of the tail's amplitude: the integrator's
    tolerance), the vehicle DOFs are NaN there (not computed) and the wheels' contact forces
    are their static loads; the peaks do not depend on the output's end."""
    kw = dict(model=model, method=method, n_modes=2)
    r = mt.simulate("erri-d214-10m", train, 250 * KMH, **kw)
    mf = mt.simulate("erri-d214-10m", train, 250 * KMH, n_modes=2)
    s = setup("erri-d214-10m", mt.AnalysisOptions(n_modes=2))
    t_exit = (load_train(train).length + 10.0) / (250 * KMH)
    dt = r.t[-1] - r.t[-2]
    assert r.t[-1] == pytest.approx(mf.t[-1], abs=dt + mf.t[1] - mf.t[0])  # same default end
    tail = r.t > t_exit * (1 + 1e-9)
    assert tail.sum() > 100
    i0 = np.flatnonzero(~tail)[-1]  # last sample on the bridge: the exit
    assert r.t[i0] == pytest.approx(t_exit, abs=1e-9 * t_exit + (dt if method == "ivp" else 0))
    # the exit state: q from the history, q' from the same run (history keys)
    pk = _raw_history(method, train, model)
    q_ref, qdd_ref = _free_ivp(s, pk["q_exit"], pk["qd_exit"], r.t[tail] - pk["t_exit"])
    amp = np.abs(r.q[:, tail]).max()
    np.testing.assert_allclose(r.q[:, tail], q_ref, atol=1e-7 * amp)
    acc_ref = s.phi_obs @ qdd_ref
    np.testing.assert_allclose(r.acceleration[:, tail], acc_ref, atol=1e-7 * np.abs(acc_ref).max())
    if r.vehicle_dofs is not None:
        assert np.all(np.isnan(r.vehicle_dofs[:, tail]))
        assert np.all(np.isfinite(r.vehicle_dofs[:, ~tail]))
    if r.contact_forces is not None:
        P = load_train(train).axle_loads
        np.testing.assert_allclose(r.contact_forces[:, tail], np.repeat(P[:, None], tail.sum(), 1))
    short = mt.simulate("erri-d214-10m", train, 250 * KMH, t_end=0.1, **kw)
    assert short.t[-1] <= 0.1 and short.t[-1] > 0.1 - 2 * dt
    assert short.acceleration.shape[1] == short.t.size
    assert short.peak_acceleration.value == r.peak_acceleration.value
    longer = mt.simulate("erri-d214-10m", train, 250 * KMH, t_end=r.t[-1] + 0.5, **kw)
    assert longer.t[-1] == pytest.approx(r.t[-1] + 0.5, abs=dt)
    with pytest.raises(mt.InvalidModelError, match="t_end"):
        mt.simulate("erri-d214-10m", train, 250 * KMH, t_end=-1.0, **kw)


def _raw_history(method, train, model, n_modes=2, speed=250 * KMH):
    from modal_tbi.analysis.solve import coupled_problem
    from modal_tbi.solvers.vehicle_models import get_vehicle_model

    s = setup("erri-d214-10m", mt.AnalysisOptions(n_modes=n_modes))
    pb = coupled_problem(s, load_train(train), get_vehicle_model(model), True, True)
    if method == "ivp":
        return pb.ivp(speed, s.phi_obs).history
    return pb.fixed_step(np.array([speed]), s.phi_obs, steps_per_period=10.0, record=True).history


def test_csv_and_netcdf_carry_the_run_metadata(tmp_path):
    """CSV rows end with the run metadata (version, modes, damping, warnings) equal to the JSON
    ``info``; NetCDF has the speeds in km/h and the JSON ``info`` as an attribute."""
    pytest.importorskip("xarray")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = mt.sweep("erri-d214-10m", "HSLM-A1", np.array([200.0, 307.0, 350.0]) * KMH, n_modes=1)
    info = r.to_dict()["info"]
    assert info["warnings"]  # one mode: fewer than the EN rule
    rows = list(csv.DictReader((tmp_path / "s.csv").open()) if r.write(tmp_path / "s.csv") else [])
    assert [float(x["speed_kmh"]) for x in rows] == [200.0, 307.0, 350.0]
    for row in rows:
        assert row["version"] == info["version"] == mt.__version__
        assert int(row["n_modes"]) == 1
        assert float(row["damping_percent"]) == pytest.approx(info["damping_percent"][0])
        assert row["bridge"] == "erri-d214-10m" and row["model"] == "MF"
        assert info["warnings"][0]["message"] in row["warnings"]
    ds = r.to_xarray()
    np.testing.assert_allclose(ds["speed_kmh"].values, [200.0, 307.0, 350.0], rtol=1e-12)
    assert ds["speed_kmh"].attrs["units"] == "km/h"
    assert json.loads(ds.attrs["info_json"]) == info
    t = mt.simulate("erri-d214-10m", "HSLM-A1", 300 * KMH)
    t.write(tmp_path / "t.csv")
    first = next(csv.DictReader((tmp_path / "t.csv").open()))
    assert float(first["speed_kmh_run"]) == 300.0 and first["n_modes"] == str(t.info.n_modes)


def test_envelope_keeps_the_users_points_exact():
    """With ``points`` and ``deck_max="envelope"`` the user's points are searched in full: their
    maxima equal a sweep of those points alone (rtol 1e-12), never NaN, however far below the
    deck maximum (x = 0.5 m on a 15 m span)."""
    v = np.array([250.0, 400.0]) * KMH
    pts = [0.5, 5.0]
    env = mt.sweep("orrvik", "HSLM-A5", v, points=pts, deck_max="envelope")
    alone = mt.sweep("orrvik", "HSLM-A5", v, points=pts)
    idx = [int(np.flatnonzero(env.x_obs == x)[0]) for x in pts]
    got = env.results["MF"].acceleration[:, idx, :]
    assert np.all(np.isfinite(got))
    np.testing.assert_allclose(got, alone.results["MF"].acceleration, rtol=1e-12)
    assert np.isnan(env.results["MF"].acceleration).any()  # other grid points were pruned


def test_deck_max_with_points_keeps_the_points_and_their_response():
    """``deck_max=True`` with ``points`` adds the points to the deck grid (union), and the
    response there is the one computed for the points alone.

    Reference: the same passage with ``points=[x]`` and no deck grid (the modal response at a
    point does not depend on the other output points), so agreement is to round-off
    (atol 1e-12 of the peak)."""
    L = mt.load_bridge(BRIDGE).span
    x = 0.37 * L  # not on the 51-point deck grid
    r = mt.simulate(BRIDGE, TRAIN, 250 / 3.6, points=[x], deck_max=True)
    assert r.x_obs.size == 52 and np.any(r.x_obs == x)
    r1 = mt.simulate(BRIDGE, TRAIN, 250 / 3.6, points=[x])
    i = int(np.nonzero(r.x_obs == x)[0][0])
    a, a1 = np.asarray(r.acceleration), np.asarray(r1.acceleration)
    col = a[i] if a.shape[0] == r.x_obs.size else a[:, i]
    ref = a1[0] if a1.shape[0] == 1 else a1[:, 0]
    np.testing.assert_allclose(col, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


def test_dt_of_an_interaction_model_is_refused():
    """``dt`` was silently ignored by the interaction models: now a one-line input error."""
    with pytest.raises(mt.InvalidModelError, match="steps_per_period"):
        mt.simulate("erri-d214-10m", "ICE2", 250 * KMH, model="SIM", dt=1e-3)


def test_absurd_speed_is_named_before_any_allocation():
    """`run --speed 1e9` (km/h): refused for the speed before the time axis is allocated (was
    8 GB of np.arange, then a dt message naming a parameter the command line does not have);
    a too fine explicit dt is refused for dt, before allocating."""
    with pytest.raises(mt.InvalidModelError, match="speed=.*not train speeds"):
        mt.simulate("ava", "ICE2", 1e9 * KMH)
    with pytest.raises(mt.InvalidModelError, match="dt=.*output samples"):
        mt.simulate("ava", "ICE2", 50.0, dt=1e-9)


@pytest.mark.filterwarnings("ignore::modal_tbi.errors.AccuracyWarning")  # 1 mode < EN's 3
def test_interaction_peak_in_the_free_vibration_is_polished():
    """A single sprung mass at 300 km/h on the 10 m beam (1 mode): the acceleration peak comes
    after the exit.  It equals the maximum of an independent solve_ivp integration of the free
    modal equation from the exit state, sampled at 1/4000 of the period (sampling shortfall
    1 - cos(pi/4000) = 3e-7; rtol 1e-6), at the same time (1e-4 s).  The tail search used to
    take its best sample at 16 per period without polishing: up to 1.9 % low (0.5 % here)."""
    v = 300 * KMH
    r = mt.simulate("erri-d214-10m", "yang-wu-2001-vehicle", v, model="QC", n_modes=1)
    h = _raw_history("fixed-step", "yang-wu-2001-vehicle", "QC", n_modes=1, speed=v)
    s = setup("erri-d214-10m", mt.AnalysisOptions(n_modes=1))
    T = 1.0 / s.modes.f[0]
    tau = np.arange(0.0, 3 * T, T / 4000)
    _, qdd = _free_ivp(s, h["q_exit"], h["qd_exit"], tau)
    acc = np.abs(s.phi_obs @ qdd)[0]
    pk = r.peak_acceleration
    assert pk.t > h["t_exit"]
    assert pk.value == pytest.approx(acc.max(), rel=1e-6)
    assert pk.t == pytest.approx(h["t_exit"] + tau[np.argmax(acc)], abs=1e-4)
