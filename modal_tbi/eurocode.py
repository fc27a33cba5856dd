"""Compatibility path: `modal_tbi.eurocode` moved to `modal_tbi.codes.en1991_2` (limits: `modal_tbi.codes.en1990_a2`) (this name stays importable).

New code should import from the new place; nothing inside the package imports this module
(an import-linter contract keeps it so).
"""

from modal_tbi.codes.en1991_2 import (  # noqa: F401
    ACC_LIMIT_BALLASTED,
    ACC_LIMIT_DIRECT_FASTENED,
    additional_damping_percent,
    check_speeds,
    first_frequency_limits_hz,
    lower_bound_damping_percent,
    max_check_speed,
    mode_cutoff_hz,
)

__all__ = [
    "ACC_LIMIT_BALLASTED",
    "ACC_LIMIT_DIRECT_FASTENED",
    "additional_damping_percent",
    "check_speeds",
    "first_frequency_limits_hz",
    "lower_bound_damping_percent",
    "max_check_speed",
    "mode_cutoff_hz",
]
