"""Screening design files: the `Factor` of a two-level design and the design TOML reader
`load_design` (every key and type checked, bridge and train files found beside the file).

`modal_tbi.studies.factorial` runs a design (`run_design`, `screen_from_toml`) and
re-exports what is defined here.
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from .._toml import numbers, read_toml, short_repr, text, typed, unknown_keys
from ..analysis.options import MAX_WORKERS
from ..analysis.speeds import parse_speeds
from ..bridges import catalogue_bridges
from ..codes.erri_d214 import SPEED_BAND_KMH
from ..errors import DataFileError, InvalidModelError, bad_value, did_you_mean
from ..solvers.vehicle_models import MODELS
from ..trains import CATALOGUE_NAMES

FloatArray = NDArray[np.float64]

RESPONSES = ("acceleration", "displacement", "reduction")


@dataclass(frozen=True)
class Factor:
    """A two-level factor: a parameter with its low and high values.

    Quantitative parameters: bridge ``EI``, ``mass_per_length``, ``damping_ratio``, ``k_phi``,
    ``k_v`` (both supports of a spring-supported beam), train ``axle_load`` (load factor) and
    vehicle data fields (``primary_stiffness`` ...; factors on the catalogue values).  Give
    ``low``/``high`` or ``relative`` (low = base (1 - r), high = base (1 + r)).  Qualitative:
    ``model`` (e.g. "MF"/"SIM") and ``train`` (two catalogue names).
    """

    name: str
    parameter: str
    low: object = None
    high: object = None
    relative: float | None = None


def _model_name(value: object, where: str) -> str:
    if not isinstance(value, str) or value.strip().upper() not in MODELS:
        did = did_you_mean(str(value), list(MODELS))
        raise bad_value(where, value, f"{did}use one of {', '.join(MODELS)}")
    return value.strip().upper()


DESIGN_KEYS = (
    "bridge",
    "train",
    "speeds_kmh",
    "response",
    "model",
    "generators",
    "workers",
    "scheduler",
    "log",
    "factor",
)
"""Top-level keys of a design TOML file (any other key is an error)."""

FACTOR_KEYS = ("name", "parameter", "low", "high", "relative")
"""Keys of a ``[[factor]]`` table."""


@dataclass(frozen=True, eq=False)
class Design:
    """A checked design file: the arguments of `screen` and the notes made while reading.

    ``scheduler`` is the dask address to use: only ever the one given by the caller (the
    command line), never one read from the file.
    """

    path: Path
    bridge: str
    train: str
    factors: tuple[Factor, ...]
    speeds: FloatArray
    model: str
    response: str
    generators: str | dict | None
    log: bool
    workers: int | None
    scheduler: str | None
    warnings: tuple[str, ...]


def _inside(path: Path, folder: Path) -> bool:
    try:
        path.resolve().relative_to(folder.resolve())
    except (ValueError, OSError, RuntimeError):
        return False
    return True


def _resolve(value: str, kind: str, folder: Path, where: str, notes: list[str]) -> str:
    """A bridge or train named in a design file: a catalogue name stays as it is; a path is
    taken relative to the design file's folder, and a note is made when it leaves it."""
    key = value.strip().lower()
    if kind == "bridge":
        if key in catalogue_bridges():
            return value
        is_path = Path(value).suffix.lower() == ".toml" or (folder / value).exists()
    else:
        if key in {n.lower() for n in CATALOGUE_NAMES} or key.startswith("regular"):
            return value
        is_path = Path(value).suffix.lower() in (".toml", ".csv") or (folder / value).exists()
    if not (is_path or os.sep in value or "/" in value):
        return value  # not a path: the loader names it unknown and suggests a name
    p = Path(value).expanduser()
    if not p.is_absolute():
        p = folder / p
    if not _inside(p, folder):
        notes.append(
            f"{where}: {kind} {value!r} is outside the design file's folder ({p}): "
            "check that it is the file you mean"
        )
    return str(p)


def _factor_from_table(t: object, i: int, folder: Path, where: str, notes: list[str]) -> Factor:
    fw = f"{where} [[factor]] {i + 1}"
    if not isinstance(t, dict):
        raise DataFileError(
            f"{fw}: is not a table: write [[factor]] with name = ..., parameter = ..."
        )
    unknown_keys(t, FACTOR_KEYS, fw)
    for key in ("name", "parameter"):
        text(t, key, fw, missing="add it (see README)", blank=False)
    for key in ("low", "high", "relative"):
        typed(
            t,
            key,
            fw,
            (str, int, float),
            "give a number (or a name for a model/train factor)",
            None,
        )
    low, high = t.get("low"), t.get("high")
    if t["parameter"] == "train":
        low = _resolve(low, "train", folder, fw, notes) if isinstance(low, str) else low
        high = _resolve(high, "train", folder, fw, notes) if isinstance(high, str) else high
    return Factor(t["name"], t["parameter"], low, high, t.get("relative"))


