"""Train data files: the catalogue TOML readers (numbers, vehicle data, ``[[catalogue]]``
entries) and the user TOML/CSV formats (read and write).

User files: TOML with ``name``, ``axle_positions_m``, ``axle_loads_kN`` (optional ``source``,
``notes``, ``approximate`` and ``[[vehicle]]`` tables), or CSV with the header
``position_m,load_kN`` and one axle per row (``#`` lines are comments; ``# name: ...`` and
``# source: ...`` set those fields).  kN appear only here and in descriptions; SI inside.
"""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cache
from os import PathLike
from pathlib import Path
from string import Formatter
from types import MappingProxyType
from typing import Any

import numpy as np

from .._toml import (
    flag,
    number,
    numbers,
    read_text,
    read_toml,
    text,
    unknown_keys,
    whole,
)
from ..errors import DataFileError, InvalidModelError, bad_value, did_you_mean
from ..units import KN
from .model import _POSITION_TOL, DATA_DIR, TRAIN_CATEGORIES, Train, VehicleData, build_train

# --------------------------------------------------------------------------------------------
# Catalogue data files
# --------------------------------------------------------------------------------------------


@cache
def catalogue_file(filename: str) -> dict[str, Any]:
    """Parsed catalogue data file (cached; callers must not modify it)."""
    return read_toml(DATA_DIR / filename)


def num(table: Mapping[str, Any], key: str, where: str, positive: bool = True) -> float:
    """A finite number (> 0 unless not `positive`) of a catalogue table (`_toml.number`)."""
    return number(table, key, where, finite=True, positive=positive)


def num_list(table: Mapping[str, Any], key: str, where: str) -> np.ndarray:
    """A non-empty list of finite lengths [m] of a catalogue table (`_toml.numbers`)."""
    return np.array(numbers(table, key, where, "m", empty=False), dtype=float)


# TOML key -> (VehicleData field, factor to SI)
_VEHICLE_KEYS: dict[str, tuple[str, float]] = {
    "car_body_mass_kg": ("car_body_mass", 1.0),
    "car_body_pitch_inertia_kgm2": ("car_body_pitch_inertia", 1.0),
    "bogie_mass_kg": ("bogie_mass", 1.0),
    "bogie_pitch_inertia_kgm2": ("bogie_pitch_inertia", 1.0),
    "wheelset_mass_kg": ("wheelset_mass", 1.0),
    "primary_stiffness_kN_per_m": ("primary_stiffness", KN),
    "primary_damping_kNs_per_m": ("primary_damping", KN),
    "secondary_stiffness_kN_per_m": ("secondary_stiffness", KN),
    "secondary_damping_kNs_per_m": ("secondary_damping", KN),
    "bogie_centre_distance_m": ("bogie_centre_distance", 1.0),
    "axle_base_m": ("axle_base", 1.0),
    "sprung_mass_kg": ("sprung_mass", 1.0),
    "unsprung_mass_kg": ("unsprung_mass", 1.0),
    "suspension_stiffness_kN_per_m": ("suspension_stiffness", KN),
    "suspension_damping_kNs_per_m": ("suspension_damping", KN),
}


def vehicle_data(table: dict[str, Any], where: str) -> VehicleData:
    """Build `VehicleData` from a catalogue table with unit-suffixed keys."""
    kwargs: dict[str, Any] = {}
    for key in table:
        if key == "source":
            kwargs["source"] = text(table, key, where)
            continue
        if key in ("as_moving_forces", "articulated"):
            kwargs[key] = flag(table, key, where)
            continue
        if key not in _VEHICLE_KEYS:
            did = did_you_mean(
                str(key),
                [*_VEHICLE_KEYS, "name", "n_axles", "source", "as_moving_forces", "articulated"],
            )
            raise DataFileError(
                f"{where}: unknown vehicle field {key!r}: {did}use one of {', '.join(_VEHICLE_KEYS)}"
            )
        name, factor = _VEHICLE_KEYS[key]
        kwargs[name] = num(table, key, where, positive=False) * factor
    try:
        return VehicleData(**kwargs)
    except InvalidModelError as exc:
        raise DataFileError(f"{where}: {exc}") from None


