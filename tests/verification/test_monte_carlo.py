"""Monte Carlo over random track profiles (issue 14): statistics, reproducibility, resume,
the Annex C comparison's ingredients.

References: the coverage of textbook confidence intervals on normal samples (Student t,
chi-square, order statistics), the 1/sqrt(N) law of the standard error, the beam's static
deflection P L^3 / (48 EI), EN 1991-2 Annex C eq. (C.4) (`codes.en1991_2.irregularity_factor`)
and the package's own smooth-track sweep.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.cli import main
from modal_tbi.codes import en1991_2 as ec
from modal_tbi.stats.montecarlo import running_mean, sample_statistics
from modal_tbi.studies.monte_carlo import _static_displacement, monte_carlo

BRIDGE = "erri-d214-10m"
KMH = 1 / 3.6
SPEEDS = np.array([240.0, 280.0]) * KMH


def _train():
    return mt.trains.ice2(n_carriages=1)


def test_intervals_have_their_nominal_coverage():
    """Over 2000 samples of N = 60 normal values the 95 % intervals of the mean and of the
    standard deviation contain the true values 95 % of the time (binomial 3-sigma band of
    2000 trials: +-1.5 %), and the distribution-free interval of the 90 % fractile at least
    95 % of the time (order statistics are conservative by construction).  With N = 30 the
    upper bound of that interval does not exist (1 - 0.9^30 < 0.975): NaN."""
    rng = np.random.default_rng(11)
    mu, sigma, p = 2.0, 0.5, 0.9
    x = rng.normal(mu, sigma, size=(60, 2000))
    st = sample_statistics(x, p=p, confidence=0.95)
    q_true = mu + sigma * 1.2815515655446004  # the normal 90 % quantile
    cover_mean = np.mean((st.mean_low <= mu) & (mu <= st.mean_high))
    cover_std = np.mean((st.std_low <= sigma) & (sigma <= st.std_high))
    cover_q = np.mean((st.fractile_low <= q_true) & (q_true <= st.fractile_high))
    assert cover_mean == pytest.approx(0.95, abs=0.015)
    assert cover_std == pytest.approx(0.95, abs=0.015)
    assert 0.95 - 0.015 <= cover_q <= 1.0
    small = sample_statistics(x[:30, :3], p=p, confidence=0.95)
    assert np.all(np.isnan(small.fractile_high)) and np.all(np.isfinite(small.fractile_low))


def test_statistics_of_a_small_sample_by_hand():
    """x = 1, 2, 3, 4: s = sqrt(5/3) = 1.2909944 (ddof 1), the 95 % interval of the mean
    2.5 +- t(0.975, 3) s / 2 = 2.5 +- 2.05426; the 95 % fractile of 1 ... 101 is 96 (linear
    between order statistics) and lies inside its interval."""
    st = sample_statistics(np.array([[1.0], [2.0], [3.0], [4.0]]))
    assert st.std[0] == pytest.approx(math.sqrt(5.0 / 3.0), rel=1e-12)
    assert st.mean_high[0] - st.mean[0] == pytest.approx(2.05426, rel=1e-5)
    big = sample_statistics(np.arange(1.0, 102.0)[:, None], p=0.95)
    assert big.fractile[0] == 96.0
    assert big.fractile_low[0] <= big.fractile[0] <= big.fractile_high[0]


def test_result_convergence_and_its_fractile_settings():
    """`MonteCarloResult.convergence` is the running mean of each realisation's worst speed;
    `statistics` uses the study's fractile and confidence."""
    from modal_tbi.results.monte_carlo import MonteCarloResult

    x = np.random.default_rng(1).uniform(size=(5, 3))
    r = MonteCarloResult(
        "b",
        "t",
        "SIM",
        "german-low",
        0,
        np.array([60.0, 70.0, 80.0]),
        {"acceleration": x},
        {"acceleration": np.zeros(3)},
        1.0,
        np.zeros(3),
        info={"fractile": 0.9, "confidence": 0.8},
    )
    n, mean, _ = r.convergence()
    assert n.tolist() == [2, 3, 4, 5]
    assert mean[-1] == pytest.approx(x.max(axis=1).mean(), rel=1e-12)
    st = r.statistics()
    assert st.p == 0.9 and st.confidence == 0.8


def test_standard_error_falls_as_one_over_root_n():
    """The running standard error of the mean is s_N / sqrt(N) (its definition) and falls as
    1/sqrt(N): from N = 100 to 400 by a factor 2 within 10 % (the spread of s_N at N = 100 is
    7 %)."""
    x = np.random.default_rng(5).exponential(1.0, size=400)
    n, m, se = running_mean(x)
    assert n[0] == 2 and n[-1] == 400
    assert m[-1] == pytest.approx(x.mean(), rel=1e-12)
    assert se[-1] == pytest.approx(x.std(ddof=1) / 20.0, rel=1e-12)
    assert se[n == 100][0] / se[-1] == pytest.approx(2.0, rel=0.1)


