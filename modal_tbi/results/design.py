"""Result of the EN 1991-2 / EN 1990 A2 dynamic design check (`modal_tbi.check`).

`CheckResult.to_dict` is the ``modal-tbi check --json`` document.  Its top-level keys are a
contract scripts rely on: ``bridge``, ``line_speed_kmh``, ``dynamic_analysis_required``,
``decision``, ``L_Phi_m``, ``Phi2``, ``Phi3``, ``load_models``, ``speeds_kmh``,
``damping_percent``, ``delta_zeta_percent``, ``checks``, ``passed``, ``version``, ``command``;
every check is ``{"check", "value", "limit", "unit", "utilisation", "passed", "train",
"speed_kmh", "x_m", "variant"}`` (plus ``"note"``).  The rest (``inputs``, ``modes``,
``cases``, ``effects``, ``curves``, ``notes``) is detail for the report.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from .. import _json

#: the check names of the JSON contract
CHECK_NAMES = (
    "deck_acceleration",
    "deflection",
    "comfort_deflection",
    "body_acceleration",
    "dynamic_factor_moment",
    "dynamic_factor_deflection",
    "end_rotation",
)


@dataclass(frozen=True)
class CheckItem:
    """One verification: the governing value against its limit.

    `limit` None: a value reported without a limit (``passed`` None, not counted in the
    overall verdict); `note` says why and what the value means.
    """

    check: str
    value: float
    limit: float | None
    unit: str
    train: str | None = None
    speed_kmh: float | None = None
    x_m: float | None = None
    variant: str | None = None
    note: str = ""

    @property
    def utilisation(self) -> float | None:
        """value / limit (None without a limit)."""
        if self.limit is None or not self.limit > 0:
            return None
        return self.value / self.limit

    @property
    def passed(self) -> bool | None:
        """value <= limit (None without a limit)."""
        u = self.utilisation
        return None if u is None else bool(u <= 1.0)

    def to_dict(self) -> dict[str, Any]:
        return {
            "check": self.check,
            "value": _json.number(self.value),
            "limit": _json.number(self.limit),
            "unit": self.unit,
            "utilisation": _json.number(self.utilisation),
            "passed": self.passed,
            "train": self.train,
            "speed_kmh": _json.number(self.speed_kmh),
            "x_m": _json.number(self.x_m),
            "variant": self.variant,
            "note": self.note,
        }


@dataclass(frozen=True, eq=False)
class CheckResult:
    """The dynamic design check of one bridge for one line speed.

    Attributes
    ----------
    bridge : str
    line_speed_kmh : float
    dynamic_analysis_required : bool
        EN 1991-2 6.4.4 / Figure 6.9 (as `codes.en1991_2.dynamic_analysis_decision` applies it).
    dynamic_analysis_run : bool
        Required, or forced.
    decision : tuple of str
        The flow chart's path, one line per decision.
    L_Phi_m, Phi2, Phi3 : float
        Determinant length and the static dynamic factors (6.4.5.2).
    load_models : tuple of str
    speeds_kmh : (float, float) or None
        The speed range of the dynamic analysis (None without one).
    damping_percent, delta_zeta_percent : float
    checks : tuple of CheckItem
        The governing case of every check (per section for the dynamic factors).
    version, command : str
    inputs : dict
        Every input with its source.
    modes : list of dict
        The modes used (frequency, modal mass).
    cases : list of dict
        Every (variant, load model, model) deck-acceleration result behind the checks.
    effects : list of dict
        The design comparison of every (quantity, variant, load model, section): moment and
        deflection at the sections, shear at the left support (6.4.6.5(3)).
    curves : dict
        Envelopes over speed for the report's figures.
    notes : tuple of str
        Assumptions and limitations the checker must read.
    """

    bridge: str
    line_speed_kmh: float
    dynamic_analysis_required: bool
    dynamic_analysis_run: bool
    decision: tuple[str, ...]
    L_Phi_m: float
    Phi2: float
    Phi3: float
    load_models: tuple[str, ...]
    speeds_kmh: tuple[float, float] | None
    damping_percent: float
    delta_zeta_percent: float
    checks: tuple[CheckItem, ...]
    version: str
    command: str
    inputs: dict[str, Any] = field(default_factory=dict)
    modes: list[dict[str, Any]] = field(default_factory=list)
    cases: list[dict[str, Any]] = field(default_factory=list)
    effects: list[dict[str, Any]] = field(default_factory=list)
    curves: dict[str, Any] = field(default_factory=dict)
    notes: tuple[str, ...] = ()

    @property
    def passed(self) -> bool:
        """Every check with a limit passed."""
        return all(c.passed is not False for c in self.checks)

    def governing(self, check: str) -> CheckItem | None:
        """The check of that name with the highest utilisation (or value), None if absent."""
        items = [c for c in self.checks if c.check == check]
        if not items:
            return None
        return max(items, key=lambda c: (c.utilisation or -1.0, c.value))

    def to_dict(self) -> dict[str, Any]:
        """The ``check --json`` document (contract keys first, then the detail)."""
        return {
            "bridge": self.bridge,
            "line_speed_kmh": self.line_speed_kmh,
            "dynamic_analysis_required": self.dynamic_analysis_required,
            "dynamic_analysis_run": self.dynamic_analysis_run,
            "decision": list(self.decision),
            "L_Phi_m": self.L_Phi_m,
            "Phi2": self.Phi2,
            "Phi3": self.Phi3,
            "load_models": list(self.load_models),
            "speeds_kmh": None if self.speeds_kmh is None else list(self.speeds_kmh),
            "damping_percent": self.damping_percent,
            "delta_zeta_percent": self.delta_zeta_percent,
            "checks": [c.to_dict() for c in self.checks],
            "passed": self.passed,
            "version": self.version,
            "command": self.command,
            "inputs": self.inputs,
            "modes": self.modes,
            "cases": self.cases,
            "effects": self.effects,
            "curves": self.curves,
            "notes": list(self.notes),
        }

    def __repr__(self) -> str:
        worst = max(self.checks, key=lambda c: c.utilisation or 0.0, default=None)
        tail = (
            "" if worst is None else f"; highest utilisation {worst.check} {worst.utilisation:.3g}"
        )
        return (
            f"CheckResult(bridge={self.bridge!r}, line_speed_kmh={self.line_speed_kmh:g}, "
            f"dynamic={self.dynamic_analysis_run}, passed={self.passed}{tail})"
        )
