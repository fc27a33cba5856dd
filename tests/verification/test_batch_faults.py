"""Fault injection on batch runs (issue 13, class 1): kill, Ctrl-C, damaged checkpoints, changed
options and concurrent runs on a tiny damping curve (2 bridges x ICE2, SIM, 150:350:25 km/h).

Each test guards one way a resumed or interrupted batch could silently mix or lose results:
the final table must equal an uninterrupted run's bit for bit, or the run must refuse with a
one-line message; no worker may outlive its parent; Ctrl-C stops within ~2 s keeping the rows.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from modal_tbi.cli import main
from modal_tbi.errors import DataFileError, InvalidModelError
from modal_tbi.studies.damping_curve import bridge_family, damping_curve
from modal_tbi.studies.runner import CheckpointWarning

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="POSIX signals")

REPO = Path(__file__).resolve().parents[2]
V = np.arange(150, 351, 25.0) / 3.6
FAM = bridge_family([8.0, 10.0], 1, [15000.0], "prestressed-concrete")

# the batch of FAM, run in a child process (argv: checkpoint path)
BATCH = """
import sys
import numpy as np
from modal_tbi.studies.damping_curve import bridge_family, damping_curve
fam = bridge_family([8.0, 10.0], 1, [15000.0], "prestressed-concrete")
damping_curve(fam, speeds=np.arange(150, 351, 25.0) / 3.6, executor="serial",
              checkpoint=sys.argv[1], progress=False)
"""


def _canon(rows) -> str:
    """Rows as canonical JSON: equal strings = equal values to the bit (floats by repr)."""
    return json.dumps(list(rows), sort_keys=True)


def _lines(path: Path) -> list[str]:
    return [ln for ln in path.read_text().splitlines() if ln.strip()] if path.exists() else []


def _wait_for(cond, timeout: float, step: float = 0.02) -> bool:
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if cond():
            return True
        time.sleep(step)
    return cond()


def _children(pid: int) -> list[int]:
    """Live descendants of `pid` (psutil if installed, else /proc)."""
    try:
        import psutil

        try:
            return [c.pid for c in psutil.Process(pid).children(recursive=True)]
        except psutil.NoSuchProcess:
            return []
    except ImportError:
        pass
    kids: dict[int, list[int]] = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                stat = Path(f"/proc/{d}/stat").read_text()
            except OSError:
                continue
            ppid = int(stat.rpartition(")")[2].split()[1])
            kids.setdefault(ppid, []).append(int(d))
    out, todo = [], [pid]
    while todo:
        for c in kids.get(todo.pop(), []):
            out.append(c)
            todo.append(c)
    return out


def _alive(pid: int) -> bool:
    """Running (a zombie or a vanished pid counts as dead)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rpartition(")")[2].split()[0] not in ("Z", "X")


