"""Screening with interaction models: loss of wheel-rail contact recorded per run, warned once,
and effects estimated without those runs (least squares on the unbalanced remainder)."""

from __future__ import annotations

import csv
import dataclasses as dc
import json
import warnings

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.errors import ContactLossWarning, InvalidModelError
from modal_tbi.stats.doe import Lenth, estimate_effects, fractional_factorial, full_factorial
from modal_tbi.studies import factorial
from modal_tbi.studies.factorial import Factor, ScreeningResult, screen

# The light, flexible 10 m beam of test_damping_fit (f1 = 7.9 Hz) at 350 km/h under ICE 2
# with SIM: at low EI the wheels lift off (F/P < 0) unless the deck is light *and* well damped
# (measured: runs 0, 2 and 6 of the 2^3 design below lose contact, the others keep it with
# F/P >= 0.039; the five stiff-deck runs have F/P > 0.58).
BEAM = mt.SimplySupportedBeam(10.0, 3.8e8, 1500.0, 0.01)
FACTORS = [
    Factor("EI", "EI", 3.8e8, 1.5e9),
    Factor("m", "mass_per_length", 1500.0, 6000.0),
    Factor("zeta", "damping_ratio", 0.01, 0.04),
]
SPEEDS = np.array([350.0]) / 3.6
LOST = [0, 2, 6]


@pytest.fixture(scope="module")
def screened():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = screen(BEAM, "ICE2", FACTORS, SPEEDS, model="SIM", max_order=1, workers=1)
    return r, [w for w in caught if issubclass(w.category, ContactLossWarning)]


def _direct_sweep(row):
    """The run of a design row swept directly (no screening code involved)."""
    ei, m, z = (f.low if x < 0 else f.high for f, x in zip(FACTORS, row, strict=True))
    b = mt.SimplySupportedBeam(10.0, ei, m, z)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return mt.sweep(b, "ICE2", SPEEDS, models=("SIM",)).results["SIM"]


def test_contact_flag_per_run_equals_a_direct_sweep(screened):
    """Per run, the flag and the minimum contact ratio are the direct sweep's (same
    computation: rtol 1e-12), and the runs known to lose contact do."""
    r, _ = screened
    assert r.contact_loss.dtype == bool and r.contact_loss.shape == (8,)
    for i, row in enumerate(r.design):
        ms = _direct_sweep(row)
        assert bool(r.contact_loss[i]) == bool(ms.contact_loss), i
        assert r.min_contact_ratio[i] == pytest.approx(ms.min_contact_ratio.min(), rel=1e-12)
        assert bool(r.contact_loss[i]) == bool(ms.min_contact_ratio.min() < 0)
    assert np.nonzero(r.contact_loss)[0].tolist() == LOST
    assert r.n_contact_loss == 3 and r.runs_ok.tolist() == [i not in LOST for i in range(8)]


def test_one_warning_names_the_count(screened):
    r, caught = screened
    assert len(caught) == 1
    msg = str(caught[0].message)
    assert "3 of 8 runs lost wheel-rail contact" in msg and "run(s) 0, 2, 6" in msg
    assert msg not in r.warnings  # the flags are the record; `warnings` keeps its meaning


def test_json_and_csv_carry_the_contact_record(screened, tmp_path):
    r, _ = screened
    doc = r.to_dict()
    for key in ("effects", "mean", "lenth_pse", "significant", "design", "y", "warnings"):
        assert key in doc  # the old keys stay
    assert doc["contact_loss"] == r.contact_loss.tolist() and doc["n_contact_loss"] == 3
    np.testing.assert_allclose(doc["min_contact_ratio"], r.min_contact_ratio, rtol=0)
    assert doc["effects_without_contact_loss"] == r.effects_without_contact_loss()
    json.dumps(doc, allow_nan=False)
    with open(r.to_csv(tmp_path / "runs.csv"), newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r_["contact_loss"] for r_ in rows] == [str(i in LOST).lower() for i in range(8)]
    np.testing.assert_allclose([float(x["y"]) for x in rows], r.y, rtol=1e-9)
    np.testing.assert_allclose(
        [float(x["min_contact_ratio"]) for x in rows], r.min_contact_ratio, rtol=1e-5
    )
    assert [[int(x[n]) for n in r.names] for x in rows] == r.design.astype(int).tolist()


def test_effects_without_contact_loss_are_least_squares(screened):
    """The 5 runs that kept contact, main effects only: the normal equations of
    y = mean + sum(effect/2) x solved by hand give the same effects (rtol 1e-10: round-off)."""
    r, _ = screened
    ok = ~r.contact_loss
    A = np.column_stack([np.ones(8), r.design])[ok]
    beta = np.linalg.solve(A.T @ A, A.T @ r.y[ok])
    e = r.effects_without_contact_loss()
    assert list(e) == ["mean", "EI", "m", "zeta"]
    np.testing.assert_allclose([e[k] for k in e], [beta[0], *(2 * beta[1:])], rtol=1e-10)
    # the full-design estimate (every run) is the difference of means, kept as it was
    assert r.effects == estimate_effects(r.design, r.y, r.names, max_order=1)


def test_unestimable_effects_are_refused(screened):
    """With interactions (7 parameters) the 5 remaining runs cannot separate the effects: a
    clear error, and ``null`` in the JSON document (the warning says why)."""
    r, _ = screened
    r2 = dc.replace(r, effects=estimate_effects(r.design, r.y, r.names, max_order=2))
    with pytest.raises(InvalidModelError, match="cannot separate the mean and 6 effect"):
        r2.effects_without_contact_loss()
    assert r2.to_dict()["effects_without_contact_loss"] is None


