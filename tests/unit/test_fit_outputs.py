"""`fit-damping --out/--plot`: the files hold the fit result, and are checked before any work."""

from __future__ import annotations

import csv
import json
import warnings

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.cli import main
from modal_tbi.studies import damping_fit
from modal_tbi.studies.damping_fit import fit_additional_damping

BAND = "295:320:5"  # around the k = 3 ICE 2 resonance of the ERRI 10 m beam (307 km/h)
V = np.arange(295, 321, 5.0) / 3.6
ARGS = ["fit-damping", "erri-d214-10m", "ICE2", "--speeds", BAND]


def _quiet(argv):
    """`main(argv)` with the sweeps' speed-range notes silenced (not what is tested here)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return main(argv)


@pytest.fixture(scope="module")
def api_fit():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fit_additional_damping("erri-d214-10m", "ICE2", "SIM", speeds=V)


def _read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _floats(rows, col):
    return np.array([float(r[col]) if r[col] != "" else np.nan for r in rows])


def test_json_out_is_the_json_document(tmp_path, capsys):
    """``--out FILE.json`` writes the document ``--json`` prints (every key, same values)."""
    out = tmp_path / "fit.json"
    assert _quiet([*ARGS, "--out", str(out), "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    written = json.loads(out.read_text())
    assert written == printed
    for key in ("delta_zeta_percent", "model", "criterion", "zeta_percent", "peak_mf_ms2"):
        assert key in written  # the documented keys are kept
    assert written["bridge"] == "erri-d214-10m" and written["train"] == "ICE2"
    assert written["info"]["version"] == mt.__version__ and written["info"]["n_modes"] >= 1


def test_csv_rows_are_the_fit_arrays(tmp_path, api_fit, capsys):
    """One row per speed; the columns equal the Python API result's arrays (10 significant
    digits are written, hence rtol 1e-9), the metadata columns the fit's settings."""
    out = tmp_path / "fit.csv"
    assert _quiet([*ARGS, "--out", str(out)]) == 0
    rows = _read_csv(out)
    f = api_fit
    assert len(rows) == f.speeds.size
    np.testing.assert_allclose(_floats(rows, "speed_kmh"), f.speeds * 3.6, rtol=1e-12)
    np.testing.assert_allclose(_floats(rows, "SIM_max_acc_ms2"), f.envelope_tbi, rtol=1e-9)
    np.testing.assert_allclose(_floats(rows, "MF_max_acc_ms2"), f.envelope_mf, rtol=1e-9)
    np.testing.assert_allclose(_floats(rows, "MF_fitted_max_acc_ms2"), f.envelope_fitted, rtol=1e-9)
    r0 = rows[0]
    assert (r0["bridge"], r0["train"], r0["model"], r0["criterion"]) == (
        "erri-d214-10m",
        "ICE2",
        "SIM",
        "highest-peak",
    )
    assert r0["version"] == mt.__version__ and int(r0["n_modes"]) == f.n_modes
    assert float(r0["zeta_percent"]) == pytest.approx(100 * f.zeta, rel=1e-6)
    assert float(r0["delta_zeta_percent"]) == pytest.approx(f.delta_zeta_percent, rel=1e-5)
    assert {r["contact_loss"] for r in rows} == {"false"}  # this case keeps contact


def test_plot_holds_the_three_curves(tmp_path, api_fit, monkeypatch, mplcleanup):
    """``--plot`` writes the figure; its axes hold TBI, MF and MF + dzeta vs speed [km/h] with
    the fit's data (read back from ``ax.lines``) and a title naming the case."""
    from modal_tbi import plotting

    seen = {}
    real_save = plotting.save

    def save(ax, path):
        seen["ax"] = ax
        seen["lines"] = {ln.get_gid(): (ln.get_xdata(), ln.get_ydata()) for ln in ax.lines}
        seen["title"] = ax.get_title()
        real_save(ax, path)

    monkeypatch.setattr(plotting, "save", save)
    png = tmp_path / "fit.png"
    assert _quiet([*ARGS, "--plot", str(png)]) == 0
    assert png.stat().st_size > 1000
    lines = seen["lines"]
    assert set(lines) == {"tbi", "mf", "mf_fitted"}
    f = api_fit
    for gid, y in (
        ("tbi", f.envelope_tbi),
        ("mf", f.envelope_mf),
        ("mf_fitted", f.envelope_fitted),
    ):
        x, yy = lines[gid]
        np.testing.assert_allclose(x, f.speeds * 3.6, rtol=1e-12)
        np.testing.assert_allclose(yy, y, rtol=1e-12)
    title = seen["title"]
    dz = f"Δζ = {f.delta_zeta_percent:.3g} %"
    for word in ("erri-d214-10m", "ICE2", "SIM", "highest-peak", "ζ = 1 %", dz):
        assert word in title


