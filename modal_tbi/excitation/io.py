"""Profile files: TOML for analytic and random profiles, CSV for sampled (measured) ones.

TOML (SI units in the key names)::

    type = "sinusoid"            # amplitude_m, wavelength_m, phase_rad (optional)
    type = "dip"                 # depth_m, length_m, start_m (optional; < 0: a bump)
    type = "step"                # height_m, length_m (transition), start_m (optional)
    type = "random"              # spectrum = "german-low" | "german-high" | "fra-1" ... "fra-6",
                                 # wavelengths_m = [shortest, longest], n_waves, seed
    type = "csv"                 # file = "measured.csv" (relative to the TOML file)
    name = "..."                 # optional, as are source and notes

CSV: a header ``x_m,r_m`` and optionally ``dr,d2r`` (r' [-] and r'' [1/m], exact derivatives)
then one station per row; ``#`` lines are comments.  r is positive downward (a dip > 0).
"""

from __future__ import annotations

import csv
import io
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np

from .._toml import number, numbers, read_text, read_toml, short_repr, unknown_keys, whole
from ..errors import DataFileError, InvalidModelError, did_you_mean
from .profiles import (
    CosineDip,
    CosineStep,
    Profile,
    SampledProfile,
    Sinusoid,
    fra_spectrum,
    german_spectrum,
    random_profile,
)

_KEYS = {
    "sinusoid": {"amplitude_m": True, "wavelength_m": True, "phase_rad": False},
    "dip": {"depth_m": True, "length_m": True, "start_m": False},
    "step": {"height_m": True, "length_m": True, "start_m": False},
    "random": {"spectrum": True, "wavelengths_m": False, "n_waves": False, "seed": False},
    "csv": {"file": True},
}
_COMMON = ("type", "name", "source", "notes")
SPECTRA = ("german-low", "german-high", *(f"fra-{k}" for k in range(1, 7)))


def _check_keys(data: dict[str, Any], kind: str, p: Path) -> None:
    unknown_keys(data, (*_COMMON, *_KEYS[kind]), str(p), f" for type {kind!r}", "use")
    for key, required in _KEYS[kind].items():
        if required and key not in data:
            raise DataFileError(f"{p}: field {key!r} is missing for type {kind!r}: add it")


def spectrum_function(name: str):
    """The one-sided density S(Omega) of a spectrum named in `SPECTRA`."""
    if name not in SPECTRA:
        did = did_you_mean(str(name), list(SPECTRA))
        raise InvalidModelError(
            f"spectrum={short_repr(name)} is not known: {did}use one of {', '.join(SPECTRA)}"
        )
    if name.startswith("german-"):
        return german_spectrum(name.split("-")[1])
    return fra_spectrum(int(name.split("-")[1]))


def _spectrum(name: Any, p: Path):
    try:
        return spectrum_function(name)
    except InvalidModelError as exc:
        raise DataFileError(f"{p}: field 'spectrum': {exc}") from None


def _build(data: dict[str, Any], kind: str, p: Path) -> Profile:
    name = str(data.get("name", p.stem))
    if kind == "sinusoid":
        return Sinusoid(
            number(data, "amplitude_m", str(p), 0.0),
            number(data, "wavelength_m", str(p), 0.0),
            number(data, "phase_rad", str(p), 0.0),
            name=name,
        )
    if kind in ("dip", "step"):
        cls, first = (CosineDip, "depth_m") if kind == "dip" else (CosineStep, "height_m")
        return cls(
            number(data, first, str(p), 0.0),
            number(data, "length_m", str(p), 0.0),
            number(data, "start_m", str(p), 0.0),
            name=name,
        )
    if kind == "random":
        band = numbers(data, "wavelengths_m", str(p), "m") if "wavelengths_m" in data else [1, 80]
        if len(band) != 2:
            raise DataFileError(
                f"{p}: field 'wavelengths_m' = {short_repr(band)}: give [shortest, longest] in m"
            )
        n = whole(data, "n_waves", str(p), 2000)
        seed = whole(data, "seed", str(p), None)
        S = _spectrum(data["spectrum"], p)
        return random_profile(S, (float(band[0]), float(band[1])), n, seed, name=name)
    return profile_from_csv(p.parent / str(data["file"]))


