"""The train catalogue: names -> trains, discovered from the data files (see `load_train`).

Every ``modal_tbi/data/trains/*.toml`` file may declare catalogue names in ``[[catalogue]]``
tables::

    [[catalogue]]
    name = "ICE2-24"                  # the catalogue name (matched case-insensitively)
    formation = "ice2"                # a rule of `formations.FORMATIONS`
    n_carriages = 24                  # further keys: the rule's keyword arguments
    power_cars = true
    description = "ICE 2, 2 power cars + 24 carriages; {summary}"

``for_each_row_of = "<key>"`` instead of ``name`` declares one entry per row of the file's list
``<key>``, named after the row's ``name``, with the row keys listed in ``row_arguments`` passed
to the rule.  The description is a template: ``{name}``, ``{source}``, ``{notes}``,
``{n_axles}``, ``{length}`` [m], ``{summary}`` (``"<n> axles, <length> m"``; ``"<n> trains"`` for
a set) and ``{n_trains}`` are filled in from the built train.  Files are listed by their
top-level ``catalogue_order``, then by file name; entries in file order.
"""

from __future__ import annotations

import inspect
import re
from functools import cache
from os import PathLike
from pathlib import Path

from ..errors import DataFileError, bad_value, unknown_name
from .formations import FORMATIONS, parse_regular
from .freight import FREIGHT_PATTERN, parse_freight
from .io import CatalogueEntry, catalogue_entries, train_from_csv, train_from_toml
from .model import DATA_DIR, Train, TrainSet

# --------------------------------------------------------------------------------------------
# Catalogue discovery
# --------------------------------------------------------------------------------------------


def _check_entry(entry: CatalogueEntry) -> None:
    where = f"{DATA_DIR / entry.file} [[catalogue]] {entry.name!r}"
    if entry.name != entry.name.strip():
        raise DataFileError(
            f"{where}: field 'name' = {entry.name!r} has leading or trailing blanks: remove them"
        )
    rule = FORMATIONS.get(entry.formation)
    if rule is None:
        raise DataFileError(
            f"{where}: field 'formation' = {entry.formation!r} is not a formation rule: "
            f"use one of {', '.join(FORMATIONS)}"
        )
    signature = inspect.signature(rule)
    try:
        signature.bind(**entry.arguments)
    except TypeError as exc:
        raise DataFileError(
            f"{where}: the arguments {dict(entry.arguments)} do not fit {entry.formation}"
            f"{signature} ({exc}): give only the rule's arguments"
        ) from None


@cache
def _catalogue() -> dict[str, CatalogueEntry]:
    """Lower-case name -> entry, in listing order, from every data file (cached)."""
    entries = [e for p in DATA_DIR.glob("*.toml") for e in catalogue_entries(p.name)]
    entries.sort(key=lambda e: (e.order, e.file))  # stable: file order within a file
    table: dict[str, CatalogueEntry] = {}
    for entry in entries:
        _check_entry(entry)
        key = entry.name.lower()
        if key in table:
            other = table[key]
            raise DataFileError(
                f"{DATA_DIR / entry.file} [[catalogue]] {entry.name!r}: the name is already "
                f"declared in {other.file} (as {other.name!r}): give it another name"
            )
        table[key] = entry
    return table


def _build(entry: CatalogueEntry) -> Train | TrainSet:
    return FORMATIONS[entry.formation](**entry.arguments)


CATALOGUE_NAMES: list[str] = [entry.name for entry in _catalogue().values()]
"""Catalogue names accepted by `load_train` (case-insensitive); plus ``regular:N,d,P``."""

_REGULAR = re.compile(r"^regular\s*:\s*(.*)$", re.IGNORECASE)
_FREIGHT = re.compile(r"^freight\s*:\s*(.*)$", re.IGNORECASE)
_FILE_SUFFIXES = (".toml", ".csv")

# --------------------------------------------------------------------------------------------
# Catalogue access
# --------------------------------------------------------------------------------------------


def _load_path(p: Path) -> Train:
    suffix = p.suffix.lower()
    if suffix == ".toml":
        return train_from_toml(p)
    if suffix == ".csv":
        return train_from_csv(p)
    raise DataFileError(f"{p}: unsupported file type {p.suffix!r}: give a .toml or .csv file")


