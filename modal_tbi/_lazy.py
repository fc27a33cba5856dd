"""Modules imported on first use, so that ``import modal_tbi`` stays fast (issue 24).

``optimize = lazy_module("scipy.optimize")`` at module level stands for the module: the first
attribute read (``optimize.brentq``) imports it, later reads go straight to it.  scipy's
submodules cost a few hundred milliseconds to import and most runs need none of them (the
exact moving-force sweep of a simply supported span uses numpy only).
"""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import Any

__all__ = ["LazyModule", "lazy_module"]


class LazyModule:
    """Stand-in for the module `name`, imported at the first attribute read."""

    __slots__ = ("_module", "_name")

    def __init__(self, name: str) -> None:
        self._name = name
        self._module: ModuleType | None = None

    def _load(self) -> ModuleType:
        if self._module is None:
            self._module = importlib.import_module(self._name)
        return self._module

    def __getattr__(self, attr: str) -> Any:  # only called for names not in __slots__
        return getattr(self._load(), attr)

    def __dir__(self) -> list[str]:
        return dir(self._load())

    def __repr__(self) -> str:
        state = "imported" if self._module is not None else "not imported yet"
        return f"<lazy module {self._name!r} ({state})>"


def lazy_module(name: str) -> Any:
    """A `LazyModule` for `name` (typed ``Any``: it is used exactly as the module)."""
    return LazyModule(name)