def test_plot_marks_contact_loss(mplcleanup):
    """The light 10 m beam of test_damping_fit loses contact under ICE 2 with SIM from
    225 km/h: of 150, 300, 350 km/h the last two are marked, on the TBI curve."""
    b = mt.SimplySupportedBeam(10.0, 3.8e8, 1500.0, 0.01)
    v = np.array([150.0, 300.0, 350.0]) / 3.6
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f = fit_additional_damping(b, "ICE2", "SIM", speeds=v)
    assert f.contact_loss and f.contact_loss_speeds_kmh() == pytest.approx([300.0, 350.0])
    ax = f.plot()  # the result's own delegate
    marks = [ln for ln in ax.lines if ln.get_gid() == "contact_loss"]
    assert len(marks) == 1
    np.testing.assert_allclose(marks[0].get_xdata(), [300.0, 350.0])
    np.testing.assert_allclose(marks[0].get_ydata(), f.envelope_tbi[1:])
    assert f.to_dict()["contact_loss_speeds_kmh"] == pytest.approx([300.0, 350.0])


def test_csv_flags_contact_loss_per_speed(tmp_path):
    """The CSV's contact_loss column is true exactly at the speeds of the contact events."""
    b = mt.SimplySupportedBeam(10.0, 3.8e8, 1500.0, 0.01)
    v = np.array([150.0, 300.0, 350.0]) / 3.6
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f = fit_additional_damping(b, "ICE2", "SIM", speeds=v)
    rows = _read_csv(f.write(tmp_path / "fit.csv"))
    assert [r["contact_loss"] for r in rows] == ["false", "true", "true"]
    assert json.loads(f.write(tmp_path / "fit.json").read_text()) == f.to_dict()
    with pytest.raises(mt.errors.InvalidModelError, match="use a .json or .csv"):
        f.write(tmp_path / "fit.npz")


def _no_fit(monkeypatch):
    def fail(*args, **kwargs):
        raise AssertionError("the fit ran although an output was invalid")

    monkeypatch.setattr(damping_fit, "fit_additional_damping", fail)


def test_existing_files_are_refused_without_force(tmp_path, monkeypatch, capsys):
    """An existing --out or --plot file: exit 2, one line, before any computation."""
    _no_fit(monkeypatch)
    for flag, name in (("--out", "fit.json"), ("--out", "fit.csv"), ("--plot", "fit.png")):
        p = tmp_path / name
        p.write_text("keep me")
        assert main([*ARGS, flag, str(p)]) == 2
        err = capsys.readouterr().err
        assert "the file exists" in err and "--force" in err and err.count("\n") == 1
        assert p.read_text() == "keep me"


def test_force_overwrites(tmp_path, capsys):
    p = tmp_path / "fit.json"
    p.write_text("old")
    assert _quiet([*ARGS, "--out", str(p), "--force", "--json"]) == 0
    assert json.loads(p.read_text()) == json.loads(capsys.readouterr().out)


@pytest.mark.parametrize(
    "flag, name, phrase",
    [
        ("--out", "fit.nc", "use one of .json, .csv"),
        ("--out", "fit.npz", "use one of .json, .csv"),
        ("--out", "fit", "no extension"),
        ("--plot", "fit.txt", "use one of .png"),
        ("--out", "missing/fit.csv", "does not exist"),
    ],
)
def test_bad_outputs_are_refused_before_the_fit(tmp_path, monkeypatch, capsys, flag, name, phrase):
    """Format and folder are checked before the fit is called (it is replaced by a failing
    stub): exit 2 with a one-line message."""
    _no_fit(monkeypatch)
    assert main([*ARGS, flag, str(tmp_path / name)]) == 2
    err = capsys.readouterr().err
    assert phrase in err and err.startswith("modal-tbi: error: ") and err.count("\n") == 1