def profile_from_toml(path: str | PathLike[str]) -> Profile:
    """Read a profile from a TOML file (keys in the module docstring).

    Raises
    ------
    DataFileError
        One line naming the file, the field and the fix (also for invalid values).
    """
    p = Path(path)
    data = read_toml(p)
    kind = data.get("type")
    if not isinstance(kind, str) or kind not in _KEYS:
        raise DataFileError(
            f"{p}: field 'type' = {short_repr(kind)}: use one of {', '.join(_KEYS)}"
        )
    _check_keys(data, str(kind), p)
    try:
        return _build(data, str(kind), p)
    except DataFileError:
        raise
    except InvalidModelError as exc:
        raise DataFileError(f"{p}: {exc}") from None


def profile_from_csv(path: str | PathLike[str]) -> SampledProfile:
    """Read a sampled profile from a CSV file with columns ``x_m,r_m[,dr,d2r]``."""
    p = Path(path)
    text = read_text(p, ".csv").splitlines()
    lines = [ln for ln in text if ln.strip() and not ln.lstrip().startswith("#")]
    rows = list(csv.reader(io.StringIO("\n".join(lines))))
    if not rows:
        raise DataFileError(f"{p}: no data: write a header x_m,r_m and one station per row")
    header = [h.strip() for h in rows[0]]
    if header[:2] != ["x_m", "r_m"] or header[2:] not in ([], ["dr", "d2r"]):
        raise DataFileError(f"{p}: header {','.join(header)!r}: write x_m,r_m (optionally ,dr,d2r)")
    parsed = []
    for i, row in enumerate(rows[1:], start=1):
        if len(row) != len(header):
            raise DataFileError(
                f"{p}: data row {i} has {len(row)} values: give {len(header)} ({','.join(header)})"
            )
        try:
            parsed.append([float(v) for v in row])
        except ValueError:
            raise DataFileError(
                f"{p}: data row {i} = {short_repr(','.join(row))} has a value that is not a "
                "number: fix it"
            ) from None
    values = np.array(parsed, dtype=float) if parsed else np.zeros((0, len(header)))
    extra = {} if len(header) == 2 else {"dr_values": values[:, 2], "d2r_values": values[:, 3]}
    try:
        return SampledProfile(values[:, 0], values[:, 1], name=p.stem, **extra)
    except InvalidModelError as exc:
        raise DataFileError(f"{p}: {exc}") from None


#: the example profiles shipped with the package (`load_profile` takes their names)
PROFILE_DIR = Path(__file__).resolve().parent.parent / "data" / "profiles"


def catalogue_profiles() -> list[str]:
    """Names of the shipped example profiles."""
    return sorted(p.stem for p in PROFILE_DIR.glob("*.toml"))


def load_profile(path: str | PathLike[str]) -> Profile:
    """A profile file by its suffix: ``.toml`` (`profile_from_toml`) or ``.csv``
    (`profile_from_csv`), or the name of a shipped example (`catalogue_profiles`)."""
    if isinstance(path, Profile):
        return path
    if not isinstance(path, (str, PathLike)):
        raise InvalidModelError(
            f"irregularity={short_repr(path)}: give a Profile or a .toml / .csv profile file"
        )
    p = Path(path)
    if not p.exists() and str(path) in catalogue_profiles():
        return profile_from_toml(PROFILE_DIR / f"{path}.toml")
    if not p.exists() and not p.suffix:
        did = did_you_mean(str(path), catalogue_profiles())
        raise InvalidModelError(
            f"irregularity={str(path)!r} is neither a file nor a shipped profile: {did}use "
            f"one of {', '.join(catalogue_profiles())} or a .toml / .csv file"
        )
    if p.suffix.lower() == ".csv":
        return profile_from_csv(p)
    if p.suffix.lower() == ".toml":
        return profile_from_toml(p)
    raise DataFileError(f"{p}: a profile file ends in .toml or .csv: rename it or convert it")
