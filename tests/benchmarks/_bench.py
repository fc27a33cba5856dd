"""Running a benchmark script's tiny CI variant and reading its ONE JSON document."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def run_tiny(script: str, *args: str, timeout: float = 300) -> dict:
    """``python benchmarks/SCRIPT --tiny ARGS`` from the repository root: its JSON document
    (the script must exit 0; its stderr tail is shown otherwise)."""
    r = subprocess.run(
        [sys.executable, str(REPO / "benchmarks" / script), "--tiny", *args],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=timeout,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout)