CATALOGUE_KEYS = ("name", "formation", "description", "for_each_row_of", "row_arguments")
"""Keys of a ``[[catalogue]]`` table that are not arguments of its formation rule."""

DESCRIPTION_FIELDS = ("name", "source", "notes", "n_axles", "length", "summary", "n_trains")
"""The ``{fields}`` a catalogue description may use (filled in from the built train)."""


@dataclass(frozen=True)
class CatalogueEntry:
    """One catalogue name declared by a ``[[catalogue]]`` table of a data file.

    Parameters
    ----------
    name : str
        The catalogue name (`load_train` matches it case-insensitively).
    formation : str
        Name of the formation rule that builds it (a key of `formations.FORMATIONS`).
    arguments : Mapping
        Keyword arguments of the rule.
    description : str
        One-line description; ``{field}`` placeholders (`DESCRIPTION_FIELDS`) are filled in.
    file : str
        Name of the data file that declares it (in `DATA_DIR`).
    order : float
        The file's ``catalogue_order`` (the listing is sorted by it, then by file name).
    """

    name: str
    formation: str
    arguments: Mapping[str, Any]
    description: str
    file: str
    order: float


def _text(table: Mapping[str, Any], key: str, where: str, fix: str) -> str:
    """A catalogue table's text that must be given and not blank (`_toml.text`)."""
    return text(table, key, where, fix=fix, missing=fix, blank=False)


def _check_description(text: str, where: str) -> None:
    try:
        fields = [f for _, f, _, _ in Formatter().parse(text) if f is not None]
    except ValueError as exc:
        raise DataFileError(
            f"{where}: field 'description' = {text!r} is not a valid template ({exc}): "
            "write a literal brace as {{ or }}"
        ) from None
    for f in fields:
        if f not in DESCRIPTION_FIELDS:
            raise DataFileError(
                f"{where}: field 'description' uses {{{f}}}: use only "
                + ", ".join(f"{{{k}}}" for k in DESCRIPTION_FIELDS)
            )


def _row_entries(
    data: Mapping[str, Any], table: Mapping[str, Any], where: str
) -> list[tuple[str, dict[str, Any]]]:
    """``(name, arguments)`` of a ``for_each_row_of`` table: one per row of the named list."""
    if "name" in table:
        raise DataFileError(
            f"{where}: field 'name' = {table['name']!r} is given with 'for_each_row_of': "
            "remove it (each row's 'name' names its entry)"
        )
    key = _text(table, "for_each_row_of", where, "give the key of a list of rows in this file")
    rows = data.get(key)
    if not isinstance(rows, list) or not rows or not all(isinstance(r, dict) for r in rows):
        raise DataFileError(
            f"{where}: field 'for_each_row_of' = {key!r}: this file has no list of tables "
            f"{key!r}: give the key of a list of rows in this file"
        )
    names = table.get("row_arguments", [])
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise DataFileError(
            f"{where}: field 'row_arguments' = {names!r} is not a list of keys: "
            'write row_arguments = ["key", ...]'
        )
    fixed = {k: v for k, v in table.items() if k not in CATALOGUE_KEYS}
    out = []
    for i, row in enumerate(rows):
        row_where = f"{where}: {key} row {i + 1}"
        name = _text(row, "name", row_where, "give the row a name (its catalogue name)")
        missing = [n for n in names if n not in row]
        if missing:
            raise DataFileError(
                f"{row_where}: field {missing[0]!r} (a row argument) is missing: add it"
            )
        out.append((name, {**fixed, **{n: row[n] for n in names}}))
    return out


