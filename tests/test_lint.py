"""Static checks run with the tests, so that `.ci/run` (the README test command) covers them."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("args", [["check", "."], ["format", "--check", "."]])
def test_ruff(args):
    """ruff lint and format are clean (configuration in pyproject.toml)."""
    exe = shutil.which("ruff")
    if exe is None:
        pytest.skip("ruff is not installed (pip install '.[test]')")
    r = subprocess.run([exe, *args], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_mypy():
    """mypy on the package is clean (configuration in pyproject.toml: non-strict, the generated
    code excluded; the incremental cache in the git-ignored .mypy_cache keeps reruns fast)."""
    exe = shutil.which("mypy")
    if exe is None:
        pytest.skip("mypy is not installed (pip install '.[test]')")
    r = subprocess.run([exe], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_derivations_build_check():
    """`python derivations/build.py --check` passes (generated code up to date)."""
    r = subprocess.run(
        [sys.executable, "derivations/build.py", "--check"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stdout + r.stderr


def _lint_imports(cwd: Path) -> subprocess.CompletedProcess:
    exe = shutil.which("lint-imports")
    if exe is None:
        pytest.skip("import-linter is not installed (pip install '.[test]')")
    return subprocess.run([exe, "--no-cache"], cwd=cwd, capture_output=True, text=True)


def test_import_layers():
    """The import-linter contracts in pyproject.toml hold: layers, no cycles, matplotlib only
    in plotting."""
    r = _lint_imports(ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "3 kept, 0 broken" in r.stdout


@pytest.mark.parametrize(
    ("module", "line", "contract"),
    [
        ("solvers/peaks.py", "from ..analysis import sweep", "layers"),
        ("solvers/events.py", "from .peaks import PeakResult", "acyclic"),
        ("trains/model.py", "import matplotlib", "matplotlib"),
    ],
)
def test_import_contracts_catch_violations(tmp_path, module, line, contract):
    """Each contract breaks on the violation it exists for (checked on a copy of the package):
    an upward import, a cycle between siblings, matplotlib outside plotting."""
    shutil.copytree(ROOT / "modal_tbi", tmp_path / "modal_tbi")
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    target = tmp_path / "modal_tbi" / module
    text = target.read_text()
    head, sep, rest = text.partition("from __future__ import annotations\n")
    target.write_text(head + sep + line + "  # noqa\n" + rest)
    exe = shutil.which("lint-imports")
    if exe is None:
        pytest.skip("import-linter is not installed (pip install '.[test]')")
    assert _lint_imports(tmp_path).returncode != 0
    r = subprocess.run(
        [exe, "--no-cache", "--contract", contract],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env={**__import__("os").environ, "PYTHONPATH": str(tmp_path)},
    )
    assert r.returncode != 0, r.stdout
    assert "BROKEN" in r.stdout, r.stdout
