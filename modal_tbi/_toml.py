"""The one TOML (and data-file) reader of the package: file errors become one-line
`DataFileError` messages; and the one set of field getters of the data files (`typed`,
`number`, `numbers`, `text`, `flag`, `whole`, `unknown_keys`), each bad field one line
``"{where}: field 'key' = value is not a number: fix"``.

Every way a file can fail to be read gives one line naming the file and the fix: a missing or
empty path, a folder, a device or pipe, a symbolic-link loop, no permission, a file too large
for a data file, text that is not UTF-8, invalid TOML, and structures nested too deeply for
the parser (``RecursionError``).
"""

from __future__ import annotations

import errno
import math
import numbers as _numbers
import os
import stat
import sys
from os import PathLike
from pathlib import Path
from typing import Any

from .errors import DataFileError, did_you_mean

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python < 3.11
    import tomli as tomllib

__all__ = [
    "read_bytes",
    "read_text",
    "read_toml",
    "short_repr",
    "TOMLDecodeError",
    "MAX_TOML_BYTES",
    "flag",
    "is_number",
    "number",
    "numbers",
    "text",
    "typed",
    "unknown_keys",
    "whole",
]

TOMLDecodeError = tomllib.TOMLDecodeError

MAX_TOML_BYTES = 16 * 1024 * 1024
"""Largest data file read [bytes] (the package's own files are a few kB)."""


def short_repr(value: Any, limit: int = 60) -> str:
    """``repr(value)`` cut to `limit` characters (values quoted in one-line messages)."""
    try:
        text = repr(value)
    except RecursionError:  # pragma: no cover - nesting is bounded by the reader
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _os_error(path: Path, exc: OSError) -> DataFileError:
    if exc.errno == errno.ELOOP:
        return DataFileError(f"{path}: is a loop of symbolic links: point the link at a file")
    if exc.errno == errno.ENOTDIR:
        return DataFileError(f"{path}: a folder on the path is a file: check the path")
    if exc.errno in (errno.EACCES, errno.EPERM):
        return DataFileError(f"{path}: cannot be read (permission denied): check its permissions")
    if exc.errno == errno.ENAMETOOLONG:
        return DataFileError(f"{path}: the file name is too long: check the path")
    reason = exc.strerror or type(exc).__name__
    return DataFileError(f"{path}: cannot be read ({reason}): check the path")


