"""Formation rules: how a train's axles follow from its data (HSLM-A, ICE 2, Eurostar, regular).

The rules live here; every number (axle gaps, loads, vehicle data) is read from the TOML files
in ``modal_tbi/data/trains/`` with its source.  `FORMATIONS` names the rules that the
``[[catalogue]]`` tables of those files may use (see `catalogue`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from os import PathLike
from typing import Any, cast

import numpy as np

from .. import _limits
from .._validate import MAGNITUDE, check_int, positive
from ..codes import en1991_2
from ..errors import DataFileError, bad_value
from ..units import KN
from .freight import en1991_fatigue_train, freight_train
from .io import (
    DATA_DIR,
    catalogue_entries,
    catalogue_file,
    num,
    num_list,
    train_from_toml,
    vehicle_data,
)
from .model import Train, TrainSet, VehicleData, build_train

# --------------------------------------------------------------------------------------------
# HSLM-A
# --------------------------------------------------------------------------------------------


def _hslm_rows() -> dict[int, dict[str, Any]]:
    """The rows of hslm_a.toml by their train number ``k``."""
    where = str(DATA_DIR / "hslm_a.toml")
    rows: dict[int, dict[str, Any]] = {}
    for i, row in enumerate(catalogue_file("hslm_a.toml")["trains"]):
        k = row.get("k")
        if isinstance(k, bool) or not isinstance(k, int) or k in rows:
            raise DataFileError(
                f"{where}: trains row {i + 1}: field 'k' = {k!r} is not a new whole number: "
                "give each row its train number (HSLM-A<k>)"
            )
        rows[k] = row
    return rows


def hslm_a(k: int) -> Train:
    """HSLM-A universal train ``A<k>`` of EN 1991-2 (Fig. 6.12, Table 6.3).

    Parameters
    ----------
    k : int
        Train number, 1 to 10.

    Returns
    -------
    Train
        ``2N + 14`` axles, all carrying P.  Vehicles: ``"power car"`` (4 axles),
        ``"end coach bogie"`` and ``"Jacobs bogie"`` (2 axles each), front to rear.

    Notes
    -----
    Axle gaps front to rear: power car 3, 11, 3; 3.525 to the end coach; end-coach bogie d;
    ``D - 1.5 d - 1.7625`` to the first of N + 1 Jacobs bogies (spacing d, centres D apart);
    ``D - 1.5 d - 1.7625``, the rear end-coach bogie d, 3.525 and the rear power car 3, 11, 3.
    """
    k = check_int(k, "k", 1, 10, "choose an HSLM-A train from 1 to 10")
    cat = catalogue_file("hslm_a.toml")
    where = str(DATA_DIR / "hslm_a.toml")
    row = _hslm_rows()[k]
    n = int(row["N"])
    D = num(row, "D_m", where)
    d = num(row, "d_m", where)
    load = num(row, "P_kN", where) * KN
    pc = num_list(cat, "power_car_axle_positions_m", where)
    gap_pc = num(cat, "power_car_to_end_coach_m", where)
    c = num(cat, "end_coach_constant_m", where)
    to_jacobs = D - 1.5 * d - c

    groups: list[tuple[str, Any, Any, VehicleData | None]] = [("power car", pc, load, None)]
    x = pc[-1] + gap_pc
    groups.append(("end coach bogie", [x, x + d], load, None))
    x = x + d + to_jacobs
    for j in range(n + 1):
        groups.append(("Jacobs bogie", [x + j * D, x + j * D + d], load, None))
    x = x + n * D + d + to_jacobs
    groups.append(("end coach bogie", [x, x + d], load, None))
    x = x + d + gap_pc
    groups.append(("power car", x + (pc[-1] - pc[::-1]), load, None))
    notes = f"N = {n} coaches, D = {D:g} m, d = {d:g} m, P = {load / KN:g} kN"
    return build_train(str(row["name"]), groups, source=str(cat["source"]), notes=notes)


def hslm_a_set() -> TrainSet:
    """The ten HSLM-A trains as one `TrainSet` named ``"HSLM-A"`` (EN 1991-2, 6.4.6.1.1)."""
    cat = catalogue_file("hslm_a.toml")
    trains = tuple(hslm_a(k) for k in sorted(_hslm_rows()))
    return TrainSet(str(cat["name"]), trains, source=str(cat["source"]))


# --------------------------------------------------------------------------------------------
# HSLM-B
# --------------------------------------------------------------------------------------------

_HSLM_B_SOURCE = (
    "EN 1991-2:2003, 6.4.6.1.1(6) and Fig. 6.13: N point forces of 170 kN at uniform spacing d, "
    "N 10-20, d 2.5-3.5 m; the N(L), d(L) of Fig. 6.14 not used (no citable reading found)"
)


def hslm_b(n: int, spacing: float) -> Train:
    """HSLM-B train of EN 1991-2 (6.4.6.1.1(6), Fig. 6.13): `n` point forces of 170 kN at a
    uniform `spacing` d [m], for simply supported spans below 7 m.

    The code gives N and d as functions of the span in Fig. 6.14; that reading was not found in
    a citable source, so `hslm_b_family` envelopes every admissible (N, d) instead.  Here any
    N in 10 ... 20 and d in 2.5 ... 3.5 m are accepted.
    """
    lo, hi = en1991_2.HSLM_B_N_RANGE
    k = check_int(n, "n", lo, hi, f"HSLM-B has {lo} to {hi} point forces")
    d_lo, d_hi = en1991_2.HSLM_B_D_RANGE_M
    d = positive("spacing", spacing, "m")
    if not d_lo - 1e-9 <= d <= d_hi + 1e-9:
        raise bad_value("spacing", spacing, f"HSLM-B spacings are {d_lo:g} to {d_hi:g} m")
    p = en1991_2.HSLM_B_FORCE_N
    groups = [("axle", [j * d], p, None) for j in range(k)]
    return build_train(
        f"HSLM-B{k}x{d:g}",
        groups,
        source=_HSLM_B_SOURCE,
        notes=f"N = {k} forces of {p / KN:g} kN every d = {d:g} m",
    )


def hslm_b_family(spacing_step: float = 0.1) -> TrainSet:
    """Every HSLM-B train of the admissible family as one `TrainSet` ``"HSLM-B"``: N = 10 ...
    20 and d = 2.5, 2.5 + `spacing_step`, ... 3.5 m (121 trains at 0.1 m).  An envelope over
    it is conservative against the span-dependent (N, d) of EN 1991-2 Fig. 6.14, which it
    contains; resonance d-steps finer than `spacing_step` are for the refinement in speed
    (a speed, not a spacing, is refined: the envelope's peak over d is sampled at the step)."""
    step = positive("spacing_step", spacing_step, "m")
    d_lo, d_hi = en1991_2.HSLM_B_D_RANGE_M
    n_d = int(round((d_hi - d_lo) / step))
    if n_d < 1 or not math.isclose(n_d * step, d_hi - d_lo, rel_tol=1e-9):
        raise bad_value(
            "spacing_step", spacing_step, f"give a step that divides {d_hi - d_lo:g} m, e.g. 0.1"
        )
    lo, hi = en1991_2.HSLM_B_N_RANGE
    spacings = [round(d_lo + i * step, 12) for i in range(n_d + 1)]
    trains = tuple(hslm_b(k, d) for k in range(lo, hi + 1) for d in spacings)
    return TrainSet("HSLM-B", trains, source=_HSLM_B_SOURCE)


# --------------------------------------------------------------------------------------------
# ICE 2
# --------------------------------------------------------------------------------------------


def ice2(n_carriages: int = 12, power_cars: bool = True) -> Train:
    """ICE 2 high-speed train: 2 power cars and `n_carriages` carriages.

    Parameters
    ----------
    n_carriages : int
        Number of carriages, >= 1 (12 in ERRI D214; 24 is also used in the literature).
    power_cars : bool
        If False, only the carriages (first carriage axle at 0).

    Returns
    -------
    Train
        Power car axles at 0, 3.00, 11.46, 14.46 m (196 kN); 4.85 m to the first carriage axle;
        carriage axles at 19.31, 21.81, 38.31, 40.81 + 26.4 k m (112 kN); rear power car
        mirrored.  Vehicles ``"power car"`` and ``"carriage"`` with their `VehicleData`
        (ERRI D214 via Arvidsson 2014; k_p, c_p per axle, k_s, c_s per bogie).
    """
    n = check_int(n_carriages, "n_carriages", 1, None, "give a whole number of carriages >= 1")
    cat = catalogue_file("ice2.toml")
    where = str(DATA_DIR / "ice2.toml")
    pc_t, car_t = cat["power_car"], cat["carriage"]
    pc_pos = num_list(pc_t, "axle_positions_m", where)
    pc_load = num(pc_t, "axle_load_kN", where) * KN
    gap = num(pc_t, "gap_to_carriage_m", where)
    pc_data = vehicle_data(pc_t["vehicle"], where + " [power_car.vehicle]")
    car_pos = num_list(car_t, "axle_positions_m", where)
    car_load = num(car_t, "axle_load_kN", where) * KN
    repeat = num(car_t, "repeat_m", where)
    car_data = vehicle_data(car_t["vehicle"], where + " [carriage.vehicle]")

    groups: list[tuple[str, Any, Any, VehicleData | None]] = []
    x0 = 0.0
    if power_cars:
        groups.append(("power car", pc_pos, pc_load, pc_data))
        x0 = pc_pos[-1] + gap
    for k in range(n):
        groups.append(("carriage", x0 + k * repeat + car_pos, car_load, car_data))
    if power_cars:
        start = x0 + (n - 1) * repeat + car_pos[-1] + gap
        groups.append(("power car", start + (pc_pos[-1] - pc_pos[::-1]), pc_load, pc_data))

    name = _catalogue_name("ice2.toml", "ice2", n_carriages=n, power_cars=bool(power_cars))
    if name is None:
        name = f"ICE2 ({n} carriages{'' if power_cars else ', no power cars'})"
    return build_train(name, groups, source=str(cat["source"]))


def _catalogue_name(filename: str, formation: str, **arguments: Any) -> str | None:
    """The name of the ``[[catalogue]]`` entry of `filename` that builds ``formation(**args)``."""
    for entry in catalogue_entries(filename):
        if entry.formation == formation and dict(entry.arguments) == arguments:
            return entry.name
    return None


# --------------------------------------------------------------------------------------------
# Eurostar
# --------------------------------------------------------------------------------------------


def eurostar() -> Train:
    """Eurostar (Class 373 "Three Capitals"): APPROXIMATE axle list from public geometry.

    Returns
    -------
    Train
        48 axles: power car (bogie pivots 14.0 m, axle base 3.0 m), two half-sets of 9
        articulated trailers on 10 bogies each (pivots 18.70 m apart), power car; all axle
        loads 166.77 kN (17 t).  ``approximate`` is True and ``notes`` lists every
        approximation (the power-car-to-trailer gap and the split gap are not published values).
    """
    cat = catalogue_file("eurostar.toml")
    where = str(DATA_DIR / "eurostar.toml")
    pc_t, tr_t, veh_t = cat["power_car"], cat["trailers"], cat["vehicle"]
    pc_pos = num_list(pc_t, "axle_positions_m", where)
    pc_load = num(pc_t, "axle_load_kN", where) * KN
    n_bogies = int(num(tr_t, "bogies_per_half_set", where))
    pitch = num(tr_t, "pivot_pitch_m", where)
    base = num(tr_t, "axle_base_m", where)
    tr_load = num(tr_t, "axle_load_kN", where) * KN
    pc_gap = num(tr_t, "power_car_to_trailer_pivot_m", where)
    split = num(tr_t, "split_pivot_gap_m", where)
    data = {key: vehicle_data(veh_t[key], f"{where} [vehicle.{key}]") for key in veh_t}

    first_pivot = 0.5 * (pc_pos[-2] + pc_pos[-1]) + pc_gap
    half: list[tuple[str, Any, Any, VehicleData | None]] = [
        ("power car", pc_pos, pc_load, data["power_car"])
    ]
    labels, bogie_data = [], []
    for k in range(n_bogies):
        if k == 0:
            labels.append("trailer end bogie (MS, motor)")
            bogie_data.append(data["ec1"])
        elif k == n_bogies - 1:
            labels.append("trailer end bogie (TBF)")
            bogie_data.append(data["ec9"])
        else:
            labels.append("Jacobs bogie")
            bogie_data.append(data["ec2_ec8"])
    # the car bodies between consecutive bogies: MS (EC1), EC2 ... EC8, TBF (EC9)
    bodies = [data["ec1"], *[data["ec2_ec8"]] * (n_bogies - 3), data["ec9"]]
    for k in range(n_bogies):
        pivot = first_pivot + k * pitch
        pos = [pivot - 0.5 * base, pivot + 0.5 * base]
        half.append((labels[k], pos, tr_load, _carrying(bogie_data[k], bodies, k)))
    centre = first_pivot + (n_bogies - 1) * pitch + 0.5 * split
    mirrored: list[tuple[Any, Any, Any, Any]] = [
        (label, (2.0 * centre - np.asarray(pos, dtype=float))[::-1], load, None)
        for label, pos, load, _ in reversed(half)
    ]
    # mirrored, bogie k (from the split) carries the body between it and bogie k - 1
    for i, k in enumerate(range(n_bogies - 1, -1, -1)):
        label, pos, load, _ = mirrored[i]
        body = None if k == 0 else k - 1
        mirrored[i] = (label, pos, load, _carrying(bogie_data[k], bodies, body))
    mirrored[-1] = (*mirrored[-1][:3], data["power_car"])
    return build_train(
        str(cat["name"]),
        half + mirrored,
        source=str(cat["source"]),
        notes=str(cat["notes"]),
        approximate=bool(cat.get("approximate", True)),
    )


def _carrying(bogie: VehicleData, bodies: list[VehicleData], k: int | None) -> VehicleData:
    """The data of a trailer bogie of an articulated rake: its own bogie fields, and the car
    body ``bodies[k]`` that rests on it and on the next bogie (`VehicleData.articulated`);
    ``k = None`` for the bogie that closes the rake."""
    if k is None or k >= len(bodies):
        return dataclasses.replace(bogie, articulated=False)
    b = bodies[k]
    return dataclasses.replace(
        bogie,
        car_body_mass=b.car_body_mass,
        car_body_pitch_inertia=b.car_body_pitch_inertia,
        articulated=True,
        source=f"bogie: {bogie.source}; car body: {b.source}",
    )


# --------------------------------------------------------------------------------------------
# Trains of conventional cars with 2D vehicle data (AVE S-103, the Manchester benchmark)
# --------------------------------------------------------------------------------------------

_CAR_GEOMETRY_KEYS = ("pivot_distance_m", "ends_m")


def coach_train(file: str, n_repeat: int = 1) -> Train:
    """A train of conventional cars (a body on two bogies each) read from a data file.

    Parameters
    ----------
    file : str
        Data file in ``modal_tbi/data/trains/`` with ``order`` (car types front to rear) and
        ``[car.<type>]`` tables: ``pivot_distance_m``, ``ends_m`` (car end beyond the front
        and the rear pivot), ``axle_base_m`` and the vehicle data (``car_body_mass_kg`` ...).
    n_repeat : int
        Number of times the ``order`` is repeated (coupled end to end), >= 1.

    Returns
    -------
    Train
        Cars coupled end to end; every axle of a car carries ``(m_c + 2 m_b + 4 m_w) g / 4``.
    """
    n = check_int(n_repeat, "n_repeat", 1, None, "give a whole number of repeats >= 1")
    cat = catalogue_file(file)
    where = str(DATA_DIR / file)
    cars = cat.get("car", {})
    groups: list[tuple[str, Any, Any, VehicleData | None]] = []
    x = 0.0  # front end of the next car
    for _ in range(n):
        for kind in cat["order"]:
            if kind not in cars:
                raise DataFileError(f"{where}: order names car {kind!r} without a [car.{kind}]")
            t = cars[kind]
            w = f"{where} [car.{kind}]"
            pivots = num(t, "pivot_distance_m", w)
            front, rear = num_list(t, "ends_m", w)
            data = vehicle_data({k: v for k, v in t.items() if k not in _CAR_GEOMETRY_KEYS}, w)
            half = 0.5 * float(cast(float, data.axle_base))
            p1 = x + front
            axles = [p1 - half, p1 + half, p1 + pivots - half, p1 + pivots + half]
            load = data.axle_load_from_masses()
            groups.append((f"car {kind}", axles, load, data))
            x = p1 + pivots + rear
    first = groups[0][1][0]
    groups = [(g, np.asarray(p) - first, load, d) for g, p, load, d in groups]
    name = _catalogue_name(file, "coach_train", file=file, n_repeat=n) if n > 1 else None
    if name is None:
        name = str(cat["name"]) if n == 1 else f"{cat['name']} x{n}"
    return build_train(name, groups, source=str(cat["source"]))


# --------------------------------------------------------------------------------------------
# Trains given as files: the Yang & Wu (2001) vehicle
# --------------------------------------------------------------------------------------------


def train_file(file: str | PathLike[str]) -> Train:
    """A train in the user TOML format read from a data file (`train_from_toml`).

    Parameters
    ----------
    file : str or path-like
        File name in ``modal_tbi/data/trains/`` (or an absolute path).
    """
    return train_from_toml(DATA_DIR / file)


def yang_wu_vehicle() -> Train:
    """The sprung-mass benchmark vehicle of Yang & Wu (2001): one axle, for the QC model.

    Sprung mass 5750 kg on a spring of 1595 kN/m, no damping, no wheel (unsprung) mass; the
    static axle load is the weight 5750 kg x 9.81 m/s^2.  Read from
    ``data/trains/yang-wu-2001-vehicle.toml``.

    Returns
    -------
    Train
        Named ``"yang-wu-2001-vehicle"``.
    """
    return train_file("yang-wu-2001-vehicle.toml")


# --------------------------------------------------------------------------------------------
# Regular train
# --------------------------------------------------------------------------------------------


#: memory [bytes] and work [evaluations] of one axle of a train being built (its vehicle,
#: group and arrays: measured 0.57 MB and 0.09 s for 1000 axles)
AXLE_BYTES = 600.0
AXLE_EVALUATIONS = 100.0


def regular_train(
    n_axles: int,
    spacing: float,
    load: float,
    name: str | None = None,
    *,
    limits: _limits.Limits | None = None,
) -> Train:
    """A train of equal, equally spaced axles.

    Parameters
    ----------
    n_axles : int
        Number of axles, >= 1.
    spacing : float
        Axle spacing [m], > 0.
    load : float
        Axle load [N], > 0.
    name : str or None
        Name; default ``"regular:N,d,P"`` with P in kN.
    limits : modal_tbi.Limits, optional
        Resource limits (default `modal_tbi._limits`): a train too large to build is refused.

    Returns
    -------
    Train
        Axles at ``0, d, 2d, ...``; one vehicle ``"axle"`` per axle, no vehicle data.
    """
    n = check_int(n_axles, "n_axles", 1, None, "give a whole number of axles >= 1")
    _limits.check(
        "n_axles",
        n,
        memory_bytes=AXLE_BYTES * n,
        evaluations=AXLE_EVALUATIONS * n,
        fix="give fewer axles",
        limits=limits,
    )
    for parameter, value, unit in (("spacing", spacing, "m"), ("load", load, "N")):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
            raise bad_value(parameter, value, f"give a positive number in {unit}")
        if not math.isfinite(float(value)) or float(value) <= 0.0:
            raise bad_value(parameter, value, f"the {parameter} must be finite and > 0 {unit}")
        positive(parameter, value, unit)  # and within the magnitudes a computation can hold
    d, p = float(spacing), float(load)
    if name is None:
        name = f"regular:{n},{d:g},{p / KN:g}"
    groups = [("axle", [j * d], p, None) for j in range(n)]
    return build_train(
        name, groups, notes=f"{n} axles of {p / KN:g} kN every {d:g} m (regular train)"
    )


def parse_regular(text: str, spec: str) -> Train:
    """Parse the ``N,d,P`` part of ``regular:N,d,P`` (P in kN)."""
    fix = "write regular:N,d,P with N axles (whole number), spacing d in m, load P in kN"
    parts = [s.strip() for s in spec.split(",")]
    if len(parts) != 3:
        raise bad_value("train", text, fix + ", e.g. regular:20,10,200")
    try:
        n_float, d, p = (float(s) for s in parts)
    except ValueError:
        raise bad_value("train", text, fix + ", e.g. regular:20,10,200") from None
    if not n_float.is_integer():
        raise bad_value("train", text, "N must be a whole number of axles, e.g. regular:20,10,200")
    for part, value, unit in (("d", d, "m"), ("P", p, "kN")):
        if not (math.isfinite(value) and MAGNITUDE[0] <= value <= MAGNITUDE[1]):
            raise bad_value(
                "train",
                text,
                f"{part} must be a positive number in {unit} (at most {MAGNITUDE[1]:g}), "
                "e.g. regular:20,10,200",
            )
    return regular_train(int(n_float), d, p * KN, name=text)


# --------------------------------------------------------------------------------------------
# The rules the catalogue may use
# --------------------------------------------------------------------------------------------

FORMATIONS: dict[str, Callable[..., Train | TrainSet]] = {
    "hslm_a": hslm_a,
    "hslm_a_set": hslm_a_set,
    "hslm_b": hslm_b,
    "hslm_b_family": hslm_b_family,
    "ice2": ice2,
    "eurostar": eurostar,
    "train_file": train_file,
    "freight_train": freight_train,
    "en1991_fatigue_train": en1991_fatigue_train,
    "coach_train": coach_train,
}
"""Formation rules by the name a ``[[catalogue]]`` table gives in its ``formation`` field."""