@cache
def catalogue_entries(filename: str) -> tuple[CatalogueEntry, ...]:
    """The catalogue entries declared by the ``[[catalogue]]`` tables of a data file (cached).

    A table has ``name``, ``formation`` (a formation rule), ``description`` and the rule's
    keyword arguments as further keys; or, instead of ``name``, ``for_each_row_of = "<key>"``
    (one entry per row of the list ``<key>`` of the file, named after the row's ``name``) with
    ``row_arguments = [...]`` (row keys passed to the rule as arguments).  The file's optional
    top-level ``catalogue_order`` (a number) places its entries in the listing.
    """
    data = catalogue_file(filename)
    where = str(DATA_DIR / filename)
    tables = data.get("catalogue", [])
    if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
        raise DataFileError(f"{where}: 'catalogue' must be an array of tables: write [[catalogue]]")
    order = number(
        data,
        "catalogue_order",
        where,
        math.inf,
        fix="give the listing position of this file's entries, e.g. catalogue_order = 5",
    )
    entries = []
    for i, table in enumerate(tables):
        t_where = f"{where} [[catalogue]] {i + 1}"
        formation = _text(
            table, "formation", t_where, 'give the name of a formation rule, e.g. "train_file"'
        )
        description = _text(table, "description", t_where, "give a one-line description")
        _check_description(description, t_where)
        if "for_each_row_of" in table:
            named = _row_entries(data, table, t_where)
        else:
            if "row_arguments" in table:
                raise DataFileError(
                    f"{t_where}: field 'row_arguments' is given without 'for_each_row_of': "
                    "add for_each_row_of or remove row_arguments"
                )
            name = _text(table, "name", t_where, "give the catalogue name")
            named = [(name, {k: v for k, v in table.items() if k not in CATALOGUE_KEYS})]
        for name, arguments in named:
            entries.append(
                CatalogueEntry(
                    name,
                    formation,
                    MappingProxyType(arguments),
                    description,
                    filename,
                    float(order),
                )
            )
    return tuple(entries)


# --------------------------------------------------------------------------------------------
# User files
# --------------------------------------------------------------------------------------------


def _check_axles(
    path: Path,
    positions: list[float],
    loads: list[float],
    pos_field: str,
    load_field: str,
    kind: str,
    label: Callable[[int], str],
) -> None:
    """Validate user axle data, raising a one-line `DataFileError` naming field and fix."""
    if not positions and not loads:
        raise DataFileError(
            f"{path}: {kind} {pos_field!r} and {load_field!r} are empty: give at least one axle"
        )
    if len(positions) != len(loads):
        raise DataFileError(
            f"{path}: {kind} {pos_field!r} has {len(positions)} values but {load_field!r} has "
            f"{len(loads)}: give one load per axle"
        )
    for i, p in enumerate(loads):
        if p <= 0.0:
            raise DataFileError(
                f"{path}: {kind} {load_field!r} {label(i)} = {p:g} kN is not positive: "
                "axle loads must be > 0 kN"
            )
    if abs(positions[0]) > _POSITION_TOL:
        raise DataFileError(
            f"{path}: {kind} {pos_field!r} starts at {positions[0]:g} m: shift so the first "
            f"axle is at 0 (subtract {positions[0]:g} m from every position)"
        )
    for i in range(len(positions) - 1):
        a, b = positions[i], positions[i + 1]
        if b == a:
            raise DataFileError(
                f"{path}: {kind} {pos_field!r} {label(i)} and {label(i + 1)} are both at {a:g} m "
                "(overlapping axles): give each axle its own position"
            )
        if b < a:
            raise DataFileError(
                f"{path}: {kind} {pos_field!r} {label(i + 1)} = {b:g} m is ahead of "
                f"{label(i)} = {a:g} m: list the axles front to rear with ascending positions"
            )


def _user_train(
    name: str,
    positions: list[float],
    loads_kn: list[float],
    texts: Mapping[str, str],
    approx: bool,
) -> Train:
    groups = [("axle", [x], p * KN, None) for x, p in zip(positions, loads_kn, strict=True)]
    return build_train(
        name,
        groups,
        source=texts["source"],
        notes=texts["notes"],
        approximate=approx,
        category=texts["category"],
    )


TRAIN_KEYS: tuple[str, ...] = (
    "name",
    "source",
    "notes",
    "approximate",
    "axle_positions_m",
    "axle_loads_kN",
)
TRAIN_KEYS += ("vehicle", "category")
"""Top-level keys of a user train TOML file."""

CATALOGUE_FILE_KEYS = ("catalogue", "catalogue_order")
"""Keys a train file may carry to be a catalogue data file too (ignored by `train_from_toml`)."""


def _check_train_keys(data: Mapping[str, Any], p: Path) -> None:
    unknown_keys(data, TRAIN_KEYS + CATALOGUE_FILE_KEYS, str(p))


