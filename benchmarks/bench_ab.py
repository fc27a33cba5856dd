#!/usr/bin/env python
"""A/B timing of two source trees of modal_tbi, side by side in one run.

Usage::

    python benchmarks/bench_ab.py --a OLD_TREE --b NEW_TREE [--rounds 3] [--out FILE.json]

A tree is a checkout whose ``modal_tbi/`` is imported (``PYTHONPATH=TREE``; e.g. a
``git worktree add /tmp/old <commit>``).  Each case runs in a fresh process per tree, the trees
alternating A, B, A, B, ... for ``--rounds`` rounds, so that both see the same machine load;
the case's own timer starts after the imports and the first (cold) call.  Prints ONE JSON
document: per case the best and median seconds of each tree, ``ratio_b_over_a`` of the bests,
the number the case computed in each tree (they must agree: same physics), and the load
average before and after.

Cases (the three figures of the project's benchmarks):

* ``hslm_a_envelope``: ``sweep("erri-d214-10m", "HSLM-A", 140:420:1 km/h)`` (MF, EN modes);
* ``rb2_ice2_sweep``: ``sweep("erri-d214-10m", "ICE2", 150:350:1 km/h, models=("RB2",))``;
* ``damping_curve``: ``damping_curve`` over 6 simply supported spans (ICE 2, SIM,
  150:350:2 km/h, serial), the inner loop of the curve benchmark.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import loadavg, log  # noqa: E402

CASES = {
    "hslm_a_envelope": """
import numpy as np, modal_tbi as mt
v = np.arange(140, 421, 1.0) / 3.6
def run():
    return mt.sweep("erri-d214-10m", "HSLM-A", v).peak()
""",
    "hslm_a_three_points_orrvik": """
import numpy as np, modal_tbi as mt
v = np.arange(140, 421, 1.0) / 3.6
def run():
    return mt.sweep("orrvik", "HSLM-A", v, points=[3.8, 7.6, 11.4]).peak()
""",
    "rb2_ice2_sweep": """
import numpy as np, modal_tbi as mt
v = np.arange(150, 351, 1.0) / 3.6
def run():
    return mt.sweep("erri-d214-10m", "ICE2", v, models=("RB2",)).peak("RB2")
""",
    "damping_curve": """
import numpy as np
try:
    from modal_tbi.studies.damping_curve import bridge_family, damping_curve
except ImportError:
    from modal_tbi.curve import bridge_family, damping_curve
fam = bridge_family([8.0, 12.0, 16.0], 2, [15000.0], "prestressed-concrete")
v = np.arange(150, 351, 2.0) / 3.6
def run():
    res = damping_curve(fam, trains=["ICE2"], model="SIM", speeds=v, executor="serial", progress=False)
    return sum(r["delta_zeta_percent"] or 0.0 for r in res.rows)
""",
}

RUNNER = """
import json, sys, time, warnings
warnings.simplefilter("ignore")
import modal_tbi
{case}
value = run()  # cold call: caches and first-call costs
t0 = time.perf_counter(); value = run(); dt = time.perf_counter() - t0
print(json.dumps({{"t": dt, "value": float(value), "file": modal_tbi.__file__}}))
"""


def one(tree: str, case: str) -> dict:
    env = {**os.environ, "PYTHONPATH": tree}
    code = RUNNER.format(case=CASES[case])
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, cwd=tree, capture_output=True, text=True, check=True
    )
    res = json.loads(out.stdout.strip().splitlines()[-1])
    if not Path(res["file"]).resolve().is_relative_to(Path(tree).resolve()):
        raise SystemExit(f"{case}: imported {res['file']}, not the tree {tree}")
    return res


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("--a", required=True, help="tree A (e.g. the code before a change)")
    ap.add_argument("--b", required=True, help="tree B (e.g. the code after it)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--out")
    a = ap.parse_args(argv)
    doc = {"a": a.a, "b": a.b, "rounds": a.rounds, "load_start": loadavg(), "cases": {}}
    for case in a.cases.split(","):
        times = {"a": [], "b": []}
        values, files = {}, {}
        for r in range(a.rounds):
            for side, tree in (("a", a.a), ("b", a.b)):
                res = one(tree, case)
                times[side].append(res["t"])
                values[side], files[side] = res["value"], res["file"]
                log(f"{case} round {r + 1} {side}: {res['t']:.3f} s")
        best = {s: min(t) for s, t in times.items()}
        doc["cases"][case] = {
            "a_best_s": best["a"],
            "b_best_s": best["b"],
            "a_median_s": statistics.median(times["a"]),
            "b_median_s": statistics.median(times["b"]),
            "ratio_b_over_a": best["b"] / best["a"],
            "value_a": values["a"],
            "value_b": values["b"],
            "same_value": values["a"] == values["b"],
            "module_a": files["a"],
            "module_b": files["b"],
        }
    doc["load_end"] = loadavg()
    text = json.dumps(doc, indent=2)
    print(text)
    if a.out:
        Path(a.out).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
