"""Maps that stay true (issue 24): every package docstring and the README's layout table name
exactly the modules and sub-packages that exist, so neither can lag the code unseen.

The map rule (what the checks below enforce):

- A package's map is the lines of its ``__init__.py`` docstring of the form
  ``- ``name``: what it holds``, one line each (no continuation line); a sub-package is written
  with a trailing slash, ``- ``interaction/``: ...``, a module without.
- The map names every module of the package (each ``*.py`` file but ``__init__.py``) and every
  sub-package (each folder with an ``__init__.py``), and nothing else.  Private modules
  (leading underscore: ``_compiled``, ``_tracking``, ``_validate``, ``__main__``, ...) are
  named too: they are where a reader looks for the compiled kernels or the one set of
  validators, and a map that leaves them out does not show where the code is.  Folders without
  ``__init__.py`` (``data/``, ``__pycache__``) are not modules and are not named.
- The seven compatibility modules at the top level (`COMPAT`: they only re-export the new
  homes, and are being removed) are left out; a map that names one fails.
- The README's table under "### The package, by layer" has one row per package and layer:
  the *modules* cell holds only module names in backticks, separated by commas; the rows of a
  package together list exactly its modules (its sub-packages have rows of their own), and
  every package has a row.  The *layer* cell is the position, counted from the bottom (0), of
  the package in the ``layers`` contract of ``pyproject.toml`` (a sub-package takes its
  parent's; in a top-level row, each module's own), and "–" for a module outside the contract.

The checks read the files (``ast`` on the source, the README text), not imported modules, so a
module that fails to import is still found.  A test runs them on a copy of the tree with a
module added and one removed: both are reported, so the checks can fail.

The test side has a map too: ``tests/README.md`` names every folder and top-level test file of
``tests/``, and every test file a document names (``tests/...py`` in the README and
``benchmarks/README.md``; any ``*.py`` in ``tests/README.md``) exists, so a renamed test file
cannot leave a stale reference.
"""

from __future__ import annotations

import ast
import re
import shutil
import sys
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # the package's own dependency below 3.11
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "modal_tbi"
README = ROOT / "README.md"
TESTS = ROOT / "tests"
DOCS = (README, ROOT / "benchmarks" / "README.md", TESTS / "README.md")
PYPROJECT = ROOT / "pyproject.toml"
COMPAT = {"curve", "damping", "screening", "eurocode", "interaction", "moving_forces", "vehicles"}
MAP_LINE = re.compile(r"^- ``([A-Za-z_][A-Za-z0-9_]*)(/?)``: \S")
TABLE_HEADING = "### The package, by layer"


def _packages(package: Path) -> list[Path]:
    """Every package folder (one with an ``__init__.py``), the top level first."""
    return sorted(p.parent for p in package.rglob("__init__.py"))


def _contents(pkg: Path, package: Path) -> dict[str, bool]:
    """The modules (False) and sub-packages (True) of `pkg`, by name; the compatibility modules
    of the top level left out."""
    names = {p.stem: False for p in pkg.glob("*.py") if p.name != "__init__.py"}
    names.update({p.name: True for p in pkg.iterdir() if (p / "__init__.py").is_file()})
    if pkg == package:
        for name in COMPAT:
            names.pop(name, None)
    return names


def _label(pkg: Path, package: Path) -> str:
    return str((pkg / "__init__.py").relative_to(package.parent))


def docstring_problems(package: Path) -> list[str]:
    """What is wrong with the docstring maps of every package under `package`."""
    problems = []
    for pkg in _packages(package):
        label = _label(pkg, package)
        doc = ast.get_docstring(ast.parse((pkg / "__init__.py").read_text())) or ""
        lines = doc.splitlines()
        mapped: dict[str, bool] = {}
        for i, line in enumerate(lines):
            if not line.startswith("- ``"):
                continue
            m = MAP_LINE.match(line)
            if m is None:
                problems.append(f"{label}: not a map line (- ``name``: text): {line!r}")
                continue
            name, is_package = m.group(1), bool(m.group(2))
            if name in mapped:
                problems.append(f"{label}: {name!r} is named twice")
            mapped[name] = is_package
            if i + 1 < len(lines) and lines[i + 1][:1].isspace() and lines[i + 1].strip():
                problems.append(f"{label}: the entry of {name!r} runs over more than one line")
        present = _contents(pkg, package)
        for name, is_package in sorted(present.items()):
            if name not in mapped:
                entry = f"- ``{name}{'/' if is_package else ''}``: what it holds"
                problems.append(f"{label}: {name!r} exists but is not in the map (add {entry!r})")
            elif mapped[name] != is_package:
                kind = "a sub-package (write it with a /)" if is_package else "a module (no /)"
                problems.append(f"{label}: {name!r} is {kind}")
        for name in sorted(set(mapped) - set(present)):
            problems.append(f"{label}: the map names {name!r}, which does not exist")
    return problems


