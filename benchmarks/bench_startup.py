#!/usr/bin/env python
"""Start-up time of modal_tbi as whole processes, two source trees A/B (issue 24).

Usage::

    python benchmarks/bench_startup.py [--a TREE] [--b TREE] [--runs 7] [--cases ...]
                                       [--cold] [--tiny] [--out FILE.json]

Each case is one fresh ``python`` process per run, timed from outside (interpreter start,
imports, work and exit), with ``PYTHONPATH=TREE``; the trees alternate A, B, A, B, ... so
that both see the same machine load.  Every case runs in two variants: ``numba`` (numba as
installed, its kernels loaded from a warm on-disk cache) and ``no_numba`` (a ``-c`` wrapper
makes ``import numba`` fail, so the numpy paths run, as after a plain ``pip install .``).
``--cold`` adds ``numba_cold`` for the sweeps: every run starts from an empty numba cache, so
it compiles the kernels (the first run after an install or an upgrade).

Like an installed package, the processes write and reuse byte code (``.pyc``, under a private
``PYTHONPYCACHEPREFIX``, so a read-only tree works) and numba's cache goes to a private
``NUMBA_CACHE_DIR`` per tree; one untimed process per tree and variant fills both first.

Cases: ``import`` (``import modal_tbi``), ``import_api`` (``from modal_tbi import sweep,
check``: the public names resolved, which a lazy package defers), ``help``
(``modal-tbi --help``), ``main_job`` (the README's ``modal-tbi sweep erri-d214-10m HSLM-A
--speeds 140:420:1``), ``rb2_job`` (``sweep erri-d214-10m ICE2 --speeds 150:350:1 --models
RB2``, a typical interaction sweep).
The command line runs as ``python -m modal_tbi`` (present in every tree).

Prints ONE JSON document: per case and variant the best and median seconds of each tree (wall
time, and CPU time, user + system of all threads, steadier on a loaded machine),
their ratio B/A (of the bests), whether both trees printed the same output, the machine's
CPUs, numba's version and the load average before and after.  ``--tiny``: one run each,
``import`` and a small sweep, for the CI test; it keeps numba's own cache of the tree (the one
the test suite fills), so that it does not compile the kernels again.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import emit, loadavg, log  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
HIDE_NUMBA = "import sys; sys.modules['numba'] = None  # import numba fails\n"
CLI = "import runpy, sys; sys.argv[0] = 'modal-tbi'; runpy.run_module('modal_tbi', run_name='__main__')"

#: case -> (python code after the variant's prologue, command-line arguments)
CASES = {
    "import": ("import modal_tbi", []),
    "import_api": ("from modal_tbi import sweep, check", []),  # the names, not just the package
    "help": (CLI, ["--help"]),
    "main_job": (CLI, ["sweep", "erri-d214-10m", "HSLM-A", "--speeds", "140:420:1"]),
    "rb2_job": (
        CLI,
        ["sweep", "erri-d214-10m", "ICE2", "--speeds", "150:350:1", "--models", "RB2"],
    ),
}
TINY_CASES = {
    "import": CASES["import"],
    "main_job": (CLI, ["sweep", "erri-d214-10m", "HSLM-A1", "--speeds", "140:160:10"]),
}
SWEEPS = ("main_job", "rb2_job")


def _numba_version() -> str | None:
    try:
        from importlib.metadata import version

        return version("numba")
    except Exception:
        return None


class Trees:
    """The two trees, each with its private byte-code and numba cache folders."""

    def __init__(self, a: str, b: str, scratch: Path, own_numba_cache: bool = True):
        self.paths = {"a": str(Path(a).resolve()), "b": str(Path(b).resolve())}
        self.scratch = scratch
        base = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        base["PYTHONPYCACHEPREFIX"] = str(scratch / "pyc")
        self.env = {}
        for side, tree in self.paths.items():  # one numba cache per tree (A = B: shared)
            self.env[side] = {**base, "PYTHONPATH": tree}
            if own_numba_cache:
                cache = scratch / ("numba-a" if tree == self.paths["a"] else "numba-b")
                self.env[side]["NUMBA_CACHE_DIR"] = str(cache)
        self._fresh = 0

    def check(self) -> dict:
        """The modal_tbi file each tree imports (it must be the tree's own)."""
        files = {}
        for side, tree in self.paths.items():
            out = self.run(side, "import modal_tbi; print(modal_tbi.__file__)", [], "no_numba")
            f = out[2].strip().splitlines()[-1]
            if not Path(f).resolve().is_relative_to(tree):
                raise SystemExit(f"tree {side} imports {f}, not the tree {tree}")
            files[side] = f
        return files

    def run(self, side: str, code: str, args: list[str], variant: str) -> tuple[float, float, str]:
        """One fresh process: (wall seconds, CPU seconds (user + system, all threads), stdout)."""
        env = dict(self.env[side])
        if variant == "numba_cold":  # an empty numba cache: the kernels compile
            self._fresh += 1
            env["NUMBA_CACHE_DIR"] = str(self.scratch / f"numba-cold-{self._fresh}")
        prologue = HIDE_NUMBA if variant == "no_numba" else ""
        cmd = [sys.executable, "-c", prologue + code, *args]
        c0, t0 = _children_cpu(), time.perf_counter()
        r = subprocess.run(cmd, env=env, cwd=self.scratch, capture_output=True, text=True)
        dt, cpu = time.perf_counter() - t0, _children_cpu() - c0
        if r.returncode != 0:
            raise SystemExit(f"{side}: {' '.join(args) or code} failed: {r.stderr[-1500:]}")
        return dt, cpu, r.stdout


def _children_cpu() -> float:
    """CPU seconds of the finished child processes so far (less sensitive to other load than
    the wall time; threads add up)."""
    try:
        import resource
    except ImportError:  # pragma: no cover - not on every platform
        return float("nan")
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def _stats(times: list[float], cpu: list[float]) -> dict:
    return {
        "best_s": min(times),
        "median_s": statistics.median(times),
        "times_s": times,
        "cpu_best_s": min(cpu),
        "cpu_median_s": statistics.median(cpu),
    }


def measure(trees: Trees, case: str, code: str, args: list[str], variant: str, runs: int) -> dict:
    """Alternating A/B fresh processes of one case and variant (after one untimed each)."""
    if variant != "numba_cold":
        for side in ("a", "b"):
            trees.run(side, code, args, variant)  # fills the byte code and numba caches
    times, cpu = {"a": [], "b": []}, {"a": [], "b": []}
    outputs = {}
    for r in range(runs):
        for side in ("a", "b"):
            dt, c, outputs[side] = trees.run(side, code, args, variant)
            times[side].append(dt)
            cpu[side].append(c)
            log(f"{case} {variant} run {r + 1} {side}: {dt:.3f} s (CPU {c:.3f} s)")
    a, b = _stats(times["a"], cpu["a"]), _stats(times["b"], cpu["b"])
    return {
        "a": a,
        "b": b,
        "ratio_b_over_a": b["best_s"] / a["best_s"],
        "same_output": outputs["a"] == outputs["b"],
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("--a", default=str(REPO), help="tree A (default: this checkout)")
    ap.add_argument("--b", default=str(REPO), help="tree B (default: this checkout)")
    ap.add_argument("--runs", type=int, default=7, help="timed processes per tree and variant")
    ap.add_argument(
        "--cases", default="import,import_api,help,main_job", help=f"of {','.join(CASES)}"
    )
    ap.add_argument("--cold", action="store_true", help="also the sweeps with an empty numba cache")
    ap.add_argument("--cold-runs", type=int, default=2, help="runs per tree of the cold variant")
    ap.add_argument("--tiny", action="store_true", help="one run, import and a small sweep (CI)")
    ap.add_argument("--out", help="also write the JSON document to this file")
    a = ap.parse_args(argv)
    cases = TINY_CASES if a.tiny else {c: CASES[c] for c in a.cases.split(",")}
    runs = 1 if a.tiny else a.runs
    numba = _numba_version()
    variants = ["numba", "no_numba"] if numba else ["no_numba"]
    scratch = Path(tempfile.mkdtemp(prefix="bench_startup_"))
    try:
        trees = Trees(a.a, a.b, scratch, own_numba_cache=not a.tiny)
        doc = {
            "a": trees.paths["a"],
            "b": trees.paths["b"],
            "modules": trees.check(),
            "runs": runs,
            "tiny": a.tiny,
            "cpus": os.cpu_count(),
            "python": sys.version.split()[0],
            "numba": numba,
            "load_start": loadavg(),
            "cases": {},
        }
        for case, (code, args) in cases.items():
            doc["cases"][case] = {"argv": args, "variants": {}}
            extra = ["numba_cold"] if a.cold and numba and case in SWEEPS else []
            for variant in variants + extra:
                n = a.cold_runs if variant == "numba_cold" else runs
                doc["cases"][case]["variants"][variant] = measure(
                    trees, case, code, args, variant, n
                )
        doc["load_end"] = loadavg()
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    emit(doc, a.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
