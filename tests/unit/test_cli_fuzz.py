"""A table of bad command lines (issue 13, classes 6-9): each gives its exit code and one line
naming the problem, before any computation (every case here runs in milliseconds).

Each row: (id, argv, expected exit code, a phrase of the message).  ``{d}`` in an argument is
the folder of the fixture files below; ``{design}`` is a design file built from `DESIGN` with
the row's edit.  Outcomes: 0 for ``--help``/listings, 2 for bad input.
"""

from __future__ import annotations

import os

import pytest

from modal_tbi.cli import main

DESIGN = """bridge = "erri-d214-10m"
train = "ICE2"
speeds_kmh = "280:300:10"
{top}
[[factor]]
name = "EI"
parameter = "EI"
relative = 0.05

[[factor]]
name = "load"
parameter = "axle_load"
low = 1.0
high = 2.0
{more}
"""

MASS = '[[factor]]\nname = "m"\nparameter = "mass_per_length"\n'

# (id, design edit (top-level lines, extra factor tables) or None, argv, rc, phrase)
CASES = [
    # --- usage, --help, counts (class 8) ---
    ("no-command", None, [], 2, "(see modal-tbi --help)"),
    ("unknown-command", None, ["nosuch"], 2, "invalid choice"),
    ("missing-args", None, ["run", "ava"], 2, "(see modal-tbi run --help)"),
    ("help-defaults", None, ["sweep", "--help"], 0, "(default: MF)"),
    ("help-defaults-batch", None, ["span-sweep", "--help"], 0, "(default: 15000.0)"),
    ("workers-0", None, ["span-sweep", "--workers", "0"], 2, "give a whole number >= 1"),
    ("workers-neg", None, ["damping-curve", "--workers", "-3"], 2, "give a whole number >= 1"),
    ("workers-text", None, ["span-sweep", "--workers", "two"], 2, "is not a whole number"),
    ("workers-huge", None, ["span-sweep", "--workers", "100000"], 2, "more than 256"),
    (
        "scheduler-empty",
        None,
        ["screen", "{d}/missing.toml", "--scheduler", ""],
        2,
        "not a scheduler address",
    ),
    (
        "scheduler-spaces",
        None,
        ["span-sweep", "--scheduler", "tcp://a b:1"],
        2,
        "not a scheduler address",
    ),
    ("frequencies-0", None, ["damping-curve", "--frequencies", "0"], 2, ">= 1"),
    ("speed-text", None, ["run", "ava", "ICE2", "--speed", "abc"], 2, "invalid float value"),
    ("speeds-nan", None, ["sweep", "ava", "ICE2", "--speeds", "nan"], 2, "finite"),
    ("speeds-inf", None, ["sweep", "ava", "ICE2", "--speeds", "100,inf"], 2, "finite"),
    # --- output paths and formats, checked before computing (classes 7, 8) ---
    ("plot-ext", None, ["modes", "ava", "--plot", "{d}/x.xyz"], 2, "extension '.xyz'"),
    ("plot-no-ext", None, ["modes", "ava", "--plot", "{d}/fig"], 2, "no extension"),
    ("plot-empty", None, ["modes", "ava", "--plot", ""], 2, "give a file name"),
    ("plot-folder", None, ["modes", "ava", "--plot", "{d}/dir.png", "--force"], 2, "is a folder"),
    ("plot-exists", None, ["modes", "ava", "--plot", "{d}/exists.png"], 2, "the file exists"),
    ("plot-dangling", None, ["modes", "ava", "--plot", "{d}/dangling.png"], 2, "broken"),
    ("plot-loop", None, ["modes", "ava", "--plot", "{d}/loop.png"], 2, "symbolic link"),
    ("plot-parent-file", None, ["modes", "ava", "--plot", "{d}/afile/x.png"], 2, "not a folder"),
    ("plot-no-folder", None, ["modes", "ava", "--plot", "{d}/nodir/x.png"], 2, "does not exist"),
    ("plot-unwritable", None, ["modes", "ava", "--plot", "/sys/x.png"], 2, "cannot write"),
    (
        "run-out-ext",
        None,
        ["run", "ava", "ICE2", "--speed", "200", "--out", "{d}/x.txt"],
        2,
        "use one of .csv, .json, .npz",
    ),
    (
        "run-plot-ext",
        None,
        ["run", "ava", "ICE2", "--speed", "200", "--plot", "{d}/x.csv"],
        2,
        "extension '.csv'",
    ),
    (
        "sweep-out-ext",
        None,
        ["sweep", "ava", "ICE2", "--speeds", "200", "--out", "{d}/x.txt"],
        2,
        "use one of .json, .csv, .npz, .nc",
    ),
    (
        "curve-out-ext",
        None,
        ["damping-curve", "--out", "{d}/x.xyz"],
        2,
        "use one of .csv, .json, .nc",
    ),
    ("span-out-nc", None, ["span-sweep", "--out", "{d}/x.nc"], 2, "use one of .csv, .json"),
    (
        "screen-plot-ext",
        None,
        ["screen", "{d}/missing.toml", "--plot", "{d}/x.xyz"],
        2,
        "extension '.xyz'",
    ),
    # --- input paths and the TOML reader (classes 7, 8) ---
    ("bridge-empty", None, ["modes", ""], 2, "bridge=''"),
    ("bridge-folder", None, ["modes", "{d}"], 2, "is a folder"),
    ("bridge-loop", None, ["modes", "{d}/loop.toml"], 2, "loop of symbolic links"),
    ("bridge-deep", None, ["modes", "{d}/deep.toml"], 2, "nested too deeply"),
    ("bridge-latin1", None, ["modes", "{d}/latin.toml"], 2, "latin.toml: is not UTF-8"),
    ("bridge-missing", None, ["modes", "{d}/missing.toml"], 2, "file not found"),
    ("bridge-syntax", None, ["modes", "{d}/bad.toml"], 2, "is not valid TOML"),
    ("bridge-typo", None, ["modes", "{d}/typo-bridge.toml"], 2, "did you mean 'span_m'"),
    ("bridge-fifo", None, ["modes", "{d}/fifo.toml"], 2, "not a regular file"),
    ("train-empty", None, ["run", "ava", "", "--speed", "200"], 2, "train=''"),
    ("train-folder", None, ["run", "ava", "{d}", "--speed", "200"], 2, "is a folder"),
    (
        "train-latin1",
        None,
        ["run", "ava", "{d}/latin.csv", "--speed", "200"],
        2,
        "latin.csv: is not UTF-8",
    ),
    ("train-loop", None, ["run", "ava", "{d}/loop.toml", "--speed", "200"], 2, "loop"),
    (
        "train-typo",
        None,
        ["run", "ava", "{d}/typo-train.toml", "--speed", "200"],
        2,
        "did you mean 'axle_loads_kN'",
    ),
    ("train-deep", None, ["run", "ava", "{d}/deep.toml", "--speed", "200"], 2, "nested too deeply"),
    ("design-empty", None, ["screen", ""], 2, "empty path"),
    ("design-folder", None, ["screen", "{d}"], 2, "is a folder"),
    ("design-deep", None, ["screen", "{d}/deep.toml"], 2, "nested too deeply"),
    ("design-latin1", None, ["screen", "{d}/latin.toml"], 2, "is not UTF-8"),
    # --- screening designs (class 6) ---
    ("log-string", ('log = "false"', ""), None, 2, "write true or false"),
    ("unknown-key", ('respons = "displacement"', ""), None, 2, "did you mean 'response'"),
    (
        "same-parameter",
        ("", '[[factor]]\nname = "EI2"\nparameter = "EI"\nrelative = 0.1\n'),
        None,
        2,
        "already used by factor 'EI'",
    ),
    (
        "same-name",
        ("", '[[factor]]\nname = "EI"\nparameter = "mass_per_length"\nrelative = 0.1\n'),
        None,
        2,
        "already used by factor 'EI'",
    ),
    (
        "low-equals-high",
        ("", MASS + "low = 1000.0\nhigh = 1000.0\n"),
        None,
        2,
        "low and high are equal",
    ),
    ("relative-zero", ("", MASS + "relative = 0.0\n"), None, 2, "0 < relative < 1"),
    ("relative-big", ("", MASS + "relative = 1.5\n"), None, 2, "0 < relative < 1"),
    ("relative-and-levels", ("", MASS + "relative = 0.1\nlow = 1.0\n"), None, 2, "not both"),
    ("level-text", ("", MASS + 'low = "a"\nhigh = 1000.0\n'), None, 2, "finite numbers"),
    ("level-negative", ("", MASS + "low = -5.0\nhigh = 1000.0\n"), None, 2, "mass_per_length"),
    (
        "generator-repeat",
        ('generators = "C=AAB"', MASS + "relative = 0.1\n"),
        None,
        2,
        "a letter repeats",
    ),
    (
        "generator-one-letter",
        ('generators = "C=B"', MASS + "relative = 0.1\n"),
        None,
        2,
        "confounded main effects",
    ),
    (
        "generator-letter",
        ('generators = "E=AB"', MASS + "relative = 0.1\n"),
        None,
        2,
        "the generated ones C",
    ),
    ("generator-readme-2", ('generators = "E=ABCD"', ""), None, 2, "at least 3 factors"),
    ("generator-type", ("generators = 3", ""), None, 2, "generators"),
    ("factor-table", None, None, 2, "array of tables"),
    ("factor-unknown-key", ("", MASS + "relativ = 0.1\n"), None, 2, "did you mean 'relative'"),
    (
        "factor-parameter",
        ("", '[[factor]]\nname = "c"\nparameter = "E1"\nrelative = 0.1\n'),
        None,
        2,
        "did you mean 'EI'",
    ),
    (
        "factor-star",
        ("", '[[factor]]\nname = "a*b"\nparameter = "k_v"\nlow = 1e9\nhigh = 2e9\n'),
        None,
        2,
        "without '*'",
    ),
    (
        "factor-vehicle-mf",
        ("", '[[factor]]\nname = "kp"\nparameter = "primary_stiffness"\nrelative = 0.1\n'),
        None,
        2,
        "do not enter the MF model",
    ),
    ("reduction-mf", ('response = "reduction"', ""), None, 2, "is 0 for MF"),
    ("model-typo", ('model = "SMI"', ""), None, 2, "did you mean 'SIM'"),
    ("workers-zero", ("workers = 0", ""), None, 2, "workers"),
    ("workers-huge-file", ("workers = 100000", ""), None, 2, "1 to 256"),
    (
        "generator-table-type",
        ("generators = { C = 1 }", MASS + "relative = 0.1\n"),
        None,
        2,
        "generators",
    ),
    (
        "generator-table-ok-letters",
        ('generators = { D = "AB" }', MASS + "relative = 0.1\n"),
        None,
        2,
        "the generated ones C",
    ),
    ("workers-text-file", ('workers = "2"', ""), None, 2, "workers"),
    ("speeds-entry", ('speeds_kmh = [280, "x"]', ""), None, 2, "entry 1"),
    ("speeds-empty-range", ('speeds_kmh = "300:280:1"', ""), None, 2, "speeds_kmh"),
    ("bridge-number", ("", ""), None, 2, "field 'bridge' = 1"),
    # --- trust boundaries (class 9) ---
    (
        "scheduler-in-file",
        ('scheduler = "tcp://10.0.0.1:8786"', ""),
        None,
        2,
        "--scheduler tcp://10.0.0.1:8786",
    ),
    (
        "bridge-outside",
        ('bridge = "../elsewhere/b.toml"', ""),
        None,
        2,
        "outside the design file's folder",
    ),
    ("train-relative", ('train = "sub/t.toml"', ""), None, 2, "sub/t.toml: file not found"),
]


