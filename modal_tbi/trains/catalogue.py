"""The train catalogue: names -> trains, discovered from the data files (see `load_train`)."""

from __future__ import annotations

import re
from collections.abc import Callable
from os import PathLike
from pathlib import Path

from ..errors import DataFileError, bad_value, unknown_name
from .formations import eurostar, hslm_a, hslm_a_set, ice2, parse_regular, yang_wu_vehicle
from .io import train_from_csv, train_from_toml
from .model import HSLM_SOURCE, Train, TrainSet

# --------------------------------------------------------------------------------------------
# Catalogue access
# --------------------------------------------------------------------------------------------

_CATALOGUE: dict[str, Callable[[], Train | TrainSet]] = {"HSLM-A": hslm_a_set}
for _k in range(1, 11):
    _CATALOGUE[f"HSLM-A{_k}"] = lambda k=_k: hslm_a(k)
_CATALOGUE["ICE2"] = ice2
_CATALOGUE["ICE2-24"] = lambda: ice2(24)
_CATALOGUE["ICE2-carriages"] = lambda: ice2(12, power_cars=False)
_CATALOGUE["Eurostar"] = eurostar
_CATALOGUE["yang-wu-2001-vehicle"] = lambda: yang_wu_vehicle()
del _k

CATALOGUE_NAMES: list[str] = list(_CATALOGUE)
"""Catalogue names accepted by `load_train` (case-insensitive); plus ``regular:N,d,P``."""

_BY_LOWER = {name.lower(): builder for name, builder in _CATALOGUE.items()}
_REGULAR = re.compile(r"^regular\s*:\s*(.*)$", re.IGNORECASE)
_FILE_SUFFIXES = (".toml", ".csv")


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
        (N axles, spacing d [m], load P [kN]), or a path to a ``.toml`` / ``.csv`` file.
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
    builder = _BY_LOWER.get(key.lower())
    if builder is not None:
        return builder()
    m = _REGULAR.match(key)
    if m:
        return parse_regular(key, m.group(1))
    if Path(key).suffix.lower() in _FILE_SUFFIXES:
        return _load_path(Path(key))
    raise unknown_name("train", key, CATALOGUE_NAMES)


def _describe(name: str) -> str:
    if name == "HSLM-A":
        return f"EN 1991-2 HSLM-A1 ... A10 as an envelope (10 trains; {HSLM_SOURCE})"
    train = _CATALOGUE[name]()
    assert isinstance(train, Train)
    summary = f"{train.n_axles} axles, {train.length:g} m"
    if name.startswith("HSLM-A"):
        return f"EN 1991-2 universal train {name}: {train.notes}; {summary}"
    if name == "ICE2":
        return f"ICE 2, 2 power cars + 12 carriages (ERRI D214); {summary}"
    if name == "ICE2-24":
        return f"ICE 2, 2 power cars + 24 carriages; {summary}"
    if name == "ICE2-carriages":
        return f"ICE 2, 12 carriages without power cars; {summary}"
    if name == "yang-wu-2001-vehicle":
        return "Yang & Wu (2001) sprung mass: 5750 kg on 1595 kN/m, no wheel mass (model QC)"
    if name == "Eurostar":
        return (
            "Eurostar (Class 373), 2 power cars + 18 articulated trailers, APPROXIMATE "
            f"(built from public geometry); {summary}"
        )
    return summary  # pragma: no cover - every catalogue entry is described above


def list_trains() -> list[tuple[str, str]]:
    """Catalogue entries with a one-line description each (for ``modal-tbi trains``).

    Returns
    -------
    list of (str, str)
        ``(name, description)`` for every name in `CATALOGUE_NAMES`.  The pattern
        ``regular:N,d,P`` (N axles, spacing d [m], load P [kN]) is accepted as well but not
        listed.
    """
    return [(name, _describe(name)) for name in CATALOGUE_NAMES]