def train_from_toml(path: str | PathLike[str]) -> Train:
    """Read a train from a TOML file.

    Parameters
    ----------
    path : str or path-like
        File with ``axle_positions_m`` (ascending, first at 0) [m] and ``axle_loads_kN``
        (same length, all > 0) [kN]; optional ``name`` (default: file stem), ``source``,
        ``notes``, ``approximate``, ``category`` (``"passenger"`` or ``"freight"``).

    Returns
    -------
    Train
        One vehicle ``"axle"`` per axle, no vehicle data.

    Raises
    ------
    DataFileError
        One line naming the file, the field and the fix.
    """
    data = read_toml(path)
    p = Path(path)
    _check_train_keys(data, p)
    defaults = {"name": p.stem, "source": "", "notes": "", "category": "passenger"}
    texts = {key: text(data, key, str(p), default) for key, default in defaults.items()}
    if texts["category"] not in TRAIN_CATEGORIES:
        raise DataFileError(
            f"{p}: field 'category' = {texts['category']!r}: use one of "
            f"{', '.join(TRAIN_CATEGORIES)}"
        )
    approx = flag(data, "approximate", str(p), False)
    per_axle = "add {} = [...] (one value per axle, in {})"
    positions = numbers(
        data, "axle_positions_m", str(p), "m", missing=per_axle.format("axle_positions_m", "m")
    )
    loads = numbers(
        data, "axle_loads_kN", str(p), "kN", missing=per_axle.format("axle_loads_kN", "kN")
    )
    _check_axles(
        p, positions, loads, "axle_positions_m", "axle_loads_kN", "field", lambda i: f"entry {i}"
    )
    tables = data.get("vehicle")
    if tables is None:
        return _user_train(texts["name"], positions, loads, texts, approx)
    if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
        raise DataFileError(f"{p}: 'vehicle' must be an array of tables: write [[vehicle]]")
    groups = []
    start = 0
    for i, t in enumerate(tables):
        where = f"{p} [[vehicle]] {i + 1}"
        n = whole(t, "n_axles", where, low=1, fix="give the number of axles")
        vname = text(t, "name", where, f"vehicle {i + 1}")
        t = {k: v for k, v in t.items() if k not in ("n_axles", "name")}
        if start + n > len(positions):
            raise DataFileError(
                f"{where}: field 'n_axles': the vehicles have more axles than axle_positions_m "
                f"({len(positions)}): make them add up"
            )
        data_v = vehicle_data(t, where) if t else None
        groups.append(
            (
                str(vname),
                positions[start : start + n],
                np.array(loads[start : start + n]) * KN,
                data_v,
            )
        )
        start += n
    if start != len(positions):
        raise DataFileError(
            f"{p}: the [[vehicle]] tables cover {start} axles but axle_positions_m has "
            f"{len(positions)}: make the n_axles add up"
        )
    return build_train(
        texts["name"],
        groups,
        source=texts["source"],
        notes=texts["notes"],
        approximate=approx,
        category=texts["category"],
    )


_CSV_COLUMNS = ("position_m", "load_kN")
_CSV_META = re.compile(r"^#\s*(name|source|notes)\s*:\s*(.*?)\s*$", re.IGNORECASE)


