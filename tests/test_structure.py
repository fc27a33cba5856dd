"""Structure of the library (issue 8): short functions, and no leftovers of the old layout."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "modal_tbi"
MAX_BODY_LINES = 80  # body lines of a function, docstring excluded
REASON_TAG = "# long function:"  # a function may be longer if it says why, right above `def`


def _functions():
    for path in sorted(PACKAGE.rglob("*.py")):
        if "_generated" in path.parts:
            continue
        lines = path.read_text().splitlines()
        for node in ast.walk(ast.parse("\n".join(lines))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                body = node.body
                first = body[0]
                has_doc = isinstance(first, ast.Expr) and isinstance(
                    getattr(first, "value", None), ast.Constant
                )
                start = first.end_lineno + 1 if has_doc and len(body) > 1 else first.lineno
                top = min([d.lineno for d in node.decorator_list] + [node.lineno])
                above = lines[top - 2].strip() if top >= 2 else ""
                yield path.relative_to(PACKAGE.parent), node, node.end_lineno - start + 1, above


def test_functions_are_short():
    """No library function is longer than ~80 body lines unless a comment right above it
    (``# long function: why``) states the reason.  Measured on the source, so a new long
    function fails this test until it is split or justified."""
    long = [
        f"{p}:{n.lineno} {n.name} ({length} lines)"
        for p, n, length, above in _functions()
        if length > MAX_BODY_LINES and not above.startswith(REASON_TAG)
    ]
    assert not long, "split these into named steps (or state why not):\n" + "\n".join(long)


def test_no_debug_prints_or_env_switches_in_the_library():
    """No debug print behind an environment variable (the old MFDEBUG) and no bare print in
    the library outside the command line (results are returned, not printed)."""
    offenders = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE)
        if rel.parts[0] in ("cli", "_generated"):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "print":
                offenders.append(f"{rel}:{node.lineno} print")
            # the resource limits may be raised from the environment (named in every limit
            # message, documented in the README); no other module reads it
            if isinstance(node, ast.Attribute) and node.attr == "environ":
                if rel.name != "_limits.py":
                    offenders.append(f"{rel}:{node.lineno} os.environ")
    assert not offenders, offenders


def test_no_literal_kmh_factor_outside_units():
    """Speed conversions use `units.KMH` / `units.KMH_PER_MS`, never a literal 3.6."""
    offenders = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE)
        if rel.parts[0] == "_generated" or rel.name == "units.py":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Constant) and node.value == 3.6:
                offenders.append(f"{rel}:{node.lineno}")
    assert not offenders, offenders
