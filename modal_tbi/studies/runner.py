"""The task runner of the studies: local processes, serial, any executor or a dask cluster,
with a JSON-lines checkpoint so that an interrupted batch resumes where it stopped.

Checkpoint rules (issue 13):

- **Key = digest of the inputs.** A row is reused only when its ``key`` equals the task's;
  the studies build the key with `task_key`: the SHA-256 of the canonical JSON of the whole
  task (bridge, train, model, criterion, the speed list itself, mode rule, ...) and of the
  package version.  A run resumed with other options therefore recomputes; rows of other
  inputs found in the checkpoint are ignored (a `CheckpointWarning` says how many).
- **Damaged lines.** Rows are appended one line at a time, so a kill can leave only the last
  line incomplete (no final newline): that line is dropped from the file with a
  `CheckpointWarning` and its task recomputed.  Any other unreadable line (a corrupt middle
  line, a last line that is complete but not a row) is a `DataFileError` naming the file and
  the line: delete that line (or the file) and rerun.
- **One run per checkpoint.** The run holds ``<checkpoint>.lock`` (created with
  ``O_CREAT | O_EXCL``, the pid inside, an advisory ``flock`` on it while the run lasts); a
  second run on the same checkpoint is refused with a one-line `InvalidModelError`.  A lock
  left by a dead process (pid gone, no flock held) is taken over with a warning.
- **Interrupts.** On Ctrl-C (or any error) the parent cancels the pending tasks, terminates
  its worker processes at once, keeps the rows already written and re-raises.  Its workers
  ignore SIGINT and die with the parent (``PR_SET_PDEATHSIG`` on Linux, a watchdog thread
  elsewhere), so a killed batch leaves no orphan processes.
"""

from __future__ import annotations

import builtins
import contextlib
import dataclasses
import hashlib
import json
import os
import re
import signal
import sys
import threading
import warnings
from collections.abc import Callable, Iterable
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from functools import partial
from pathlib import Path
from typing import Any

from .._version import __version__
from ..errors import (
    DataFileError,
    InvalidModelError,
    MissingDependencyError,
    SolverError,
    bad_value,
)

__all__ = [
    "CheckpointWarning",
    "data_digest",
    "gathered_warnings",
    "reissue_warnings",
    "run_tasks",
    "task_key",
]


class CheckpointWarning(UserWarning):
    """A checkpoint line was dropped or ignored (truncated last line, rows of other inputs)."""


def _plain(obj: Any) -> Any:
    """JSON fallback: numpy scalars and arrays to Python numbers and lists, dataclasses (a
    `Train`, ...) to dicts, paths to strings."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return dataclasses.asdict(obj)
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if hasattr(obj, "tolist"):
        return obj.tolist()
    if hasattr(obj, "item"):
        return obj.item()
    raise TypeError(f"{type(obj).__name__} is not JSON-serialisable")


def task_key(task: dict[str, Any]) -> str:
    """SHA-256 (hex) of the canonical JSON of `task` (its ``key`` left out) and the version.

    Canonical: sorted keys, no spaces, floats by their shortest repr (exact), numpy values as
    Python ones.  Any input that changes a row must be in the task, so that it changes the key.
    """
    body = {k: v for k, v in task.items() if k != "key"}
    text = json.dumps(
        {"modal_tbi": __version__, "task": body},
        sort_keys=True,
        separators=(",", ":"),
        default=_plain,
    )
    return hashlib.sha256(text.encode()).hexdigest()


def data_digest(obj: Any) -> str:
    """SHA-256 of the canonical JSON of `obj` (e.g. a loaded `Train`: a train file edited
    between two runs changes it, where its name or path would not)."""
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=_plain)
    return hashlib.sha256(text.encode()).hexdigest()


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


# --- the lock ------------------------------------------------------------------------------


def _pid_alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:  # a zombie (dead, not yet reaped) holds nothing
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rpartition(")")[2].split()[0] not in ("Z", "X")
    except (OSError, IndexError):
        return True


def _read_pid(fd: int) -> int | None:
    os.lseek(fd, 0, os.SEEK_SET)
    text = os.read(fd, 64).decode(errors="replace").strip()
    try:
        return int(text.split()[0])
    except (ValueError, IndexError):
        return None


def _flock(fd: int) -> bool:
    """Try an exclusive advisory lock on `fd` (True if held, or if flock does not exist)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: the pid alone decides
        return True
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    return True


