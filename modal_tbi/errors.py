"""Exception hierarchy of `modal_tbi`.

Every error raised for bad user input is an `InvalidModelError` (a `ValueError`) whose
message is one line naming the parameter, the offending value and the fix.  The CLI turns
these into exit code 2 without a traceback.
"""

from __future__ import annotations


class ModalTBIError(Exception):
    """Base class of all errors raised deliberately by `modal_tbi`."""


class InvalidModelError(ModalTBIError, ValueError):
    """A model, option or input value is invalid (bad user input)."""


class DataFileError(InvalidModelError):
    """A bridge or train data file (TOML/CSV) is malformed; the message names file and field."""


class UnknownNameError(InvalidModelError, KeyError):
    """A catalogue name is unknown; the message suggests the closest known name."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class MissingDependencyError(InvalidModelError, ImportError):
    """An optional extra is needed for what was asked (the message names the pip command)."""


class SolverError(ModalTBIError, RuntimeError):
    """A numerical procedure failed (root finding, integration)."""


class ContactLossWarning(UserWarning):
    """A wheel-deck contact force became tensile: the no-loss-of-contact model is invalid there."""


class AccuracyWarning(UserWarning):
    """A setting below what is known to be accurate (fewer modes than the EN 1991-2 rule asks,
    a coarser fixed step than verified): the result may be noticeably off."""


class PlausibilityWarning(UserWarning):
    """An input far outside the usual range (bridge frequency, static deflection, axle load,
    speed): most likely a unit mistake; the analysis runs as asked."""


class SpeedRangeEdgeWarning(UserWarning):
    """The maximum of a sweep sits at its first or last speed: widen the speed range."""


def bad_value(parameter: str, value: object, fix: str) -> InvalidModelError:
    """Build the standard one-line message ``parameter=value is invalid: fix``."""
    if hasattr(value, "item") and getattr(value, "ndim", None) == 0:
        value = value.item()  # numpy scalar -> plain number in the message
    return InvalidModelError(f"{parameter}={value!r} is invalid: {fix}")


def closest_name(name: str, choices: list[str]) -> str | None:
    """Return the catalogue entry closest to `name` (case-insensitive), or None."""
    import difflib

    lowered = {c.lower(): c for c in choices}
    match = difflib.get_close_matches(name.lower(), list(lowered), n=1, cutoff=0.3)
    return lowered[match[0]] if match else None


def did_you_mean(name: str, choices: list[str]) -> str:
    """``"did you mean 'x'? "`` for the entry of `choices` closest to `name`, or ``""``: the one
    spelling of that hint in every message."""
    hint = closest_name(name, choices)
    return f"did you mean {hint!r}? " if hint else ""


def unknown_name(kind: str, name: str, choices: list[str]) -> UnknownNameError:
    """Build an `UnknownNameError` suggesting the closest catalogue entry."""
    suggestion = did_you_mean(name, choices)
    return UnknownNameError(
        f"{kind}={name!r} is not in the catalogue: {suggestion}"
        f"known: {', '.join(choices)}; or give a path to a TOML file"
    )
