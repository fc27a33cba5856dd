"""The bridge catalogue and the bridge TOML format.

The catalogue is discovered from the data files: every ``modal_tbi/data/bridges/<name>.toml``
is a catalogue bridge called ``<name>`` (each file names its source).  The same reader builds
user files (layout in the README).
"""

from __future__ import annotations

import math
from functools import cache
from pathlib import Path

from .._toml import read_toml
from ..errors import DataFileError, InvalidModelError, unknown_name
from .beams import Bridge, SimplySupportedBeam, SpringSupportedBeam, Support

BRIDGE_DIR = Path(__file__).resolve().parent.parent / "data" / "bridges"


@cache
def catalogue_bridges() -> tuple[str, ...]:
    """Names of the catalogue bridges: the stems of the TOML files in `BRIDGE_DIR`, sorted."""
    return tuple(sorted(p.stem for p in BRIDGE_DIR.glob("*.toml")))


_TOP_KEYS = {"name", "type", "span_m", "EI_Nm2", "mass_kg_per_m", "damping_percent", "source"}
_SUPPORT_KEYS = {"k_v_N_per_m", "k_phi_Nm_per_rad", "mass_kg", "mass_length_m"}


def _toml_number(table: dict, key: str, where: str, default: float | None = None) -> float:
    if key not in table:
        if default is not None:
            return default
        raise DataFileError(f"{where}: field {key!r} is missing: add it (SI units, see README)")
    v = table[key]
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise DataFileError(f"{where}: field {key!r} = {v!r} is not a number: give a number")
    if isinstance(v, float) and math.isnan(v):
        raise DataFileError(f"{where}: field {key!r} is NaN: give a number")
    return float(v)


def bridge_from_dict(data: dict, where: str = "bridge") -> Bridge:
    """Build a bridge from the documented TOML layout (already parsed to a dict)."""
    unknown = set(data) - _TOP_KEYS - {"left", "right"}
    if unknown:
        raise DataFileError(
            f"{where}: unknown field(s) {sorted(unknown)}: allowed are "
            f"{sorted(_TOP_KEYS | {'left', 'right'})}"
        )
    kind = data.get("type")
    if kind not in ("simply-supported", "spring-supported"):
        raise DataFileError(
            f'{where}: field \'type\' = {kind!r}: give "simply-supported" or "spring-supported"'
        )
    name = str(data.get("name", Path(where).stem))
    zeta_pct = _toml_number(data, "damping_percent", where)
    if not 0 <= zeta_pct < 50:
        raise DataFileError(
            f"{where}: field 'damping_percent' = {zeta_pct:g} is invalid: give the damping in "
            "percent, 0 <= value < 50 (e.g. 1.0 for 1 %)"
        )
    common = dict(
        span=_toml_number(data, "span_m", where),
        EI=_toml_number(data, "EI_Nm2", where),
        mass_per_length=_toml_number(data, "mass_kg_per_m", where),
        damping_ratio=zeta_pct / 100.0,
        name=name,
        source=str(data.get("source", "")),
    )
    try:
        if kind == "simply-supported":
            extra = {"left", "right"} & set(data)
            if extra:
                raise DataFileError(
                    f'{where}: tables {sorted(extra)} are only for type = "spring-supported"'
                )
            return SimplySupportedBeam(**common)
        sides = {}
        for side in ("left", "right"):
            t = data.get(side)
            if not isinstance(t, dict):
                raise DataFileError(
                    f"{where}: table [{side}] is missing: add k_v_N_per_m, k_phi_Nm_per_rad, mass_kg"
                )
            bad = set(t) - _SUPPORT_KEYS
            if bad:
                raise DataFileError(
                    f"{where}: [{side}] unknown field(s) {sorted(bad)}: allowed {sorted(_SUPPORT_KEYS)}"
                )
            sides[side] = Support(
                k_v=_toml_number(t, "k_v_N_per_m", f"{where} [{side}]", math.inf),
                k_phi=_toml_number(t, "k_phi_Nm_per_rad", f"{where} [{side}]", math.inf),
                mass=_toml_number(t, "mass_kg", f"{where} [{side}]", 0.0),
                mass_length=_toml_number(t, "mass_length_m", f"{where} [{side}]", 0.0),
            )
        return SpringSupportedBeam(**common, **sides)
    except DataFileError:
        raise
    except InvalidModelError as exc:
        raise DataFileError(f"{where}: {exc}") from None


def bridge_from_toml(path: str | Path) -> Bridge:
    """Read a bridge TOML file (layout in the README)."""
    p = Path(path)
    return bridge_from_dict(read_toml(p), where=str(p))


def load_bridge(name_or_path: str | Path | Bridge) -> Bridge:
    """A catalogue bridge by name (case-insensitive) or a bridge TOML file."""
    if isinstance(name_or_path, SimplySupportedBeam | SpringSupportedBeam):
        return name_or_path
    text = str(name_or_path)
    key = text.strip().lower()
    if key in catalogue_bridges():
        return bridge_from_toml(BRIDGE_DIR / f"{key}.toml")
    p = Path(text)
    if p.suffix.lower() == ".toml" or p.exists():
        return bridge_from_toml(p)
    raise unknown_name("bridge", text, list(catalogue_bridges()))


def list_bridges() -> list[tuple[str, str]]:
    """(name, one-line description) of every catalogue bridge."""
    out = []
    for name in catalogue_bridges():
        b = load_bridge(name)
        kind = "simply supported" if isinstance(b, SimplySupportedBeam) else "spring supported"
        out.append(
            (
                name,
                f"{kind}, L = {b.span:g} m, mu = {b.mass_per_length:g} kg/m, "
                f"zeta = {100 * b.damping_ratio:g} %",
            )
        )
    return out