def _result(X, y, names, lost, max_order=None):
    eff = estimate_effects(X, y, names, max_order=max_order)
    n = len(y)
    return ScreeningResult(
        names=tuple(names),
        design=X,
        response="acceleration",
        y=np.asarray(y, dtype=float),
        effects=eff,
        lenth=Lenth(1.0, 1.0, 1.0, ()),
        aliases={},
        warnings=(),
        critical_speeds=np.full(n, 80.0),
        contact_loss=np.isin(np.arange(n), lost),
        min_contact_ratio=np.zeros(n),
    )


def test_least_squares_recovers_an_exact_model():
    """y exactly linear with an A*B interaction: any runs left out, the fit recovers the
    effects (2 x coefficients) to round-off; nothing left out gives `effects` itself."""
    X = full_factorial(4)
    y = 5.0 + 0.5 * (2.0 * X[:, 0] - 1.0 * X[:, 1] + 0.4 * X[:, 2] + 0.6 * X[:, 0] * X[:, 1])
    r = _result(X, y, "ABCD", lost=[1, 6, 11], max_order=2)
    e = r.effects_without_contact_loss()
    want = {"mean": 5.0, "A": 2.0, "B": -1.0, "C": 0.4, "D": 0.0, "A*B": 0.6}
    want.update({k: 0.0 for k in ("A*C", "A*D", "B*C", "B*D", "C*D")})
    assert e.keys() == want.keys()
    np.testing.assert_allclose([e[k] for k in want], list(want.values()), atol=1e-12)
    r0 = _result(X, y, "ABCD", lost=[], max_order=2)
    assert r0.effects_without_contact_loss() == r0.effects and r0.n_contact_loss == 0


def test_aliased_effects_of_a_fraction_share_the_estimate():
    """2^(4-1) with D = ABC: A*B is aliased with C*D.  One run left out, main effects and
    two-factor interactions are 1 + 4 + 3 alias groups = 8 parameters for 7 runs: refused;
    main effects only are fitted (checked against lstsq by hand)."""
    X = fractional_factorial(3, "D=ABC").matrix
    rng = np.random.default_rng(3)
    y = 10 + X @ np.array([1.0, -0.5, 0.3, 0.2]) + 0.05 * rng.standard_normal(8)
    r = _result(X, y, "ABCD", lost=[5], max_order=2)
    full = _result(X, y, "ABCD", lost=[], max_order=2).effects_without_contact_loss()
    assert full["A*B"] == full["C*D"]  # as estimate_effects gives them
    # the least-squares path on every run of the fraction reproduces them (aliased columns
    # fitted once, signs kept): rtol 1e-10, round-off
    names = [k for k in full if k != "mean"]
    ls = factorial._least_squares_effects(X, y, "ABCD", names, np.ones(8, bool), False)
    np.testing.assert_allclose([ls[k] for k in full], list(full.values()), rtol=1e-10, atol=1e-12)
    with pytest.raises(InvalidModelError, match="7 of 8 runs"):
        r.effects_without_contact_loss()
    r1 = _result(X, y, "ABCD", lost=[5], max_order=1)
    ok = np.arange(8) != 5
    beta = np.linalg.lstsq(np.column_stack([np.ones(8), X])[ok], y[ok], rcond=None)[0]
    e = r1.effects_without_contact_loss()
    np.testing.assert_allclose([e[k] for k in "ABCD"], 2 * beta[1:], rtol=1e-10)


DESIGN = """
bridge = "erri-d214-10m"
train = "ICE2"
speeds_kmh = "300,350"
model = "SIM"
workers = 1

[[factor]]
name = "EI"
parameter = "EI"
relative = 0.2

[[factor]]
name = "load"
parameter = "axle_load"
low = 1.0
high = 2.0
"""


def _fake_runs(monkeypatch, lost):
    def run_tasks(tasks, func, **kwargs):
        return [
            {
                "key": t["key"],
                "value": 2.0 + i + 0.1 * i * i,
                "edge": False,
                "speed": t["speeds"][0],
                "contact_loss": i in lost,
                "min_contact_ratio": -0.2 if i in lost else 0.5,
            }
            for i, t in enumerate(tasks)
        ]

    monkeypatch.setattr(factorial, "run_tasks", run_tasks)


def test_screen_cli_shows_the_count(tmp_path, monkeypatch, capsys):
    """Text output says how many runs lost contact (runs faked: the CLI is tested, not the
    solver); --json carries the flags and one warning reaches stderr."""
    from modal_tbi.cli import main

    f = tmp_path / "design.toml"
    f.write_text(DESIGN)
    _fake_runs(monkeypatch, lost={3})
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        assert main(["screen", str(f)]) == 0
    out = capsys.readouterr().out
    assert "runs that lost wheel-rail contact: 1 of 4" in out
    assert "run(s) 3: responses invalid; too few runs left" in out
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert main(["screen", str(f), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["contact_loss"] == [False, False, False, True] and doc["n_contact_loss"] == 1
    assert sum(issubclass(w.category, ContactLossWarning) for w in caught) == 1
    _fake_runs(monkeypatch, lost=set())
    assert main(["screen", str(f)]) == 0
    assert "runs that lost wheel-rail contact: 0 of 4" in capsys.readouterr().out
