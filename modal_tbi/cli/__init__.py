"""Command-line interface ``modal-tbi <command> ...``: text in, files out; no physics here.

`main` (defined here) is the entry point and gives the exit codes: 0 success; 2 bad input (the
package's own input errors, `InvalidModelError` and its kinds, argparse usage errors, and a file
the system refuses to read or write); 130 Ctrl-C; 1 a solver failure (`SolverError`) or an
internal error (any other exception: one line saying so, the traceback with ``--debug``).

- ``parser``: the argument parser (sub-commands and flags are a contract with users' scripts)
- ``commands``: one function per sub-command, each calling one API function
- ``warmup``: ``modal-tbi warmup`` (numba kernels compiled ahead), the note of a first compile
- ``__main__``: ``python -m modal_tbi.cli`` runs the command line
"""

from __future__ import annotations

import os
import sys
import warnings

from ..analysis.speeds import parse_speeds
from ..errors import InvalidModelError, ModalTBIError
from .commands import COMMANDS
from .parser import build_parser
from .warmup import enable_compile_note

__all__ = ["COMMANDS", "build_parser", "main", "parse_speeds"]


def _one_line(exc: BaseException) -> str:
    text = str(exc)
    return text.splitlines()[0] if text else type(exc).__name__


def _format_warning(message, category, filename, lineno, line=None) -> str:
    """Warnings at the command line: one line each, no source location."""
    return f"modal-tbi: warning: {' '.join(str(message).split())}\n"


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (never calls sys.exit itself)."""
    saved = warnings.formatwarning
    warnings.formatwarning = _format_warning  # display only: recorded warnings are unchanged
    try:
        return _main(argv)
    finally:
        warnings.formatwarning = saved


def _main(argv: list[str] | None) -> int:
    parser = build_parser()
    try:
        a = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help / --version (0) or usage error (2)
        return int(exc.code or 0)
    a.argv = list(sys.argv[1:] if argv is None else argv)
    enable_compile_note()  # one line on stderr if numba compiles a kernel (not on a cache load)
    try:
        return COMMANDS[a.command](a)
    except BrokenPipeError:  # output piped into e.g. `head`: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except InvalidModelError as exc:
        if a.debug:
            raise
        print(f"modal-tbi: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except ModalTBIError as exc:
        if a.debug:
            raise
        print(f"modal-tbi: solver error: {_one_line(exc)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("modal-tbi: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug, not the user's input: say so, exit 1
        if a.debug:
            raise
        if isinstance(exc, OSError) and exc.filename is not None:
            # the file system refused a read or write that the checks could not foresee
            reason = exc.strerror or type(exc).__name__
            print(
                f"modal-tbi: error: {exc.filename}: {reason}: check the path and its permissions",
                file=sys.stderr,
            )
            return 2
        print(
            f"modal-tbi: internal error: {type(exc).__name__}: {_one_line(exc)} "
            "(run with --debug for the traceback, and please report it)",
            file=sys.stderr,
        )
        return 1
