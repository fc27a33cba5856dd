"""The one resource estimator: refuse a request whose estimated memory or work is beyond a bound.

Every place that allocates in proportion to the size of a request (the mode count, the number
of axles, the moving-force sweep, the fixed-step sweep) estimates its largest arrays and its
work *before* it starts, and calls `check`.  A request beyond the limits is an
`InvalidModelError` of one line::

    n_modes=2000 would need ~59.6 GiB (limit 4 GiB): use fewer modes (n_modes or fmax), or raise
    the limit with MODAL_TBI_MAX_MEMORY_GIB=120 (environment) or
    limits=modal_tbi.analysis.Limits(memory_gib=120)

The estimates count the arrays the code really allocates (documented where each is made), not
the process's total footprint: a real run needs somewhat more.  Work is counted in
*evaluations* (one evaluation is of the order of 10 ns to 1 us; see each estimate), the limit
corresponds to minutes of computation.

Limits: `MAX_MEMORY_GIB` and `MAX_EVALUATIONS`; override them per call with an explicit
``limits=Limits(...)`` argument where the API takes one (`sweep`, `simulate`, ``modes``,
`regular_train`), or for a whole process (e.g. the command line) with the environment
variables `ENV_MEMORY` and `ENV_EVALUATIONS`.  Nothing here is module state: the environment is
read at each check.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

from .errors import InvalidModelError

__all__ = [
    "ENV_EVALUATIONS",
    "ENV_MEMORY",
    "GIB",
    "MAX_EVALUATIONS",
    "MAX_MEMORY_GIB",
    "Limits",
    "check",
    "resolve",
]

#: memory bound of one request: the estimated largest arrays [GiB]
MAX_MEMORY_GIB = 4.0
#: work bound of one request [evaluations] (about 1 to 30 minutes, depending on the solver)
MAX_EVALUATIONS = 2.0e9
#: environment variables that raise (or lower) the limits for a whole process
ENV_MEMORY = "MODAL_TBI_MAX_MEMORY_GIB"
ENV_EVALUATIONS = "MODAL_TBI_MAX_EVALUATIONS"
GIB = float(2**30)
#: how the messages name the explicit argument (`Limits` is re-exported by `modal_tbi.analysis`)
_WHERE = "limits=modal_tbi.analysis.Limits"


@dataclass(frozen=True)
class Limits:
    """Resource limits of one request: memory [GiB] and work [evaluations] (``inf``: none)."""

    memory_gib: float = MAX_MEMORY_GIB
    evaluations: float = MAX_EVALUATIONS

    def __post_init__(self) -> None:
        for name in ("memory_gib", "evaluations"):
            value = getattr(self, name)
            try:
                v = float(value)
            except (TypeError, ValueError):
                v = float("nan")
            if isinstance(value, bool) or not v > 0:
                raise InvalidModelError(
                    f"limits.{name}={value!r} is invalid: give a positive number (inf: no limit)"
                )
            object.__setattr__(self, name, v)

    @classmethod
    def from_env(cls) -> Limits:
        """The default limits, or those of `ENV_MEMORY` / `ENV_EVALUATIONS` where set."""
        values = {}
        for name, env in (("memory_gib", ENV_MEMORY), ("evaluations", ENV_EVALUATIONS)):
            text = os.environ.get(env, "").strip()
            if not text:
                continue
            try:
                values[name] = float(text)
            except ValueError:
                raise InvalidModelError(
                    f"{env}={text!r} is invalid: give a positive number (inf: no limit)"
                ) from None
            if not values[name] > 0:
                raise InvalidModelError(
                    f"{env}={text!r} is invalid: give a positive number (inf: no limit)"
                )
        return cls(**values)


def resolve(limits: Limits | None) -> Limits:
    """`limits` itself, or the defaults with the environment's overrides."""
    if limits is None:
        return Limits.from_env()
    if not isinstance(limits, Limits):
        raise InvalidModelError(
            f"limits={limits!r} is invalid: give modal_tbi.Limits(memory_gib=..., "
            "evaluations=...) or None"
        )
    return limits


def _number(x: float) -> str:
    return f"{x:.3g}" if math.isfinite(x) else "inf"


def check(
    parameter: str,
    value: object,
    *,
    memory_bytes: float = 0.0,
    evaluations: float = 0.0,
    fix: str,
    limits: Limits | None = None,
) -> None:
    """Refuse a request estimated to need more than the limits (one-line `InvalidModelError`).

    Parameters
    ----------
    parameter, value
        What sets the size of the request (named in the message, e.g. ``"n_modes"``, 2000).
    memory_bytes, evaluations
        The estimates [bytes], [evaluations].
    fix
        How to make the request smaller (``"use fewer modes (n_modes or fmax)"``).
    limits
        Explicit limits; default `Limits.from_env()`.
    """
    lim = resolve(limits)
    gib = float(memory_bytes) / GIB
    if hasattr(value, "item") and getattr(value, "ndim", None) == 0:
        value = value.item()
    if not gib <= lim.memory_gib:
        need = max(2.0 * gib, 1.0)
        raise InvalidModelError(
            f"{parameter}={value!r} would need ~{_number(gib)} GiB (limit "
            f"{_number(lim.memory_gib)} GiB): {fix}, or raise the limit with "
            f"{ENV_MEMORY}={need:.0f} (environment) or {_WHERE}(memory_gib={need:.0f})"
        )
    ev = float(evaluations)
    if not ev <= lim.evaluations:
        need = 2.0 * ev
        raise InvalidModelError(
            f"{parameter}={value!r} would need ~{_number(ev)} evaluations (limit "
            f"{_number(lim.evaluations)}): {fix}, or raise the limit with "
            f"{ENV_EVALUATIONS}={need:.2g} (environment) or {_WHERE}(evaluations={need:.2g})"
        )
