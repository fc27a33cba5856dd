"""The bridge catalogue and the bridge TOML format.

The catalogue is discovered from the data files: every ``modal_tbi/data/bridges/<name>.toml``
is a catalogue bridge called ``<name>`` (each file names its source).  The same reader builds
user files (layout in the README).
"""

from __future__ import annotations

import math
from functools import cache
from os import PathLike
from pathlib import Path
from typing import Any, cast

import numpy as np

from .._toml import REQUIRED, number, numbers, read_toml, short_repr, text, unknown_keys
from ..errors import DataFileError, InvalidModelError, bad_value, unknown_name
from .beams import SimplySupportedBeam, SpringSupportedBeam, Support
from .continuous import ContinuousBeam
from .series import SpanSeries
from .table import ModalTable, modal_table_from_dict

Bridge = SimplySupportedBeam | SpringSupportedBeam | ContinuousBeam | SpanSeries | ModalTable

BRIDGE_DIR = Path(__file__).resolve().parent.parent / "data" / "bridges"


@cache
def catalogue_bridges() -> tuple[str, ...]:
    """Names of the catalogue bridges: the stems of the TOML files in `BRIDGE_DIR`, sorted."""
    return tuple(sorted(p.stem for p in BRIDGE_DIR.glob("*.toml")))


_TOP_KEYS = {"name", "type", "span_m", "EI_Nm2", "mass_kg_per_m", "damping_percent", "source"}
_SUPPORT_KEYS = {"k_v_N_per_m", "k_phi_Nm_per_rad", "mass_kg", "mass_length_m"}
#: the springs between adjacent deck ends of a series (`SpanSeries` coupling; default 0)
_COUPLING_KEYS = ("coupling_k_v_N_per_m", "coupling_k_phi_Nm_per_rad")


def _toml_number(table: dict, key: str, where: str, default: float = REQUIRED) -> float:
    """A number of a bridge file (NaN refused, infinity allowed: a rigid support)."""
    return number(table, key, where, default, missing="add it (SI units, see README)")


