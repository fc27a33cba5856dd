"""Preparing, running and classifying the campaign's cases (in-process or as subprocesses).

Outcome classes (first match wins):

- ``hang``: no exit within the timeout;
- ``traceback``: ``Traceback`` on stderr (subprocess) or an exception out of ``main`` (in
  process);
- ``overwrite``: a file that existed before the run changed although ``--force`` was not given;
- ``ok``: exit 0;
- ``input-error``: exit 2 and exactly one error line (see below) starting ``modal-tbi``;
- ``usage-new-flag``: (old tree only) exit 2 because the case uses a flag the old parser lacks;
- ``solver-error``: exit 1, one line ``modal-tbi: solver error: ...`` (legitimate, flagged);
- ``internal-error``: exit 1, one line ``modal-tbi: internal error: ...`` (a bug by the policy);
- ``unclear``: exit 1 or 2 with no error line, more than one, or one not naming the program;
- ``wrong-exit``: any other exit code (130 included: nobody pressed Ctrl-C).

The error-line rule: stderr lines that are warnings are dropped first -- lines starting
``modal-tbi: warning:`` (the CLI's one-line warnings) and Python's default warning display
(``FILE:LINE: SomeWarning: ...`` followed by its indented source line, as the old tree prints
them) -- and blank lines; what remains must be exactly one line.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from .grammar import INPUTS, Case

TIMEOUT = 60.0
PY_WARNING = re.compile(r"^\S.*:\d+: \w*Warning: ")


@dataclass
class Outcome:
    case: int
    command: str
    expect: str
    outcome: str
    rc: int | None
    seconds: float
    err_lines: list[str] = field(default_factory=list)
    note: str = ""
    litter: list[str] = field(default_factory=list)  # files left in the case folder on error


def write_inputs(root: Path) -> Path:
    d = root / "in"
    d.mkdir(parents=True, exist_ok=True)
    for name, text in INPUTS.items():
        (d / name).write_text(text)
    return d


def _fill(text: str, inp: Path, cdir: Path) -> str:
    return text.replace("{in}", str(inp)).replace("{c}", str(cdir))


def prepare(case: Case, root: Path, inp: Path) -> tuple[list[str], Path, dict[str, str]]:
    """Creates the case folder and its files; returns (argv, folder, {existing file: hash})."""
    cdir = root / f"c{case.id:04d}"
    if cdir.exists():
        shutil.rmtree(cdir)
    cdir.mkdir(parents=True)
    for name, data in case.files.items():
        (cdir / name).write_bytes(data)
    for name in case.dirs:
        (cdir / name).mkdir(exist_ok=True)
    for name, target in case.symlinks:
        os.symlink(_fill(target, inp, cdir), cdir / name)
    for name in case.fifos:
        os.mkfifo(cdir / name)
    before = {}
    for name in case.existing:
        p = cdir / name
        p.write_bytes(f"precious output {case.id}\n".encode())
        before[str(p)] = _digest(p)
    argv = [_fill(a, inp, cdir) for a in case.argv]
    return argv, cdir, before


def _digest(p: Path) -> str:
    try:
        return hashlib.sha256(p.read_bytes()).hexdigest()
    except OSError as exc:
        return f"unreadable {exc}"


def _listing(cdir: Path) -> set[str]:
    return {str(p.relative_to(cdir)) for p in cdir.rglob("*")}


def error_lines(err: str) -> list[str]:
    out = []
    skip_source = False
    for ln in err.splitlines():
        if skip_source and ln.startswith((" ", "\t")):
            skip_source = False
            continue
        skip_source = False
        if not ln.strip() or ln.startswith("modal-tbi: warning:"):
            continue
        if PY_WARNING.match(ln):
            skip_source = True
            continue
        out.append(ln)
    return out


def classify(
    case: Case,
    rc: int | None,
    err: str,
    timed_out: bool,
    escaped: str | None,
    before: dict[str, str],
    cdir: Path,
    files_before: set[str],
    seconds: float,
    new_flags: list[str] | None = None,
) -> Outcome:
    lines = error_lines(err)
    o = Outcome(case.id, case.command, case.expect, "", rc, round(seconds, 2), lines[:5])
    changed = [p for p, h in before.items() if _digest(Path(p)) != h]
    if rc not in (0, None):
        o.litter = sorted(_listing(cdir) - files_before)
    if timed_out:
        o.outcome = "hang"
    elif escaped is not None or "Traceback (most recent call last)" in err:
        o.outcome = "traceback"
        o.note = escaped or ""
    elif changed and not case.force:
        o.outcome = "overwrite"
        o.note = ", ".join(changed)
    elif rc == 0:
        o.outcome = "ok"
    elif rc == 2 and new_flags:
        o.outcome = "usage-new-flag"
        o.note = " ".join(new_flags)
    elif rc in (1, 2):
        if len(lines) != 1 or not lines[0].startswith("modal-tbi"):
            o.outcome = "unclear"
        elif rc == 2:
            o.outcome = "input-error"
        elif lines[0].startswith("modal-tbi: solver error:"):
            o.outcome = "solver-error"
        elif lines[0].startswith("modal-tbi: internal error:"):
            o.outcome = "internal-error"
        else:
            o.outcome = "unclear"
    else:
        o.outcome = "wrong-exit"
    return o


# --------------------------------------------------------------------------------------------
# running


class _Timeout(BaseException):
    """Raised by the alarm in an in-process run (a BaseException: `main` does not catch it)."""


def _alarm(signum, frame):
    raise _Timeout


def _show_on_stderr(message, category, filename, lineno, file=None, line=None):
    sys.stderr.write(warnings.formatwarning(message, category, filename, lineno, line))


def run_inprocess(case: Case, root: Path, inp: Path, timeout: float = TIMEOUT) -> Outcome:
    from modal_tbi.cli import main

    argv, cdir, before = prepare(case, root, inp)
    files_before = _listing(cdir)
    out, err = io.StringIO(), io.StringIO()
    rc, escaped, timed_out = None, None, False
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, timeout)
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            # as on the command line: pytest's filters (RuntimeWarning -> error) do not apply
            warnings.resetwarnings()
            warnings.simplefilter("default")
            warnings.showwarning = _show_on_stderr  # as on the command line, not pytest's record
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                rc = main(argv)
    except _Timeout:
        timed_out = True
    except SystemExit as exc:  # main never calls sys.exit
        escaped = f"SystemExit({exc.code!r}) escaped main()"
        rc = exc.code if isinstance(exc.code, int) else 1
    except BaseException as exc:  # noqa: BLE001 - any escape is the finding
        escaped = f"{type(exc).__name__}: {str(exc)[:300]} escaped main()"
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
        seconds = time.perf_counter() - t0
        try:
            import matplotlib.pyplot as plt

            plt.close("all")
        except Exception:  # noqa: BLE001
            pass
    o = classify(case, rc, err.getvalue(), timed_out, escaped, before, cdir, files_before, seconds)
    _cleanup(cdir)
    return o


def run_subprocess(
    case: Case,
    root: Path,
    inp: Path,
    tree: str | None = None,
    timeout: float = TIMEOUT,
    old_options: dict[str, set[str]] | None = None,
) -> Outcome:
    """`python -m modal_tbi ARGV`; with `tree`, PYTHONPATH=tree and working folder tree."""
    argv, cdir, before = prepare(case, root, inp)
    files_before = _listing(cdir)
    env = dict(os.environ)
    env.setdefault("MPLBACKEND", "Agg")
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    env.setdefault("OMP_NUM_THREADS", "1")
    if tree:
        env["PYTHONPATH"] = tree
        cwd = tree
    else:
        env.pop("PYTHONPATH", None)
        cwd = str(cdir)
    t0 = time.perf_counter()
    timed_out = False
    proc = subprocess.Popen(
        [sys.executable, "-m", "modal_tbi", *argv],
        cwd=cwd,
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    try:
        _, err_b = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        timed_out = True
        os.killpg(proc.pid, signal.SIGKILL)  # the process group this call started
        _, err_b = proc.communicate()
    seconds = time.perf_counter() - t0
    err = err_b.decode("utf-8", "replace")
    new_flags = None
    if old_options is not None:
        new_flags = flags_missing(argv, old_options) or None
        if new_flags and "unrecognized arguments" not in err and "invalid choice" not in err:
            new_flags = None  # it failed (or not) for another reason first
    o = classify(
        case,
        None if timed_out else proc.returncode,
        err,
        timed_out,
        None,
        before,
        cdir,
        files_before,
        seconds,
        new_flags,
    )
    _cleanup(cdir)
    return o


def _cleanup(cdir: Path) -> None:
    shutil.rmtree(cdir, ignore_errors=True)


def flags_missing(argv: list[str], options: dict[str, set[str]]) -> list[str]:
    """The options of `argv` that the (old) parser's sub-command does not have."""
    if not argv or argv[0] not in options:
        return []
    have = options[argv[0]]
    return [a for a in argv[1:] if a.startswith("--") and len(a) > 2 and a not in have]


OPTIONS_SCRIPT = r"""
import argparse, json
from modal_tbi.cli import build_parser
p = build_parser()
sub = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction))
print(json.dumps({n: sorted(s for a in q._actions for s in a.option_strings)
                  for n, q in sub.choices.items()}))
"""


def parser_options(tree: str | None) -> dict[str, set[str]]:
    import json

    env = dict(os.environ)
    if tree:
        env["PYTHONPATH"] = tree
    out = subprocess.run(
        [sys.executable, "-c", OPTIONS_SCRIPT],
        cwd=tree or None,
        env=env,
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    ).stdout
    return {k: set(v) for k, v in json.loads(out).items()}