def _write_fixtures(d):
    (d / "afile").write_text("x")
    (d / "exists.png").write_bytes(b"\x89PNG")
    (d / "dir.png").mkdir()
    os.symlink(d / "nowhere.png", d / "dangling.png")
    os.symlink(d / "loop2.toml", d / "loop.toml")
    os.symlink(d / "loop.toml", d / "loop2.toml")
    os.symlink(d / "loop3.png", d / "loop.png")
    os.symlink(d / "loop.png", d / "loop3.png")
    (d / "deep.toml").write_text("a = " + "[" * 3000 + "]" * 3000)
    (d / "latin.toml").write_bytes("name = 'caf\xe9'\n".encode("latin-1"))
    (d / "latin.csv").write_bytes("position_m,load_kN\n0,100\n# caf\xe9\n".encode("latin-1"))
    (d / "bad.toml").write_text("span_m = = 3\n")
    (d / "typo-bridge.toml").write_text(
        'type = "simply-supported"\nspann_m = 10.0\nEI_Nm2 = 1e10\nmass_kg_per_m = 1e4\n'
        "damping_percent = 1.0\n"
    )
    (d / "typo-train.toml").write_text("axle_positions_m = [0.0, 3.0]\naxle_load_kN = [100, 100]\n")
    if hasattr(os, "mkfifo"):
        os.mkfifo(d / "fifo.toml")


