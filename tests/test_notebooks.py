"""Execute every notebook in ``notebooks/`` top to bottom; a cell that raises fails the test.

The default suite runs them with ``MODAL_TBI_FAST=1`` (coarse sweeps, a fraction of notebook
05's design); the slow set (``python -m pytest -m slow``) runs them in their default, full mode
(``MODAL_TBI_FAST`` unset), as a user opening them would.  Both with ``MPLBACKEND=Agg``, in the
notebook's folder.  Each notebook asserts its headline numbers for the mode it runs in.
"""

from __future__ import annotations

from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

NOTEBOOK_DIR = Path(__file__).resolve().parents[1] / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))
CELL_TIMEOUT = 300  # s per cell (fast mode)
FULL_CELL_TIMEOUT = 3600  # s per cell in full mode (notebook 05's 2 x 64 runs take minutes)


def test_notebooks_found():
    assert NOTEBOOKS, f"no notebooks in {NOTEBOOK_DIR}"


def _execute(path: Path, timeout: int) -> None:
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(
        nb,
        kernel_name="python3",
        timeout=timeout,
        resources={"metadata": {"path": str(path.parent)}},
    )
    # Raises nbclient.exceptions.CellExecutionError (with the traceback) if any cell raises.
    client.execute()


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_runs(path: Path, monkeypatch: pytest.MonkeyPatch):
    # The kernel subprocess inherits this process's environment.
    monkeypatch.setenv("MODAL_TBI_FAST", "1")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    _execute(path, CELL_TIMEOUT)


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_runs_full(path: Path, monkeypatch: pytest.MonkeyPatch):
    # Full mode: the notebooks' default, the sweeps and designs their text describes.
    monkeypatch.delenv("MODAL_TBI_FAST", raising=False)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    _execute(path, FULL_CELL_TIMEOUT)