def load_train(name_or_path: str | PathLike[str] | Train | TrainSet) -> Train | TrainSet:
    """Return a catalogue train, a regular train or a train read from a file.

    Parameters
    ----------
    name_or_path : str, path-like, Train or TrainSet
        A catalogue name (case-insensitive, see `CATALOGUE_NAMES`), ``"regular:N,d,P"``
        (N axles, spacing d [m], load P [kN]), ``"freight:WAGON,N[,LOCO]"`` (N wagons of a
        wagon type, ``-tare`` for the empty state, optionally behind LOCO or ``2xLOCO``; see
        `trains.freight`), or a path to a ``.toml`` / ``.csv`` file.
        `Train` and `TrainSet` instances are returned unchanged.

    Returns
    -------
    Train or TrainSet
        ``"HSLM-A"`` gives the `TrainSet` of the ten HSLM-A trains.

    Raises
    ------
    UnknownNameError
        If the name is not in the catalogue (the message suggests the closest name).
    DataFileError
        If a file is missing or malformed.
    InvalidModelError
        If a ``regular:`` specification is malformed.
    """
    if isinstance(name_or_path, (Train, TrainSet)):
        return name_or_path
    if isinstance(name_or_path, PathLike):
        return _load_path(Path(name_or_path))
    if not isinstance(name_or_path, str):
        raise bad_value(
            "train",
            name_or_path,
            "give a catalogue name, 'regular:N,d,P' or the path of a .toml/.csv file",
        )
    key = name_or_path.strip()
    if not key:
        raise bad_value(
            "train",
            name_or_path,
            "the name is empty: give a catalogue name (modal-tbi trains lists them), "
            "'regular:N,d,P' or the path of a .toml/.csv file",
        )
    entry = _catalogue().get(key.lower())
    if entry is not None:
        return _build(entry)
    m = _REGULAR.match(key)
    if m:
        return parse_regular(key, m.group(1))
    m = _FREIGHT.match(key)
    if m:
        return parse_freight(key, m.group(1))
    if Path(key).suffix.lower() in _FILE_SUFFIXES:
        return _load_path(Path(key))
    raise unknown_name("train", key, CATALOGUE_NAMES)


def _describe(entry: CatalogueEntry) -> str:
    train = _build(entry)
    if isinstance(train, TrainSet):
        n = len(train)
        fields = {"n_trains": n, "summary": f"{n} trains", "notes": ""}
    else:
        fields = {
            "n_trains": 1,
            "n_axles": train.n_axles,
            "length": train.length,
            "summary": f"{train.n_axles} axles, {train.length:g} m",
            "notes": train.notes,
        }
    fields.update(name=entry.name, source=train.source)
    try:
        return entry.description.format(**fields)
    except (KeyError, IndexError, ValueError) as exc:
        raise DataFileError(
            f"{DATA_DIR / entry.file} [[catalogue]] {entry.name!r}: field 'description' = "
            f"{entry.description!r} cannot be filled in for a {type(train).__name__} ({exc!r}): "
            f"use only {', '.join('{' + k + '}' for k in fields)}"
        ) from None


def list_trains() -> list[tuple[str, str]]:
    """Catalogue entries with a one-line description each (for ``modal-tbi trains``).

    Returns
    -------
    list of (str, str)
        ``(name, description)`` for every name in `CATALOGUE_NAMES`.  The pattern
        ``regular:N,d,P`` (N axles, spacing d [m], load P [kN]) is accepted as well but not
        listed.
    """
    return [(entry.name, _describe(entry)) for entry in _catalogue().values()]


def catalogue_table() -> list[dict[str, object]]:
    """The catalogue as records: ``name``, ``description``, ``category`` (``"passenger"`` /
    ``"freight"``; ``"set"`` for a train set), ``approximate`` (assumed axle list or vehicle
    data, see the train's notes) and ``source`` (for ``modal-tbi trains``)."""
    rows: list[dict[str, object]] = []
    for entry in _catalogue().values():
        train = _build(entry)
        rows.append(
            {
                "name": entry.name,
                "description": _describe(entry),
                "category": train.category if isinstance(train, Train) else "set",
                "approximate": bool(train.approximate) if isinstance(train, Train) else False,
                "source": train.source,
            }
        )
    return rows


def shorthand_help() -> list[tuple[str, str]]:
    """The train patterns `load_train` accepts besides the catalogue names."""
    from .freight import locomotive_names, wagon_names

    return [
        ("regular:N,d,P", "N equal axles at spacing d [m], load P [kN] each"),
        (
            FREIGHT_PATTERN,
            f"N wagons ({', '.join(wagon_names())}; -tare for empty) behind LOCO or 2xLOCO "
            f"({', '.join(locomotive_names())})",
        ),
    ]
