"""The task runner of the studies: local processes, serial, any executor or a dask cluster,
with a JSON-lines checkpoint so that an interrupted batch resumes where it stopped.
"""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Callable, Iterable
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from ..errors import MissingDependencyError

__all__ = ["run_tasks"]


def _progress(total: int, enabled: bool | None):
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - optional
        return None
    return tqdm(total=total, file=sys.stderr, unit="analysis")


def run_tasks(
    tasks: list[dict[str, Any]],
    func: Callable[[dict[str, Any]], dict[str, Any]],
    *,
    executor: Executor | str | None = None,
    workers: int | None = None,
    checkpoint: str | Path | None = None,
    progress: bool | None = None,
) -> list[dict[str, Any]]:
    """Run `func` over `tasks` (each with a unique ``key``), resuming from `checkpoint`.

    `executor`: None (local processes, `workers` of them), ``"serial"``, a dask scheduler
    address ``"tcp://..."`` (needs the ``dist`` extra), or any `concurrent.futures.Executor`.
    Finished rows are appended to the JSON-lines `checkpoint` as they arrive; rows already in
    it are not recomputed.
    """
    done: dict[str, dict[str, Any]] = {}
    ck = Path(checkpoint) if checkpoint else None
    if ck and ck.exists():
        for line in ck.read_text().splitlines():
            if line.strip():
                row = json.loads(line)
                done[row["key"]] = row
    todo = [t for t in tasks if t["key"] not in done]
    bar = _progress(len(todo), progress)
    fh = ck.open("a") if ck else None
    own = None
    try:
        if executor == "serial" or (executor is None and (workers or 0) == 1):
            results: Iterable = (func(t) for t in todo)
        else:
            if isinstance(executor, str):
                own = _dask_executor(executor)
                ex = own
            elif executor is None:
                import multiprocessing as mp

                n = workers or min(4, os.cpu_count() or 1)
                own = ProcessPoolExecutor(max_workers=n, mp_context=mp.get_context("fork"))
                ex = own
            else:
                ex = executor
            futures = [ex.submit(func, t) for t in todo]
            results = (f.result() for f in as_completed(futures))
        for row in results:
            done[row["key"]] = row
            if fh:
                fh.write(json.dumps(row, default=float) + "\n")
                fh.flush()
            if bar is not None:
                bar.update(1)
    finally:
        if fh:
            fh.close()
        if bar is not None:
            bar.close()
        if own is not None:
            own.shutdown()
    return [done[t["key"]] for t in tasks]


def _dask_executor(address: str):
    try:
        from distributed import Client
    except ImportError:
        raise MissingDependencyError(
            f"scheduler={address!r} needs dask.distributed: pip install 'modal-tbi[dist]'"
        ) from None
    client = Client(address)

    class _Exec:
        def __init__(self, c):
            self.c = c
            self.ex = c.get_executor()

        def submit(self, fn, *a, **k):
            return self.ex.submit(fn, *a, **k)

        def shutdown(self):
            self.ex.shutdown()
            self.c.close()

    return _Exec(client)
