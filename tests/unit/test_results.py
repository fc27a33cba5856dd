"""Result objects: round trips and exports."""

from __future__ import annotations

import json

import numpy as np
import pytest

import modal_tbi as mt


def test_time_response_npz_round_trip(tmp_path):
    r = mt.simulate("erri-d214-10m", "ICE2", 250 / 3.6, points=[2.5, 5.0])
    p = r.to_npz(tmp_path / "r.npz")
    r2 = mt.TimeResponse.from_npz(p)
    np.testing.assert_array_equal(r2.acceleration, r.acceleration)
    assert r2.peak_acceleration == r.peak_acceleration
    assert r2.info == r.info


def test_exact_peak_at_least_sampled():
    r = mt.simulate("orrvik", "ICE2", 220 / 3.6, deck_max=True)
    assert r.peak_acceleration.value >= np.abs(r.acceleration).max() * (1 - 1e-12)
    assert r.peak_displacement.value >= np.abs(r.displacement).max() * (1 - 1e-12)
    assert r.x_obs.size == 51


def test_sweep_result_exports(tmp_path):
    v = np.array([200.0, 300.0]) / 3.6
    r = mt.sweep("bryngean", "HSLM-A", v)
    d = r.to_dict()
    assert json.loads(json.dumps(d))["results"]["MF"]["per_train"]["HSLM-A1"]["peak_acc_ms2"] > 0
    assert r.envelope().shape == (2,)
    assert r.critical_speed() in v
    r.write(tmp_path / "s.csv")
    assert (tmp_path / "s.csv").read_text().splitlines()[0].startswith("speed_kmh,MF_max_acc_ms2")
    with pytest.raises(mt.InvalidModelError, match="extension"):
        r.write(tmp_path / "s.xlsx")
    with pytest.raises(mt.InvalidModelError, match="not in this sweep"):
        r.envelope("SIM")


def test_to_xarray(tmp_path):
    xr = pytest.importorskip("xarray")
    r = mt.sweep("bryngean", "ICE2", np.array([200.0, 250.0]) / 3.6)
    ds = r.to_xarray()
    assert isinstance(ds, xr.Dataset)
    assert ds["max_acceleration"].attrs["units"] == "m/s^2"
    assert ds["max_acceleration"].dims == ("model", "train", "x", "speed")
    try:
        r.write(tmp_path / "s.nc")
    except ValueError as exc:  # no netCDF engine installed
        pytest.skip(str(exc))


def test_plots(mplcleanup):
    from modal_tbi import plotting

    r = mt.sweep("bryngean", "HSLM-A", np.array([200.0, 300.0]) / 3.6)
    ax = r.plot(per_train=True)
    assert ax.has_data() and "[m/s²]" in ax.get_ylabel() and "[km/h]" in ax.get_xlabel()
    ax = mt.simulate("bryngean", "ICE2", 200 / 3.6).plot(quantity="displacement")
    assert "[mm]" in ax.get_ylabel()
    ax = plotting.plot_modes(mt.load_bridge("ava").modes())
    assert len(ax.lines) >= 3


def test_simulate_dt_validation():
    with pytest.raises(mt.InvalidModelError, match="dt"):
        mt.simulate("erri-d214-10m", "ICE2", 50.0, dt=0.01)


def test_tbi_time_response_round_trip(tmp_path):
    tr = mt.Train("2 cars", mt.ice2().vehicles[:2])
    r = mt.simulate("erri-d214-10m", tr, 250 / 3.6, model="RB2")
    assert r.vehicle_dofs.shape == (12, r.t.size) and r.contact_forces.shape == (8, r.t.size)
    r2 = mt.TimeResponse.from_npz(r.to_npz(tmp_path / "tbi.npz"))
    np.testing.assert_array_equal(r2.vehicle_dofs, r.vehicle_dofs)
    assert r2.min_contact_ratio == r.min_contact_ratio and r2.max_body_acc == r.max_body_acc


def test_sweep_defaults_to_its_own_model_and_short_reprs():
    """A sweep without MF answers peak()/critical_speed()/envelope() for its first model (it
    used to raise, defaulting to MF); an unknown train is a one-line input error; reprs are one
    line without arrays; JSON speeds carry no float noise (307.00000000000006)."""
    import numpy as np

    import modal_tbi as mt
    from modal_tbi.errors import InvalidModelError

    v = np.array([300.0, 307.0]) / 3.6
    s = mt.sweep("erri-d214-10m", "ICE2", v, models=("SIM",), n_modes=3)
    assert s.peak() == s.peak("SIM") and s.critical_speed() == s.critical_speed("SIM")
    both = mt.sweep("erri-d214-10m", "ICE2", v, models=("SIM", "MF"), n_modes=3)
    assert both.peak() == both.peak("MF")  # MF stays the default where it is present
    with pytest.raises(InvalidModelError, match="train='ICE3' is not in this sweep"):
        s.envelope(train="ICE3")
    text = repr(s)
    assert "\n" not in text and "array" not in text and "SIM 19.5" not in text[:10]
    assert text.startswith("SweepResult(bridge='erri-d214-10m'") and "2 speeds 300-307 km/h" in text
    r = mt.simulate("erri-d214-10m", "ICE2", 307.0 / 3.6, n_modes=3)
    assert "\n" not in repr(r) and "307 km/h" in repr(r)
    assert r.to_dict()["speed_kmh"] == 307.0
    crit = mt.sweep("erri-d214-10m", "ICE2", v, n_modes=3).to_dict()["results"]["MF"]
    assert crit["critical_speed_kmh"] in (300.0, 307.0)


def test_documents_carry_run_metadata_and_pandas_export():
    """Every JSON document carries the run metadata (version, method, modes and cut-off,
    damping with Δζ, status, warnings); `to_pandas` gives a tidy table whose values are the
    result's own arrays (issue 13: outputs a user can hand on)."""
    import numpy as np

    import modal_tbi as mt

    v = np.array([200.0, 250.0, 300.0]) / 3.6
    s = mt.sweep("erri-d214-10m", "HSLM-A", v, delta_zeta=0.005)
    info = s.to_dict()["info"]
    assert info["version"] == mt.__version__ and info["method"] == "exact-modal"
    assert info["n_modes"] == s.info.n_modes and info["delta_zeta_percent"] == 0.5
    assert info["damping_percent"] == [1.5] * s.info.n_modes
    assert any(w["category"] == "SpeedRangeEdgeWarning" for w in info["warnings"])
    df = s.to_pandas()
    assert len(df) == 10 * 1 * 3 and set(df["train"]) == set(s.train_names)
    a7 = df[(df["train"] == "HSLM-A7")].sort_values("speed_kmh")
    np.testing.assert_array_equal(a7["max_acc_ms2"].to_numpy(), s.envelope("MF", train="HSLM-A7"))
    np.testing.assert_allclose(a7["speed_kmh"].to_numpy(), [200.0, 250.0, 300.0])
    r = mt.simulate("erri-d214-10m", "ICE2", 250 / 3.6)
    rd = r.to_pandas()
    np.testing.assert_array_equal(rd["acc_ms2@x=5"].to_numpy(), r.acceleration[0])
    assert rd.attrs["info"]["n_modes"] == r.info.n_modes and r.to_dict()["info"]["success"]
