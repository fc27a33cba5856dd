"""Two-level factorial designs and effect estimates (domain.md section 5; Box, Hunter & Hunter)."""

from __future__ import annotations

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi import screening as sc  # the compatibility path: doe + factorial in one
from modal_tbi.errors import InvalidModelError


def test_worked_example_exact():
    """domain.md: Y00 = 26.74, Y10 = 29.29, Y01 = 25.49, Y11 = 27.92 (first index S) gives
    mu = 27.36, S = 2.49, M = -1.31, S*M = -0.06 (rounded to 2 decimals as published)."""
    X = sc.full_factorial(2)
    y = [26.74, 29.29, 25.49, 27.92]  # standard order: S alternates fastest
    e = sc.estimate_effects(X, y, ["S", "M"])
    assert round(e["mean"], 2) == 27.36 and round(e["S"], 2) == 2.49
    assert round(e["M"], 2) == -1.31 and round(e["S*M"], 2) == -0.06
    # the +-1 regression form reproduces every run exactly
    for row, yy in zip(X, y, strict=True):
        assert sc.predict(e, {"S": row[0], "M": row[1]}) == pytest.approx(yy, abs=1e-12)


def test_full_factorial_standard_order():
    X = sc.full_factorial(3)
    assert X.shape == (8, 3)
    np.testing.assert_array_equal(X[:, 0], [-1, 1, -1, 1, -1, 1, -1, 1])
    np.testing.assert_array_equal(X[:, 2], [-1, -1, -1, -1, 1, 1, 1, 1])
    assert np.allclose(X.T @ X, 8 * np.eye(3))  # orthogonal columns


def test_2_7_4_resolution_iii():
    """Textbook 2^(7-4)_III with D = AB, E = AC, F = BC, G = ABC: 16 defining words (15 + I),
    shortest of length 3; A aliased with BD, CE, FG (Box, Hunter & Hunter Table 6.2)."""
    d = sc.fractional_factorial(3, "D=AB, E=AC, F=BC, G=ABC")
    assert d.matrix.shape == (8, 7) and d.resolution == 3 and len(d.defining_relation) == 15
    assert {"ABD", "ACE", "BCF", "ABCG"} <= set(d.defining_relation)
    al = d.aliases(2)
    assert {"BD", "CE", "FG"} <= set(al["A"])
    X = d.matrix
    assert np.allclose(X.T @ X, 8 * np.eye(7))


def test_2_5_1_resolution_v():
    """2^(5-1)_V with E = ABCD: I = ABCDE; main effects aliased with 4-factor, 2-factor with
    3-factor interactions."""
    d = sc.fractional_factorial(4, {"E": "ABCD"})
    assert d.resolution == 5 and d.defining_relation == ("ABCDE",)
    al = d.aliases(2)
    assert al["A"] == ["BCDE"] and al["AB"] == ["CDE"]


def test_lenth_pse_and_significance():
    """Lenth (1989): with one large effect among small ones it is the only significant one."""
    rng = np.random.default_rng(1)
    X = sc.full_factorial(4)
    names = list("ABCD")
    y = 10 + 3.0 * X[:, 0] + 0.05 * rng.standard_normal(16)
    e = sc.estimate_effects(X, y, names)
    L = sc.lenth(e)
    assert L.significant == ("A",)
    assert 0 < L.pse < 0.2 and L.me > L.pse and L.sme > L.me


def test_log_transform_and_replicates():
    X = sc.full_factorial(2)
    y = np.exp(1 + 0.2 * X[:, 0] - 0.1 * X[:, 1])
    e = sc.estimate_effects(X, y, ["A", "B"], log=True)
    assert e["A"] == pytest.approx(0.4) and e["B"] == pytest.approx(-0.2) and abs(e["A*B"]) < 1e-12
    reps = np.column_stack([y, y * 1.0])
    assert sc.estimate_effects(X, reps, ["A", "B"])["A"] == pytest.approx(
        sc.estimate_effects(X, y, ["A", "B"])["A"]
    )
    with pytest.raises(InvalidModelError, match="positive"):
        sc.estimate_effects(X, -y, ["A", "B"], log=True)


def test_half_normal_scores_sorted():
    e = {"mean": 1.0, "A": 3.0, "B": -0.1, "A*B": 0.5}
    names, vals, q = sc.half_normal_scores(e)
    assert names == ["B", "A*B", "A"] and np.all(np.diff(vals) >= 0) and np.all(np.diff(q) > 0)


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

    X = sc.full_factorial(3)
    y = 1 + X[:, 0] - 0.5 * X[:, 1] * X[:, 2]
    e = sc.estimate_effects(X, y, list("ABC"))
    for ax in (
        plotting.plot_half_normal(e, lenth=sc.lenth(e)),
        plotting.plot_normal(e),
        plotting.plot_marginal_means(X, y, list("ABC")),
        plotting.plot_interaction(X, y, list("ABC"), "B", "C"),
    ):
        assert ax.has_data()