def _design_speeds(data: Mapping, where: str) -> FloatArray:
    """The ``speeds_kmh`` of a design file (text or a list of numbers) -> speeds [m/s]."""
    default_band = "{:g}:{:g}:1".format(*SPEED_BAND_KMH)
    speeds = typed(
        data, "speeds_kmh", where, (str, list), 'write e.g. "150:350:1" or [150, 200]', default_band
    )
    if isinstance(speeds, list):
        speeds = ",".join(repr(x) for x in numbers(data, "speeds_kmh", where, "km/h"))
    try:
        return parse_speeds(speeds)
    except InvalidModelError as exc:
        raise DataFileError(f"{where}: field 'speeds_kmh': {exc}") from None


def _design_options(data: Mapping, where: str) -> tuple:
    """(response, model, generators, log, workers) of a design file, typed and checked."""
    response = typed(
        data, "response", where, (str,), f"use one of {', '.join(RESPONSES)}", "acceleration"
    )
    if response not in RESPONSES:
        did = did_you_mean(response, list(RESPONSES))
        raise DataFileError(
            f"{where}: field 'response' = {response!r}: {did}use one of {', '.join(RESPONSES)}"
        )
    model = typed(data, "model", where, (str,), f"use one of {', '.join(MODELS)}", "MF")
    try:
        model = _model_name(model, "model")
    except InvalidModelError as exc:
        raise DataFileError(f"{where}: field {exc}") from None
    generators = typed(
        data, "generators", where, (str, dict), 'write e.g. generators = "D=ABC"', None
    )
    log = typed(data, "log", where, (bool,), "write true or false (without quotes)", False)
    workers = typed(data, "workers", where, (int,), "give a whole number of processes >= 1", None)
    if workers is not None and not 1 <= workers <= MAX_WORKERS:
        raise DataFileError(
            f"{where}: field 'workers' = {workers!r} is invalid: give a whole number of "
            f"processes, 1 to {MAX_WORKERS}"
        )
    return response, model, generators, log, workers


def load_design(path, *, scheduler: str | None = None) -> Design:
    """Read and check a design TOML file (keys in the README), without running it.

    Every key and type is checked (an unknown key is an error with a suggestion); bridge and
    train files are found relative to the design file's folder (a note is recorded when one is
    outside it).  A ``scheduler`` key is read but not used: dask exchanges pickled data, so the
    address must come from the caller (`scheduler`, the command line's ``--scheduler``).
    """
    data = read_toml(path)
    p = Path(path)
    where = str(p)
    folder = p.parent
    unknown_keys(data, DESIGN_KEYS, where)
    for key in ("bridge", "train", "factor"):
        if key not in data:
            raise DataFileError(f"{where}: field {key!r} is missing: add it (see README)")
    notes: list[str] = []
    quoted = "write it in quotes"
    bridge = typed(
        data, "bridge", where, (str,), "give a catalogue name or a bridge TOML path", None
    )
    train = typed(data, "train", where, (str,), "give a catalogue name or a train file path", None)
    for key, value in (("bridge", bridge), ("train", train)):
        if not value.strip():
            raise DataFileError(f"{where}: field {key!r} is empty: give a name or a file path")
    bridge = _resolve(bridge, "bridge", folder, where, notes)
    train = _resolve(train, "train", folder, where, notes)
    v = _design_speeds(data, where)
    response, model, generators, log, workers = _design_options(data, where)
    in_file = typed(data, "scheduler", where, (str,), quoted, None)
    if in_file is not None and scheduler is None:
        plain = re.compile(r"[\w.:/@\[\]+-]+")
        cmd_file = where if plain.fullmatch(where) else "DESIGN.toml"
        cmd_address = in_file if plain.fullmatch(in_file) else "ADDRESS"
        raise DataFileError(
            f"{where}: field 'scheduler' = {short_repr(in_file)} is not used from a data file "
            "(dask exchanges pickled data): if you trust it, pass it on the command line: "
            f"modal-tbi screen {cmd_file} --scheduler {cmd_address}"
        )
    tables = data["factor"]
    if not isinstance(tables, list):
        raise DataFileError(f"{where}: 'factor' must be an array of tables: write [[factor]]")
    factors = tuple(_factor_from_table(t, i, folder, where, notes) for i, t in enumerate(tables))
    return Design(
        path=p,
        bridge=bridge,
        train=train,
        factors=factors,
        speeds=v,
        model=model,
        response=response,
        generators=generators,
        log=log,
        workers=workers,
        scheduler=scheduler,
        warnings=tuple(notes),
    )
