"""The train model: axles, vehicles and their data, trains and train sets (SI units).

A train is a sequence of axles.  Axle ``j`` sits a distance ``a_j`` [m] behind the train's first
axle (``a_0 = 0``, ascending) and carries a static load ``P_j`` [N].  Axles are grouped into
`Vehicle` objects (power cars, carriages, bogies of articulated rakes) that can carry the
`VehicleData` a train-bridge interaction (TBI) model needs.  Several trains analysed as an
envelope (e.g. HSLM-A1 ... A10) form a `TrainSet`.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, cast

import numpy as np

from .._validate import boolean
from ..codes.en1991_2 import SLEEPER_SHARES, SLEEPER_SPACING_M
from ..errors import InvalidModelError, bad_value
from ..units import KN, G

DATA_DIR = Path(__file__).resolve().parent.parent / "data" / "trains"
"""Folder of the catalogue data files (one TOML file per train family, each with its source)."""

HSLM_SOURCE = "EN 1991-2:2003, 6.4.6.1.1, Fig. 6.12 and Table 6.3"

REGULAR_PATTERN = "regular:N,d,P"
"""Catalogue pattern for a regular train: N axles, spacing d [m], axle load P [kN]."""

_POSITION_TOL = 1e-9  # [m] tolerance on "first axle at 0"
_ROUND_DECIMALS = 9  # positions built from sums of gaps are rounded to 1e-9 m


# --------------------------------------------------------------------------------------------
# Data classes
# --------------------------------------------------------------------------------------------

_NON_NEGATIVE_FIELDS = (
    "primary_damping",
    "secondary_damping",
    "suspension_damping",
    "unsprung_mass",
)


_TEXT_AND_FLAGS = ("source", "as_moving_forces", "articulated")

#: the categories a train may declare (`Train.category`); freight trains get their own default
#: speed range (see `analysis.speeds.default_band_kmh`)
TRAIN_CATEGORIES = ("passenger", "freight")


@dataclass(frozen=True)
class VehicleData:
    """Mechanical data of a vehicle for train-bridge interaction models (all SI, None = unknown).

    Parameters
    ----------
    car_body_mass : float or None
        Car body mass m_c [kg].
    car_body_pitch_inertia : float or None
        Car body pitch moment of inertia J_c [kg m^2].
    bogie_mass : float or None
        Mass of one bogie frame m_b [kg].
    bogie_pitch_inertia : float or None
        Pitch moment of inertia of one bogie J_b [kg m^2].
    wheelset_mass : float or None
        Mass of one wheelset m_w [kg].
    primary_stiffness : float or None
        Primary suspension stiffness k_p per axle [N/m].
    primary_damping : float or None
        Primary suspension damping c_p per axle [N s/m].
    secondary_stiffness : float or None
        Secondary suspension stiffness k_s per bogie [N/m].
    secondary_damping : float or None
        Secondary suspension damping c_s per bogie [N s/m].
    bogie_centre_distance : float or None
        Distance between the bogie centres (pivots) of the car [m].
    axle_base : float or None
        Axle spacing within a bogie [m].
    sprung_mass : float or None
        Sprung mass per axle of a quarter-car (QC) vehicle [kg].
    unsprung_mass : float or None
        Unsprung (wheel) mass per axle of a QC vehicle [kg]; 0 allowed.
    suspension_stiffness : float or None
        Single-layer suspension stiffness per axle (QC, RB1) [N/m].
    suspension_damping : float or None
        Single-layer suspension damping per axle (QC, RB1) [N s/m]; 0 allowed.
    source : str
        Public source of the values (and how per-axle / per-bogie values were read).
    as_moving_forces : bool
        True for a vehicle whose mechanical data are not known (e.g. a locomotive in a freight
        train) but which runs in an interaction analysis: its axles then act on the deck as
        their static loads (moving forces) while the other vehicles interact; the result's
        notes say so.  The other fields must then be None.
    articulated : bool
        True for a vehicle that is a running gear of an articulated rake (a two-axle Jacobs
        bogie, or a single-axle gear of a Talgo-like set):
        the car body of these data (``car_body_mass``, ``car_body_pitch_inertia``) rests with
        its front on this bogie and its rear on the next vehicle's bogie, which it shares with
        the next body when that one is articulated too.  The rake ends with the first
        vehicle after it that is not articulated (its body fields are not used).  The bogie
        fields always describe this vehicle's own bogie (no pitch inertia for a single axle).  RB2 couples the whole
        rake (hinged articulations above the bogies); SIM and MM (per axle) do not need
        the bodies; RB1 and QC from two-layer data refuse rakes (one-line error).

    Raises
    ------
    InvalidModelError
        If a value is not a finite number, or not positive (dampings may be zero).
    """

    car_body_mass: float | None = None
    car_body_pitch_inertia: float | None = None
    bogie_mass: float | None = None
    bogie_pitch_inertia: float | None = None
    wheelset_mass: float | None = None
    primary_stiffness: float | None = None
    primary_damping: float | None = None
    secondary_stiffness: float | None = None
    secondary_damping: float | None = None
    bogie_centre_distance: float | None = None
    axle_base: float | None = None
    sprung_mass: float | None = None
    unsprung_mass: float | None = None
    suspension_stiffness: float | None = None
    suspension_damping: float | None = None
    source: str = ""
    as_moving_forces: bool = False
    articulated: bool = False

    def __post_init__(self) -> None:
        for flag in ("as_moving_forces", "articulated"):
            object.__setattr__(self, flag, boolean(f"VehicleData.{flag}", getattr(self, flag)))
        for f in fields(self):
            if f.name == "source":
                if not isinstance(self.source, str):
                    raise bad_value("VehicleData.source", self.source, "give the source as text")
                continue
            if f.name in _TEXT_AND_FLAGS:
                continue
            value = getattr(self, f.name)
            if value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
                raise bad_value(f"VehicleData.{f.name}", value, "give a number in SI units")
            value = float(value)
            non_negative = f.name in _NON_NEGATIVE_FIELDS
            if not math.isfinite(value) or value < 0.0 or (value == 0.0 and not non_negative):
                need = "finite and >= 0" if non_negative else "finite and > 0"
                raise bad_value(f"VehicleData.{f.name}", value, f"the value must be {need}")
            object.__setattr__(self, f.name, value)
        if self.as_moving_forces:
            given = [f.name for f in fields(self) if f.name not in _TEXT_AND_FLAGS]
            given = [n for n in given if getattr(self, n) is not None]
            if given:
                raise bad_value(
                    "VehicleData.as_moving_forces",
                    True,
                    f"a vehicle acting as moving forces has no mechanical data: drop "
                    f"{', '.join(given)} or set as_moving_forces = False",
                )

    def axle_load_from_masses(self, g: float = G) -> float | None:
        """Static axle load of a conventional 4-axle car from its masses.

        Parameters
        ----------
        g : float
            Gravitational acceleration [m/s^2].

        Returns
        -------
        float or None
            ``(m_c + 2 m_b + 4 m_w) g / 4`` [N], or None if a mass is unknown.
        """
        masses = (self.car_body_mass, self.bogie_mass, self.wheelset_mass)
        if any(m is None for m in masses):
            return None
        m_c, m_b, m_w = cast("tuple[float, float, float]", masses)
        return (m_c + 2.0 * m_b + 4.0 * m_w) * g / 4.0


def _as_float_array(values: Any, parameter: str) -> np.ndarray:
    """Return `values` as a new 1-D finite float array with at least one entry."""
    try:
        arr = np.array(values, dtype=float)
    except (TypeError, ValueError):
        raise bad_value(parameter, values, "give a 1-D sequence of numbers") from None
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1 or arr.size == 0:
        raise bad_value(parameter, values, "give a non-empty 1-D sequence of numbers")
    if not np.all(np.isfinite(arr)):
        raise bad_value(parameter, values, "all values must be finite")
    return arr


@dataclass(frozen=True, eq=False)
class Vehicle:
    """A group of axles belonging to one vehicle (or one bogie of an articulated rake).

    Parameters
    ----------
    name : str
        What the group is, e.g. ``"power car"``, ``"carriage"``, ``"Jacobs bogie"``, ``"axle"``.
    axle_positions : array_like
        Absolute axle positions in the train [m]: distance behind the train's first axle.
    axle_loads : array_like
        Static axle loads [N], same length, all > 0.
    data : VehicleData or None
        Mechanical data for interaction models, None if unknown.

    Raises
    ------
    InvalidModelError
        If the arrays are empty, not finite, of different lengths, or a load is not positive.
    """

    name: str
    axle_positions: np.ndarray
    axle_loads: np.ndarray
    data: VehicleData | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise bad_value("Vehicle.name", self.name, "give the vehicle name as text")
        pos = _as_float_array(self.axle_positions, "Vehicle.axle_positions")
        loads = _as_float_array(self.axle_loads, "Vehicle.axle_loads")
        if pos.size != loads.size:
            raise bad_value(
                "Vehicle.axle_loads",
                loads.size,
                f"give one load per axle ({pos.size} axle positions, {loads.size} loads)",
            )
        if np.any(loads <= 0.0):
            raise bad_value("Vehicle.axle_loads", loads.min(), "axle loads must be > 0 N")
        if self.data is not None and not isinstance(self.data, VehicleData):
            raise bad_value("Vehicle.data", self.data, "give a VehicleData instance or None")
        pos.setflags(write=False)
        loads.setflags(write=False)
        object.__setattr__(self, "axle_positions", pos)
        object.__setattr__(self, "axle_loads", loads)

    @property
    def n_axles(self) -> int:
        """Number of axles of the vehicle."""
        return int(self.axle_positions.size)

    def __repr__(self) -> str:
        return (
            f"Vehicle(name={self.name!r}, n_axles={self.n_axles}, "
            f"first_axle={self.axle_positions[0]:g} m, data={'yes' if self.data else 'no'})"
        )


@dataclass(frozen=True, eq=False)
class Train:
    """A train: vehicles whose axles, taken together, are ascending with the first at 0.

    Parameters
    ----------
    name : str
        Name of the train.
    vehicles : tuple of Vehicle
        Vehicles front to rear; their axles together must be strictly ascending from 0.
    source : str
        Public source of the data.
    notes : str
        Remarks, e.g. where the data are an approximation.
    approximate : bool
        True if the axle list, or vehicle data the train carries, are not published values
        (assumptions, see `notes`).
    category : str
        ``"passenger"`` (default) or ``"freight"`` (`TRAIN_CATEGORIES`): freight trains have
        their own default speed range in the studies.

    Raises
    ------
    InvalidModelError
        If there are no vehicles, the first axle is not at 0 or axles are not strictly ascending.
    """

    name: str
    vehicles: tuple[Vehicle, ...]
    source: str = ""
    notes: str = ""
    approximate: bool = False
    category: str = "passenger"

    if TYPE_CHECKING:  # set in __post_init__ (not dataclass fields; ClassVar keeps them out)
        _positions: ClassVar[np.ndarray]
        _loads: ClassVar[np.ndarray]
        _vehicle_index: ClassVar[np.ndarray]

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise bad_value("Train.name", self.name, "give the train name as text")
        if self.category not in TRAIN_CATEGORIES:
            raise bad_value(
                "Train.category", self.category, f"use one of {', '.join(TRAIN_CATEGORIES)}"
            )
        try:
            vehicles = tuple(self.vehicles)
        except TypeError:
            raise bad_value("Train.vehicles", self.vehicles, "give a sequence of Vehicle") from None
        if not vehicles:
            raise bad_value("Train.vehicles", vehicles, "give at least one vehicle")
        for v in vehicles:
            if not isinstance(v, Vehicle):
                raise bad_value("Train.vehicles", v, "every entry must be a Vehicle")
        object.__setattr__(self, "vehicles", vehicles)
        object.__setattr__(self, "approximate", bool(self.approximate))
        pos = np.concatenate([v.axle_positions for v in vehicles])
        loads = np.concatenate([v.axle_loads for v in vehicles])
        index = np.repeat(np.arange(len(vehicles)), [v.n_axles for v in vehicles])
        if abs(pos[0]) > _POSITION_TOL:
            raise InvalidModelError(
                f"train {self.name!r}: first axle at {pos[0]:g} m is invalid: "
                "shift so the first axle is at 0"
            )
        gaps = np.diff(pos)
        if np.any(gaps <= 0.0):
            k = int(np.flatnonzero(gaps <= 0.0)[0])
            raise InvalidModelError(
                f"train {self.name!r}: axle {k + 1} at {pos[k + 1]:g} m is not behind axle {k} "
                f"at {pos[k]:g} m: axles must be strictly ascending (no overlapping axles)"
            )
        for arr in (pos, loads, index):
            arr.setflags(write=False)
        object.__setattr__(self, "_positions", pos)
        object.__setattr__(self, "_loads", loads)
        object.__setattr__(self, "_vehicle_index", index)

    @property
    def axle_positions(self) -> np.ndarray:
        """All axle positions, ascending, first at 0 [m] (read-only array)."""
        return self._positions

    @property
    def axle_loads(self) -> np.ndarray:
        """Static axle loads, same order as `axle_positions` [N] (read-only array)."""
        return self._loads

    @property
    def axle_vehicle_index(self) -> np.ndarray:
        """Index into `vehicles` of the vehicle each axle belongs to (read-only int array)."""
        return self._vehicle_index

    @property
    def n_axles(self) -> int:
        """Number of axles."""
        return int(self._positions.size)

    @property
    def length(self) -> float:
        """Position of the last axle: first-to-last axle distance [m]."""
        return float(self._positions[-1])

    @property
    def total_load(self) -> float:
        """Sum of the static axle loads [N]."""
        return float(self._loads.sum())

    def scaled(self, factor: float) -> Train:
        """Return a copy with every axle load multiplied by `factor`.

        Parameters
        ----------
        factor : float
            Load factor [-], finite and > 0.  Vehicle data (masses, suspension) are kept.

        Returns
        -------
        Train
            The scaled train, named ``"<name> (loads x<factor>)"``.
        """
        if isinstance(factor, bool) or not isinstance(factor, (int, float, np.number)):
            raise bad_value("factor", factor, "give a positive number")
        f = float(factor)
        if not math.isfinite(f) or f <= 0.0:
            raise bad_value("factor", factor, "the load factor must be finite and > 0")
        vehicles = tuple(
            Vehicle(v.name, v.axle_positions, v.axle_loads * f, v.data) for v in self.vehicles
        )
        return Train(
            name=f"{self.name} (loads x{f:g})",
            vehicles=vehicles,
            source=self.source,
            notes=self.notes,
            approximate=self.approximate,
            category=self.category,
        )

    def on_sleepers(self, spacing: float = SLEEPER_SPACING_M) -> Train:
        """Return the train with every axle load spread by the rail over three sleepers:
        0.25 / 0.5 / 0.25 of it at -a, 0, +a (EN 1991-2 6.3.6.1(1), Fig. 6.4), a = `spacing`.

        A load model of point forces only: the vehicle data are dropped (an interaction model
        needs one contact per wheel, and rejects the result).  The forces are shifted by `a`
        so the first is at 0.

        Parameters
        ----------
        spacing : float
            Sleeper spacing a [m] (0.6 m usual), > 0 and less than half the shortest axle
            spacing (the three forces of neighbouring axles must not overlap).
        """
        if isinstance(spacing, bool) or not isinstance(spacing, (int, float, np.number)):
            raise bad_value("spacing", spacing, "give the sleeper spacing in m, e.g. 0.6")
        a = float(spacing)
        gap = float(np.diff(self._positions).min()) if self.n_axles > 1 else math.inf
        if not (math.isfinite(a) and 0.0 < a < 0.5 * gap):
            raise bad_value(
                "spacing",
                spacing,
                f"give a sleeper spacing in m, > 0 and < half the shortest axle spacing "
                f"({gap:g} m) of {self.name!r}",
            )
        offsets = a * np.array([0.0, 1.0, 2.0])
        shares = np.asarray(SLEEPER_SHARES)
        vehicles = tuple(
            Vehicle(
                v.name,
                np.round((v.axle_positions[:, None] + offsets).ravel(), _ROUND_DECIMALS),
                (v.axle_loads[:, None] * shares).ravel(),
                None,
            )
            for v in self.vehicles
        )
        return Train(
            name=f"{self.name} (on sleepers, a = {a:g} m)",
            vehicles=vehicles,
            source=self.source,
            notes=(self.notes + " " if self.notes else "")
            + "axle loads spread over three sleepers (EN 1991-2 6.3.6.1)",
            approximate=self.approximate,
            category=self.category,
        )

    def __repr__(self) -> str:
        return (
            f"Train(name={self.name!r}, n_axles={self.n_axles}, length={self.length:g} m, "
            f"total_load={self.total_load / KN:g} kN, vehicles={len(self.vehicles)}"
            f"{', approximate' if self.approximate else ''})"
        )


@dataclass(frozen=True, eq=False)
class TrainSet:
    """Several trains analysed together as an envelope (e.g. ``HSLM-A``).

    Parameters
    ----------
    name : str
        Name of the set.
    trains : tuple of Train
        The trains, at least one.
    source : str
        Public source of the data.
    """

    name: str
    trains: tuple[Train, ...]
    source: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise bad_value("TrainSet.name", self.name, "give the set name as text")
        try:
            trains = tuple(self.trains)
        except TypeError:
            raise bad_value("TrainSet.trains", self.trains, "give a sequence of Train") from None
        if not trains:
            raise bad_value("TrainSet.trains", trains, "give at least one train")
        for t in trains:
            if not isinstance(t, Train):
                raise bad_value("TrainSet.trains", t, "every entry must be a Train")
        object.__setattr__(self, "trains", trains)

    def __iter__(self) -> Iterator[Train]:
        return iter(self.trains)

    def __len__(self) -> int:
        return len(self.trains)

    @property
    def names(self) -> list[str]:
        """Names of the trains in the set."""
        return [t.name for t in self.trains]

    def __repr__(self) -> str:
        return f"TrainSet(name={self.name!r}, trains={self.names})"


def build_train(
    name: str,
    groups: Sequence[tuple[str, Any, Any, VehicleData | None]],
    source: str = "",
    notes: str = "",
    approximate: bool = False,
    category: str = "passenger",
) -> Train:
    """Make a `Train` from ``(vehicle name, positions [m], load(s) [N], data)`` groups."""
    vehicles = []
    for vname, positions, loads, data in groups:
        pos = np.round(np.asarray(positions, dtype=float), _ROUND_DECIMALS) + 0.0
        load = np.broadcast_to(np.asarray(loads, dtype=float), pos.shape)
        vehicles.append(Vehicle(vname, pos, load, data))
    return Train(
        name,
        tuple(vehicles),
        source=source,
        notes=notes,
        approximate=approximate,
        category=category,
    )


def characteristic_length(train: Train) -> float:
    """The train's repeated axle-group distance d [m] (coach pitch), from its vehicles.

    The most frequent distance between the first axles of consecutive vehicles (to 1 cm):
    26.4 m for ICE 2, D for HSLM-A, 18.7 m for Eurostar's articulated trailers.  For a train
    of single axles (user axle lists) the most frequent axle spacing.
    """
    firsts = np.array([v.axle_positions[0] for v in train.vehicles])
    if firsts.size < 3:
        firsts = train.axle_positions
    gaps = np.round(np.diff(firsts), 2)
    gaps = gaps[gaps > 0]
    if gaps.size == 0:
        raise InvalidModelError(
            f"train={train.name!r} has a single axle group: no characteristic length for resonances"
        )
    vals, counts = np.unique(gaps, return_counts=True)
    return float(vals[np.argmax(counts)])