class _Lock:
    """``<checkpoint>.lock``: exclusive for one run (see the module docstring)."""

    def __init__(self, checkpoint: Path):
        self.checkpoint = checkpoint
        self.path = checkpoint.with_name(checkpoint.name + ".lock")
        self.fd: int | None = None

    def _busy(self, pid: int | None) -> InvalidModelError:
        who = f"pid {pid}" if pid else "another process"
        if pid and not _pid_alive(pid):
            who = f"leftover worker processes of the dead run pid {pid}"
        return bad_value(
            "checkpoint",
            str(self.checkpoint),
            f"another run ({who}) is using it (lock file {self.path}): wait for it to finish, "
            "or write to another output; delete the lock file only if no such run exists",
        )

    def acquire(self) -> None:
        for _ in range(5):
            created = True
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_RDWR, 0o644)
            except FileExistsError:
                created = False
                try:
                    fd = os.open(self.path, os.O_RDWR)
                except FileNotFoundError:  # released meanwhile: try again
                    continue
                except OSError as exc:
                    raise bad_value(
                        "checkpoint",
                        str(self.checkpoint),
                        f"cannot open its lock file {self.path} ({exc.strerror}): another "
                        "user's run may hold it; write to another output",
                    ) from None
            except OSError as exc:
                raise bad_value(
                    "checkpoint",
                    str(self.checkpoint),
                    f"cannot create the lock file {self.path} ({exc.strerror}): "
                    "write to a folder you can write to",
                ) from None
            if not _flock(fd):
                pid = _read_pid(fd)
                os.close(fd)
                raise self._busy(pid)
            try:  # the file may have been released and replaced while we opened it
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if not same:
                os.close(fd)
                continue
            if not created:
                pid = _read_pid(fd)
                if pid is not None and pid != os.getpid() and _pid_alive(pid):
                    os.close(fd)
                    raise self._busy(pid)
                warnings.warn(
                    f"checkpoint {self.checkpoint}: taking over the stale lock {self.path} "
                    f"of pid {pid} (no longer running)",
                    CheckpointWarning,
                    stacklevel=3,
                )
            os.ftruncate(fd, 0)
            os.lseek(fd, 0, os.SEEK_SET)
            os.write(fd, f"{os.getpid()}\n".encode())
            self.fd = fd
            return
        raise self._busy(None)

    def release(self) -> None:
        if self.fd is None:
            return
        try:
            os.unlink(self.path)
        except FileNotFoundError:
            pass
        os.close(self.fd)
        self.fd = None


# --- the checkpoint ------------------------------------------------------------------------


def _damaged(ck: Path, lineno: int, what: str) -> DataFileError:
    return DataFileError(
        f"checkpoint {ck}, line {lineno}: {what}; delete that line (or the whole file, to "
        "start over) and rerun"
    )


def _read_checkpoint(ck: Path) -> dict[str, dict[str, Any]]:
    """The rows of `ck` by key; a truncated last line is cut off the file (with a warning)."""
    done: dict[str, dict[str, Any]] = {}
    if not ck.exists():
        return done
    try:
        data = ck.read_bytes()
    except OSError as exc:
        raise DataFileError(
            f"checkpoint {ck} cannot be read ({exc.strerror}): give a readable file, or delete "
            "it to start over"
        ) from None
    lines = data.split(b"\n")
    complete = data.endswith(b"\n") or not data
    offset = 0
    for i, raw in enumerate(lines, start=1):
        last = i == len(lines) - (1 if complete else 0)
        if i == len(lines) and complete:
            break
        start, offset = offset, offset + len(raw) + 1
        if not raw.strip():
            continue
        try:
            row = json.loads(raw.decode("utf-8"))
            ok = isinstance(row, dict) and isinstance(row.get("key"), str)
        except (UnicodeDecodeError, ValueError):
            ok = False
        if ok:
            done[row["key"]] = row
            continue
        if last and not complete:  # the normal result of a kill while writing
            warnings.warn(
                f"checkpoint {ck}, line {i}: truncated last line (an interrupted write) "
                "dropped; its analysis is recomputed",
                CheckpointWarning,
                stacklevel=3,
            )
            with ck.open("r+b") as fh:
                fh.truncate(start)
            return done
        raise _damaged(ck, i, "not a complete result row (the file is damaged)")
    if not complete:  # a whole row but no final newline: add it before appending
        with ck.open("ab") as fh:
            fh.write(b"\n")
    return done


# --- the workers ---------------------------------------------------------------------------


