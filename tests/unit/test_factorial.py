"""Factorial screening of train–bridge systems (`modal_tbi.studies.factorial`): the design
file and the ``screen`` command, the factors' checks, the result document and the effect plots.
The designs and effects themselves are tested in test_doe.py."""

from __future__ import annotations

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.errors import InvalidModelError
from modal_tbi.stats import doe
from modal_tbi.studies import factorial

DESIGN = """
bridge = "erri-d214-10m"
train = "ICE2"
speeds_kmh = "280:340:4"
response = "acceleration"
workers = 1

[[factor]]
name = "EI"
parameter = "EI"
relative = 0.05

[[factor]]
name = "load"
parameter = "axle_load"
low = 1.0
high = 2.0
"""


def test_screen_cli_end_to_end(tmp_path, capsys):
    """MF screening of EI and axle load from a design TOML through the CLI: the MF model is
    linear, so the runs at load x2 are exactly twice those at x1 (rtol 1e-9, round-off)."""
    import json

    from modal_tbi.cli import main

    f = tmp_path / "design.toml"
    f.write_text(DESIGN)
    rc = main(["screen", str(f), "--json", "--plot", str(tmp_path / "hn.png")])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    for key in ("effects", "mean", "lenth_pse", "significant"):
        assert key in doc
    y = np.array(doc["y"])
    np.testing.assert_allclose(y[2:], 2 * y[:2], rtol=1e-9)  # runs 2, 3 have load high
    assert (tmp_path / "hn.png").stat().st_size > 1000
    f.write_text(DESIGN.replace('parameter = "EI"', 'parameter = "colour"'))
    assert main(["screen", str(f)]) == 2


def test_screening_plots(mplcleanup):
    from modal_tbi import plotting

    X = doe.full_factorial(3)
    y = 1 + X[:, 0] - 0.5 * X[:, 1] * X[:, 2]
    e = doe.estimate_effects(X, y, list("ABC"))
    for ax in (
        plotting.plot_half_normal(e, lenth=doe.lenth(e)),
        plotting.plot_normal(e),
        plotting.plot_marginal_means(X, y, list("ABC")),
        plotting.plot_interaction(X, y, list("ABC"), "B", "C"),
    ):
        assert ax.has_data()


def test_support_factor_on_a_simply_supported_bridge_is_bad_input():
    """A relative k_phi factor on a bridge without springs is a one-line input error naming the
    factor (it used to end in an AttributeError before any run)."""
    with pytest.raises(InvalidModelError, match="factor kphi.*spring-supported"):
        factorial.screen(
            "erri-d214-10m",
            "ICE2",
            [
                factorial.Factor("kphi", "k_phi", relative=0.2),
                factorial.Factor("EI", "EI", relative=0.1),
            ],
            np.array([200.0, 210.0]) / 3.6,
            workers=1,
        )


# --- issue 13: designs that used to be accepted when wrong ---


def _fake_runs(monkeypatch):
    from modal_tbi.studies import factorial

    def run_tasks(tasks, func, **kwargs):
        return [
            {"key": t["key"], "value": 2.0 + i, "edge": False, "speed": t["speeds"][0]}
            for i, t in enumerate(tasks)
        ]

    monkeypatch.setattr(factorial, "run_tasks", run_tasks)


def test_screen_rejects_constant_and_duplicate_factors(monkeypatch):
    _fake_runs(monkeypatch)
    v = np.array([280.0, 290.0]) / 3.6
    ei = factorial.Factor("EI", "EI", relative=0.1)
    cases = [
        ([ei, factorial.Factor("m", "mass_per_length", 1e4, 1e4)], "low and high are equal"),
        ([ei, factorial.Factor("EI2", "EI", relative=0.2)], "already used by factor 'EI'"),
        (
            [ei, factorial.Factor("EI", "mass_per_length", relative=0.2)],
            "already used by factor 'EI'",
        ),
        ([ei, factorial.Factor("m", "mass_per_length", "1e4", 2e4)], "finite numbers"),
        ([ei, factorial.Factor("z", "damping_ratio", 0.01, 0.7)], "damping"),
        ([ei, factorial.Factor("x", "colour", relative=0.1)], "use one of"),
        ([ei, factorial.Factor("model", "model", "MF", "mf")], "low and high are equal"),
        ([ei], "at least 2 factors"),
    ]
    for factors, phrase in cases:
        with pytest.raises(InvalidModelError, match=phrase):
            factorial.screen("erri-d214-10m", "ICE2", factors, v)
    with pytest.raises(InvalidModelError, match="log"):
        factorial.screen(
            "erri-d214-10m", "ICE2", [ei, factorial.Factor("l", "axle_load", 1.0, 2.0)], v, log="no"
        )


