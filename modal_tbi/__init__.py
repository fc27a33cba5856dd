"""modal_tbi: railway bridge dynamics under trains by modal superposition.

SI units throughout the API (m, s, kg, N; speeds in m/s; damping as fractions).

Subpackages by layer, lowest first (a module imports only from layers below it; the
import-linter contract in ``pyproject.toml`` enforces it): ``units``, ``errors``,
``_validate``, ``_toml``, ``_generated``, ``codes``, ``stats`` · ``modes`` · ``bridges``,
``trains`` · ``excitation`` · ``solvers`` · ``results`` · ``analysis`` · ``studies`` ·
``plotting`` · ``cli``.  The old module paths ``eurocode``, ``damping``, ``curve``,
``screening``, ``vehicles``, ``interaction`` and ``moving_forces`` stay importable.

``import modal_tbi`` imports nothing but the version (issue 24: a fast start): each public
name (``modal_tbi.sweep``, ``from modal_tbi import check``, ...) and each subpackage
(``modal_tbi.bridges``) is imported on first use (PEP 562 module ``__getattr__``).
"""

from __future__ import annotations

import importlib
import importlib.util
from typing import TYPE_CHECKING, Any

from ._version import __version__

#: where each public name lives (imported from there at first use)
_EXPORTS: dict[str, tuple[str, ...]] = {
    ".analysis": ("load_effects", "simulate", "sweep"),
    ".bridges": (
        "ContinuousBeam",
        "ModalTable",
        "SimplySupportedBeam",
        "SpanSeries",
        "SpringSupportedBeam",
        "Support",
        "list_bridges",
        "load_bridge",
    ),
    ".errors": (
        "DataFileError",
        "InvalidModelError",
        "ModalTBIError",
        "SolverError",
        "UnknownNameError",
    ),
    ".modes": ("ModeSet",),
    ".results": ("Peak", "RunInfo", "SweepResult", "TimeResponse"),
    ".results.design": ("CheckResult",),
    ".studies.check": ("check",),
    ".studies.damping_fit": ("DampingFit", "fit_additional_damping"),
    ".trains": (
        "Train",
        "TrainSet",
        "Vehicle",
        "VehicleData",
        "freight_train",
        "hslm_a",
        "hslm_a_set",
        "ice2",
        "list_trains",
        "load_train",
        "regular_train",
    ),
}
_WHERE = {name: module for module, names in _EXPORTS.items() for name in names}

__all__ = [
    "CheckResult",
    "ContinuousBeam",
    "check",
    "DampingFit",
    "fit_additional_damping",
    "DataFileError",
    "InvalidModelError",
    "ModalTBIError",
    "ModeSet",
    "Peak",
    "RunInfo",
    "SimplySupportedBeam",
    "SpanSeries",
    "ModalTable",
    "SolverError",
    "SpringSupportedBeam",
    "Support",
    "SweepResult",
    "TimeResponse",
    "Train",
    "TrainSet",
    "UnknownNameError",
    "Vehicle",
    "VehicleData",
    "__version__",
    "freight_train",
    "hslm_a",
    "hslm_a_set",
    "ice2",
    "list_bridges",
    "list_trains",
    "load_bridge",
    "load_train",
    "regular_train",
    "load_effects",
    "simulate",
    "sweep",
]

if TYPE_CHECKING:  # the same names for type checkers and editors (checked by a unit test)
    from .analysis import load_effects, simulate, sweep
    from .bridges import (
        ContinuousBeam,
        ModalTable,
        SimplySupportedBeam,
        SpanSeries,
        SpringSupportedBeam,
        Support,
        list_bridges,
        load_bridge,
    )
    from .errors import (
        DataFileError,
        InvalidModelError,
        ModalTBIError,
        SolverError,
        UnknownNameError,
    )
    from .modes import ModeSet
    from .results import Peak, RunInfo, SweepResult, TimeResponse
    from .results.design import CheckResult
    from .studies.check import check
    from .studies.damping_fit import DampingFit, fit_additional_damping
    from .trains import (
        Train,
        TrainSet,
        Vehicle,
        VehicleData,
        freight_train,
        hslm_a,
        hslm_a_set,
        ice2,
        list_trains,
        load_train,
        regular_train,
    )


def __getattr__(name: str) -> Any:
    """A public name or a subpackage, imported at first use (then a plain global)."""
    module = _WHERE.get(name)
    if module is not None:
        value = getattr(importlib.import_module(module, __name__), name)
    elif name.isidentifier() and not name.startswith("__") and _is_submodule(name):
        value = importlib.import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def _is_submodule(name: str) -> bool:
    return importlib.util.find_spec(f"{__name__}.{name}") is not None


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