def _default_sigint() -> None:  # pragma: no cover - runs in the child before exec
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _spawn(args: list[str]) -> subprocess.Popen:
    """The CLI as a user's terminal starts it: Ctrl-C with its default action.  (A test run
    started in the background of a shell without job control, as some CI runners do,
    inherits an ignored SIGINT, and pytest-xdist's workers pass it on: the CLI would then
    rightly ignore the test's Ctrl-C.)"""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.Popen(
        [sys.executable, *args],
        cwd=REPO,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_default_sigint,
    )


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted run: its rows and its complete checkpoint."""
    ck = tmp_path_factory.mktemp("ref") / "ref.jsonl"
    res = damping_curve(FAM, speeds=V, executor="serial", checkpoint=ck, progress=False)
    assert len(_lines(ck)) == 2 and not ck.with_name(ck.name + ".lock").exists()
    return res.rows, ck.read_text()


def test_sigkill_then_resume_equals_uninterrupted(reference, tmp_path):
    """A batch SIGKILLed after its first row, then resumed: the table equals the uninterrupted
    run's bit for bit, only the missing row is computed, and the lock the dead run left behind
    is taken over (its pid is dead)."""
    ck = tmp_path / "c.jsonl"
    p = _spawn(["-c", BATCH, str(ck)])
    try:
        assert _wait_for(lambda: len(_lines(ck)) >= 1, 60), p.stderr
        os.kill(p.pid, signal.SIGKILL)
    finally:
        p.wait(10)
    done = len(_lines(ck))
    assert done == 1 and ck.with_name(ck.name + ".lock").exists()
    with pytest.warns(CheckpointWarning, match="stale lock"):
        res = damping_curve(FAM, speeds=V, executor="serial", checkpoint=ck, progress=False)
    assert _canon(res.rows) == _canon(reference[0])
    assert len(_lines(ck)) == 2  # one row reused, one computed: nothing twice
    assert not ck.with_name(ck.name + ".lock").exists()


@pytest.mark.parametrize(
    "change",
    [
        {"bridges": bridge_family([8.0, 10.0], 1, [15000.0], "steel")},
        {"speeds": np.r_[V[:4], V[4] + 1 / 3.6, V[5:]]},  # same first, last and count
        {"n_modes": 2},
    ],
    ids=["bridge-type", "speed-list", "n-modes"],
)
def test_changed_option_recomputes(reference, tmp_path, change):
    """Resuming a finished checkpoint with another bridge type (damping), another speed list
    with the same ends and count, or another mode count recomputes every row (a stale-rows
    warning) instead of returning the old rows."""
    ck = tmp_path / "c.jsonl"
    ck.write_text(reference[1])
    kw = {"bridges": FAM, "speeds": V, "n_modes": None, **change}
    with pytest.warns(CheckpointWarning, match="2 row"):
        res = damping_curve(
            kw["bridges"],
            speeds=kw["speeds"],
            n_modes=kw["n_modes"],
            executor="serial",
            checkpoint=ck,
            progress=False,
        )
    assert len(_lines(ck)) == 4  # both recomputed and appended
    fresh = damping_curve(
        kw["bridges"], speeds=kw["speeds"], n_modes=kw["n_modes"], executor="serial", progress=False
    )
    assert _canon(res.rows) == _canon(fresh.rows)
    old = {r["key"] for r in reference[0]}
    assert not old & {r["key"] for r in res.rows}
    if "bridges" in change:
        assert res.rows[0]["zeta_percent"] != reference[0][0]["zeta_percent"]
    if "n_modes" in change:
        assert [r["n_modes"] for r in res.rows] == [2, 2]


def test_corrupt_middle_line_is_a_one_line_error(reference, tmp_path):
    """A damaged line that is not the last one: a one-line DataFileError naming the file and the
    line and telling to delete it; nothing is computed or appended."""
    ck = tmp_path / "c.jsonl"
    first, second = reference[1].splitlines()
    ck.write_text(first[: len(first) // 2] + "\n" + second + "\n")
    before = ck.read_text()
    with pytest.raises(DataFileError) as ei:
        damping_curve(FAM, speeds=V, executor="serial", checkpoint=ck, progress=False)
    msg = str(ei.value)
    assert "\n" not in msg and str(ck) in msg and "line 1" in msg and "delete" in msg
    assert ck.read_text() == before and not ck.with_name(ck.name + ".lock").exists()
    # a complete last line that is not a row is damage too (a kill cuts before the newline)
    ck.write_text(first + "\n" + '["not", "a row"]\n')
    with pytest.raises(DataFileError, match="line 2"):
        damping_curve(FAM, speeds=V, executor="serial", checkpoint=ck, progress=False)


def test_truncated_last_line_is_dropped_and_recomputed(reference, tmp_path):
    """A last line cut mid-row (what a kill leaves): dropped with a warning, that row
    recomputed, the table equals the uninterrupted run's and the file holds whole lines."""
    ck = tmp_path / "c.jsonl"
    first, second = reference[1].splitlines()
    ck.write_text(first + "\n" + second[:100])
    with pytest.warns(CheckpointWarning, match="truncated"):
        res = damping_curve(FAM, speeds=V, executor="serial", checkpoint=ck, progress=False)
    assert _canon(res.rows) == _canon(reference[0])
    assert ck.read_text() == reference[1]