def test_bad_statistics_inputs_are_one_line_errors():
    with pytest.raises(mt.InvalidModelError, match="fractile"):
        sample_statistics(np.ones((3, 2)), p=1.5)
    with pytest.raises(mt.InvalidModelError, match="samples"):
        sample_statistics(np.ones((1, 2)))


def test_static_deflection_is_the_beam_formula():
    """One axle of 100 kN on a simply supported 10 m beam: the largest midspan deflection is
    P L^3 / (48 EI), reached with the axle at midspan (train positions every 0.05 m hit it
    exactly); the modal series (40 modes) converges as 1/n^4: its truncation is 1e-5 (the
    three modes of the EN set would miss 2.3e-3); 1e-4 asserted."""
    beam = mt.SimplySupportedBeam(span=10.0, EI=1e10, mass_per_length=1e4, damping_ratio=0.01)
    tr = mt.trains.regular_train(1, 10.0, 100e3)
    w = _static_displacement(beam, tr, None)
    assert w == pytest.approx(100e3 * 10.0**3 / (48 * 1e10), rel=1e-4)


@pytest.fixture(scope="module")
def serial_run():
    return monte_carlo(BRIDGE, _train(), SPEEDS, "SIM", "german-low", 3, seed=4, executor="serial")


def test_same_seed_same_numbers_on_any_number_of_workers(serial_run):
    """Realisation i's profile depends on (seed, i) only: two worker processes give the serial
    run's numbers exactly; another seed gives other numbers."""
    two = monte_carlo(BRIDGE, _train(), SPEEDS, "SIM", "german-low", 3, seed=4, workers=2)
    for q in serial_run.samples:
        np.testing.assert_array_equal(two.samples[q], serial_run.samples[q])
    other = monte_carlo(BRIDGE, _train(), SPEEDS, "SIM", "german-low", 2, seed=5, workers=1)
    assert not np.allclose(other.samples["acceleration"], serial_run.samples["acceleration"][:2])
    # no realisation of one seed is one of another's (streams do not overlap)
    for row in other.samples["acceleration"]:
        assert not np.any(np.all(row == serial_run.samples["acceleration"], axis=1))


def test_realisation_i_is_the_ith_spawned_seed_sequence():
    """Realisation i's phases are those of ``SeedSequence(seed).spawn(n)[i]`` (the module's
    statement), exactly."""
    from modal_tbi.excitation.io import spectrum_function
    from modal_tbi.excitation.profiles import random_profile
    from modal_tbi.studies.monte_carlo import _profile

    task = {"index": 2, "seed": 7, "spectrum": "german-low", "wavelengths": [1.0, 80.0]}
    task |= {"n_waves": 50, "lead_in": 100.0}
    child = np.random.SeedSequence(7).spawn(3)[2]
    ref = random_profile(
        spectrum_function("german-low"), (1.0, 80.0), 50, seed=np.random.default_rng(child)
    )
    np.testing.assert_array_equal(_profile(task).profile.phase, ref.phase)


def test_smooth_row_is_the_smooth_track_sweep_and_profiles_differ(serial_run):
    """The smooth-track row is `sweep` without a profile (same numbers); the realisations
    differ from it and from each other; Annex C phi'' is eq. (C.4) of the deck."""
    ref = mt.sweep(BRIDGE, _train(), SPEEDS, models=("SIM",), step_check=False)
    np.testing.assert_allclose(
        serial_run.smooth["acceleration"], ref.results["SIM"].acceleration[0].max(axis=0)
    )
    acc = serial_run.samples["acceleration"]
    assert np.all(acc.std(axis=0) > 1e-3 * acc.mean(axis=0))
    assert np.all(np.abs(acc - serial_run.smooth["acceleration"]) > 0)
    L_phi = ec.determinant_length([10.0])
    n0 = serial_run.info["n0_hz"]
    assert n0 == pytest.approx(float(mt.load_bridge(BRIDGE).modes().f[0]), rel=1e-12)
    assert serial_run.phi_double_prime[0] == pytest.approx(
        ec.irregularity_factor(L_phi, n0, SPEEDS[0])
    )
    doc = json.loads(json.dumps(serial_run.to_dict()))
    assert doc["n_realisations"] == 3
    assert set(doc["quantities"]) >= {"acceleration", "displacement", "load_ratio"}