@pytest.fixture(scope="module")
def fixtures(tmp_path_factory):
    d = tmp_path_factory.mktemp("fuzz")
    _write_fixtures(d)
    return d


def _design_text(case_id, edit):
    if case_id == "factor-table":
        return 'bridge = "erri-d214-10m"\ntrain = "ICE2"\n[factor]\nname = "a"\n'
    if case_id == "bridge-number":
        return DESIGN.replace('bridge = "erri-d214-10m"', "bridge = 1").format(top="", more="")
    top, more = edit
    if top.startswith(("bridge =", "train =")):  # replaces the default line
        key = top.split("=")[0].strip()
        default = {"bridge": 'bridge = "erri-d214-10m"', "train": 'train = "ICE2"'}[key]
        return DESIGN.replace(default, top).format(top="", more=more)
    if top.startswith("speeds_kmh"):
        return DESIGN.replace('speeds_kmh = "280:300:10"', top).format(top="", more=more)
    return DESIGN.format(top=top, more=more)


@pytest.mark.parametrize("case_id, edit, argv, rc, phrase", CASES, ids=[c[0] for c in CASES])
def test_bad_command_line(case_id, edit, argv, rc, phrase, fixtures, tmp_path, capsys):
    if case_id == "bridge-fifo" and not hasattr(os, "mkfifo"):
        pytest.skip("no named pipes here")
    if argv is None:  # a design-file case
        design = tmp_path / "design.toml"
        design.write_text(_design_text(case_id, edit))
        argv = ["screen", str(design)]
    argv = [a.replace("{d}", str(fixtures)) for a in argv]
    got = main(argv)
    cap = capsys.readouterr()
    text = cap.err + cap.out
    assert got == rc, text
    assert phrase in text, text
    if rc == 2:
        errors = [ln for ln in cap.err.splitlines() if "error" in ln]
        assert len(errors) == 1, cap.err  # one line; warnings may precede it
        assert "Traceback" not in cap.err and "internal error" not in cap.err
        assert "modal-tbi modal-tbi" not in cap.err


def test_table_covers_every_outcome():
    by_rc = {}
    for c in CASES:
        by_rc[c[3]] = by_rc.get(c[3], 0) + 1
    assert set(by_rc) == {0, 2} and len(CASES) >= 60
