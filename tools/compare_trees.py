#!/usr/bin/env python
"""Bit-for-bit comparison of the numbers two source trees of modal_tbi compute.

Usage::

    python tools/compare_trees.py --a OLD_TREE --b NEW_TREE [--cases NAME,...] [--keep DIR]

A tree is a checkout whose ``modal_tbi/`` is imported (``PYTHONPATH=TREE``; e.g. ``git worktree
add /tmp/old <commit>``).  Each case is one command-line call with ``--json`` (or ``--out
FILE.json``), run in a fresh process per tree; the two JSON documents are compared number by
number with ``==`` (no tolerance: a refactoring must not change a bit), after dropping what is
not a computed number (version, command line, wall times) and mapping keys and flags renamed
between the trees (`RENAMED_FLAGS`, `RENAMED_KEYS`: written here, where the renames are).

Prints ONE JSON document: per case ``"same"``, the first differences (path, a, b) and the
seconds per tree.  Exit code 1 when any case differs or fails.

The cases cover the reference cases of the project's regression runs (MF sweeps of the
catalogue, interaction sweeps and runs, Delta zeta fits) and the wave-2 surfaces (design check,
freight, continuous beams, series, modal tables, rail path, profiles, contact springs, Monte
Carlo, the batch studies, screening).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: flag renames from tree A (before) to tree B (after); applied to B's command lines
RENAMED_FLAGS: dict[str, str] = {"--zeta-add": "--delta-zeta"}
#: JSON key renames from A to B; applied to A's documents before the comparison
RENAMED_KEYS: dict[str, str] = {
    "zeta_add_percent": "delta_zeta_percent",
    "zeta_add": "delta_zeta",
    "phi2": "phi_double_prime",
    "phi2_weight": "phi_double_prime_weight",
    "phi2_check": "phi_double_prime_check",
}
#: keys that are not computed numbers (dropped wherever they occur)
VOLATILE = {"version", "command", "wall_time_s", "elapsed_s", "seconds"}

_DESIGN = """
bridge = "erri-d214-10m"
train = "ICE2"
speeds_kmh = "250:330:4"
response = "acceleration"
model = "MF"
workers = 1
[[factor]]
name = "EI"
parameter = "EI"
relative = 0.2
[[factor]]
name = "mass"
parameter = "mass_per_length"
relative = 0.1
[[factor]]
name = "model"
parameter = "model"
low = "MF"
high = "SIM"
"""

#: name -> command-line arguments (after ``modal-tbi``); ``{tmp}`` is a scratch folder
CASES: dict[str, list[str]] = {
    "modes-ava": ["modes", "ava"],
    "sweep-hslm-a": ["sweep", "erri-d214-10m", "HSLM-A", "--speeds", "140:420:1"],
    "sweep-orrvik-zeta": ["sweep", "orrvik", "ICE2", "--speeds", "150:350:1", "--zeta-add", "0.5"],
    "sweep-deck-max": [
        "sweep",
        "erri-d214-10m",
        "HSLM-A",
        "--speeds",
        "140:420:2",
        "--points",
        "2.5,5",
        "--deck-max",
    ],
    "sweep-tbi-refine": [
        "sweep",
        "erri-d214-10m",
        "ICE2",
        "--speeds",
        "150:350:5",
        "--models",
        "MF,SIM,RB2",
        "--refine",
    ],
    "run-rb2": ["run", "erri-d214-10m", "ICE2", "--speed", "250", "--model", "RB2"],
    "run-sim-ivp": [
        "run",
        "erri-d214-10m",
        "ICE2",
        "--speed",
        "300",
        "--model",
        "SIM",
        "--method",
        "ivp",
    ],
    "run-mf-portal": ["run", "ava", "ICE2", "--speed", "220", "--deck-max"],
    "fit-damping": [
        "fit-damping",
        "erri-d214-10m",
        "ICE2",
        "--model",
        "SIM",
        "--speeds",
        "150:350:2",
    ],
    "freight": [
        "sweep",
        "erri-d214-10m",
        "freight:E4,10,TRAXX-F140AC",
        "--speeds",
        "40:160:2",
        "--models",
        "MF,QC,RB1",
    ],
    "continuous": ["sweep", "sbd-three-span", "HSLM-A", "--speeds", "140:420:2"],
    "series": ["sweep", "series-3x10m", "ICE2", "--speeds", "150:350:2", "--models", "MF,SIM"],
    "modal-table": ["sweep", "ava-fe", "ICE2", "--speeds", "150:350:2"],
    "rail-path": [
        "sweep",
        "erri-d214-10m",
        "ICE2",
        "--speeds",
        "280:320:5",
        "--models",
        "SIM",
        "--rail-bending",
        "--contact-stiffness",
        "1.5e9",
    ],
    "profile": [
        "sweep",
        "erri-d214-10m",
        "ICE2",
        "--speeds",
        "280:320:5",
        "--models",
        "SIM",
        "--profile",
        "dip-2mm-2m",
    ],
    "approach-portal": [
        "sweep",
        "orrvik",
        "ICE2",
        "--speeds",
        "200:260:5",
        "--models",
        "MF,SIM",
        "--approach-length",
        "0",
    ],
    "monte-carlo": [
        "monte-carlo",
        "erri-d214-10m",
        "ICE2",
        "--speeds",
        "280:300:10",
        "--realisations",
        "3",
        "--model",
        "SIM",
        "--workers",
        "1",
        "--quiet",
    ],
    "check-erri": ["check", "erri-d214-10m", "--line-speed", "300"],
    "check-bryngean": ["check", "bryngean", "--line-speed", "250"],
    "check-orrvik-tbi": [
        "check",
        "orrvik",
        "--line-speed",
        "250",
        "--trains",
        "ICE2",
        "--tbi",
        "SIM",
        "--speed-step",
        "4",
    ],
    "check-low-speed": [
        "check",
        "erri-d214-10m",
        "--line-speed",
        "160",
        "--force-dynamic",
        "--mass-factors",
        "0.9,1.1",
        "--sections",
        "2.5,5",
    ],
    "damping-curve": [
        "damping-curve",
        "--spans",
        "10:20:5",
        "--frequencies",
        "1",
        "--masses",
        "10000",
        "--speeds",
        "150:350:5",
        "--workers",
        "1",
        "--quiet",
    ],
    "span-sweep": [
        "span-sweep",
        "--spans",
        "10:20:5",
        "--speeds",
        "150:350:5",
        "--workers",
        "1",
        "--quiet",
    ],
    "screen": ["screen", "{tmp}/design.toml", "--quiet"],
}


def _normalise(doc, key_map: dict[str, str]):
    """`doc` with volatile keys dropped and renamed keys mapped (recursively)."""
    if isinstance(doc, dict):
        return {
            key_map.get(k, k): _normalise(v, key_map) for k, v in doc.items() if k not in VOLATILE
        }
    if isinstance(doc, list):
        return [_normalise(v, key_map) for v in doc]
    return doc


def _diff(a, b, path: str, out: list, limit: int = 8) -> None:
    """Append (path, a, b) of every difference between `a` and `b` to `out` (first `limit`)."""
    if len(out) >= limit:
        return
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append((f"{path}/{k}", a.get(k, "<missing>"), b.get(k, "<missing>")))
            else:
                _diff(a[k], b[k], f"{path}/{k}", out, limit)
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _diff(x, y, f"{path}[{i}]", out, limit)
    elif a != b and not (a != a and b != b):  # NaN == NaN here
        out.append((path, a, b))


def _run(tree: str, args: list[str], tmp: str) -> tuple[object, float, str]:
    """One case in a fresh process of `tree`: (JSON document or None, seconds, stderr tail)."""
    out = Path(tmp) / f"out-{os.getpid()}-{time.monotonic_ns()}.json"
    args = [a.replace("{tmp}", tmp) for a in args]
    cmd = [sys.executable, "-m", "modal_tbi", *args]
    if args[0] in ("modes",):
        cmd.append("--json")
    else:
        cmd += ["--out", str(out)] if args[0] in ("check", "fit-damping") else ["--json"]
    env = {**os.environ, "PYTHONPATH": tree, "PYTHONHASHSEED": "0"}
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=tmp)
    dt = time.perf_counter() - t0
    if p.returncode not in (0,):
        return None, dt, p.stderr.strip()[-400:]
    text = out.read_text() if out.exists() else p.stdout
    return json.loads(text), dt, ""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--a", required=True, help="tree before")
    ap.add_argument("--b", required=True, help="tree after")
    ap.add_argument("--cases", help="comma-separated case names (default: all)")
    ns = ap.parse_args(argv)
    names = ns.cases.split(",") if ns.cases else list(CASES)
    report, ok = {}, True
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "design.toml").write_text(_DESIGN)
        for name in names:
            args_a = CASES[name]
            args_b = [RENAMED_FLAGS.get(x, x) for x in args_a]
            doc_a, ta, err_a = _run(ns.a, args_a, tmp)
            doc_b, tb, err_b = _run(ns.b, args_b, tmp)
            diffs: list = []
            if doc_a is None or doc_b is None:
                same = False
            else:
                _diff(_normalise(doc_a, RENAMED_KEYS), _normalise(doc_b, {}), "", diffs)
                same = not diffs
            ok &= same
            report[name] = {
                "same": same,
                "differences": [list(d) for d in diffs],
                "seconds": [round(ta, 2), round(tb, 2)],
                **({"error_a": err_a} if err_a else {}),
                **({"error_b": err_b} if err_b else {}),
            }
            print(f"{name}: {'same' if same else 'DIFFERENT'}", file=sys.stderr, flush=True)
    print(json.dumps({"a": ns.a, "b": ns.b, "all_same": ok, "cases": report}, indent=2))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
