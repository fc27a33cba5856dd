"""The batch runner (issue 13, class 1): checkpoint keys, damaged lines, the lock, interrupts.

Cheap tasks only (no analysis): each test guards one rule of `modal_tbi.studies.runner`.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import numpy as np
import pytest

from modal_tbi.errors import DataFileError, InvalidModelError
from modal_tbi.studies import runner
from modal_tbi.studies.runner import CheckpointWarning, run_tasks, task_key

TASK = {
    "study": "t/1",
    "bridge": {"name": "B", "span_m": 10.0, "damping_percent": 1.0},
    "train": "ICE2",
    "model": "SIM",
    "criterion": "highest-peak",
    "speeds": [41.0, 42.0, 43.0],
    "n_modes": None,
}


def square(task):
    return {"key": task["key"], "x": task["x"], "y": task["x"] ** 2 / 3}


def _tasks(n):
    return [{"key": f"k{i}", "x": float(i)} for i in range(n)]


@pytest.mark.parametrize(
    "path, value",
    [
        (("bridge", "damping_percent"), 0.5),  # the bridge type
        (("bridge", "span_m"), 10.000000001),
        (("speeds",), [41.0, 42.5, 43.0]),  # same ends and count
        (("n_modes",), 2),
        (("model",), "RB2"),
        (("criterion",), "envelope"),
        (("train",), "Eurostar"),
        (("study",), "t/2"),
        (("extra_option",), 1),
    ],
)
def test_task_key_changes_with_every_input(path, value):
    """Any change of any input, however deep or small, gives another key."""
    t = json.loads(json.dumps(TASK))
    d = t
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value
    assert task_key(t) != task_key(TASK)


def test_task_key_is_canonical_and_versioned(monkeypatch):
    """Same inputs, same key: independent of dict order, of numpy vs Python numbers and of the
    task's own ``key``; another package version gives another key (a SHA-256 hex digest)."""
    k = task_key(TASK)
    assert len(k) == 64 and int(k, 16) >= 0
    shuffled = dict(reversed(list(TASK.items())))
    shuffled["speeds"] = np.array(TASK["speeds"])
    shuffled["key"] = "whatever"
    assert task_key(shuffled) == k
    monkeypatch.setattr(runner, "__version__", "9.9.9")
    assert task_key(TASK) != k


def test_resume_reuses_only_matching_rows(tmp_path):
    """Rows whose key is a task's are reused, others ignored with a warning and recomputed."""
    ck = tmp_path / "c.jsonl"
    first = run_tasks(_tasks(3), square, executor="serial", checkpoint=ck, progress=False)
    calls = []

    def counting(task):
        calls.append(task["key"])
        return square(task)

    tasks = _tasks(3)[1:] + [{"key": "new", "x": 7.0}]
    with pytest.warns(CheckpointWarning, match="1 row"):
        rows = run_tasks(tasks, counting, executor="serial", checkpoint=ck, progress=False)
    assert calls == ["new"] and rows[:2] == first[1:] and rows[2]["y"] == 49 / 3


def test_fresh_and_resumed_rows_are_identical(tmp_path):
    """Returned rows are read back from their JSON: numpy values become Python ones, and a
    resumed row equals the fresh one to the bit."""
    ck = tmp_path / "c.jsonl"

    def npy(task):
        return {"key": task["key"], "v": np.float64(1) / 3, "n": np.int64(3), "a": np.ones(2)}

    fresh = run_tasks(_tasks(1), npy, executor="serial", checkpoint=ck, progress=False)
    again = run_tasks(_tasks(1), npy, executor="serial", checkpoint=ck, progress=False)
    assert fresh == again == [{"key": "k0", "v": 1 / 3, "n": 3, "a": [1.0, 1.0]}]
    assert type(fresh[0]["v"]) is float and type(fresh[0]["n"]) is int


def test_truncated_last_line_is_cut_and_recomputed(tmp_path):
    """A last line without its newline and not a whole row (a kill while writing): dropped with
    a warning, cut off the file (so the next row does not glue onto it), recomputed."""
    ck = tmp_path / "c.jsonl"
    run_tasks(_tasks(2), square, executor="serial", checkpoint=ck, progress=False)
    text = ck.read_text()
    ck.write_text(text[: len(text) - 10])
    with pytest.warns(CheckpointWarning, match="line 2: truncated"):
        rows = run_tasks(_tasks(2), square, executor="serial", checkpoint=ck, progress=False)
    assert ck.read_text() == text and rows == [square(t) for t in _tasks(2)]


def test_whole_last_row_without_newline_is_kept(tmp_path):
    """A complete last row missing only its newline is reused, and the newline restored."""
    ck = tmp_path / "c.jsonl"
    run_tasks(_tasks(1), square, executor="serial", checkpoint=ck, progress=False)
    ck.write_text(ck.read_text().rstrip("\n"))
    rows = run_tasks(_tasks(2), square, executor="serial", checkpoint=ck, progress=False)
    assert [json.loads(s)["key"] for s in ck.read_text().splitlines()] == ["k0", "k1"]
    assert rows == [square(t) for t in _tasks(2)]