def train_from_csv(path: str | PathLike[str]) -> Train:
    """Read a train from a CSV file.

    Parameters
    ----------
    path : str or path-like
        File with the header ``position_m,load_kN`` and one axle per row: position [m]
        (ascending, first at 0) and load [kN] (> 0).  Blank lines and lines starting with
        ``#`` are ignored, except ``# name: ...``, ``# source: ...`` and ``# notes: ...``.

    Returns
    -------
    Train
        Named after ``# name:`` or the file stem; one vehicle ``"axle"`` per axle.

    Raises
    ------
    DataFileError
        One line naming the file, the column (and row) and the fix.
    """
    text = read_text(path, ".csv")
    p = Path(path)
    meta = {"name": p.stem, "source": "", "notes": ""}
    lines: list[tuple[int, str]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            m = _CSV_META.match(stripped)
            if m:
                meta[m.group(1).lower()] = m.group(2)
            continue
        lines.append((lineno, line))
    header_fix = "the first line must be 'position_m,load_kN', then one axle per row"
    if not lines:
        raise DataFileError(f"{p}: file is empty: {header_fix}")
    header = [h.strip() for h in next(csv.reader([lines[0][1]]))]
    lowered = [h.lower() for h in header]
    columns = []
    for col in _CSV_COLUMNS:
        if col.lower() not in lowered:
            raise DataFileError(f"{p}: header {header} has no column {col!r}: {header_fix}")
        columns.append(lowered.index(col.lower()))
    rows = lines[1:]
    if not rows:
        raise DataFileError(
            f"{p}: columns 'position_m' and 'load_kN' are empty: add one row per axle"
        )
    positions: list[float] = []
    loads: list[float] = []
    row_numbers: list[int] = []
    for lineno, line in rows:
        cells = next(csv.reader([line]))
        for col, target, unit in zip(_CSV_COLUMNS, columns, ("m", "kN"), strict=True):
            if target >= len(cells):
                raise DataFileError(
                    f"{p}: column {col!r} row {lineno} is missing: give position_m,load_kN"
                )
            cell = cells[target].strip()
            try:
                value = float(cell)
            except ValueError:
                raise DataFileError(
                    f"{p}: column {col!r} row {lineno} = {cell!r} is not a number: "
                    f"write it in {unit}"
                ) from None
            if not math.isfinite(value):
                raise DataFileError(f"{p}: column {col!r} row {lineno} = {cell!r} is not finite")
            (positions if col == "position_m" else loads).append(value)
        row_numbers.append(lineno)
    _check_axles(
        p, positions, loads, "position_m", "load_kN", "column", lambda i: f"row {row_numbers[i]}"
    )
    texts = {"source": meta["source"], "notes": meta["notes"], "category": "passenger"}
    return _user_train(meta["name"], positions, loads, texts, False)


def _toml_string(text: str, field: str) -> str:
    """A TOML basic string for any text (ASCII out: every other character escaped)."""
    out = ['"']
    for ch in text:
        c = ord(ch)
        if ch in '"\\':
            out.append("\\" + ch)
        elif 0x20 <= c < 0x7F:
            out.append(ch)
        elif 0xD800 <= c <= 0xDFFF:
            raise bad_value(f"train.{field}", text, "remove the lone surrogate character")
        elif c <= 0xFFFF:
            out.append(f"\\u{c:04X}")
        else:
            out.append(f"\\U{c:08X}")
    out.append('"')
    return "".join(out)


def write_train_toml(train: Train, path: str | PathLike[str]) -> Path:
    """Write `train` as a TOML file readable by `train_from_toml`.

    Parameters
    ----------
    train : Train
        The train (vehicle grouping and vehicle data are not written).
    path : str or path-like
        Output file.

    Returns
    -------
    Path
        The path written.
    """
    p = Path(path)
    lines = [f"name = {_toml_string(train.name, 'name')}"]
    if train.source:
        lines.append(f"source = {_toml_string(train.source, 'source')}")
    if train.notes:
        lines.append(f"notes = {_toml_string(train.notes, 'notes')}")
    if train.approximate:
        lines.append("approximate = true")
    if train.category != "passenger":
        lines.append(f"category = {_toml_string(train.category, 'category')}")
    pos = ", ".join(repr(float(x)) for x in train.axle_positions)
    loads = ", ".join(repr(float(x) / KN) for x in train.axle_loads)
    lines.append(f"axle_positions_m = [{pos}]")
    lines.append(f"axle_loads_kN = [{loads}]")
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return p


def write_train_csv(train: Train, path: str | PathLike[str]) -> Path:
    """Write `train` as a CSV file readable by `train_from_csv`.

    Parameters
    ----------
    train : Train
        The train; name, source and notes go into ``# key: value`` comment lines.
    path : str or path-like
        Output file.

    Returns
    -------
    Path
        The path written.
    """
    p = Path(path)
    lines = [f"# name: {train.name}"]
    for key in ("source", "notes"):
        value = " ".join(str(getattr(train, key)).split())
        if value:
            lines.append(f"# {key}: {value}")
    lines.append(",".join(_CSV_COLUMNS))
    for x, load in zip(train.axle_positions, train.axle_loads, strict=True):
        lines.append(f"{float(x)!r},{float(load) / KN!r}")
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return p
