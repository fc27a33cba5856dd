"""The one TOML reader of the package: file errors become one-line `DataFileError` messages."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .errors import DataFileError

try:
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python < 3.11
    import tomli as tomllib

__all__ = ["read_toml", "TOMLDecodeError"]

TOMLDecodeError = tomllib.TOMLDecodeError


def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse a TOML file, turning I/O and syntax errors into `DataFileError` naming the file."""
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise DataFileError(f"{path}: file not found: check the path") from None
    except IsADirectoryError:
        raise DataFileError(f"{path}: is a folder, not a file: give a .toml file") from None
    except tomllib.TOMLDecodeError as exc:
        raise DataFileError(f"{path}: is not valid TOML ({exc}): fix the syntax") from None
    except UnicodeDecodeError:
        raise DataFileError(f"{path}: is not UTF-8 text: save it as UTF-8") from None