@pytest.mark.parametrize(
    "text, line",
    [
        ('{"key": "k0", "x"\n{"key": "k1", "x": 1.0, "y": 0.3}\n', 1),
        ('{"key": "k0", "x": 0.0, "y": 0.0}\n[1, 2]\n', 2),  # whole line, not a row
        ('{"key": "k0", "x": 0.0, "y": 0.0}\n{"x": 1}\n{"key": "k1"', 2),  # no key
        (b'\xff\xfe{"key": "k0"}\n', 1),  # not UTF-8
    ],
)
def test_damaged_line_is_a_one_line_error(tmp_path, text, line):
    """Any damaged line but a truncated last one: DataFileError naming the file, the line and
    the fix; the file is left as it was and nothing is computed."""
    ck = tmp_path / "c.jsonl"
    (ck.write_bytes if isinstance(text, bytes) else ck.write_text)(text)
    before = ck.read_bytes()

    def boom(task):
        raise AssertionError("computed despite a damaged checkpoint")

    with pytest.raises(DataFileError) as ei:
        run_tasks(_tasks(2), boom, executor="serial", checkpoint=ck, progress=False)
    msg = str(ei.value)
    assert "\n" not in msg and f"{ck}, line {line}:" in msg and "delete that line" in msg
    assert ck.read_bytes() == before


def _lockfile(ck):
    return ck.with_name(ck.name + ".lock")


def test_lock_refuses_a_live_holder_and_is_released(tmp_path):
    """A lock held by a live run (here: a pid that exists) refuses the second run with a
    one-line error naming the pid; after a normal run no lock file remains."""
    ck = tmp_path / "c.jsonl"
    run_tasks(_tasks(1), square, executor="serial", checkpoint=ck, progress=False)
    assert not _lockfile(ck).exists()
    _lockfile(ck).write_text(f"{os.getppid()}\n")
    with pytest.raises(InvalidModelError) as ei:
        run_tasks(_tasks(1), square, executor="serial", checkpoint=ck, progress=False)
    msg = str(ei.value)
    assert "\n" not in msg and f"pid {os.getppid()}" in msg and "another run" in msg
    assert _lockfile(ck).read_text() == f"{os.getppid()}\n"  # not stolen


