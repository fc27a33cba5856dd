"""Run the campaign outside pytest and print the outcome table.

    python tests/campaign/run.py --seed 13 --n 400 --mode subprocess [--tree /tmp/old13]
    python tests/campaign/run.py --seed 13 --n 400 --mode inprocess --jsonl results.jsonl

With --tree, each case runs as `PYTHONPATH=TREE python -m modal_tbi ...` from TREE, and cases
using a flag that tree's parser lacks are counted as `usage-new-flag`.
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from campaign import execute, grammar  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--n", type=int, default=400)
    ap.add_argument("--first", type=int, default=0)
    ap.add_argument("--mode", choices=["inprocess", "subprocess"], default="subprocess")
    ap.add_argument("--tree", default=None)
    ap.add_argument("--timeout", type=float, default=execute.TIMEOUT)
    ap.add_argument("--jsonl", default=None)
    ap.add_argument("--only", default=None, help="comma-separated case numbers")
    a = ap.parse_args(argv)
    cases = grammar.generate(a.seed, a.first + a.n)[a.first :]
    if a.only:
        keep = {int(x) for x in a.only.split(",")}
        cases = [c for c in grammar.generate(a.seed, max(keep) + 1) if c.id in keep]
    old_options = execute.parser_options(a.tree) if a.tree else None
    fh = open(a.jsonl, "w") if a.jsonl else None
    counts = collections.Counter()
    t0 = time.time()
    with tempfile.TemporaryDirectory(prefix="modal-tbi-campaign-") as tmp:
        root = Path(tmp)
        inp = execute.write_inputs(root)
        for case in cases:
            if a.mode == "inprocess":
                o = execute.run_inprocess(case, root, inp, a.timeout)
            else:
                o = execute.run_subprocess(case, root, inp, a.tree, a.timeout, old_options)
            counts[o.outcome] += 1
            rec = dataclasses.asdict(o) | {"argv": case.argv, "tags": case.tags}
            if fh:
                fh.write(json.dumps(rec) + "\n")
                fh.flush()
            if o.outcome not in ("ok", "input-error", "usage-new-flag"):
                short = [x if len(x) < 80 else x[:60] + f"...({len(x)})" for x in case.argv]
                print(
                    f"[{o.outcome}] #{case.id} {short} -> {[e[:300] for e in o.err_lines[:2]]}",
                    flush=True,
                )
    print(f"{len(cases)} cases in {time.time() - t0:.0f} s:", dict(sorted(counts.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
