"""``modal-tbi warmup`` and the note of a first numba compilation (issue 24).

Each case runs the command line in fresh processes; the numba cases use their own empty
``NUMBA_CACHE_DIR``, so the first process really compiles and the second really loads.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from modal_tbi.cli.warmup import COMPILE_NOTE
from modal_tbi.solvers import _compiled

ROOT = Path(__file__).resolve().parents[2]
HIDE_NUMBA = "import sys; sys.modules['numba'] = None\n"


def _cli(
    args: list[str], env: dict | None = None, prologue: str = ""
) -> subprocess.CompletedProcess:
    code = prologue + "import sys\nfrom modal_tbi.cli import main\nsys.exit(main(sys.argv[1:]))\n"
    return subprocess.run(
        [sys.executable, "-c", code, *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, **(env or {})},
    )


def test_warmup_without_numba_says_so():
    r = _cli(["warmup"], prologue=HIDE_NUMBA)
    assert r.returncode == 0, r.stderr
    assert "numba is not installed: nothing to compile" in r.stdout
    assert COMPILE_NOTE not in r.stderr


def test_warmup_is_listed_in_the_help():
    r = _cli(["--help"])
    assert r.returncode == 0 and "warmup" in r.stdout


@pytest.mark.skipif(not _compiled.AVAILABLE, reason="numba is not installed")
def test_first_compile_is_announced_once_and_the_cache_serves_the_next_process(tmp_path):
    env = {"NUMBA_CACHE_DIR": str(tmp_path)}
    first = _cli(["warmup"], env)
    assert first.returncode == 0, first.stderr
    assert first.stderr.count(COMPILE_NOTE) == 1, first.stderr  # once, though 10 kernels compile
    assert "moving-force kernels: compiled" in first.stdout
    assert "interaction kernels: compiled" in first.stdout
    assert str(tmp_path) in first.stdout  # where the cache is
    # a later process loads every kernel from the cache: no note, nothing compiled
    again = _cli(
        ["sweep", "erri-d214-10m", "ICE2", "--speeds", "150:170:10", "--models", "MF,RB2"], env
    )
    assert again.returncode == 0, again.stderr
    assert COMPILE_NOTE not in again.stderr
    second = _cli(["warmup"], env)
    assert second.returncode == 0, second.stderr
    assert second.stdout.count("loaded from the on-disk cache") == 2, second.stdout
    assert COMPILE_NOTE not in second.stderr