def test_lock_held_in_another_process_is_exclusive(tmp_path):
    """While another process holds the lock (flock + its pid), the run is refused; once that
    process is dead, its stale lock is taken over with a warning."""
    ck = tmp_path / "c.jsonl"
    code = (
        "import sys, time\nfrom pathlib import Path\nfrom modal_tbi.studies.runner import _Lock\n"
        "lk = _Lock(Path(sys.argv[1])); lk.acquire(); print('held', flush=True); time.sleep(60)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code, str(ck)], stdout=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "held"
        with pytest.raises(InvalidModelError, match=f"pid {p.pid}"):
            run_tasks(_tasks(1), square, executor="serial", checkpoint=ck, progress=False)
    finally:
        p.kill()
        p.wait(10)
    with pytest.warns(CheckpointWarning, match=f"stale lock .* pid {p.pid}"):
        rows = run_tasks(_tasks(1), square, executor="serial", checkpoint=ck, progress=False)
    assert rows == [square(_tasks(1)[0])] and not _lockfile(ck).exists()


def interrupt_at_2(task):
    if task["x"] == 2.0:
        raise KeyboardInterrupt
    return square(task)


def test_ctrl_c_serial_keeps_the_rows_written(tmp_path):
    """Ctrl-C during task 3 of 4 (serial): re-raised, rows 1-2 kept in the checkpoint, the lock
    released; the resume computes only the rest."""
    ck = tmp_path / "c.jsonl"
    with pytest.raises(KeyboardInterrupt):
        run_tasks(_tasks(4), interrupt_at_2, executor="serial", checkpoint=ck, progress=False)
    assert len(ck.read_text().splitlines()) == 2 and not _lockfile(ck).exists()
    calls = []
    run_tasks(
        _tasks(4),
        lambda t: calls.append(t["key"]) or square(t),
        executor="serial",
        checkpoint=ck,
        progress=False,
    )
    assert calls == ["k2", "k3"]


def fail_fast_or_sleep(task):
    if task["x"] == 0.0:
        raise ValueError("boom")
    time.sleep(20)
    return square(task)


def test_error_in_a_worker_stops_the_pool_at_once(tmp_path):
    """A task failing in a worker process: the error reaches the caller within ~2 s, the queued
    and running tasks (20 s each) are not waited for, no worker is left."""
    t0 = time.monotonic()
    with pytest.raises(ValueError, match="boom"):
        run_tasks(
            _tasks(6), fail_fast_or_sleep, workers=2, checkpoint=tmp_path / "c", progress=False
        )
    assert time.monotonic() - t0 < 3.0
    import multiprocessing as mp

    assert _wait(lambda: not mp.active_children(), 2.0)


def _wait(cond, timeout):
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end and not cond():
        time.sleep(0.02)
    return cond()


@pytest.mark.parametrize("workers", [0, -1, 1.5, True])
def test_bad_worker_count_is_one_line(workers):
    with pytest.raises(InvalidModelError, match="workers="):
        run_tasks(_tasks(1), square, workers=workers, progress=False)


def test_unreachable_scheduler_is_one_line_input_error(monkeypatch):
    """A dask scheduler that does not answer gives one line naming the address and the fix
    within the timeout (it used to wait 30 s and end in a traceback)."""
    import time

    import pytest

    pytest.importorskip("distributed")
    from modal_tbi.errors import InvalidModelError
    from modal_tbi.studies import runner

    monkeypatch.setattr(runner, "SCHEDULER_TIMEOUT_S", 1.0)
    t0 = time.perf_counter()
    with pytest.raises(InvalidModelError) as exc:
        runner.run_tasks([{"key": "a"}], dict, executor="tcp://127.0.0.1:9", progress=False)
    assert time.perf_counter() - t0 < 15
    msg = str(exc.value)
    assert msg.startswith("scheduler='tcp://127.0.0.1:9' is invalid: cannot connect within 1 s")
    assert "\n" not in msg


def warning_square(task):
    """A run that warns with its own numbers (one kind), and a second kind on odd runs."""
    import warnings as w

    from modal_tbi.errors import AccuracyWarning, SpeedRangeEdgeWarning

    w.warn(
        f"MF: maximum at the last speed ({task['x']:.1f} km/h)", SpeedRangeEdgeWarning, stacklevel=2
    )
    if int(task["x"]) % 2:
        w.warn(f"step changes the peak by {task['x'] / 10:.2g} %", AccuracyWarning, stacklevel=2)
    return square(task)


@pytest.mark.parametrize("executor, workers", [("serial", None), (None, 2)])
def test_warnings_of_many_runs_are_said_once_per_kind(executor, workers):
    """Six runs warning with different numbers: one line per kind with its count (the
    category kept), raised in worker processes too; the rows carry no trace of them."""
    import warnings as w

    from modal_tbi.errors import AccuracyWarning, SpeedRangeEdgeWarning

    with w.catch_warnings(record=True) as caught:
        w.simplefilter("always")
        rows = run_tasks(_tasks(6), warning_square, executor=executor, workers=workers)
    said = sorted((c.category.__name__, str(c.message)) for c in caught)
    assert said == [
        (AccuracyWarning.__name__, "3 of 6 runs: step changes the peak by 0.1 %"),
        (SpeedRangeEdgeWarning.__name__, "6 of 6 runs: MF: maximum at the last speed (0.0 km/h)"),
    ]
    assert all(set(r) == {"key", "x", "y"} for r in rows)


def test_reissue_counts_runs_per_kind_and_keeps_a_single_warning():
    """A run that raises one kind twice counts once; kinds differ by text, not only by
    number; one warning of an unknown total comes back word for word."""
    import warnings as w

    runs = [
        [("AccuracyWarning", "a 1.5"), ("AccuracyWarning", "a 2.5"), ("UserWarning", "b")],
        [("AccuracyWarning", "a 3"), ("AccuracyWarning", "other 3")],
    ]
    with w.catch_warnings(record=True) as caught:
        w.simplefilter("always")
        counts = runner.reissue_warnings(runs, "runs", total=2)
    assert counts == {"AccuracyWarning": 2, "UserWarning": 1}
    assert sorted(str(c.message) for c in caught) == [
        "1 of 2 runs: b",
        "1 of 2 runs: other 3",
        "2 of 2 runs: a 1.5",
    ]
    with w.catch_warnings(record=True) as caught:
        w.simplefilter("always")
        with runner.gathered_warnings("trial sweeps"):
            w.warn("only 1.0", UserWarning, stacklevel=2)
    assert [str(c.message) for c in caught] == ["only 1.0"]
    with w.catch_warnings(record=True) as caught:
        w.simplefilter("always")
        with runner.gathered_warnings("trial sweeps"):
            for x in (1.0, 2.0, 3.0):
                w.warn(f"edge at {x}", UserWarning, stacklevel=2)
    assert [str(c.message) for c in caught] == ["3 trial sweeps: edge at 1.0"]


def test_a_gathered_warning_is_the_same_kind_as_a_single_one():
    """One run's fit said "2 trial sweeps of the fit: MF: edge at 350", another's only
    "MF: edge at 340" (one sweep): one kind over the runs, not two."""
    import warnings as w

    runs = [
        [("UserWarning", "2 trial sweeps of the fit: MF: edge at 350")],
        [("UserWarning", "MF: edge at 340")],
    ]
    with w.catch_warnings(record=True) as caught:
        w.simplefilter("always")
        runner.reissue_warnings(runs, "runs", total=2)
    assert [str(c.message) for c in caught] == [
        "2 of 2 runs: 2 trial sweeps of the fit: MF: edge at 350"
    ]