def _layers(pyproject: Path) -> dict[str, int]:
    """Module path -> layer of the ``layers`` contract, counted from the bottom (0)."""
    contracts = tomllib.loads(pyproject.read_text())["tool"]["importlinter"]["contracts"]
    (layers,) = [c["layers"] for c in contracts if c.get("id") == "layers"]
    return {
        name.strip(): len(layers) - 1 - i
        for i, line in enumerate(layers)
        for name in line.split("|")
    }


def _layer_of(dotted: str, layers: dict[str, int]) -> str:
    """The layer of a module path (the nearest enclosing entry of the contract), or "–"."""
    parts = dotted.split(".")
    while parts:
        if ".".join(parts) in layers:
            return str(layers[".".join(parts)])
        parts.pop()
    return "–"


def _table_rows(text: str) -> list[list[str]]:
    """The cells of the rows of the layout table (header and rule left out)."""
    lines = text[text.index(TABLE_HEADING) :].splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("| layer |"))
    rows = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        rows.append(cells[:3] + [" | ".join(cells[3:])])
    return rows


def readme_problems(text: str, package: Path, pyproject: Path) -> list[str]:
    """What is wrong with the README's layout table against the tree and the contract."""
    layers = _layers(pyproject)
    problems = []
    listed: dict[Path, list[str]] = {}
    for layer, pkg_cell, modules_cell, _what in _table_rows(text):
        m = re.fullmatch(r"`(modal_tbi|[a-z_/]+)/`", pkg_cell)
        if m is None:
            problems.append(f"README: package cell {pkg_cell!r} is not `name/`")
            continue
        pkg = package if m.group(1) == "modal_tbi" else package / m.group(1)
        names = re.findall(r"`([A-Za-z_][A-Za-z0-9_]*)`", modules_cell)
        if ", ".join(f"`{n}`" for n in names) != modules_cell:
            problems.append(f"README: {pkg_cell}: the modules cell holds more than names")
        listed.setdefault(pkg, []).extend(names)
        if pkg == package:
            dotted = [f"modal_tbi.{n}" for n in names]
        else:
            dotted = [".".join(pkg.relative_to(package.parent).parts)]
        for d in dotted:
            if _layer_of(d, layers) != layer:
                problems.append(
                    f"README: {d} is in layer {_layer_of(d, layers)} of the contract, "
                    f"the table says {layer}"
                )
    for pkg in _packages(package):
        label = f"`{'modal_tbi' if pkg == package else pkg.relative_to(package).as_posix()}/`"
        if pkg not in listed:
            problems.append(f"README: package {label} has no row in the layout table")
            continue
        names = listed[pkg]
        modules = {n for n, is_package in _contents(pkg, package).items() if not is_package}
        for n in sorted(modules - set(names)):
            problems.append(f"README: {label}: module {n!r} exists but is not in the table")
        for n in sorted(set(names) - modules):
            problems.append(f"README: {label}: the table names {n!r}, which is not a module")
        for n in sorted({n for n in names if names.count(n) > 1}):
            problems.append(f"README: {label}: {n!r} is listed twice")
    for pkg in sorted(set(listed) - set(_packages(package))):
        problems.append(f"README: the table has a row for {pkg}, which is not a package")
    return problems


def test_every_package_docstring_maps_its_modules():
    """Each package's docstring names each of its modules and sub-packages in one line, and
    nothing that does not exist."""
    assert _packages(PACKAGE)[0] == PACKAGE  # the top level is checked too
    problems = docstring_problems(PACKAGE)
    assert not problems, "\n".join(problems)


