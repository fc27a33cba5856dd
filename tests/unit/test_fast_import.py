"""A fast start (issue 24): ``import modal_tbi`` and the command line import only what they use.

No timings here (they live in ``benchmarks/bench_startup.py``): these tests check which modules
a fresh process has imported, which is what the start-up time follows, and that the lazy public
names are the same objects as before.
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

import modal_tbi
from modal_tbi._lazy import LazyModule, lazy_module

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ("scipy", "numba", "pandas", "xarray", "matplotlib", "dask", "tqdm", "sympy")


def _imported_after(code: str, *, hide_numba: bool = False) -> set[str]:
    """Top-level packages imported by a fresh process running `code` (plus the package's own
    modules, as ``modal_tbi.x.y``)."""
    prologue = "import sys\n" + ("sys.modules['numba'] = None\n" if hide_numba else "")
    epilogue = (
        "\nimport json\n"
        "mods = {m if m.startswith('modal_tbi') else m.split('.')[0]\n"
        "        for m, v in list(sys.modules.items()) if v is not None}\n"
        "print('\\nMODULES=' + json.dumps(sorted(mods)))\n"
    )
    r = subprocess.run(
        [sys.executable, "-c", prologue + code + epilogue],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    return set(json.loads(r.stdout.rsplit("MODULES=", 1)[1]))


def test_import_modal_tbi_imports_nothing_heavy():
    mods = _imported_after("import modal_tbi")
    assert not mods & {*HEAVY, "numpy"}, sorted(mods & {*HEAVY, "numpy"})
    assert {m for m in mods if m.startswith("modal_tbi")} == {"modal_tbi", "modal_tbi._version"}


def test_version_and_help_import_nothing_heavy():
    for argv in (["--version"], ["--help"], ["sweep", "--help"]):
        code = (
            "from modal_tbi.cli import main\n"
            "import contextlib, io\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            f"    assert main({argv!r}) == 0\n"
        )
        mods = _imported_after(code)
        assert not mods & set(HEAVY), (argv, sorted(mods & set(HEAVY)))


@pytest.mark.parametrize(("train", "models"), [("HSLM-A1", "MF"), ("ICE2", "RB2")])
def test_sweeps_without_numba_import_no_scipy(train, models):
    """The README's main job and an interaction sweep need numpy only (scipy's submodules are
    imported by the functions that use them: continuous-beam roots, the ivp reference, fits)."""
    code = (
        "from modal_tbi.cli import main\n"
        "import contextlib, io\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        f"    assert main(['sweep', 'erri-d214-10m', {train!r}, '--speeds', '150:160:5',\n"
        f"                 '--models', {models!r}]) == 0\n"
    )
    mods = _imported_after(code, hide_numba=True)
    assert not mods & set(HEAVY), sorted(mods & set(HEAVY))
    assert "modal_tbi.studies.check" not in mods  # the sweep does not need the design check


def test_public_names_resolve_to_the_defining_objects():
    import modal_tbi.analysis
    import modal_tbi.studies.check

    assert modal_tbi.sweep is modal_tbi.analysis.sweep
    assert modal_tbi.check is modal_tbi.studies.check.check
    for name in modal_tbi.__all__:
        assert getattr(modal_tbi, name) is not None, name
    assert set(modal_tbi.__all__) <= set(dir(modal_tbi))
    assert set(modal_tbi.__all__) == {"__version__", *modal_tbi._WHERE}
    ns: dict = {}
    exec("from modal_tbi import *", ns)
    assert {n for n in ns if n != "__builtins__"} == set(modal_tbi.__all__)


def test_subpackages_are_attributes_and_unknown_names_fail():
    assert modal_tbi.units is sys.modules["modal_tbi.units"]
    assert modal_tbi.bridges.SimplySupportedBeam is modal_tbi.SimplySupportedBeam
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        modal_tbi.not_a_name  # noqa: B018
    assert not hasattr(modal_tbi, "units.KMH")  # AttributeError, not an import error
    with pytest.raises(ImportError):
        exec("from modal_tbi import not_a_name", {})


def test_type_checking_block_lists_the_same_names():
    """The ``if TYPE_CHECKING:`` imports (for editors) and the lazy table agree."""
    tree = ast.parse((ROOT / "modal_tbi" / "__init__.py").read_text())
    block = next(
        n for n in tree.body if isinstance(n, ast.If) and "TYPE_CHECKING" in ast.dump(n.test)
    )
    static = {
        alias.name: "." * node.level + (node.module or "")
        for node in block.body
        if isinstance(node, ast.ImportFrom)
        for alias in node.names
    }
    assert static == modal_tbi._WHERE


def test_lazy_module_imports_at_first_attribute_read():
    m = LazyModule("json")
    assert "not imported yet" in repr(m)
    assert m.dumps([1]) == "[1]"
    assert "imported" in repr(m) and "not" not in repr(m)
    assert "loads" in dir(m)
    missing = lazy_module("modal_tbi_no_such_module")
    with pytest.raises(ModuleNotFoundError):
        missing.anything  # noqa: B018