def test_checkpoint_resumes_and_adds_realisations(tmp_path, serial_run):
    """A run with a checkpoint writes one row per realisation (and the smooth one); rerun with
    more realisations it computes only the new ones and the shared ones are identical."""
    ck = tmp_path / "mc.jsonl"
    first = monte_carlo(
        BRIDGE, _train(), SPEEDS, "SIM", "german-low", 2, seed=4, executor="serial", checkpoint=ck
    )
    assert len(ck.read_text().splitlines()) == 3
    more = monte_carlo(
        BRIDGE, _train(), SPEEDS, "SIM", "german-low", 3, seed=4, executor="serial", checkpoint=ck
    )
    assert len(ck.read_text().splitlines()) == 4
    np.testing.assert_array_equal(more.samples["acceleration"][:2], first.samples["acceleration"])
    np.testing.assert_array_equal(more.samples["acceleration"], serial_run.samples["acceleration"])


def test_monte_carlo_cli(tmp_path, capsys):
    out = tmp_path / "mc.json"
    rc = main(
        [
            "monte-carlo",
            BRIDGE,
            "ICE2",
            "--speeds",
            "260:280:20",
            "--realisations",
            "2",
            "--workers",
            "1",
            "--json",
            "--out",
            str(out),
            "--quiet",
        ]
    )
    doc = json.loads(capsys.readouterr().out)
    assert rc == 0 and doc["n_realisations"] == 2 and doc["spectrum"] == "german-low"
    assert json.loads(out.read_text())["seed"] == 0
    assert math.isfinite(doc["phi_double_prime"][0])


@pytest.mark.parametrize(
    "argv, flag",
    [
        (["--fractile", "1.5"], "--fractile"),
        (["--spectrum", "fra-9"], "--spectrum"),
        (["--model", "MF"], "model"),
        (["--wavelengths", "80"], "--wavelengths"),
        (["--wavelengths", "80,1"], "wavelengths"),
        (["--realisations", "1"], "n_realisations"),
        (["--lead-in", "0"], "--lead-in"),
    ],
)
def test_monte_carlo_cli_bad_input(argv, flag, capsys):
    rc = main(["monte-carlo", BRIDGE, "ICE2", "--speeds", "260:280:20", *argv])
    err = capsys.readouterr().err
    assert rc == 2 and flag in err and len(err.strip().splitlines()) == 1


def test_profile_flag_of_run_and_sweep(tmp_path, capsys):
    """--profile reads a profile file; the JSON carries Delta Q / Q and the profile's
    description; a missing file is a one-line error (exit 2)."""
    prof = tmp_path / "dip.toml"
    prof.write_text('type = "dip"\ndepth_m = 0.002\nlength_m = 2.0\nstart_m = 3.0\n')
    rc = main(["run", BRIDGE, "ICE2", "--speed", "250", "--model", "SIM", "--profile", str(prof)])
    assert rc == 0 and "Delta Q / Q" in capsys.readouterr().out
    rc = main(
        ["sweep", BRIDGE, "ICE2", "--speeds", "250:260:10", "--models", "SIM", "--json"]
        + ["--profile", str(prof), "--lead-in", "50"]
    )
    doc = json.loads(capsys.readouterr().out)
    assert rc == 0 and doc["info"]["irregularity"]["lead_in_m"] == 50.0
    assert doc["results"]["SIM"]["max_load_ratio"] > 0
    rc = main(["sweep", BRIDGE, "ICE2", "--speeds", "250:260:10", "--profile", "nope.toml"])
    assert rc == 2 and "--profile" in capsys.readouterr().err
    rc = main(["sweep", BRIDGE, "ICE2", "--speeds", "250:260:10", "--profile", str(prof)])
    assert rc == 2 and "interaction model" in capsys.readouterr().err


def test_model_names_are_canonical_and_multi_span_bridges_get_their_own_l_phi():
    """``model="sim"`` is SIM (as in `sweep`); a continuous viaduct's phi'' uses Table 6.2's
    L_Phi of its spans (not the total length), a mode table caps the static solution at its
    own modes, and a series of decks has no one L_Phi (no Annex C verdict)."""
    v = np.array([200.0]) * KMH
    r = monte_carlo("sbd-three-span", _train(), v, "sim", "german-low", 2, executor="serial")
    assert r.model == "SIM"
    L_phi = ec.determinant_length([17.4, 20.3, 19.3], continuous=True)  # Table 6.2: 24.7 m
    assert r.info["determinant_length_m"] == pytest.approx(L_phi)
    assert r.phi_double_prime[0] == pytest.approx(
        ec.irregularity_factor(L_phi, r.info["n0_hz"], v[0])
    )
    fe = monte_carlo("ava-fe", _train(), v, "SIM", "german-low", 2, executor="serial")
    assert fe.static_displacement > 0
    series = monte_carlo("series-3x10m", _train(), v, "SIM", "german-low", 2, executor="serial")
    assert series.phi_double_prime_check()["conservative"] is None