def test_readme_layout_table_maps_the_tree():
    """The README's layout table lists every package and module once, at its layer of the
    import contract."""
    assert len(_table_rows(README.read_text())) >= len(_packages(PACKAGE))
    problems = readme_problems(README.read_text(), PACKAGE, PYPROJECT)
    assert not problems, "\n".join(problems)


def test_the_checks_see_an_added_and_a_removed_module(tmp_path):
    """On a copy of the package with a module added (``solvers/dummy.py``) and one removed
    (``stats/montecarlo.py``), and a new empty sub-package (``plotting/extra/``), both checks
    report each change; the compatibility modules stay out of the maps."""
    copy = tmp_path / "modal_tbi"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__", "data"))
    (copy / "solvers" / "dummy.py").write_text('"""A module no map names."""\n')
    (copy / "stats" / "montecarlo.py").unlink()
    (copy / "plotting" / "extra").mkdir()
    (copy / "plotting" / "extra" / "__init__.py").write_text('"""No map."""\n')

    docs = "\n".join(docstring_problems(copy))
    assert "modal_tbi/solvers/__init__.py: 'dummy' exists but is not in the map" in docs
    assert "modal_tbi/stats/__init__.py: the map names 'montecarlo', which does not exist" in docs
    assert "modal_tbi/plotting/__init__.py: 'extra' exists but is not in the map" in docs
    assert not any(name in docs for name in (f"'{c}'" for c in COMPAT))

    table = "\n".join(readme_problems(README.read_text(), copy, PYPROJECT))
    assert "`solvers/`: module 'dummy' exists but is not in the table" in table
    assert "`stats/`: the table names 'montecarlo', which is not a module" in table
    assert "package `plotting/extra/` has no row" in table

    # a layer cell that disagrees with the contract is reported
    text = README.read_text().replace("| 3 | `modes/` |", "| 4 | `modes/` |")
    assert "modal_tbi.modes is in layer 3 of the contract, the table says 4" in "\n".join(
        readme_problems(text, PACKAGE, PYPROJECT)
    )


def _stale_file_names(doc: Path, tests: Path) -> list[str]:
    """Files named in backticks in `doc` that do not exist: ``tests/...py`` paths (from the
    repository root) anywhere; in ``tests/README.md`` also ``modal_tbi/...py`` paths, paths
    relative to ``tests/`` and bare file names (found anywhere under it)."""
    stale = []
    in_tests = doc.parent == tests
    for name in re.findall(r"`([\w./-]+\.py)`", doc.read_text()):
        if name.startswith("tests/") or (in_tests and name.startswith("modal_tbi/")):
            found = (tests.parent / name).is_file()
        elif in_tests:
            found = (tests / name).is_file() or any(tests.rglob(name))
        else:
            continue
        if not found:
            stale.append(f"{doc.relative_to(tests.parent)} names {name}, which does not exist")
    return stale


def test_documents_name_only_test_files_that_exist():
    """The READMEs name no test file that was renamed or removed."""
    problems = [p for doc in DOCS for p in _stale_file_names(doc, TESTS)]
    assert not problems, "\n".join(problems)


def test_tests_readme_names_every_folder_and_top_level_file():
    """``tests/README.md`` names each folder of ``tests/`` (``unit/``, ``references/``, ...) and
    each top-level test file, so a new tier cannot go undocumented."""
    text = (TESTS / "README.md").read_text()
    entries = [f"{p.name}/" for p in TESTS.iterdir() if p.is_dir() and p.name != "__pycache__"]
    entries += [p.name for p in TESTS.glob("*.py")]
    missing = [e for e in sorted(entries) if f"`{e}`" not in text]
    assert not missing, f"tests/README.md does not name {missing}"


def test_the_document_checks_see_a_renamed_file(tmp_path):
    """A test file named by a document but renamed is reported."""
    tests = tmp_path / "tests"
    (tests / "unit").mkdir(parents=True)
    (tests / "unit" / "test_new.py").write_text("")
    doc = tests / "README.md"
    doc.write_text("`unit/test_new.py`, `test_new.py`, `unit/test_old.py`, `test_gone.py`\n")
    assert _stale_file_names(doc, tests) == [
        "tests/README.md names unit/test_old.py, which does not exist",
        "tests/README.md names test_gone.py, which does not exist",
    ]
