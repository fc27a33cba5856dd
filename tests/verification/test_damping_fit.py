"""Additional-damping calibration (issue 4): MF + dzeta against interaction models."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.cli import main
from modal_tbi.studies.damping_fit import fit_additional_damping
from modal_tbi.trains import characteristic_length

V = np.arange(290, 326, 1.0) / 3.6  # around the k = 3 ICE 2 resonance of the ERRI 10 m beam


def test_characteristic_lengths():
    """Coach pitch: ICE 2 26.4 m (IAPF), HSLM-A1 D = 18 m (EN 1991-2 Table 6.3), Eurostar 18.7 m."""
    assert characteristic_length(mt.ice2()) == pytest.approx(26.4)
    assert characteristic_length(mt.hslm_a(1)) == pytest.approx(18.0)
    assert characteristic_length(mt.hslm_a(10)) == pytest.approx(27.0)


@pytest.mark.parametrize("dz0", [0.004, -0.003])
@pytest.mark.parametrize("criterion", ["highest-peak", "envelope"])
def test_fit_recovers_a_known_additional_damping(dz0, criterion):
    """Target = MF itself at zeta + dz0 (a synthetic 'TBI' result): the fit must return dz0.

    Exact target, so the tolerance is the root finder's (xtol 1e-7 on dzeta) plus the
    flatness of the misfit near its minimum for the envelope criterion: 2e-6 absolute."""
    b = mt.load_bridge("erri-d214-10m")
    bt = b if dz0 > 0 else b.with_damping(b.damping_ratio + dz0)
    target = mt.sweep(bt, "ICE2", V, delta_zeta=max(dz0, 0.0)).envelope()
    f = fit_additional_damping(b, "ICE2", speeds=V, criterion=criterion, tbi_envelope=target)
    assert f.delta_zeta == pytest.approx(dz0, abs=2e-6)
    assert f.resonance_in_band and f.resonance_order == 3
    if dz0 < 0:
        assert "negative" in f.message


def test_fit_sim_erri_10m_ice2_residual():
    """ERRI D214 procedure on its 10 m beam under ICE 2 with SIM: MF at zeta + dzeta matches the
    SIM peak within 0.5 % (the issue's requirement; the root finder reaches ~1e-6), dzeta
    positive (interaction lowers the resonance peak).  Measured: 0.60 % (EN curve: 0.33 %)."""
    f = fit_additional_damping("erri-d214-10m", "ICE2", "SIM", speeds=V)
    assert f.resonance_in_band and f.delta_zeta > 0
    assert abs(f.peak_mf_fitted / f.peak_tbi - 1) < 5e-3
    assert abs(f.residual) < 5e-3
    doc = f.to_dict()
    assert doc["delta_zeta_percent"] == pytest.approx(100 * f.delta_zeta)


def test_per_resonance_criterion():
    """One dzeta per order k with d f1 / k in the band; the k = 3 one equals the highest-peak fit."""
    v = np.arange(200, 326, 1.0) / 3.6
    b = mt.load_bridge("erri-d214-10m")
    env = mt.sweep(b, "ICE2", v, delta_zeta=0.005).envelope()
    f = fit_additional_damping(b, "ICE2", speeds=v, criterion="per-resonance", tbi_envelope=env)
    ks = {r.k: r for r in f.per_resonance}
    assert 3 in ks and 4 in ks
    assert ks[3].delta_zeta == pytest.approx(0.005, abs=2e-6)
    assert f.delta_zeta == pytest.approx(0.005, abs=2e-6)


def test_no_resonance_in_band_is_flagged():
    """Band 320-350 km/h lies above the k = 3 peak (307 km/h): the MF maximum sits at the band
    edge, which ERRI D214 excluded; no dzeta is returned."""
    v = np.arange(320, 351, 2.0) / 3.6
    b = mt.load_bridge("erri-d214-10m")
    env = mt.sweep(b, "ICE2", v, delta_zeta=0.003).envelope()
    f = fit_additional_damping(b, "ICE2", speeds=v, tbi_envelope=env)
    assert not f.resonance_in_band and math.isnan(f.delta_zeta) and "excluded" in f.message
    assert f.to_dict()["delta_zeta_percent"] is None


def test_fit_damping_cli_json(capsys):
    rc = main(["fit-damping", "erri-d214-10m", "ICE2", "--speeds", "295:320:1", "--json"])
    out = capsys.readouterr().out
    assert rc == 0
    doc = json.loads(out)
    for key in (
        "delta_zeta_percent",
        "model",
        "criterion",
        "peak_mf_ms2",
        "peak_tbi_ms2",
        "peak_mf_fitted_ms2",
        "critical_speed_kmh",
        "resonance_in_band",
    ):
        assert key in doc
    assert doc["model"] == "SIM" and doc["criterion"] == "highest-peak" and doc["resonance_in_band"]
    rc = main(
        [
            "fit-damping",
            "erri-d214-10m",
            "ICE2",
            "--speeds",
            "295:320:5",
            "--criterion",
            "per-resonance",
            "--json",
        ]
    )
    assert rc == 0 and "per_resonance" in json.loads(capsys.readouterr().out)
    assert main(["fit-damping", "erri-d214-10m", "ICE2", "--criterion", "best"]) == 2


V_CONTACT = np.arange(150, 351, 25.0) / 3.6


def test_contact_loss_is_recorded_in_the_fit():
    """A light, flexible 10 m beam (1.5 t/m, f1 = 7.9 Hz) under ICE 2 with SIM loses wheel-rail
    contact (F/P < 0) at 5 of the 9 speeds (225-350 km/h; min F/P = -0.169 at 350 km/h): the fit
    still returns a dzeta, but its message, ``contact_loss`` and the events say it is invalid,
    in the object and in ``to_dict()`` (what ``fit-damping --json`` prints)."""
    b = mt.SimplySupportedBeam(10.0, 3.8e8, 1500.0, 0.01)
    with pytest.warns(mt.errors.ContactLossWarning):
        f = fit_additional_damping(b, "ICE2", "SIM", speeds=V_CONTACT)
    doc = f.to_dict()
    assert f.contact_loss is True and doc["contact_loss"] is True
    assert "loss of wheel-rail contact" in doc["message"] and doc["message"] != "ok"
    assert "5 speed(s) (225 to 350 km/h" in doc["message"]
    grid = [e["speed_kmh"] for e in doc["contact_loss_events"] if not e.get("refined")]
    assert grid == pytest.approx([225.0, 250.0, 300.0, 325.0, 350.0])
    # refined maxima (default refine=True) at a tensile contact force are events too, marked
    refined = [e for e in doc["contact_loss_events"] if e.get("refined")]
    assert all(e["min_contact_ratio"] < 0 for e in refined)
    if refined:
        assert "refined maxim" in doc["message"]
    assert doc["min_contact_ratio"] == pytest.approx(-0.169, abs=2e-3)
    assert doc["min_contact_ratio"] == min(
        e["min_contact_ratio"] for e in doc["contact_loss_events"]
    )
    json.dumps(doc, allow_nan=False)  # the JSON document stays valid


def test_contact_flag_is_none_when_the_envelope_is_given():
    """With a precomputed TBI envelope contact was not checked: None, not False."""
    b = mt.load_bridge("erri-d214-10m")
    env = mt.sweep(b, "ICE2", V, delta_zeta=0.004).envelope()
    f = fit_additional_damping(b, "ICE2", speeds=V, tbi_envelope=env)
    assert f.contact_loss is None and f.to_dict()["contact_loss"] is None and f.message == "ok"


@pytest.mark.parametrize("model", ["MF", "mf"])
def test_mf_is_not_an_interaction_model(model, capsys):
    """MF is the model being calibrated: asking to fit it against itself is a one-line error
    (API and CLI exit 2) before any sweep."""
    with pytest.raises(mt.errors.InvalidModelError) as ei:
        fit_additional_damping("erri-d214-10m", "ICE2", model, speeds=V)
    msg = str(ei.value)
    assert "\n" not in msg and msg.startswith(f"model={model!r}") and "SIM" in msg
    assert "not an interaction model" in msg
    rc = main(["fit-damping", "erri-d214-10m", "ICE2", "--model", model, "--speeds", "295:320:5"])
    assert rc == 2 and "not an interaction model" in capsys.readouterr().err