def test_support_factor_on_a_simply_supported_bridge_is_bad_input():
    """A relative k_phi factor on a bridge without springs is a one-line input error naming the
    factor (it used to end in an AttributeError before any run)."""
    with pytest.raises(InvalidModelError, match="factor kphi.*spring-supported"):
        sc.screen(
            "erri-d214-10m",
            "ICE2",
            [sc.Factor("kphi", "k_phi", relative=0.2), sc.Factor("EI", "EI", relative=0.1)],
            np.array([200.0, 210.0]) / 3.6,
            workers=1,
        )


# --- issue 13: designs that used to be accepted when wrong ---


def test_generator_words_are_checked():
    """D=AAB used to give a column equal to B with a reported resolution III; a one-letter
    word, a repeated generated letter, I and two equal words are rejected the same way."""
    for bad, phrase in [
        ("D=AAB", "a letter repeats"),
        ("D=B", "confounded main effects"),
        ("D=AB, D=AC", "generated twice"),
        ("I=AB", "identity"),
        ("D=AB, E=AB", "resolution II"),
        ("C=AB", "is a base factor"),
        ("D=AE", "is not a base factor"),
    ]:
        with pytest.raises(InvalidModelError, match=phrase):
            sc.fractional_factorial(3, bad)
    d = sc.fractional_factorial(3, "d = ab")  # lower case is read as upper case
    assert d.generators == {"D": "AB"} and d.resolution == 3


def test_log_must_be_a_boolean():
    X = sc.full_factorial(2)
    with pytest.raises(InvalidModelError, match="log='false'"):
        sc.estimate_effects(X, [1.0, 2.0, 3.0, 4.0], ["A", "B"], log="false")


def test_lenth_with_zero_pse_reports_nothing_significant():
    """More than half the effects exactly zero: PSE = ME = 0 used to make every non-zero
    effect 'significant'."""
    L = sc.lenth({"mean": 1.0, "A": 2.0, "B": 0.0, "A*B": 0.0})
    assert L.pse == 0 and L.me == 0 and L.significant == ()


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
    ei = sc.Factor("EI", "EI", relative=0.1)
    cases = [
        ([ei, sc.Factor("m", "mass_per_length", 1e4, 1e4)], "low and high are equal"),
        ([ei, sc.Factor("EI2", "EI", relative=0.2)], "already used by factor 'EI'"),
        ([ei, sc.Factor("EI", "mass_per_length", relative=0.2)], "already used by factor 'EI'"),
        ([ei, sc.Factor("m", "mass_per_length", "1e4", 2e4)], "finite numbers"),
        ([ei, sc.Factor("z", "damping_ratio", 0.01, 0.7)], "damping"),
        ([ei, sc.Factor("x", "colour", relative=0.1)], "use one of"),
        ([ei, sc.Factor("model", "model", "MF", "mf")], "low and high are equal"),
        ([ei], "at least 2 factors"),
    ]
    for factors, phrase in cases:
        with pytest.raises(InvalidModelError, match=phrase):
            sc.screen("erri-d214-10m", "ICE2", factors, v)
    with pytest.raises(InvalidModelError, match="log"):
        sc.screen("erri-d214-10m", "ICE2", [ei, sc.Factor("l", "axle_load", 1.0, 2.0)], v, log="no")


def test_screen_generated_letters_follow_the_factor_order(monkeypatch):
    _fake_runs(monkeypatch)
    v = np.array([280.0]) / 3.6
    f = [
        sc.Factor("EI", "EI", relative=0.1),
        sc.Factor("m", "mass_per_length", relative=0.1),
        sc.Factor("z", "damping_ratio", 0.01, 0.02),
        sc.Factor("l", "axle_load", 1.0, 1.2),
    ]
    r = sc.screen("erri-d214-10m", "ICE2", f, v, generators="D=ABC")
    assert r.design.shape == (8, 4) and r.aliases["A"] == ["BCD"]
    np.testing.assert_array_equal(r.design[:, 3], np.prod(r.design[:, :3], axis=1))
    with pytest.raises(InvalidModelError, match="the generated ones D"):
        sc.screen("erri-d214-10m", "ICE2", f, v, generators="E=ABC")
    with pytest.raises(InvalidModelError, match="at least 3 factors"):
        sc.screen("erri-d214-10m", "ICE2", f[:2], v, generators="E=ABCD")


def test_screening_json_has_no_nan():
    from modal_tbi.stats.doe import Lenth
    from modal_tbi.studies.factorial import ScreeningResult

    r = ScreeningResult(
        names=("A", "B"),
        design=sc.full_factorial(2),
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
    factor = sc.Factor("EI", "EI", relative=0.1)
    with pytest.raises(InvalidModelError, match="factor EI.*per-span values"):
        _levels(factor, per_span)
    series = mt.SpanSeries([mt.SimplySupportedBeam(10.0, 3.8e9, 1e4, 0.01)] * 2)
    with pytest.raises(InvalidModelError, match="factor EI.*has none"):
        _levels(factor, series)
    one = mt.ContinuousBeam([10.0, 12.0], 3.8e9, 1e4, 0.01)
    assert _levels(factor, one) == pytest.approx((0.9 * 3.8e9, 1.1 * 3.8e9))
