"""Compatibility path: `modal_tbi.curve` moved to `modal_tbi.studies.damping_curve`, `.runner` and `.span_sweep` (this name stays importable).

New code should import from the new place; nothing inside the package imports this module
(an import-linter contract keeps it so).
"""

from modal_tbi.studies.damping_curve import (  # noqa: F401
    FIELDS,
    CurveResult,
    bridge_family,
    damping_curve,
    dimensionless,
    fit_definitions,
)
from modal_tbi.studies.runner import (  # noqa: F401
    run_tasks,
)
from modal_tbi.studies.span_sweep import (  # noqa: F401
    span_sweep,
    write_span_rows,
)

__all__ = [
    "CurveResult",
    "FIELDS",
    "bridge_family",
    "damping_curve",
    "dimensionless",
    "fit_definitions",
    "run_tasks",
    "span_sweep",
    "write_span_rows",
]