def _die_with_parent(parent: int) -> None:
    """In a worker: exit when the parent process dies."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            if libc.prctl(1, signal.SIGKILL, 0, 0, 0) == 0:  # PR_SET_PDEATHSIG
                if os.getppid() != parent:  # died before prctl took effect
                    os._exit(1)
                return
        except (OSError, AttributeError):  # pragma: no cover
            pass

    def watch():  # pragma: no cover - platforms without PR_SET_PDEATHSIG
        import time

        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _worker_init(parent: int, lock_fd: int | None) -> None:
    """Initialiser of the local worker processes: Ctrl-C is the parent's, die with it, and do
    not keep the (forked) checkpoint lock alive."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent(parent)
    if lock_fd is not None:
        try:
            os.close(lock_fd)
        except OSError:
            pass


def _stop_pool(pool: ProcessPoolExecutor, futures: list) -> None:
    """Cancel what has not started, terminate the workers now, do not wait for the queue."""
    for f in futures:
        f.cancel()
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(timeout=1.0)
        if p.is_alive():  # pragma: no cover - SIGTERM ignored
            p.kill()
            p.join(timeout=1.0)


# --- warnings of many runs ----------------------------------------------------------------

#: the row key under which `run_tasks` carries a task's warnings back (popped before return)
_WARNINGS_KEY = "_warnings"
#: the count an aggregated warning starts with ("3 trial sweeps of the fit: ", "2 of 5 runs: ")
_COUNT = re.compile(r"^(?:\d+(?: of \d+)? [a-z ]+: )+")
#: numbers in a message (a kind of warning is its text with the counts and numbers taken out)
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def _with_warnings(func: Callable[[dict[str, Any]], dict[str, Any]], task: dict[str, Any]):
    """`func(task)` with the warnings it raises recorded in the row (as [category, text])."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        row = func(task)
    if caught:
        row = {**row, _WARNINGS_KEY: [[_category_name(w.category), str(w.message)] for w in caught]}
    return row


def _category_name(category: type[Warning]) -> str:
    return category.__name__


def _category(name: str) -> type[Warning]:
    """The warning class of a recorded category name (ours, the checkpoint's or a builtin)."""
    from .. import errors

    found = getattr(errors, name, None) or globals().get(name) or getattr(builtins, name, None)
    ok = isinstance(found, type) and issubclass(found, Warning)
    return found if ok else UserWarning  # type: ignore[return-value]


def reissue_warnings(
    runs: Iterable[Iterable[tuple[str, str]]],
    what: str,
    total: int | None = None,
    stacklevel: int = 3,
) -> dict[str, int]:
    """Warn once per kind of the warnings gathered from many runs (`runs`: per run its
    (category name, text) records), with how many `what` raised it: ``"3 of 16 runs: <the
    first text>"`` (`total` known) or ``"3 trial sweeps: <...>"``; a kind is the category and
    the text with its numbers (and a leading count of an earlier gathering) taken out, and a run counts once per kind; a kind raised by one
    run of an unknown total is re-issued as it was.  Returns per category the number of runs
    that raised it (for a result's info)."""
    kinds: dict[tuple[str, str], list[str]] = {}
    counts: dict[str, int] = {}
    for records in runs:
        seen: dict[tuple[str, str], str] = {}
        for name, text in records:
            seen.setdefault((name, _NUMBER.sub("#", _COUNT.sub("", text))), text)
        for (name, kind), text in seen.items():
            kinds.setdefault((name, kind), []).append(text)
        for name in {name for name, _ in seen}:
            counts[name] = counts.get(name, 0) + 1
    for (name, _), texts in kinds.items():
        n, of = len(texts), "" if total is None else f" of {total}"
        message = texts[0] if n == 1 and total is None else f"{n}{of} {what}: {texts[0]}"
        warnings.warn(message, _category(name), stacklevel=stacklevel)
    return counts


@contextlib.contextmanager
def gathered_warnings(what: str):
    """Inside: warnings are collected; on exit each kind is issued once with its count (the
    trial sweeps of a fit: every warning counts as one of `what`; `reissue_warnings`)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        yield
    records = [[(_category_name(w.category), str(w.message))] for w in caught]
    reissue_warnings(records, what, stacklevel=4)


def run_tasks(
    tasks: list[dict[str, Any]],
    func: Callable[[dict[str, Any]], dict[str, Any]],
    *,
    executor: Executor | str | None = None,
    workers: int | None = None,
    checkpoint: str | Path | None = None,
    progress: bool | None = None,
    what: str = "runs",
) -> list[dict[str, Any]]:
    """Run `func` over `tasks` (each with a unique ``key``), resuming from `checkpoint`.

    The warnings the runs raise are gathered (in worker processes too) and issued once per
    kind with the number of `what` that raised it (`reissue_warnings`), not once per run.

    `executor`: None (local processes, `workers` of them), ``"serial"``, a dask scheduler
    address ``"tcp://..."`` (needs the ``dist`` extra), or any `concurrent.futures.Executor`.
    Finished rows are appended to the JSON-lines `checkpoint` as they arrive; rows already in
    it whose key is a task's are not recomputed (build keys with `task_key`).  Every row is
    returned as read back from JSON, so fresh and resumed rows are alike to the bit.  See the
    module docstring for damaged checkpoints, the lock and interrupts.
    """
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers < 1
    ):
        raise bad_value("workers", workers, "give a whole number of processes >= 1")
    ck = Path(checkpoint) if checkpoint else None
    lock = _Lock(ck) if ck else None
    if lock:
        lock.acquire()
    try:
        rows = _run(tasks, partial(_with_warnings, func), executor, workers, ck, lock, progress)
    finally:
        if lock:
            lock.release()
    reissue_warnings(
        ([tuple(r) for r in row.get(_WARNINGS_KEY, ())] for row in rows), what, total=len(rows)
    )
    return [{k: v for k, v in row.items() if k != _WARNINGS_KEY} for row in rows]


def _run(tasks, func, executor, workers, ck, lock, progress) -> list[dict[str, Any]]:
    done = _read_checkpoint(ck) if ck else {}
    keys = {t["key"] for t in tasks}
    stale = sum(1 for k in done if k not in keys)
    if stale:
        warnings.warn(
            f"checkpoint {ck}: {stale} row(s) were computed with other inputs (options or "
            "package version changed): ignored, those analyses are recomputed",
            CheckpointWarning,
            stacklevel=3,
        )
    todo = [t for t in tasks if t["key"] not in done]
    bar = _progress(len(todo), progress)
    fh = None  # opened with the first finished row: nothing is written if nothing is done
    own = None
    futures: list = []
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
                own = ProcessPoolExecutor(
                    max_workers=min(n, max(1, len(todo))),
                    mp_context=mp.get_context("fork"),
                    initializer=_worker_init,
                    initargs=(os.getpid(), lock.fd if lock else None),
                )
                ex = own
            else:
                ex = executor
            futures = [ex.submit(func, t) for t in todo]
            results = (f.result() for f in as_completed(futures))
        for row in results:
            line = json.dumps(row, default=_plain)
            row = json.loads(line)
            done[row["key"]] = row
            if ck and fh is None:
                fh = ck.open("ab")
            if fh:
                fh.write(line.encode() + b"\n")  # one write per row: a kill truncates one line
                fh.flush()
            if bar is not None:
                bar.update(1)
    except BaseException as exc:  # Ctrl-C or an error: stop now, keep what is written
        if isinstance(own, ProcessPoolExecutor):
            _stop_pool(own, futures)
        else:
            for f in futures:
                f.cancel()
            if own is not None:
                own.shutdown(wait=False)
        own = None
        if isinstance(exc, BrokenProcessPool):
            raise SolverError(
                "a worker process died (killed, or out of memory); the finished rows are kept"
                + (f" in {ck}: rerun to resume" if ck else "")
            ) from None
        raise
    finally:
        if fh:
            fh.close()
        if bar is not None:
            bar.close()
        if own is not None:
            own.shutdown()
    return [done[t["key"]] for t in tasks]


#: how long to wait for a dask scheduler before giving up [s]
SCHEDULER_TIMEOUT_S = 5.0


def _dask_executor(address: str):
    try:
        from distributed import Client
    except ImportError:
        raise MissingDependencyError(
            f"scheduler={address!r} needs dask.distributed: pip install 'modal-tbi[dist]'"
        ) from None
    try:
        client = Client(address, timeout=SCHEDULER_TIMEOUT_S)
    except (OSError, TimeoutError, ValueError) as exc:  # unreachable, refused, malformed
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InvalidModelError(
            f"scheduler={address!r} is invalid: cannot connect within {SCHEDULER_TIMEOUT_S:g} s "
            f"({reason}): check the address and that the scheduler is running"
        ) from None

    class _Exec:
        def __init__(self, c):
            self.c = c
            self.ex = c.get_executor()

        def submit(self, fn, *a, **k):
            return self.ex.submit(fn, *a, **k)

        def shutdown(self, wait=True):
            self.ex.shutdown(wait=wait)
            self.c.close()

    return _Exec(client)