def test_screen_generated_letters_follow_the_factor_order(monkeypatch):
    _fake_runs(monkeypatch)
    v = np.array([280.0]) / 3.6
    f = [
        factorial.Factor("EI", "EI", relative=0.1),
        factorial.Factor("m", "mass_per_length", relative=0.1),
        factorial.Factor("z", "damping_ratio", 0.01, 0.02),
        factorial.Factor("l", "axle_load", 1.0, 1.2),
    ]
    r = factorial.screen("erri-d214-10m", "ICE2", f, v, generators="D=ABC")
    assert r.design.shape == (8, 4) and r.aliases["A"] == ["BCD"]
    np.testing.assert_array_equal(r.design[:, 3], np.prod(r.design[:, :3], axis=1))
    with pytest.raises(InvalidModelError, match="the generated ones D"):
        factorial.screen("erri-d214-10m", "ICE2", f, v, generators="E=ABC")
    with pytest.raises(InvalidModelError, match="at least 3 factors"):
        factorial.screen("erri-d214-10m", "ICE2", f[:2], v, generators="E=ABCD")


def test_screening_json_has_no_nan():
    from modal_tbi.stats.doe import Lenth
    from modal_tbi.studies.factorial import ScreeningResult

    r = ScreeningResult(
        names=("A", "B"),
        design=doe.full_factorial(2),
        response="acceleration",
        y=np.array([1.0, 2.0, 3.0, np.nan]),
        effects={"mean": float("nan"), "A": 1.0, "B": float("inf"), "A*B": 0.0},
        lenth=Lenth(pse=float("nan"), me=float("nan"), sme=float("nan"), significant=()),
        aliases={},
        warnings=(),
        critical_speeds=np.full(4, 80.0),
    )
    import json

    doc = r.to_dict()
    assert doc["mean"] is None and doc["effects"]["B"] is None and doc["y"][3] is None
    json.dumps(doc, allow_nan=False)


def test_readme_screening_design_runs(tmp_path, monkeypatch):
    """The design TOML of the README is valid (it used to give E=ABCD with two factors)."""
    import re
    from pathlib import Path

    from modal_tbi.studies.factorial import load_design, run_design

    _fake_runs(monkeypatch)
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    block = re.search(r"Design file.*?```toml\n(.*?)```", readme, re.S).group(1)
    text = "\n".join(line[2:] if line.startswith("  ") else line for line in block.splitlines())
    f = tmp_path / "design.toml"
    f.write_text(text)
    d = load_design(f)
    r = run_design(d)
    assert len(d.factors) >= 3 and r.design.shape[1] == len(d.factors)


def test_per_span_bridges_are_refused_for_bridge_factors():
    """A continuous beam with per-span EI (and a series of decks) has no single EI to vary:
    a one-line error naming the factor (it used to end in a TypeError); a continuous beam with
    one EI takes the factor."""
    from modal_tbi.studies.factorial import _levels

    per_span = mt.ContinuousBeam([10.0, 12.0], [3.8e9, 5e9], 1e4, 0.01, name="two")
    factor = factorial.Factor("EI", "EI", relative=0.1)
    with pytest.raises(InvalidModelError, match="factor EI.*per-span values"):
        _levels(factor, per_span)
    series = mt.SpanSeries([mt.SimplySupportedBeam(10.0, 3.8e9, 1e4, 0.01)] * 2)
    with pytest.raises(InvalidModelError, match="factor EI.*has none"):
        _levels(factor, series)
    one = mt.ContinuousBeam([10.0, 12.0], 3.8e9, 1e4, 0.01)
    assert _levels(factor, one) == pytest.approx((0.9 * 3.8e9, 1.1 * 3.8e9))


def test_runs_at_the_band_edge_are_one_note():
    """Three of five runs with their maximum at the last speed: one note naming how many,
    which runs and the edge speed, not one line per run (issue 24)."""
    from modal_tbi.studies.factorial import _edge_warnings

    rows = [{"edge": e, "speed": 350.0 / 3.6} for e in (True, False, True, True, False)]
    (note,) = _edge_warnings(rows)
    assert note.startswith("3 of 5 runs have their maximum at the edge of the speed range")
    assert "350 km/h; run(s) 0, 2, 3" in note
    assert _edge_warnings([{"edge": False, "speed": 1.0}]) == ()
