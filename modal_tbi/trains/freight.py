"""Freight trains: wagons (EN 15528 reference wagons, documented wagon types) in tare or laden
state, locomotives, and trains of N wagons behind locomotives (``freight:WAGON,N[,LOCO]``).

Every number is read from ``modal_tbi/data/trains/freight.toml`` with its source.  A wagon is a
four-axle bogie wagon: axles at ``o, o + s, L - o - s, L - o`` from its front buffer (overhang
o, bogie axle base s, length over buffers L).  Wagons and locomotives are coupled buffer to
buffer, so the gap between the last axle of one vehicle and the first of the next is the sum of
their overhangs.

Vehicle data for the single-layer interaction models (QC, RB1; SIM runs too, to show why it is
unsuitable) follow from the wagon's mass and its bogie type (``[bogie.<type>]``): the car body
with its payload and both bogie frames rides on the per-axle primary suspension (the Y25 has no
secondary suspension) over the wheelsets.  Values the sources do not give (the Y25 spring
stiffness, the equivalent viscous damping of its friction dampers, the body's mass distribution)
are assumptions stated in the data file; trains carrying them are flagged ``approximate`` and
their notes say which values are assumed.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _limits
from .._validate import check_int
from ..errors import DataFileError, bad_value, did_you_mean
from ..units import KN, TONNE, G
from .io import DATA_DIR, catalogue_entries, catalogue_file, num, num_list, vehicle_data
from .model import Train, VehicleData, build_train

FREIGHT_FILE = "freight.toml"
FREIGHT_PATTERN = "freight:WAGON,N[,LOCO]"
"""Shorthand of a freight train: N wagons of type WAGON (``-tare``/``-laden`` suffix, laden by
default), optionally behind LOCO (a locomotive name, ``2xNAME`` for two)."""

STATES = ("laden", "tare")
_AXLE_BYTES = 600.0  # memory [bytes] and work of one axle of a train being built, as for
_AXLE_EVALUATIONS = 100.0  # `formations.regular_train`
_WHERE = str(DATA_DIR / FREIGHT_FILE)


@dataclass(frozen=True)
class WagonSpec:
    """Geometry and masses of one wagon type in one loading state (SI units).

    Attributes
    ----------
    name : str
        Wagon type, e.g. ``"D4"`` (EN 15528) or ``"Sgmmns"``.
    state : str
        ``"laden"`` or ``"tare"``.
    axle_offsets : ndarray
        Axle positions from the front buffer [m].
    length : float
        Length over buffers [m].
    mass : float
        Total mass in this state [kg] (axle load x 4 / g).
    bogie : str or None
        Bogie type whose data give the vehicle data (None: no vehicle data).
    source : str
        Where the geometry and masses come from.
    """

    name: str
    state: str
    axle_offsets: np.ndarray
    length: float
    mass: float
    bogie: str | None
    source: str

    @property
    def axle_load(self) -> float:
        """Static axle load [N] (equal on the four axles)."""
        return self.mass * G / 4.0


def _data() -> dict[str, Any]:
    return catalogue_file(FREIGHT_FILE)


def _en15528_rows() -> dict[str, dict[str, Any]]:
    t = _data()["en15528"]
    return {str(row["name"]): row for row in t["wagons"]}


def _wagon_tables() -> dict[str, dict[str, Any]]:
    return {str(t["name"]): t for t in _data().get("wagon", [])}


def wagon_names() -> list[str]:
    """Wagon types: the EN 15528 reference wagons, then the documented wagon types."""
    return [*_en15528_rows(), *_wagon_tables()]


def locomotive_names() -> list[str]:
    """Locomotive types of the data file."""
    return [str(t["name"]) for t in _data().get("locomotive", [])]


def _four_axle(length: float, bogie_centres: float, axle_base: float) -> np.ndarray:
    c = 0.5 * length
    h, s = 0.5 * bogie_centres, 0.5 * axle_base
    return np.array([c - h - s, c - h + s, c + h - s, c + h + s])


def wagon_spec(name: str, state: str = "laden") -> WagonSpec:
    """The geometry and mass of wagon type `name` in `state` (``"laden"`` or ``"tare"``).

    EN 15528 reference wagons (Table A.1) define the laden state only (a line-category load
    model); a tare state exists for wagon types whose tare mass is documented.
    """
    if state not in STATES:
        raise bad_value("state", state, f"use one of {', '.join(STATES)}")
    rows, tables = _en15528_rows(), _wagon_tables()
    name = _canonical(name, [*rows, *tables])
    if name in rows:
        t, row = _data()["en15528"], rows[name]
        where = f"{_WHERE} [en15528] wagon {name}"
        if state == "tare":
            raise bad_value(
                "wagon",
                f"{name}-tare",
                "EN 15528 reference wagons define the laden state only: use a documented "
                f"wagon type for a tare state ({', '.join(tables)})",
            )
        o, s = num(t, "overhang_m", where), num(t, "axle_base_m", where)
        x = num(row, "inner_axle_distance_m", where)
        offsets = np.array([o, o + s, o + s + x, o + 2 * s + x])
        mass = 4.0 * num(row, "axle_load_t", where) * TONNE
        return WagonSpec(
            name, state, offsets, 2 * o + 2 * s + x, mass, t.get("bogie"), str(t["source"])
        )
    if name in tables:
        t = tables[name]
        where = f"{_WHERE} [[wagon]] {name}"
        offsets, length = _gaps_offsets(t, where)
        tare = num(t, "tare_t", where) * TONNE
        mass = tare if state == "tare" else tare + num(t, "payload_t", where) * TONNE
        return WagonSpec(name, state, offsets, length, mass, t.get("bogie"), str(t["source"]))
    raise bad_value(
        "wagon",
        name,
        _suggest(name, wagon_names(), "wagon type") + " (modal-tbi trains lists them)",
    )


def _canonical(name: str, names: list[str]) -> str:
    """`name` as the data file spells it (names are matched case-insensitively)."""
    lower = {n.lower(): n for n in names}
    return lower.get(str(name).strip().lower(), name)


def _suggest(name: str, names: list[str], what: str) -> str:
    return f"{did_you_mean(name, names)}use a {what}: {', '.join(names)}"


def _bogie_table(bogie: str) -> dict[str, Any]:
    tables = _data().get("bogie", {})
    if bogie not in tables:
        raise DataFileError(f"{_WHERE}: bogie type {bogie!r} has no [bogie.{bogie}] table: add it")
    return tables[bogie]


def wagon_vehicle_data(spec: WagonSpec) -> tuple[VehicleData, list[str]]:
    """Single-layer vehicle data of a wagon from its mass and its bogie type, and the list
    of assumptions they rest on (for the train's notes).

    The suspended mass ``m_s = M - 4 m_u`` (body, payload, both bogie frames) rides on one
    spring and dashpot per axle (the axleboxes' values of the loading state added); the
    unsprung mass ``m_u`` is a wheelset with its axleboxes.  The pitch inertia is that of the
    body and payload spread uniformly over the length over buffers plus the bogie frames at
    the bogie centres.  SIM gets the bogie frame on the same spring.
    """
    where = f"{_WHERE} [bogie.{spec.bogie}]"
    b = _bogie_table(str(spec.bogie))
    n_box = num(b, "axleboxes_per_axle", where)
    m_frame = num(b, "bogie_frame_mass_kg", where)
    m_u = num(b, "wheelset_mass_kg", where) + n_box * num(b, "axlebox_mass_kg", where)
    k = n_box * num(b, f"stiffness_per_axlebox_{spec.state}_kN_per_m", where) * 1e3
    c = n_box * num(b, f"damping_per_axlebox_{spec.state}_kNs_per_m", where) * 1e3
    m_s = spec.mass - 4.0 * m_u
    m_body = m_s - 2.0 * m_frame
    if m_body <= 0.0:
        raise DataFileError(
            f"{_WHERE}: wagon {spec.name} ({spec.state}) of {spec.mass / TONNE:g} t is lighter "
            f"than its two bogies ({(2 * m_frame + 4 * m_u) / TONNE:g} t): fix the masses"
        )
    off = spec.axle_offsets
    a = 0.25 * (off[2] + off[3] - off[0] - off[1])  # half the bogie-centre distance
    J = m_body * spec.length**2 / 12.0 + 2.0 * m_frame * a**2
    data = VehicleData(
        car_body_mass=m_s,
        car_body_pitch_inertia=J,
        bogie_mass=m_frame,
        wheelset_mass=m_u,
        primary_stiffness=k,
        primary_damping=c,
        sprung_mass=m_s / 4.0,
        unsprung_mass=m_u,
        suspension_stiffness=k,
        suspension_damping=c,
        axle_base=float(off[1] - off[0]),
        bogie_centre_distance=2.0 * a,
        source=f"{spec.source}; bogie {spec.bogie}: {b['source']}",
    )
    return data, [str(x) for x in b.get("assumptions", [])]


@dataclass(frozen=True)
class _Loco:
    name: str
    offsets: np.ndarray
    length: float
    loads: np.ndarray
    data: VehicleData | None
    source: str
    notes: str
    approximate: bool


def _gaps_offsets(t: Mapping[str, Any], where: str) -> tuple[np.ndarray, float]:
    """Axle offsets from the front buffer and the length over buffers, from ``gaps_m``
    (buffer, axle gaps, buffer) or from a four-axle ``length_over_buffers_m``,
    ``bogie_centres_m``, ``axle_base_m``."""
    if "gaps_m" in t:
        gaps = num_list(t, "gaps_m", where)
        if gaps.size < 2 or np.any(gaps <= 0.0):
            raise DataFileError(f"{where}: field 'gaps_m' must list >= 2 positive gaps [m]")
        return np.cumsum(gaps)[:-1], float(gaps.sum())
    length = num(t, "length_over_buffers_m", where)
    return (
        _four_axle(length, num(t, "bogie_centres_m", where), num(t, "axle_base_m", where)),
        length,
    )


def _locomotive(name: str) -> _Loco:
    tables = {str(t["name"]): t for t in _data().get("locomotive", [])}
    name = _canonical(name, list(tables))
    if name not in tables:
        raise bad_value("locomotive", name, _suggest(name, list(tables), "locomotive"))
    t = tables[name]
    where = f"{_WHERE} [[locomotive]] {name}"
    offsets, length = _gaps_offsets(t, where)
    if "axle_load_kN" in t:
        load = num(t, "axle_load_kN", where) * KN
    else:
        load = num(t, "mass_t", where) * TONNE * G / offsets.size
    veh = t.get("vehicle")
    data = vehicle_data(dict(veh), where + " vehicle") if isinstance(veh, Mapping) else None
    return _Loco(
        name,
        offsets,
        length,
        np.full(offsets.size, load),
        data,
        str(t["source"]),
        str(t.get("notes", "")),
        bool(t.get("approximate", False)),
    )


def freight_train(
    wagon: str,
    n_wagons: int,
    locomotive: str | None = None,
    n_locomotives: int = 1,
    state: str = "laden",
    name: str | None = None,
) -> Train:
    """A freight train: `n_wagons` wagons of type `wagon` behind `n_locomotives` locomotives.

    Parameters
    ----------
    wagon : str
        Wagon type (`wagon_names`): an EN 15528 reference wagon ``"A1"`` ... ``"E5"`` or a
        documented type (``"Sgmmns"``).
    n_wagons : int
        Number of wagons, >= 1.
    locomotive : str or None
        Locomotive type (`locomotive_names`), None for a rake of wagons only.
    n_locomotives : int
        1 or 2 locomotives at the head (ignored without `locomotive`).
    state : str
        ``"laden"`` (default) or ``"tare"``.
    name : str or None
        Train name; default the catalogue name of this formation if there is one, else
        ``"freight:<wagon>[-tare],<N>[,<loco>]"`` (also for a train given by that shorthand).

    Returns
    -------
    Train
        ``category = "freight"``; vehicles ``"locomotive"`` and ``"wagon <type>"``; wagons with
        single-layer vehicle data when their bogie type has data (then ``approximate`` and the
        assumptions in ``notes``).
    """
    n = check_int(n_wagons, "n_wagons", 1, None, "give a whole number of wagons >= 1")
    _limits.check(
        "n_wagons",
        n,
        memory_bytes=_AXLE_BYTES * 4 * n,
        evaluations=_AXLE_EVALUATIONS * 4 * n,
        fix="give fewer wagons",
    )
    spec = wagon_spec(wagon, state)
    groups: list[tuple[str, Any, Any, VehicleData | None]] = []
    sources, notes = [], []
    approximate = False
    x = 0.0  # front buffer of the next vehicle, from the train's front buffer
    if locomotive is not None:
        k = check_int(n_locomotives, "n_locomotives", 1, 2, "give 1 or 2 locomotives")
        loco = _locomotive(locomotive)
        for _ in range(k):
            groups.append(("locomotive", x + loco.offsets, loco.loads, loco.data))
            x += loco.length
        sources.append(f"locomotive {loco.name}: {loco.source}")
        if loco.notes:
            notes.append(loco.notes)
        approximate = loco.approximate
    data, assumptions = (None, []) if spec.bogie is None else wagon_vehicle_data(spec)
    if spec.bogie is not None:
        sources.append(f"bogie {spec.bogie}: {_bogie_table(spec.bogie)['source']}")
    for _ in range(n):
        groups.append((f"wagon {spec.name}", x + spec.axle_offsets, spec.axle_load, data))
        x += spec.length
    sources.insert(0, f"wagon {spec.name}: {spec.source}")
    notes.insert(
        0,
        f"{n} x {spec.name} ({spec.state}, {spec.axle_load / G / TONNE:g} t per axle, "
        f"{spec.length:g} m over buffers)",
    )
    if assumptions:
        notes.append("ASSUMED (vehicle data): " + "; ".join(assumptions))
    first = groups[0][1][0]
    groups = [(g, np.asarray(p) - first, load, d) for g, p, load, d in groups]
    if name is None:
        loco_name = None if locomotive is None else loco.name
        name = _entry_name(spec.name, n, loco_name, n_locomotives, state)
    return build_train(
        name,
        groups,
        source="; ".join(sources),
        notes="; ".join(notes),
        approximate=approximate or bool(assumptions),
        category="freight",
    )


def _entry_name(wagon: str, n: int, loco: str | None, n_loco: int, state: str) -> str:
    """The catalogue name of this formation if the data file declares it, else the
    ``freight:`` shorthand that builds it."""
    args = {"wagon": wagon, "n_wagons": n, "locomotive": loco, "state": state}
    args["n_locomotives"] = n_loco if loco is not None else 1
    for entry in catalogue_entries(FREIGHT_FILE):
        full = {"locomotive": None, "n_locomotives": 1, "state": "laden", **entry.arguments}
        if entry.formation == "freight_train" and full == args:
            return entry.name
    tag = wagon + ("-tare" if state == "tare" else "")
    lead = "" if loco is None else f",{'2x' if n_loco == 2 else ''}{loco}"
    return f"freight:{tag},{n}{lead}"


#: LOCO or NxLOCO in a freight specification (also read by the CLI's train lists)
LOCO_PATTERN = re.compile(r"^(?:(\d+)\s*x\s*)?(.+)$", re.IGNORECASE)


def parse_freight(text: str, spec: str) -> Train:
    """Parse the ``WAGON,N[,LOCO]`` part of ``freight:WAGON,N[,LOCO]``."""
    fix = (
        "write freight:WAGON,N[,LOCO] (WAGON a wagon type, -tare for tare, N wagons, LOCO a "
        "locomotive or 2xLOCO), e.g. freight:D4,20,TRAXX-F140AC"
    )
    parts = [s.strip() for s in spec.split(",")]
    if len(parts) not in (2, 3) or not all(parts):
        raise bad_value("train", text, fix)
    wagon, state = parts[0], "laden"
    for st in STATES:
        if wagon.lower().endswith("-" + st):
            wagon, state = wagon[: -len(st) - 1], st
            break
    if any(wagon.lower().endswith("-" + st) for st in STATES):
        raise bad_value("train", text, "give one state suffix (-tare or -laden); " + fix)
    if not re.fullmatch(r"[0-9]+", parts[1]) or int(parts[1]) < 1:
        raise bad_value("train", text, "N must be a whole number of wagons >= 1; " + fix)
    loco, n_loco = None, 1
    if len(parts) == 3:
        m = LOCO_PATTERN.match(parts[2])
        loco = m.group(2).strip() if m else parts[2]
        n_loco = int(m.group(1)) if m and m.group(1) else 1
        if n_loco not in (1, 2):
            raise bad_value("train", text, "give 1 or 2 locomotives (LOCO or 2xLOCO); " + fix)
    return freight_train(wagon, int(parts[1]), loco, n_loco, state)


def en1991_fatigue_train(type: int) -> Train:  # noqa: A002 - the code's own word
    """EN 1991-2 Annex D.3 fatigue freight train of `type` 5, 6, 7, 8, 11 or 12: a load model
    (point loads, no vehicle data, MF only), vehicles coupled buffer to buffer.

    Returns
    -------
    Train
        Named ``"EN-fatigue-<type>"``, ``category = "freight"``; ``notes`` gives the type and
        the locomotive and wagons.
    """
    t = _data()["en1991_annex_d"]
    types = {int(k): v for k, v in t["types"].items()}
    if isinstance(type, bool) or type not in types:
        raise bad_value("type", type, f"use one of {', '.join(str(k) for k in sorted(types))}")
    spec, where = types[type], f"{_WHERE} [en1991_annex_d]"
    if "sequence" in spec:
        sequence = [str(w) for w in spec["sequence"]]
    else:
        wagon, count = spec["wagons"]
        sequence = [str(wagon)] * int(count)
    groups: list[tuple[str, Any, Any, VehicleData | None]] = []
    x = 0.0
    for key in [str(spec["locomotive"]), *sequence]:
        veh = t["vehicles"][key]
        offsets, length = _gaps_offsets(veh, f"{where} vehicle {key}")
        load = num(veh, "axle_load_kN", f"{where} vehicle {key}") * KN
        label = "locomotive" if key.startswith("loco") else f"wagon {key}"
        groups.append((label, x + offsets, load, None))
        x += length
    first = groups[0][1][0]
    groups = [(g, np.asarray(p) - first, load, d) for g, p, load, d in groups]
    return build_train(
        f"EN-fatigue-{type}",
        groups,
        source=str(t["source"]),
        notes=f"{type}: locomotive + {len(sequence)} wagons, {x:.2f} m over buffers",
        category="freight",
    )
