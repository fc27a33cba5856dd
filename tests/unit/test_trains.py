"""Unit tests of `modal_tbi.trains`: catalogue trains, user files and their errors."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi._toml import read_toml
from modal_tbi.errors import DataFileError, InvalidModelError, UnknownNameError
from modal_tbi.trains import (
    CATALOGUE_NAMES,
    DATA_DIR,
    HSLM_SOURCE,
    Train,
    TrainSet,
    Vehicle,
    VehicleData,
    eurostar,
    hslm_a,
    hslm_a_set,
    ice2,
    list_trains,
    load_train,
    regular_train,
    train_from_csv,
    train_from_toml,
    write_train_csv,
    write_train_toml,
    yang_wu_vehicle,
)
from modal_tbi.trains import catalogue as catalogue_module
from modal_tbi.trains import io as io_module
from modal_tbi.trains.formations import FORMATIONS
from modal_tbi.units import KN

G = 9.81  # as used by ERRI D214 / domain brief

# EN 1991-2:2003, Table 6.3: k -> (N, D [m], d [m], P [kN])
HSLM_TABLE = {
    1: (18, 18.0, 2.0, 170.0),
    2: (17, 19.0, 3.5, 200.0),
    3: (16, 20.0, 2.0, 180.0),
    4: (15, 21.0, 3.0, 190.0),
    5: (14, 22.0, 2.0, 170.0),
    6: (13, 23.0, 2.0, 180.0),
    7: (13, 24.0, 2.0, 190.0),
    8: (12, 25.0, 2.5, 190.0),
    9: (11, 26.0, 2.0, 210.0),
    10: (11, 27.0, 2.0, 210.0),
}


# ------------------------------------------------------------------------------------------
# HSLM-A
# ------------------------------------------------------------------------------------------


def test_hslm_a1_axle_count_and_length():
    """EN 1991-2:2003 Fig. 6.12 / Table 6.3: HSLM-A1 has 50 axles, last axle at 397.525 m."""
    t = hslm_a(1)
    assert t.n_axles == 50
    assert t.length == pytest.approx(397.525, abs=1e-9)
    assert t.axle_positions[0] == 0.0


@pytest.mark.parametrize("k", range(1, 11))
def test_hslm_a_counts_loads_symmetry(k):
    """EN 1991-2:2003 Fig. 6.12 / Table 6.3: 2N + 14 axles, all P, symmetric train."""
    n, D, d, P = HSLM_TABLE[k]
    t = hslm_a(k)
    assert t.name == f"HSLM-A{k}"
    assert t.n_axles == 2 * n + 14
    np.testing.assert_allclose(t.axle_loads, P * KN)
    gaps = np.diff(t.axle_positions)
    np.testing.assert_allclose(gaps, gaps[::-1], atol=1e-9)
    assert t.source == "EN 1991-2:2003, 6.4.6.1.1, Fig. 6.12 and Table 6.3"
    assert not t.approximate


@pytest.mark.parametrize("k", range(1, 11))
def test_hslm_a_gap_rule(k):
    """EN 1991-2:2003 Fig. 6.12: gaps 3, 11, 3, 3.525, d, D-1.5d-1.7625, then d, D-d, ..."""
    n, D, d, _ = HSLM_TABLE[k]
    gaps = np.diff(hslm_a(k).axle_positions)
    front = [3.0, 11.0, 3.0, 3.525, d, D - 1.5 * d - 1.7625]
    jacobs = [d, D - d] * n + [d]
    expected = front + jacobs + front[::-1]
    np.testing.assert_allclose(gaps, expected, atol=1e-9)
    # summing the gaps: length = 2 (17 + 3.525 - 1.7625) + (N + 2) D = 37.525 + (N + 2) D
    assert hslm_a(k).length == pytest.approx(37.525 + (n + 2) * D)


def test_hslm_a_vehicles():
    """HSLM-A1 split into power cars, end-coach bogies and N + 1 Jacobs bogies."""
    t = hslm_a(1)
    names = [v.name for v in t.vehicles]
    assert names[0] == names[-1] == "power car"
    assert names.count("Jacobs bogie") == 19
    assert names.count("end coach bogie") == 2
    assert sum(v.n_axles for v in t.vehicles) == t.n_axles
    assert t.axle_vehicle_index[0] == 0 and t.axle_vehicle_index[-1] == len(t.vehicles) - 1


def test_hslm_a_set():
    s = hslm_a_set()
    assert isinstance(s, TrainSet)
    assert s.name == "HSLM-A"
    assert len(s) == 10
    assert s.names == [f"HSLM-A{k}" for k in range(1, 11)]
    assert "EN 1991-2" in s.source


@pytest.mark.parametrize("k", [0, 11, 1.0, True, "1"])
def test_hslm_a_bad_index(k):
    with pytest.raises(InvalidModelError, match="k="):
        hslm_a(k)


# ------------------------------------------------------------------------------------------
# ICE 2
# ------------------------------------------------------------------------------------------


def test_ice2_layout():
    """ERRI D214 ICE 2 with IAPF (2007) layout: 56 axles, last at 350.52 m."""
    t = ice2()
    assert t.name == "ICE2"
    assert t.n_axles == 56
    assert t.length == pytest.approx(350.52, abs=1e-9)
    front = [0, 3.0, 11.46, 14.46, 19.31, 21.81, 38.31, 40.81, 45.71, 48.21, 64.71, 67.21]
    rear = [309.71, 312.21, 328.71, 331.21, 336.06, 339.06, 347.52, 350.52]
    np.testing.assert_allclose(t.axle_positions[:12], front, atol=1e-9)
    np.testing.assert_allclose(t.axle_positions[-8:], rear, atol=1e-9)
    gaps = np.diff(t.axle_positions)
    np.testing.assert_allclose(gaps, gaps[::-1], atol=1e-9)  # rear power car mirrored
    np.testing.assert_allclose(t.axle_loads[:4], 196 * KN)
    np.testing.assert_allclose(t.axle_loads[4:-4], 112 * KN)
    np.testing.assert_allclose(t.axle_loads[-4:], 196 * KN)
    assert [v.name for v in t.vehicles] == ["power car"] + ["carriage"] * 12 + ["power car"]
    assert "ERRI D214" in t.source and "IAPF" in t.source


def test_ice2_variants():
    """Literature variants (domain brief 4): 24 carriages + 2 power cars; 12 carriages alone."""
    t24 = ice2(24)
    assert t24.name == "ICE2-24"
    assert t24.n_axles == 8 + 4 * 24
    assert t24.length == pytest.approx(14.46 + 4.85 + 26.4 * 23 + 21.5 + 4.85 + 14.46)
    tc = ice2(12, power_cars=False)
    assert tc.name == "ICE2-carriages"
    assert tc.n_axles == 48
    np.testing.assert_allclose(tc.axle_positions[:5], [0.0, 2.5, 19.0, 21.5, 26.4])
    assert tc.length == pytest.approx(26.4 * 11 + 21.5)
    np.testing.assert_allclose(tc.axle_loads, 112 * KN)
    t3 = ice2(3)
    assert t3.n_axles == 8 + 12 and "3 carriages" in t3.name
    with pytest.raises(InvalidModelError, match="n_carriages"):
        ice2(0)


def test_ice2_static_load_from_masses():
    """ERRI D214 via Arvidsson 2014: (m_c + 2 m_b + 4 m_w) g / 4 = 196.2 kN and 111.8 kN."""
    t = ice2()
    power, carriage = t.vehicles[0].data, t.vehicles[1].data
    for data, expected in ((power, 196.2), (carriage, 111.8)):
        explicit = (data.car_body_mass + 2 * data.bogie_mass + 4 * data.wheelset_mass) * G / 4
        assert explicit / KN == pytest.approx(expected, rel=1e-3)
        assert data.axle_load_from_masses(G) == pytest.approx(explicit)


def test_ice2_vehicle_data_values_and_units():
    """ERRI D214 via Arvidsson 2014 table, converted to SI; carriage bogie 6.11 Hz, body 0.64 Hz."""
    t = ice2()
    p, c = t.vehicles[0].data, t.vehicles[1].data
    assert p.car_body_mass == 60768 and p.car_body_pitch_inertia == 1.344e6
    assert p.primary_stiffness == 4800e3 and p.primary_damping == 108e3
    assert p.secondary_stiffness == 1760e3 and p.secondary_damping == 152e3
    assert p.bogie_centre_distance == 11.46 and p.axle_base == 3.0
    assert c.bogie_mass == 2373 and c.wheelset_mass == 1728
    assert c.bogie_centre_distance == 19.0 and c.axle_base == 2.5
    assert "per axle" in c.source and "per bogie" in c.source
    f_bogie = np.sqrt((2 * c.primary_stiffness + c.secondary_stiffness) / c.bogie_mass) / 2 / np.pi
    assert f_bogie == pytest.approx(6.11, abs=0.01)
    # car body on 2 secondary springs in series with 2 x 2 primary springs, per half car
    k_eq = 1 / (1 / c.secondary_stiffness + 1 / (2 * c.primary_stiffness))
    f_body = np.sqrt(2 * k_eq / c.car_body_mass) / 2 / np.pi
    assert f_body == pytest.approx(0.64, abs=0.01)


# ------------------------------------------------------------------------------------------
# Eurostar
# ------------------------------------------------------------------------------------------


def test_eurostar_geometry():
    """Class 373 (Wikipedia): 2 power cars + 18 articulated trailers, 48 axles, ~387 m."""
    t = eurostar()
    assert t.approximate
    assert "approximat" in t.notes.lower()
    assert t.source
    assert t.n_axles == 48
    assert t.length == pytest.approx(387.0, abs=1e-9)
    gaps = np.diff(t.axle_positions)
    np.testing.assert_allclose(gaps, gaps[::-1], atol=1e-9)
    # 18.70 m articulated pitch between consecutive Jacobs bogies
    jacobs = [v for v in t.vehicles if v.name == "Jacobs bogie"]
    assert len(jacobs) == 16
    centres = np.array([v.axle_positions.mean() for v in jacobs[:8]])
    np.testing.assert_allclose(np.diff(centres), 18.7, atol=1e-9)
    assert all(v.n_axles == 2 for v in t.vehicles if v.name != "power car")
    np.testing.assert_allclose(t.axle_loads, 17 * G * KN)
    assert all(v.data is not None for v in t.vehicles)


# ------------------------------------------------------------------------------------------
# Regular train, Train/Vehicle/VehicleData invariants
# ------------------------------------------------------------------------------------------


def test_regular_train():
    t = regular_train(20, 10.0, 200 * KN)
    assert t.n_axles == 20
    assert t.length == pytest.approx(190.0)
    assert t.total_load == pytest.approx(20 * 200 * KN)
    np.testing.assert_allclose(np.diff(t.axle_positions), 10.0)
    assert t.name == "regular:20,10,200"
    assert regular_train(1, 5.0, 1.0, name="single").n_axles == 1
    for args in ((0, 10.0, 1.0), (3, 0.0, 1.0), (3, 10.0, -1.0), (3, float("nan"), 1.0)):
        with pytest.raises(InvalidModelError):
            regular_train(*args)


def test_regular_pattern():
    t = load_train("regular:20,10,200")
    assert isinstance(t, Train)
    assert t.n_axles == 20 and t.length == pytest.approx(190.0)
    np.testing.assert_allclose(t.axle_loads, 200 * KN)
    assert load_train("Regular: 3, 2.5, 100").length == pytest.approx(5.0)
    for bad in ("regular:20,10", "regular:a,10,200", "regular:2.5,10,200", "regular:0,1,1"):
        with pytest.raises(InvalidModelError):
            load_train(bad)


@pytest.mark.parametrize("text, part", [("regular:3,1e308,170", "d"), ("regular:3,20,-5", "P")])
def test_regular_train_names_the_part_of_its_text(text, part):
    """`regular:3,1e308,170` overflowed into 'Vehicle.axle_positions=array([inf])' (an API name,
    not what the user wrote): the message names the train text and its part."""
    with pytest.raises(InvalidModelError, match=f"train='{text}'.*{part} must be a positive"):
        mt.load_train(text)


def test_scaled():
    t = ice2()
    s = t.scaled(0.5)
    np.testing.assert_allclose(s.axle_loads, 0.5 * t.axle_loads)
    np.testing.assert_array_equal(s.axle_positions, t.axle_positions)
    assert s.total_load == pytest.approx(0.5 * t.total_load)
    assert s.vehicles[0].data is t.vehicles[0].data
    assert t.axle_loads[0] == 196 * KN  # original unchanged
    for bad in (0.0, -1.0, float("inf"), "2"):
        with pytest.raises(InvalidModelError):
            t.scaled(bad)


def test_train_arrays_read_only():
    t = hslm_a(3)
    with pytest.raises(ValueError):
        t.axle_positions[0] = 1.0
    with pytest.raises(ValueError):
        t.axle_loads[0] = 1.0


def test_train_validation():
    v = Vehicle("axle", [0.0, 1.0], [1.0, 1.0])
    with pytest.raises(InvalidModelError, match="shift so the first axle is at 0"):
        Train("t", (Vehicle("axle", [1.0, 2.0], [1.0, 1.0]),))
    with pytest.raises(InvalidModelError, match="strictly ascending"):
        Train("t", (v, Vehicle("axle", [1.0], [1.0])))
    with pytest.raises(InvalidModelError):
        Train("t", ())
    with pytest.raises(InvalidModelError):
        Vehicle("axle", [0.0, 1.0], [1.0])
    with pytest.raises(InvalidModelError):
        Vehicle("axle", [0.0], [0.0])
    with pytest.raises(InvalidModelError):
        VehicleData(wheelset_mass=-1.0)
    assert VehicleData(secondary_damping=0).secondary_damping == 0.0
    assert VehicleData().axle_load_from_masses() is None


# ------------------------------------------------------------------------------------------
# Catalogue access
# ------------------------------------------------------------------------------------------


def test_catalogue_names_all_load():
    for name in CATALOGUE_NAMES:
        obj = load_train(name)
        assert isinstance(obj, (Train, TrainSet))
    assert isinstance(load_train("HSLM-A"), TrainSet)
    assert [n for n, _ in list_trains()] == CATALOGUE_NAMES
    assert all(desc for _, desc in list_trains())
    expected = {f"HSLM-A{k}" for k in range(1, 11)} | {
        "HSLM-A",
        "HSLM-B",
        "ICE2",
        "ICE2-24",
        "ICE2-carriages",
        "Eurostar",
        "yang-wu-2001-vehicle",
        "steel-25t-generic",
        "Sgmmns-20",
        "Sgmmns-20-tare",
        "E4-30",
        *(f"EN-fatigue-{k}" for k in (5, 6, 7, 8, 11, 12)),
        "AVE-S103",
        "Manchester-benchmark",
        "Manchester-benchmark-8",
    }
    assert set(CATALOGUE_NAMES) == expected


def test_case_insensitive():
    assert load_train("ice2").n_axles == 56
    assert load_train("  EUROSTAR ").name == "Eurostar"
    assert load_train("hslm-a7").name == "HSLM-A7"
    assert load_train("Ice2-Carriages").n_axles == 48
    assert isinstance(load_train("hslm-a"), TrainSet)


def test_instances_pass_through():
    t = hslm_a(2)
    s = hslm_a_set()
    assert load_train(t) is t
    assert load_train(s) is s


def test_unknown_name_suggestion():
    with pytest.raises(UnknownNameError, match="did you mean 'ICE2'"):
        load_train("ICE 2")
    with pytest.raises(UnknownNameError, match="hslm-a11"):
        load_train("hslm-a11")
    with pytest.raises(InvalidModelError):
        load_train(12)


# ------------------------------------------------------------------------------------------
# The catalogue is discovered from the data files
# ------------------------------------------------------------------------------------------


def _declared_names(folder):
    """Catalogue names declared by the [[catalogue]] tables of the TOML files in `folder`, in
    listing order (catalogue_order, then file name), read with the plain TOML reader."""
    files = []
    for path in folder.glob("*.toml"):
        data = read_toml(path)
        names = []
        for table in data.get("catalogue", []):
            if "for_each_row_of" in table:
                names += [row["name"] for row in data[table["for_each_row_of"]]]
            else:
                names.append(table["name"])
        files.append((data.get("catalogue_order", float("inf")), path.name, names))
    return [name for _, _, names in sorted(files) for name in names]


def test_catalogue_names_are_the_declared_ones():
    """A name is in the catalogue iff a data file declares it, in the same order as before."""
    assert CATALOGUE_NAMES == _declared_names(DATA_DIR)
    assert CATALOGUE_NAMES == [
        "HSLM-A",
        *(f"HSLM-A{k}" for k in range(1, 11)),
        "HSLM-B",
        "ICE2",
        "ICE2-24",
        "ICE2-carriages",
        "Eurostar",
        "yang-wu-2001-vehicle",
        "steel-25t-generic",
        "Sgmmns-20",
        "Sgmmns-20-tare",
        "E4-30",
        *(f"EN-fatigue-{k}" for k in (5, 6, 7, 8, 11, 12)),
        "AVE-S103",
        "Manchester-benchmark",
        "Manchester-benchmark-8",
    ]


@pytest.mark.parametrize("name", CATALOGUE_NAMES)
def test_catalogue_entry_builds_with_description_and_source(name):
    obj = load_train(name)
    assert obj.name == name
    assert obj.source
    if isinstance(obj, TrainSet):
        assert all(t.source for t in obj)
    description = dict(list_trains())[name]
    assert description and "{" not in description and "}" not in description


def test_formation_registry():
    assert set(FORMATIONS) == {
        "hslm_a",
        "hslm_a_set",
        "hslm_b",
        "hslm_b_family",
        "ice2",
        "eurostar",
        "train_file",
        "freight_train",
        "coach_train",
        "en1991_fatigue_train",
    }
    assert read_toml(DATA_DIR / "hslm_a.toml")["source"] == HSLM_SOURCE


YANG_WU_SOURCE = (
    "Yang Y.B., Wu Y.S. (2001), A versatile element for analyzing vehicle-bridge interaction "
    "response, Eng. Struct. 23, 452-469"
)


def test_yang_wu_vehicle_numbers_exact():
    """Yang & Wu (2001): 5750 kg on 1595 kN/m, undamped, no wheel mass, load = the weight."""
    for t in (yang_wu_vehicle(), load_train("Yang-Wu-2001-Vehicle")):
        assert t.name == "yang-wu-2001-vehicle"
        assert t.axle_positions.tolist() == [0.0]
        assert t.axle_loads.tolist() == [5750.0 * 9.81]  # exactly, not approximately
        assert t.source == YANG_WU_SOURCE and t.notes == "" and not t.approximate
        assert [v.name for v in t.vehicles] == ["sprung mass"]
        assert t.vehicles[0].data == VehicleData(
            sprung_mass=5750.0,
            unsprung_mass=0.0,
            suspension_stiffness=1595e3,
            suspension_damping=0.0,
            source=YANG_WU_SOURCE,
        )
    # the data file is an ordinary user train file
    assert train_from_toml(DATA_DIR / "yang-wu-2001-vehicle.toml").axle_loads[0] == 5750.0 * 9.81


def _clear_caches():
    catalogue_module._catalogue.cache_clear()
    io_module.catalogue_entries.cache_clear()
    io_module.catalogue_file.cache_clear()


@pytest.fixture
def data_dir(tmp_path, monkeypatch):
    """An empty replacement for the catalogue data folder (caches cleared before and after)."""
    folder = tmp_path / "trains"
    folder.mkdir()
    monkeypatch.setattr(io_module, "DATA_DIR", folder)
    monkeypatch.setattr(catalogue_module, "DATA_DIR", folder)
    _clear_caches()
    yield folder
    _clear_caches()


def _names():
    return [entry.name for entry in catalogue_module._catalogue().values()]


def test_catalogue_follows_the_files(data_dir):
    """Adding a data file adds its names; a file without [[catalogue]] adds none."""
    shutil.copy(DATA_DIR / "eurostar.toml", data_dir)
    (data_dir / "plain.toml").write_text("axle_positions_m = [0.0]\naxle_loads_kN = [1.0]\n")
    assert _names() == ["Eurostar"]
    mine = data_dir / "mine.toml"
    mine.write_text(
        'name = "My train"\nsource = "me"\n'
        "axle_positions_m = [0.0, 2.5]\naxle_loads_kN = [100.0, 120.0]\n"
        f'[[catalogue]]\nname = "My train"\nformation = "train_file"\nfile = "{mine.as_posix()}"\n'
        'description = "mine: {summary}"\n'
    )
    _clear_caches()
    assert _names() == ["Eurostar", "My train"]
    t = load_train("my TRAIN")
    assert t.name == "My train" and t.axle_loads.tolist() == [100e3, 120e3]
    assert list_trains()[-1] == ("My train", "mine: 2 axles, 2.5 m")
    with pytest.raises(UnknownNameError):
        load_train("ICE2")


@pytest.mark.parametrize(
    ("entry", "match"),
    [
        ('name = "X"\nformation = "tgv"\ndescription = "x"', "'tgv' is not a formation rule"),
        ('name = "X"\nformation = "ice2"\nwagons = 3\ndescription = "x"', "do not fit ice2"),
        ('name = "X"\nformation = "eurostar"\ndescription = "{speed}"', "uses {speed}"),
        ('name = "X"\nformation = "eurostar"', "'description' is missing"),
        ('formation = "eurostar"\ndescription = "x"', "'name' is missing"),
        ('name = "eurostar"\nformation = "eurostar"\ndescription = "x"', "already declared"),
        ('name = "X"\nformation = "hslm_a"\nfor_each_row_of = "rows"\ndescription = "x"', "'name'"),
        ('for_each_row_of = "rows"\nformation = "hslm_a"\ndescription = "x"', "no list of tables"),
    ],
)
def test_catalogue_entry_errors(data_dir, entry, match):
    shutil.copy(DATA_DIR / "eurostar.toml", data_dir)
    (data_dir / "bad.toml").write_text("[[catalogue]]\n" + entry + "\n")
    with pytest.raises(DataFileError, match=match) as info:
        catalogue_module._catalogue()
    assert "bad.toml" in str(info.value) and "\n" not in str(info.value)


# ------------------------------------------------------------------------------------------
# User files: round trips
# ------------------------------------------------------------------------------------------


def test_toml_round_trip(tmp_path):
    t = eurostar()
    path = write_train_toml(t, tmp_path / "es.toml")
    back = load_train(str(path))
    assert isinstance(back, Train)
    assert back.name == t.name and back.source == t.source and back.approximate
    np.testing.assert_allclose(back.axle_positions, t.axle_positions, rtol=0, atol=1e-12)
    np.testing.assert_allclose(back.axle_loads, t.axle_loads, rtol=1e-12)


def test_csv_round_trip(tmp_path):
    t = ice2()
    path = write_train_csv(t, tmp_path / "ice.csv")
    back = load_train(path)  # path-like
    assert back.name == "ICE2" and back.source == t.source
    np.testing.assert_allclose(back.axle_positions, t.axle_positions, rtol=0, atol=1e-12)
    np.testing.assert_allclose(back.axle_loads, t.axle_loads, rtol=1e-12)


def test_toml_minimal(tmp_path):
    p = tmp_path / "mine.toml"
    p.write_text("axle_positions_m = [0, 2.5, 10]\naxle_loads_kN = [100, 100, 120.5]\n")
    t = train_from_toml(p)
    assert t.name == "mine"
    np.testing.assert_allclose(t.axle_loads, [100e3, 100e3, 120.5e3])


def test_csv_minimal(tmp_path):
    p = tmp_path / "mine.csv"
    p.write_text("# my train\nposition_m, load_kN\n0, 100\n\n2.5, 100\n")
    t = train_from_csv(p)
    assert t.name == "mine" and t.n_axles == 2


# ------------------------------------------------------------------------------------------
# User files: errors
# ------------------------------------------------------------------------------------------

GOOD_POS = "axle_positions_m = [0.0, 3.0, 14.0]"
GOOD_LOAD = "axle_loads_kN = [100.0, 100.0, 100.0]"


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (GOOD_POS, "axle_loads_kN.*missing"),
        (GOOD_LOAD, "axle_positions_m.*missing"),
        (
            GOOD_POS + "\naxle_loads_kN = [100.0, 'x', 100.0]",
            "axle_loads_kN.*entry 1.*not a number",
        ),
        (GOOD_POS + "\naxle_loads_kN = [100.0, -5.0, 100.0]", "axle_loads_kN.*not positive"),
        (GOOD_POS + "\naxle_loads_kN = [100.0, 0.0, 100.0]", "axle_loads_kN.*not positive"),
        (GOOD_POS + "\naxle_loads_kN = [100.0, 100.0]", "axle_loads_kN.*one load per axle"),
        (GOOD_LOAD + "\naxle_positions_m = [0.0, 14.0, 3.0]", "axle_positions_m.*ascending"),
        (GOOD_LOAD + "\naxle_positions_m = [0.0, 3.0, 3.0]", "axle_positions_m.*overlapping"),
        (GOOD_LOAD + "\naxle_positions_m = [1.0, 3.0, 14.0]", "shift so the first axle is at 0"),
        ("axle_positions_m = []\naxle_loads_kN = []", "empty"),
        (GOOD_LOAD + "\naxle_positions_m = 5.0", "axle_positions_m.*not a list"),
        (GOOD_POS + "\n" + GOOD_LOAD + "\nname = 3", "name"),
        ("axle_positions_m = [0.0", "not valid TOML"),
    ],
)
def test_toml_errors(tmp_path, text, match):
    p = tmp_path / "bad.toml"
    p.write_text(text + "\n")
    with pytest.raises(DataFileError, match=match) as info:
        load_train(str(p))
    message = str(info.value)
    assert "bad.toml" in message and "\n" not in message


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", "empty"),
        ("position_m,load_kN\n", "empty"),
        ("pos,load_kN\n0,100\n", "position_m"),
        ("position_m,load_kN\n0,abc\n", "load_kN.*row 2.*not a number"),
        ("position_m,load_kN\n0,100\n3,-1\n", "load_kN.*row 3.*not positive"),
        ("position_m,load_kN\n0,100\n3\n", "load_kN.*row 3.*missing"),
        ("position_m,load_kN\n0,100\n3,100\n2,100\n", "position_m.*ascending"),
        ("position_m,load_kN\n0,100\n0,100\n", "position_m.*overlapping"),
        ("position_m,load_kN\n2,100\n5,100\n", "shift so the first axle is at 0"),
    ],
)
def test_csv_errors(tmp_path, text, match):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(DataFileError, match=match) as info:
        train_from_csv(p)
    message = str(info.value)
    assert "bad.csv" in message and "\n" not in message


def test_missing_and_unsupported_files(tmp_path):
    with pytest.raises(DataFileError, match="not found"):
        load_train(str(tmp_path / "nothing.toml"))
    with pytest.raises(DataFileError, match="not found"):
        load_train(tmp_path / "nothing.csv")
    other = tmp_path / "train.txt"
    other.write_text("x")
    with pytest.raises(DataFileError, match=r"\.toml or \.csv"):
        load_train(other)


# --- issue 13: one strict schema for train files ---


def test_train_toml_rejects_unknown_keys_with_a_suggestion(tmp_path):
    f = tmp_path / "t.toml"
    f.write_text("axle_positions_m = [0.0, 3.0]\naxle_load_kN = [100.0, 100.0]\n")
    with pytest.raises(
        DataFileError, match="unknown field 'axle_load_kN': did you mean 'axle_loads_kN'"
    ):
        train_from_toml(f)
    f.write_text(
        "axle_positions_m = [0.0, 3.0]\naxle_loads_kN = [100.0, 100.0]\n"
        "[[vehicle]]\nn_axles = 2\nwheelset_mas_kg = 1000.0\n"
    )
    with pytest.raises(DataFileError, match="did you mean 'wheelset_mass_kg'"):
        train_from_toml(f)
    f.write_text(
        "axle_positions_m = [0.0]\naxle_loads_kN = [100.0]\n[[vehicle]]\nname = 3\nn_axles = 1\n"
    )
    with pytest.raises(DataFileError, match="field 'name' = 3 is not text"):
        train_from_toml(f)


def test_catalogue_keys_are_allowed_in_train_files(tmp_path):
    f = tmp_path / "t.toml"
    f.write_text(
        "catalogue_order = 3\naxle_positions_m = [0.0, 3.0]\naxle_loads_kN = [100.0, 120.0]\n"
        '[[catalogue]]\nname = "x"\nformation = "train_file"\nfile = "t.toml"\n'
        'description = "d"\n'
    )
    assert train_from_toml(f).n_axles == 2


def test_every_train_data_file_still_loads():
    """Every data file read as a user train file (formation train_file) passes the strict
    schema, and every catalogue name builds."""
    from modal_tbi.trains.io import catalogue_entries

    files = {
        e.arguments["file"]
        for p in DATA_DIR.glob("*.toml")
        for e in catalogue_entries(p.name)
        if e.formation == "train_file"
    }
    assert files
    for name in files:
        assert train_from_toml(DATA_DIR / name).n_axles >= 1
    for name in CATALOGUE_NAMES:
        load_train(name)


def test_write_train_toml_round_trips_any_text(tmp_path):
    """Names, sources and notes with quotes, backslashes, control characters, DEL and
    characters beyond the BMP (json.dumps wrote surrogate pairs TOML rejects)."""
    t = load_train("regular:3,5,100")
    odd = 'q"uo\\te\n\ttab \x7f del \x01 caf\u00e9 \U0001f682 train'
    t2 = Train(odd, t.vehicles, source=odd[::-1], notes=odd)
    out = write_train_toml(t2, tmp_path / "t.toml")
    back = train_from_toml(out)
    assert (back.name, back.source, back.notes) == (odd, odd[::-1], odd)
    np.testing.assert_array_equal(back.axle_positions, t.axle_positions)
    np.testing.assert_array_equal(back.axle_loads, t.axle_loads)


def test_data_file_reader_names_the_file_for_every_failure(tmp_path, monkeypatch):
    """Symbolic-link loops, pipes, folders, empty paths and oversized files give one line
    naming the file, for TOML and CSV alike (they used to end in OSError tracebacks)."""
    import os

    from modal_tbi import _toml

    os.symlink(tmp_path / "b.csv", tmp_path / "a.csv")
    os.symlink(tmp_path / "a.csv", tmp_path / "b.csv")
    with pytest.raises(DataFileError, match="a.csv: is a loop of symbolic links"):
        train_from_csv(tmp_path / "a.csv")
    if hasattr(os, "mkfifo"):
        os.mkfifo(tmp_path / "p.toml")
        with pytest.raises(DataFileError, match="p.toml: is not a regular file"):
            train_from_toml(tmp_path / "p.toml")
    (tmp_path / "d.csv").mkdir()
    with pytest.raises(DataFileError, match="d.csv: is a folder"):
        train_from_csv(tmp_path / "d.csv")
    with pytest.raises(DataFileError, match="empty path"):
        train_from_toml("")
    with pytest.raises(DataFileError, match="is not a path"):
        train_from_csv(3)
    big = tmp_path / "big.toml"
    big.write_text("axle_positions_m = [0.0]\naxle_loads_kN = [100.0]\n" + "# pad\n" * 100)
    monkeypatch.setattr(_toml, "MAX_TOML_BYTES", 64)
    with pytest.raises(DataFileError, match="big.toml: is .* larger than a data file"):
        train_from_toml(big)
    deep = tmp_path / "deep.toml"
    deep.write_text("axle_positions_m = " + "[" * 5000 + "]" * 5000)
    monkeypatch.setattr(_toml, "MAX_TOML_BYTES", 2**20)
    with pytest.raises(DataFileError, match="deep.toml: is nested too deeply"):
        train_from_toml(deep)


@pytest.mark.parametrize("name", ["", "   "])
def test_empty_train_name_says_so(name):
    """An empty name is not 'not in the catalogue': the message says it is empty."""
    with pytest.raises(InvalidModelError, match="the name is empty"):
        load_train(name)