def read_bytes(path: str | PathLike[str], kind: str = ".toml") -> bytes:
    """The bytes of a data file, every failure a one-line `DataFileError` naming the file
    (`kind` names the expected file type in the fix)."""
    if not isinstance(path, str | PathLike):
        raise DataFileError(
            f"file={short_repr(path)} is not a path: give the path of a {kind} file"
        )
    if isinstance(path, str) and not path.strip():
        raise DataFileError(f"file={path!r} is an empty path: give the path of a {kind} file")
    path = Path(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise DataFileError(f"{path}: file not found: check the path") from None
    except OSError as exc:
        raise _os_error(path, exc) from None
    except ValueError:  # an embedded NUL in the path
        raise DataFileError(f"file={str(path)!r} is not a valid path: check it") from None
    if stat.S_ISDIR(st.st_mode):
        raise DataFileError(f"{path}: is a folder, not a file: give a {kind} file")
    if not stat.S_ISREG(st.st_mode):
        raise DataFileError(f"{path}: is not a regular file (a device or pipe): give a {kind} file")
    if st.st_size > MAX_TOML_BYTES:
        raise DataFileError(
            f"{path}: is {st.st_size / 2**20:.0f} MiB, larger than a data file can be "
            f"({MAX_TOML_BYTES // 2**20} MiB): check that it is the right file"
        )
    try:
        with open(path, "rb") as fh:
            return fh.read(MAX_TOML_BYTES + 1)
    except OSError as exc:
        raise _os_error(path, exc) from None


def read_text(path: str | PathLike[str], kind: str) -> str:
    """A UTF-8 data file as text (a byte-order mark is dropped), or a one-line `DataFileError`."""
    raw = read_bytes(path, kind)
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise DataFileError(
            f"{path}: is not UTF-8 text (byte {exc.start}): save it as UTF-8"
        ) from None


def read_toml(path: str | PathLike[str]) -> dict[str, Any]:
    """Parse a TOML file, turning every read and syntax error into a `DataFileError` naming the
    file (one line)."""
    raw = read_bytes(path, ".toml")
    path = Path(path)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise DataFileError(
            f"{path}: is not UTF-8 text (byte {exc.start}): save it as UTF-8"
        ) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = " ".join(str(exc).split())
        raise DataFileError(f"{path}: is not valid TOML ({msg}): fix the syntax") from None
    except RecursionError:
        raise DataFileError(
            f"{path}: is nested too deeply to read (arrays or tables inside each other): "
            "a data file needs at most a few levels"
        ) from None


def unknown_keys(keys, allowed, where: str, what: str = "", lead: str = "allowed are") -> None:
    """Refuse the first key not in `allowed`: ``"{where}: unknown field 'k'{what}: did you mean
    ...? {lead} a, b, c"`` (the one message of every data file's key check)."""
    allowed = list(allowed)
    for key in keys:
        if key not in allowed:
            raise DataFileError(
                f"{where}: unknown field {key!r}{what}: {did_you_mean(str(key), allowed)}{lead} "
                f"{', '.join(allowed)}"
            )


#: `default` of a getter when the field must be given
REQUIRED: Any = object()

_WHAT = {str: "text", bool: "true or false", list: "a list", dict: "a table", float: "a number"}


def is_number(value: Any) -> bool:
    """True for an integer or a float (a numpy one too), not for a boolean or text."""
    return isinstance(value, _numbers.Real) and not isinstance(value, bool)


def _what(types: tuple[type, ...]) -> str:
    words = [_WHAT.get(t, "a whole number" if float not in types else None) for t in types]
    return " or ".join(dict.fromkeys(w for w in words if w))


def typed(
    table: Any,
    key: str,
    where: str,
    types: type | tuple[type, ...],
    fix: str,
    default: Any = REQUIRED,
    missing: str = "add it",
) -> Any:
    """``table[key]`` if it has one of `types` (a boolean is not a number), `default` when the
    field is absent; else a one-line `DataFileError`: ``"{where}: field 'key' is missing:
    {missing}"`` or ``"{where}: field 'key' = value is not text: {fix}"``."""
    if key not in table:
        if default is REQUIRED:
            raise DataFileError(f"{where}: field {key!r} is missing: {missing}")
        return default
    value = table[key]
    types = types if isinstance(types, tuple) else (types,)
    if not isinstance(value, types) or (isinstance(value, bool) and bool not in types):
        raise DataFileError(
            f"{where}: field {key!r} = {short_repr(value)} is not {_what(types)}: {fix}"
        )
    return value


def number(
    table: Any,
    key: str,
    where: str,
    default: Any = REQUIRED,
    *,
    finite: bool = False,
    positive: bool = False,
    fix: str = "give a number",
    missing: str = "add it",
) -> float:
    """A number field as a float (`default` when absent).  NaN is refused; infinities too when
    `finite` or `positive` (> 0) is asked."""
    if key not in table and default is not REQUIRED:
        return default
    v = float(typed(table, key, where, (int, float), fix, REQUIRED, missing))
    if finite or positive:
        if not math.isfinite(v) or (positive and v <= 0.0):
            must = "finite and > 0" if positive else "finite"
            raise DataFileError(f"{where}: field {key!r} = {v!r} must be {must}")
    elif math.isnan(v):
        raise DataFileError(f"{where}: field {key!r} is NaN: {fix}")
    return v


def numbers(
    table: Any,
    key: str,
    where: str,
    unit: str,
    *,
    empty: bool = True,
    missing: str | None = None,
) -> list[float]:
    """A list of finite numbers in `unit` (an empty list only when `empty`)."""
    form = f"write {key} = [...] in {unit}"
    value = typed(
        table, key, where, list, form, REQUIRED, missing or f"add {key} = [...] in {unit}"
    )
    if not value and not empty:
        raise DataFileError(f"{where}: field {key!r} is empty: give at least one number in {unit}")
    for i, v in enumerate(value):
        if not is_number(v):
            raise DataFileError(
                f"{where}: field {key!r} entry {i} = {short_repr(v)} is not a number: "
                f"write it in {unit}"
            )
        if not math.isfinite(v):
            raise DataFileError(f"{where}: field {key!r} entry {i} = {v!r} is not finite")
    return [float(v) for v in value]


def text(
    table: Any,
    key: str,
    where: str,
    default: Any = REQUIRED,
    *,
    fix: str = "write it in quotes",
    missing: str = "add it",
    blank: bool = True,
) -> str:
    """A text field (`default` when absent); a blank text only when `blank`."""
    value = typed(table, key, where, str, fix, default, missing)
    if not blank and isinstance(value, str) and not value.strip():
        raise DataFileError(f"{where}: field {key!r} = {value!r} is empty: {fix}")
    return value


def flag(table: Any, key: str, where: str, default: Any = REQUIRED) -> bool:
    """A true/false field (`default` when absent)."""
    return typed(table, key, where, bool, "write true or false (no quotes)", default)


def whole(
    table: Any, key: str, where: str, default: Any = REQUIRED, *, low: int = 0, fix: str = "fix it"
) -> int:
    """A whole-number field >= `low` (`default` when absent)."""
    if key not in table:
        if default is REQUIRED:
            raise DataFileError(f"{where}: field {key!r} is missing: add it")
        return default
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise DataFileError(
            f"{where}: field {key!r} = {short_repr(value)} is not a whole number >= {low}: {fix}"
        )
    return value