def bridge_from_dict(data: dict, where: str = "bridge") -> Bridge:
    """Build a bridge from the documented TOML layout (already parsed to a dict)."""
    if data.get("type") == "modal-table":
        return modal_table_from_dict(data, where)
    allowed = sorted(_TOP_KEYS | {"left", "right", "spans_m", "supports", "decks", *_COUPLING_KEYS})
    unknown_keys(data, allowed, where)
    kind = data.get("type")
    if kind not in ("simply-supported", "spring-supported", "continuous", "series"):
        raise DataFileError(
            f"{where}: field 'type' = {short_repr(kind)}: give \"simply-supported\", "
            '"spring-supported", "continuous", "series" or "modal-table"'
        )
    for key in ("name", "source"):
        text(data, key, where, "")
    name = str(data.get("name", Path(where).stem))
    if kind == "series":
        return _series(data, where, name)
    zeta_pct = _toml_number(data, "damping_percent", where)
    if not 0 <= zeta_pct < 50:
        raise DataFileError(
            f"{where}: field 'damping_percent' = {zeta_pct:g} is invalid: give the damping in "
            "percent, 0 <= value < 50 (e.g. 1.0 for 1 %)"
        )
    if kind == "continuous":
        return _continuous(data, where, name, zeta_pct / 100.0)
    common: dict[str, Any] = dict(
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
        sides: dict[str, Any] = {}
        for side in ("left", "right"):
            t = data.get(side)
            if not isinstance(t, dict):
                raise DataFileError(
                    f"{where}: table [{side}] is missing: add k_v_N_per_m, k_phi_Nm_per_rad, mass_kg"
                )
            unknown_keys(t, sorted(_SUPPORT_KEYS), f"{where} [{side}]")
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


def _numbers(data: dict, key: str, where: str, unit: str) -> float | list[float]:
    """A number or a list of numbers (one per span) in `unit`."""
    if isinstance(data.get(key), list):
        return numbers(data, key, where, unit)
    return _toml_number(data, key, where)


def _continuous(data: dict, where: str, name: str, zeta: float) -> ContinuousBeam:
    """type = "continuous": spans_m = [...], EI_Nm2 and mass_kg_per_m one value or one per
    span, optional [[supports]] tables (k_v_N_per_m default rigid, k_phi_Nm_per_rad default 0
    = pinned, mass_kg), one per support."""
    extra = {"left", "right", "span_m"} & set(data)
    if extra:
        raise DataFileError(
            f'{where}: {sorted(extra)} are not for type = "continuous": give spans_m and '
            "[[supports]]"
        )
    spans = data.get("spans_m")
    if not isinstance(spans, list) or not spans:
        raise DataFileError(f"{where}: field 'spans_m' must be a list of span lengths in m")
    supports = []
    for i, t in enumerate(data.get("supports", [])):
        if not isinstance(t, dict) or set(t) - (_SUPPORT_KEYS - {"mass_length_m"}):
            raise DataFileError(
                f"{where}: [[supports]] {i + 1}: give k_v_N_per_m, k_phi_Nm_per_rad, mass_kg"
            )
        at = f"{where} [[supports]] {i + 1}"
        supports.append(
            Support(
                k_v=_toml_number(t, "k_v_N_per_m", at, math.inf),
                k_phi=_toml_number(t, "k_phi_Nm_per_rad", at, 0.0),
                mass=_toml_number(t, "mass_kg", at, 0.0),
            )
        )
    try:
        return ContinuousBeam(
            # (a single number too: ContinuousBeam checks and converts them)
            spans=tuple(cast(Any, _numbers(data, "spans_m", where, "m"))),
            EI=cast(Any, _numbers(data, "EI_Nm2", where, "N m^2")),
            mass_per_length=cast(Any, _numbers(data, "mass_kg_per_m", where, "kg/m")),
            damping_ratio=zeta,
            supports=tuple(supports),
            name=name,
            source=str(data.get("source", "")),
        )
    except DataFileError:
        raise
    except InvalidModelError as exc:
        raise DataFileError(f"{where}: {exc}") from None


def _series(data: dict, where: str, name: str) -> SpanSeries:
    """type = "series": decks = [...] of catalogue names or files (relative to this file), or
    [[decks]] tables in the single-span layout; no other bridge field."""
    extra = set(data) - {"name", "type", "decks", "source", *_COUPLING_KEYS}
    if extra:
        raise DataFileError(
            f'{where}: {sorted(extra)} are not for type = "series": each deck holds its data '
            f"(the series only the springs between deck ends, {', '.join(_COUPLING_KEYS)})"
        )
    entries = data.get("decks")
    if not isinstance(entries, list) or not entries:
        raise DataFileError(
            f"{where}: field 'decks' must list the decks: catalogue names, files or tables"
        )
    base = Path(where).parent
    decks = []
    for i, entry in enumerate(entries):
        at = f"{where} deck {i + 1}"
        if isinstance(entry, dict):
            deck = bridge_from_dict(entry, where=at)
        elif isinstance(entry, str):
            key = entry.strip().lower()
            deck = load_bridge(entry if key in catalogue_bridges() else base / entry)
        else:
            raise DataFileError(f"{at}: give a catalogue name, a file or a table")
        if not isinstance(deck, SimplySupportedBeam | SpringSupportedBeam):
            raise DataFileError(f"{at}: a deck must be a single span (simply or spring supported)")
        decks.append(deck)
    return SpanSeries(
        tuple(decks),
        name=name,
        source=str(data.get("source", "")),
        coupling_k_v=_coupling(data, "coupling_k_v_N_per_m", where),
        coupling_k_phi=_coupling(data, "coupling_k_phi_Nm_per_rad", where),
    )


def _coupling(data: dict, key: str, where: str) -> float:
    """A series' deck-end spring from its file: a finite number >= 0 (default 0)."""
    v = _toml_number(data, key, where, 0.0)
    if not (math.isfinite(v) and v >= 0):
        raise DataFileError(f"{where}: field {key!r} = {v}: give a finite stiffness >= 0")
    return v


def bridge_from_toml(path: str | Path) -> Bridge:
    """Read a bridge TOML file (layout in the README)."""
    p = Path(path)
    return bridge_from_dict(read_toml(p), where=str(p))


def load_bridge(name_or_path: str | Path | Bridge) -> Bridge:
    """A catalogue bridge by name (case-insensitive) or a bridge TOML file."""
    if isinstance(
        name_or_path,
        SimplySupportedBeam | SpringSupportedBeam | ContinuousBeam | SpanSeries | ModalTable,
    ):
        return name_or_path
    if not isinstance(name_or_path, str | PathLike):
        raise bad_value(
            "bridge",
            short_repr(name_or_path),
            "give a catalogue name, the path of a bridge TOML file or a bridge object",
        )
    text = str(name_or_path)
    key = text.strip().lower()
    if not key:
        raise bad_value(
            "bridge", text, "give a catalogue name (modal-tbi bridges lists them) or a TOML file"
        )
    if key in catalogue_bridges():
        return bridge_from_toml(BRIDGE_DIR / f"{key}.toml")
    p = Path(text)
    if p.suffix.lower() == ".toml" or p.exists():
        return bridge_from_toml(p)
    raise unknown_name("bridge", text, list(catalogue_bridges()))


def _masses(b):
    if isinstance(b, SpanSeries):
        return tuple(float(d.mass_per_length) for d in b.decks)
    if isinstance(b, ModalTable):
        return None if b.mass_per_length is None else tuple(np.ravel(b.mass_per_length))
    return b.mass_per_length


def _mu_text(mu) -> str:
    if mu is None:
        return "not given"
    if isinstance(mu, tuple):
        return f"{min(mu):g}-{max(mu):g}"
    return f"{mu:g}"


def list_bridges() -> list[tuple[str, str]]:
    """(name, one-line description) of every catalogue bridge."""
    out = []
    for name in catalogue_bridges():
        b = load_bridge(name)
        kind = {
            SimplySupportedBeam: "simply supported",
            SpringSupportedBeam: "spring supported",
            ContinuousBeam: f"continuous, {getattr(b, 'n_spans', 1)} spans",
            SpanSeries: f"series of {len(getattr(b, 'decks', ()))} decks",
            ModalTable: f"tabulated modes ({getattr(b, 'frequencies', ()).__len__()})",
        }[type(b)]
        out.append(
            (
                name,
                f"{kind}, L = {b.span:g} m, mu = {_mu_text(_masses(b))} kg/m, "
                f"zeta = {100 * b.damping_ratio:g} %",
            )
        )
    return out