def test_damaged_checkpoint_at_the_cli_exits_2(tmp_path, capsys):
    """The CLI's progress file damaged: exit 2 with one line naming it (no traceback)."""
    out = tmp_path / "c.json"
    Path(str(out) + ".progress.jsonl").write_text('{"key": "x"\n{}\n')
    rc = main(
        ["damping-curve", "--spans", "8", "--frequencies", "1", "--masses", "15000"]
        + ["--speeds", "150:350:25", "--workers", "1", "--out", str(out)]
    )
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and ".progress.jsonl, line 1" in err


def test_second_concurrent_run_is_refused(tmp_path):
    """While a batch runs on a checkpoint, a second run on it is refused at once with a one-line
    error naming the pid and the lock file, and writes nothing."""
    ck = tmp_path / "c.jsonl"
    lock = ck.with_name(ck.name + ".lock")
    p = _spawn(["-c", BATCH, str(ck)])
    try:
        assert _wait_for(lambda: lock.exists() and lock.read_text().strip(), 60), p.stderr
        t0 = time.monotonic()
        with pytest.raises(InvalidModelError) as ei:
            damping_curve(FAM, speeds=V, executor="serial", checkpoint=ck, progress=False)
        assert time.monotonic() - t0 < 1.0
        msg = str(ei.value)
        assert "\n" not in msg and f"pid {p.pid}" in msg and str(lock) in msg
        assert p.poll() is None and lock.read_text().split()[0] == str(p.pid)
    finally:
        p.kill()
        p.wait(10)


CLI = ["-m", "modal_tbi", "damping-curve", "--frequencies", "3", "--masses", "15000,20000"]


def test_sigint_stops_within_two_seconds_and_keeps_rows(tmp_path):
    """Ctrl-C (SIGINT) during a 30-analysis batch (101 speeds each) on 2 worker processes:
    the CLI exits 130 within 2 s (not after computing the ~30 s of remaining work), the rows
    written so far stay in the progress file, and no worker process is left.  (The batch is
    long enough that it cannot finish before the signal even on a loaded machine; the CLI is
    started with Ctrl-C at its default action, see `_spawn`.)"""
    out = tmp_path / "c.json"
    ck = Path(str(out) + ".progress.jsonl")
    p = _spawn(
        CLI + ["--spans", "8:16:2", "--speeds", "150:350:2", "--workers", "2", "--out", str(out)]
    )
    try:
        assert _wait_for(lambda: len(_lines(ck)) >= 1, 60), p.stderr
        kids = _children(p.pid)
        assert len(kids) >= 2
        n_at_sigint = len(_lines(ck))
        t0 = time.monotonic()
        os.kill(p.pid, signal.SIGINT)
        rc = p.wait(10)
        dt = time.monotonic() - t0
    finally:
        if p.poll() is None:
            p.kill()
            p.wait(10)
    err = p.stderr.read()
    assert rc == 130 and "interrupted" in err and "Traceback" not in err, err
    assert dt < 2.0, dt
    assert n_at_sigint <= len(_lines(ck)) < 30 and not out.exists()
    assert _wait_for(lambda: not any(_alive(k) for k in kids), 1.0), kids
    assert not ck.with_name(ck.name + ".lock").exists()


def test_sigkill_leaves_no_orphan_workers(tmp_path):
    """SIGKILL of the parent while its 2 workers are inside long analyses (41 speeds): the
    workers die with it within 1 s, instead of running on as orphans."""
    out = tmp_path / "c.json"
    p = _spawn(
        CLI + ["--spans", "8:10:2", "--speeds", "150:350:5", "--workers", "2", "--out", str(out)]
    )
    try:
        assert _wait_for(lambda: len(_children(p.pid)) >= 2, 60), p.stderr
        time.sleep(1.0)  # the workers are now busy inside a task
        kids = _children(p.pid)
        assert all(_alive(k) for k in kids)
        os.kill(p.pid, signal.SIGKILL)
    finally:
        p.wait(10)
    assert _wait_for(lambda: not any(_alive(k) for k in kids), 1.0), kids
