"""A seeded grammar of `modal-tbi` command lines, good and bad (the randomized campaign).

`generate(seed, n)` returns `n` `Case` objects; case ``i`` depends only on ``(seed, i)``, so a
case is reproduced by its seed and number whatever ``n`` is.  A case is a sub-command with a
random mix of valid values and mutations (bad numbers, misspelt names, malformed speed text,
garbled input files, awkward output paths).  Arguments hold two placeholders filled in when the
case is prepared: ``{in}``, the campaign's shared input folder (read-only by convention), and
``{c}``, the case's own folder (its files, pre-existing outputs, symbolic links).

Each value is labelled ``ok`` (valid), ``bad`` (the CLI must refuse it) or ``dubious`` (either
outcome is acceptable: an unusual but possibly legitimate value).  A case expects ``bad`` if any
of its values is bad, else ``dubious`` if any is, else ``ok``.  The expectation is not the
pass/fail rule (that is the policy: no traceback, no hang, no overwrite, one-line errors with
exit 2); it reports values the CLI accepts although they are bad, and valid runs it refuses.
"""

from __future__ import annotations

import random
import re
from dataclasses import dataclass, field

RANK = {"ok": 0, "dubious": 1, "bad": 2}

CATALOGUE_BRIDGES = [
    "ava",
    "bryngean",
    "erri-d214-10m",
    "norra-kungsvagen",
    "orrvik",
    "yang-wu-2001",
]
# trains with (two-layer) vehicle data: every interaction model applies
VEHICLE_TRAINS = ["ICE2", "{in}/car.toml"]
MF_TRAINS = [
    "regular:3,20,170",
    "regular:2,15,200",
    "HSLM-A1",
    "{in}/train.csv",
    "Eurostar",
    "freight:D4,3",
    "freight:Sgmmns-tare,2,TRAXX-F140AC",
]
TBI_MODELS = ["SIM", "RB2", "MM", "QC", "RB1"]

BRIDGE_SS = """# a copy of the ERRI D214 10 m beam
name = "campaign-beam"
type = "simply-supported"
span_m = 10.0
EI_Nm2 = 3.80312e9
mass_kg_per_m = 10000.0
damping_percent = 1.0
source = "campaign"
"""

BRIDGE_SPRING = """name = "campaign-frame"
type = "spring-supported"
span_m = 12.0
EI_Nm2 = 5e9
mass_kg_per_m = 15000.0
damping_percent = 2.0

[left]
k_v_N_per_m = 1.5e9
k_phi_Nm_per_rad = 1e9
mass_kg = 3e5
mass_length_m = 0.1

[right]
k_v_N_per_m = 1.5e9
k_phi_Nm_per_rad = 1e9
mass_kg = 3e5
mass_length_m = 0.1
"""

TRAIN_TOML = """name = "one ICE2 carriage"
axle_positions_m = [0.0, 2.5, 19.0, 21.5]
axle_loads_kN = [112.0, 112.0, 112.0, 112.0]
source = "campaign"

[[vehicle]]
name = "carriage"
n_axles = 4
car_body_mass_kg = 33930.0
car_body_pitch_inertia_kgm2 = 2.115e6
bogie_mass_kg = 2373.0
bogie_pitch_inertia_kgm2 = 1832.0
wheelset_mass_kg = 1728.0
primary_stiffness_kN_per_m = 1600.0
primary_damping_kNs_per_m = 20.0
secondary_stiffness_kN_per_m = 300.0
secondary_damping_kNs_per_m = 6.0
"""

TRAIN_CSV = "# name: three axles\n# source: campaign\nposition_m,load_kN\n0,150\n3,150\n20,150\n"

DESIGN_HEAD = """bridge = "{bridge}"
train = "{train}"
speeds_kmh = "200:210:5"
workers = 1
"""
FACTORS = {
    "EI": 'name = "EI"\nparameter = "EI"\nrelative = 0.05\n',
    "mass": 'name = "mass"\nparameter = "mass_per_length"\nrelative = 0.1\n',
    "damping": 'name = "damping"\nparameter = "damping_ratio"\nlow = 0.01\nhigh = 0.02\n',
    "load": 'name = "load"\nparameter = "axle_load"\nlow = 1.0\nhigh = 2.0\n',
}

#: the files every case may name as {in}/...: name -> text
INPUTS = {
    "bridge.toml": BRIDGE_SS,
    "frame.toml": BRIDGE_SPRING,
    "car.toml": TRAIN_TOML,
    "train.csv": TRAIN_CSV,
}


@dataclass
class Case:
    id: int
    command: str
    argv: list[str]
    files: dict[str, bytes] = field(default_factory=dict)  # case-folder name -> content
    existing: list[str] = field(default_factory=list)  # pre-existing outputs (case folder)
    symlinks: list[tuple[str, str]] = field(default_factory=list)  # (name, target) in {c}
    fifos: list[str] = field(default_factory=list)
    dirs: list[str] = field(default_factory=list)
    expect: str = "ok"
    tags: list[str] = field(default_factory=list)

    def mark(self, what: str, label: str) -> None:
        if label != "ok":
            self.tags.append(f"{what} [{label}]")
        if RANK[label] > RANK[self.expect]:
            self.expect = label

    @property
    def force(self) -> bool:
        return "--force" in self.argv


# --------------------------------------------------------------------------------------------
# values


def _choice(rng, table):
    """table: list of (value, label); returns one."""
    return table[rng.randrange(len(table))]


BAD_NUMBERS = [
    ("0", "bad"),
    ("-1", "bad"),
    ("-200", "bad"),
    ("nan", "bad"),
    ("NaN", "bad"),
    ("inf", "bad"),
    ("-inf", "bad"),
    ("1e400", "bad"),
    ("abc", "bad"),
    ("", "bad"),
    (" ", "bad"),
    ("1,5", "bad"),
    ("0x10", "bad"),
    ("٣", "dubious"),  # an Arabic-Indic digit: float() accepts it
    ("١٢٠", "dubious"),
    ("²", "bad"),
    ("1e12", "dubious"),
    ("1e308", "dubious"),
    ("1e-300", "dubious"),
    ("--", "bad"),
    ("200km/h", "bad"),
    ("ä", "bad"),
]

SPEEDS_OK = ["200:210:5", "200,250", "250", "180:200:10", "200:200:1", " 200:210:5 "]
SPEEDS_BAD = [
    ("200:100:5", "bad"),
    ("1e12", "bad"),
    ("a:b:c", "bad"),
    ("200:210:0", "bad"),
    ("200:210:-5", "bad"),
    ("", "bad"),
    (":", "bad"),
    ("::", "bad"),
    ("200:", "bad"),
    ("nan", "bad"),
    ("inf", "bad"),
    ("100,inf", "bad"),
    ("-100:-50:10", "bad"),
    ("0:10:5", "bad"),
    ("200:210:5:1", "bad"),
    ("200;210", "bad"),
    ("1:1e9:1", "bad"),
    ("200:210:1e-12", "bad"),
    ("1e12:1e12:1", "bad"),
    ("200,,210", "dubious"),
    ("200 : 210 : 5", "dubious"),
    ("２００", "dubious"),  # full-width digits
    ("200:210:nan", "bad"),
    ("nan:210:5", "bad"),
    ("200:inf:5", "bad"),
    ("1e-300", "bad"),
    ("5", "dubious"),  # a very slow passage
    ("2000", "dubious"),  # implausibly fast (a warning)
    ("200:210", "dubious"),
    (",", "bad"),
    ("🚄", "bad"),
    ("-200", "bad"),
    ("0", "bad"),
]

BRIDGE_OK = CATALOGUE_BRIDGES + ["AVA", "Erri-D214-10m", "{in}/bridge.toml", "{in}/frame.toml"]
BRIDGE_BAD = [
    ("erri-d214-1Om", "bad"),
    ("avaa", "bad"),
    ("brygean", "bad"),
    ("", "bad"),
    (" ", "bad"),
    ("ävä", "bad"),
    ("🌉", "bad"),
    ("nosuch", "bad"),
    ("{c}/missing.toml", "bad"),
    ("{c}", "bad"),
    ("{in}/car.toml", "bad"),  # a train file as the bridge
    ("{in}/train.csv", "bad"),
    ("-", "bad"),
    ("x" * 5000, "bad"),
    ("{c}/" + "y" * 300 + ".toml", "bad"),
    ("/dev/null", "bad"),
    ("ICE2", "bad"),
    ("erri-d214-10m ", "dubious"),
    ("../ava", "bad"),
]

TRAIN_BAD = [
    ("regular:3,20", "bad"),
    ("regular:0,20,170", "bad"),
    ("regular:-3,20,170", "bad"),
    ("regular:3,-20,170", "bad"),
    ("regular:3,0,170", "bad"),
    ("regular:3,20,-170", "bad"),
    ("regular:3,20,0", "bad"),
    ("regular:3,20,nan", "bad"),
    ("regular:3,inf,170", "bad"),
    ("regular:1e9,20,170", "bad"),
    ("regular:100000000,1,170", "bad"),
    ("regular:a,b,c", "bad"),
    ("regular:", "bad"),
    ("regular:3.5,20,170", "bad"),
    ("regular:3,20,170,5", "bad"),
    ("freight:D4", "bad"),
    ("freight:D4,0", "bad"),
    ("freight:D4-tare,3", "bad"),
    ("freight:D4,3,Vectron", "bad"),
    ("freight:Q9,3", "bad"),
    ("freight:D4,3,3xTRAXX-F140AC", "bad"),
    ("Regular:3,20,170", "dubious"),
    ("ICE3", "bad"),
    ("", "bad"),
    ("HSLM-A11", "bad"),
    ("HSLM-A0", "bad"),
    ("hslm-a", "dubious"),
    ("ice2", "ok"),
    ("{in}/bridge.toml", "bad"),
    ("{c}/missing.csv", "bad"),
    ("{c}", "bad"),
    ("🚆", "bad"),
    ("x" * 5000, "bad"),
]

OUT_FORMATS = {
    "run": (".csv", ".json", ".npz"),
    "sweep": (".json", ".csv", ".npz", ".nc"),
    "damping-curve": (".csv", ".json", ".nc"),
    "span-sweep": (".csv", ".json"),
}
PLOT_OK = (".png", ".pdf", ".svg", ".jpg")


def _path_slot(rng, case: Case, flag: str, formats, mutate: bool, stem: str) -> list[str]:
    """An --out / --plot value (and the files it needs in the case folder)."""
    ext = rng.choice(formats)
    if not mutate:
        kind = rng.choice(["new", "new", "new", "unicode", "existing-force"])
    else:
        kind = rng.choice(
            [
                "wrong-ext",
                "no-ext",
                "empty",
                "blank",
                "folder",
                "missing-folder",
                "parent-file",
                "sys",
                "proc",
                "existing",
                "existing",
                "existing",
                "dangling",
                "loop",
                "long",
                "tilde",
                "dotname",
                "upper-ext",
                "fifo-force",
                "other-ext",
            ]
        )
    name = f"{stem}{ext}"
    label = "ok"
    if kind == "new":
        value = f"{{c}}/{name}"
    elif kind == "unicode":
        value = f"{{c}}/résumé ✓ {stem}{ext}"
    elif kind == "existing-force":
        value = f"{{c}}/{name}"
        case.existing.append(name)
        if "--force" not in case.argv:
            case.argv.append("--force")
    elif kind == "wrong-ext":
        value, label = (
            f"{{c}}/{stem}{rng.choice(['.txt', '.xyz', '.toml', '.json.bak', '.'])}",
            "bad",
        )
    elif kind == "other-ext":  # a format of another command
        others = [e for e in (".csv", ".json", ".npz", ".nc", ".png", ".txt") if e not in formats]
        value, label = f"{{c}}/{stem}{rng.choice(others)}", "bad"
    elif kind == "no-ext":
        value, label = f"{{c}}/{stem}", "bad"
    elif kind == "empty":
        value, label = "", "bad"
    elif kind == "blank":
        value, label = "   ", "bad"
    elif kind == "folder":
        case.dirs.append(f"dir{ext}")
        value, label = f"{{c}}/dir{ext}", "bad"
    elif kind == "missing-folder":
        value, label = f"{{c}}/nodir/{name}", "bad"
    elif kind == "parent-file":
        case.files["afile"] = b"x"
        value, label = f"{{c}}/afile/{name}", "bad"
    elif kind == "sys":
        value, label = f"/sys/{name}", "bad"
    elif kind == "proc":
        value, label = f"/proc/{name}", "bad"
    elif kind == "existing":
        case.existing.append(name)
        value = f"{{c}}/{name}"
        label = "bad"  # unless --force is added below
    elif kind == "dangling":
        case.symlinks.append((name, "{c}/nowhere" + ext))
        value, label = f"{{c}}/{name}", "bad"
    elif kind == "loop":
        case.symlinks.append((name, "{c}/loop2" + ext))
        case.symlinks.append(("loop2" + ext, "{c}/" + name))
        value, label = f"{{c}}/{name}", "bad"
    elif kind == "long":
        value, label = "{c}/" + "a" * 300 + ext, "bad"
    elif kind == "tilde":
        value, label = f"~nosuchuser/{name}", "bad"
    elif kind == "dotname":
        value, label = f"{{c}}/{ext}", "dubious"
    elif kind == "upper-ext":
        value, label = f"{{c}}/{stem}{ext.upper()}", "dubious"
    elif kind == "fifo-force":  # --force over a named pipe: writing would wait for a reader
        case.fifos.append(name)
        value, label = f"{{c}}/{name}", "dubious"
        if "--force" not in case.argv:
            case.argv.append("--force")
    else:  # pragma: no cover
        raise AssertionError(kind)
    case.mark(f"{flag} {kind} {value[:60]!r}", label)
    return [flag, value]


# --------------------------------------------------------------------------------------------
# garbled files


def _random_bytes(rng, n):
    return bytes(rng.randrange(256) for _ in range(n))


def _lines_with_values(text):
    return [i for i, ln in enumerate(text.splitlines()) if "=" in ln and not ln.startswith("#")]


WRONG_VALUES = [
    ('"abc"', "bad"),
    ("true", "bad"),
    ("[1, 2]", "bad"),
    ("{ a = 1 }", "bad"),
    ("-1.0", "bad"),
    ("0", "bad"),
    ("0.0", "bad"),
    ("nan", "bad"),
    ("inf", "bad"),
    ("-inf", "bad"),
    ("1e308", "dubious"),
    ("1e-300", "dubious"),
    ('""', "bad"),
    ("[]", "bad"),
    ("1979-05-27T07:32:00Z", "bad"),
    ('"1e9"', "bad"),
]


def mutate_toml(rng, text: str, kind_hint: str) -> tuple[bytes, str, str]:
    """A garbled version of a valid TOML text: (content, label, description)."""
    lines = text.splitlines()
    idx = _lines_with_values(text)
    op = rng.choice(
        [
            "truncate",
            "insert-bytes",
            "random-bytes",
            "empty",
            "delete-key",
            "delete-key",
            "unknown-key",
            "typo-key",
            "wrong-value",
            "wrong-value",
            "wrong-value",
            "nested-table",
            "duplicate-key",
            "deep",
            "latin1",
            "bom",
            "crlf",
            "long-string",
            "array-table",
            "syntax",
        ]
    )
    label = "bad"
    if op == "truncate":
        data = text.encode()
        data = data[: rng.randrange(len(data))]
        label = "dubious"
    elif op == "insert-bytes":
        data = text.encode()
        k = rng.randrange(len(data))
        data = data[:k] + _random_bytes(rng, rng.randint(1, 8)) + data[k:]
        label = "dubious"
    elif op == "random-bytes":
        data = _random_bytes(rng, rng.randint(1, 300))
        label = "bad"
    elif op == "empty":
        data = b""
    elif op == "delete-key":
        i = rng.choice(idx)
        key = lines[i].split("=")[0].strip()
        label = "dubious" if key in ("name", "source", "workers") else "bad"
        data = "\n".join(ln for j, ln in enumerate(lines) if j != i).encode()
    elif op == "unknown-key":
        i = rng.choice(idx)
        lines.insert(i + 1, rng.choice(["spam = 1", 'colour = "red"', "über = 2", "x = [1]"]))
        data = "\n".join(lines).encode()
    elif op == "typo-key":
        i = rng.choice(idx)
        key, _, val = lines[i].partition("=")
        key = key.strip()
        k = rng.randrange(len(key))
        key = key[:k] + key[k + 1 :] if len(key) > 1 else key + "x"
        lines[i] = f"{key} ={val}"
        data = "\n".join(lines).encode()
    elif op == "wrong-value":
        i = rng.choice(idx)
        key = lines[i].split("=")[0].strip()
        val, label = _choice(rng, WRONG_VALUES)
        if key in ("name", "source", "description"):
            label = "dubious" if val.startswith('"') else "bad"
        if key in ("n_axles",) and val in ("1e308", "1e-300"):
            label = "bad"
        lines[i] = f"{key} = {val}"
        data = "\n".join(lines).encode()
    elif op == "nested-table":
        extra = rng.choice(
            ["[spam]\nx = 1", "[left.sub]\nk = 1", "[a.b.c.d]\ne = 2", "[vehicle]\nn_axles = 4"]
        )
        data = (text + "\n" + extra + "\n").encode()
    elif op == "duplicate-key":
        i = rng.choice(idx)
        lines.insert(i + 1, lines[i])
        data = "\n".join(lines).encode()
    elif op == "deep":
        data = (text + "\nz = " + "[" * 5000 + "]" * 5000 + "\n").encode()
    elif op == "latin1":
        data = (text + "\n# caf").encode() + b"\xe9\n"
    elif op == "bom":
        data = b"\xef\xbb\xbf" + text.encode()
        label = "dubious"
    elif op == "crlf":
        data = text.replace("\n", "\r\n").encode()
        label = "ok"
    elif op == "long-string":
        i = rng.choice(idx)
        key = lines[i].split("=")[0].strip()
        lines[i] = f'{key} = "{"ab" * 50000}"'
        label = "dubious" if key in ("name", "source") else "bad"
        data = "\n".join(lines).encode()
    elif op == "array-table":  # [x] <-> [[x]]
        if "[[" in text:
            data = text.replace("[[", "[").replace("]]", "]").encode()
        elif "[left]" in text:
            data = text.replace("[left]", "[[left]]").encode()
        else:
            data = (text + "\n[[span_m]]\n").encode()
    else:  # syntax
        i = rng.choice(idx)
        lines[i] = lines[i].replace("=", rng.choice(["= =", ":", "==", ""]), 1)
        data = "\n".join(lines).encode()
    return data, label, f"{kind_hint} {op}"


def mutate_csv(rng) -> tuple[bytes, str, str]:
    head = "position_m,load_kN\n"
    rows = ["0,150", "3,150", "20,150"]
    op = rng.choice(
        [
            "header-typo",
            "missing-column",
            "extra-column",
            "non-numeric",
            "negative",
            "zero-load",
            "nan",
            "inf",
            "unsorted",
            "duplicate",
            "first-not-0",
            "empty",
            "header-only",
            "semicolon",
            "random-bytes",
            "latin1",
            "bom",
            "crlf",
            "blank-lines",
            "many-rows",
            "trailing-comma",
            "huge-load",
            "no-header",
        ]
    )
    label = "bad"
    if op == "header-typo":
        data = "positon_m,load_kN\n" + "\n".join(rows)
    elif op == "missing-column":
        data = "position_m\n0\n3\n20\n"
    elif op == "extra-column":
        data = "position_m,load_kN,extra\n0,150,1\n3,150,1\n"
        label = "dubious"
    elif op == "non-numeric":
        data = head + "0,150\n3,abc\n"
    elif op == "negative":
        data = head + "0,150\n3,-150\n"
    elif op == "zero-load":
        data = head + "0,0\n3,150\n"
    elif op == "nan":
        data = head + "0,nan\n3,150\n"
    elif op == "inf":
        data = head + "0,150\ninf,150\n"
    elif op == "unsorted":
        data = head + "0,150\n20,150\n3,150\n"
    elif op == "duplicate":
        data = head + "0,150\n3,150\n3,150\n"
    elif op == "first-not-0":
        data = head + "5,150\n8,150\n"
    elif op == "empty":
        data = ""
    elif op == "header-only":
        data = head
    elif op == "semicolon":
        data = "position_m;load_kN\n0;150\n3;150\n"
    elif op == "random-bytes":
        return _random_bytes(rng, rng.randint(1, 200)), "bad", "csv random-bytes"
    elif op == "latin1":
        return (head + "0,150\n# caf").encode() + b"\xe9\n", "bad", "csv latin1"
    elif op == "bom":
        return b"\xef\xbb\xbf" + (head + "\n".join(rows)).encode(), "dubious", "csv bom"
    elif op == "crlf":
        data = (head + "\n".join(rows) + "\n").replace("\n", "\r\n")
        label = "ok"
    elif op == "blank-lines":
        data = head + "\n0,150\n\n3,150\n\n"
        label = "dubious"
    elif op == "many-rows":
        data = head + "\n".join(f"{3 * i},150" for i in range(200000))
        label = "dubious"
    elif op == "trailing-comma":
        data = head + "0,150,\n3,150,\n"
        label = "dubious"
    elif op == "huge-load":
        data = head + "0,1e308\n3,1e308\n"
        label = "dubious"
    else:  # no-header
        data = "\n".join(rows)
    return data.encode(), label, f"csv {op}"


DESIGN_EDITS = [  # (top-level line or replacement, label)
    ('log = "false"', "bad"),
    ('respons = "displacement"', "bad"),
    ('response = "accel"', "bad"),
    ('response = "reduction"', "bad"),  # with MF
    ('model = "SMI"', "bad"),
    ('model = ""', "bad"),
    ("model = 3", "bad"),
    ('generators = "C=AAB"', "bad"),
    ('generators = "C=B"', "bad"),
    ('generators = "E=AB"', "bad"),
    ("generators = 3", "bad"),
    ("generators = { C = 1 }", "bad"),
    ('generators = ""', "dubious"),
    ("workers = 0", "bad"),
    ("workers = -1", "bad"),
    ("workers = 100000", "bad"),
    ('workers = "2"', "bad"),
    ("workers = 1.5", "bad"),
    ("workers = true", "bad"),
    ('scheduler = "tcp://10.0.0.1:8786"', "bad"),
    ('scheduler = ""', "bad"),
    ("scheduler = 5", "bad"),
    ("[spam]\nx = 1", "bad"),
    ("log = 1", "bad"),
]
DESIGN_REPLACE = [  # (old, new, label)
    ('speeds_kmh = "200:210:5"', 'speeds_kmh = [200, "x"]', "bad"),
    ('speeds_kmh = "200:210:5"', 'speeds_kmh = "210:200:1"', "bad"),
    ('speeds_kmh = "200:210:5"', "speeds_kmh = []", "bad"),
    ('speeds_kmh = "200:210:5"', "speeds_kmh = [200, 210]", "ok"),
    ('speeds_kmh = "200:210:5"', "speeds_kmh = 200", "dubious"),
    ('speeds_kmh = "200:210:5"', 'speeds_kmh = "nan"', "bad"),
    ('speeds_kmh = "200:210:5"', 'speeds_kmh = "1:1e9:1"', "bad"),
    ('speeds_kmh = "200:210:5"', "speeds_kmh = [200, inf]", "bad"),
    ('speeds_kmh = "200:210:5"', "speeds_kmh = [-200]", "bad"),
    ('speeds_kmh = "200:210:5"', "", "dubious"),  # the default band: 201 speeds
    ('bridge = "{bridge}"', "bridge = 1", "bad"),
    ('bridge = "{bridge}"', 'bridge = ""', "bad"),
    ('bridge = "{bridge}"', 'bridge = "../elsewhere/b.toml"', "bad"),
    ('bridge = "{bridge}"', 'bridge = "nosuch"', "bad"),
    ('bridge = "{bridge}"', 'bridge = "missing.toml"', "bad"),
    ('bridge = "{bridge}"', 'bridge = "."', "bad"),
    ('bridge = "{bridge}"', "", "bad"),
    ('bridge = "{bridge}"', 'bridge = ["ava"]', "bad"),
    ('bridge = "{bridge}"', 'bridge = "garbled.toml"', "bad"),
    ('train = "{train}"', "train = 1", "bad"),
    ('train = "{train}"', 'train = "ICE3"', "bad"),
    ('train = "{train}"', 'train = "regular:3,20"', "bad"),
    ('train = "{train}"', 'train = "sub/t.toml"', "bad"),
    ('train = "{train}"', "", "bad"),
    ('train = "{train}"', 'train = "HSLM-A"', "dubious"),
    ('train = "{train}"', 'train = "/etc/passwd"', "bad"),
]
FACTOR_EDITS = [  # an extra [[factor]] table, label
    ('name = "EI2"\nparameter = "EI"\nrelative = 0.1', "bad"),  # parameter used twice
    ('name = "EI"\nparameter = "k_v"\nlow = 1e9\nhigh = 2e9', "bad"),  # name used twice
    ('name = "m"\nparameter = "mass_per_length"\nlow = 1000.0\nhigh = 1000.0', "bad"),
    ('name = "m"\nparameter = "mass_per_length"\nrelative = 0.0', "bad"),
    ('name = "m"\nparameter = "mass_per_length"\nrelative = 1.5', "bad"),
    ('name = "m"\nparameter = "mass_per_length"\nrelative = -0.1', "bad"),
    ('name = "m"\nparameter = "mass_per_length"\nrelative = nan', "bad"),
    ('name = "m"\nparameter = "mass_per_length"\nrelative = 0.1\nlow = 1.0', "bad"),
    ('name = "m"\nparameter = "mass_per_length"\nlow = "a"\nhigh = 1000.0', "bad"),
    ('name = "m"\nparameter = "mass_per_length"\nlow = -5.0\nhigh = 1000.0', "bad"),
    ('name = "m"\nparameter = "mass_per_length"\nlow = 1000.0', "bad"),
    ('name = "m"\nparameter = "mass_per_length"', "bad"),
    ('name = "m"\nparameter = "mass_per_length"\nlow = inf\nhigh = 1000.0', "bad"),
    ('name = "m"\nparameter = "mass_per_length"\nrelativ = 0.1', "bad"),
    ('name = "c"\nparameter = "E1"\nrelative = 0.1', "bad"),
    ('name = "a*b"\nparameter = "k_v"\nlow = 1e9\nhigh = 2e9', "bad"),
    ('name = "kp"\nparameter = "primary_stiffness"\nrelative = 0.1', "bad"),  # MF
    ('name = ""\nparameter = "k_v"\nlow = 1e9\nhigh = 2e9', "bad"),
    ('name = 5\nparameter = "k_v"\nlow = 1e9\nhigh = 2e9', "bad"),
    ('parameter = "k_v"\nlow = 1e9\nhigh = 2e9', "bad"),
    ('name = "mod"\nparameter = "model"\nlow = "MF"\nhigh = "XYZ"', "bad"),
    ('name = "mod"\nparameter = "model"\nlow = 1\nhigh = 2', "bad"),
    ('name = "tr"\nparameter = "train"\nlow = "ICE2"\nhigh = "ICE3"', "bad"),
    ('name = "d"\nparameter = "damping_ratio"\nlow = 0.5\nhigh = 2.0', "bad"),  # 200 %
    ('name = "kv"\nparameter = "k_v"\nlow = 1e9\nhigh = 2e9', "dubious"),  # simply supported
    ('name = "m"\nparameter = "mass_per_length"\nlow = 1e-300\nhigh = 1e308', "dubious"),
    ("unicode-name", "ok"),  # the first factor renamed 'üñí'
]


def _design(rng, case: Case, mutate: bool) -> str:
    """Writes design.toml (and the files it names) into the case folder; returns its argv path."""
    bridge = rng.choice(["erri-d214-10m", "ava", "b.toml", "orrvik"])
    train = rng.choice(["regular:3,20,170", "ICE2", "t.csv"])
    if bridge == "b.toml":
        case.files["b.toml"] = BRIDGE_SS.encode()
    if train == "t.csv":
        case.files["t.csv"] = TRAIN_CSV.encode()
    names = rng.sample(sorted(FACTORS), rng.choice([1, 2, 2, 3]))
    if "load" not in names and rng.random() < 0.5:
        names.append("load")
    if len(names) < 2:  # a design needs two factors (no draw: the other cases do not change)
        names.append(next(n for n in sorted(FACTORS) if n not in names))
    head = DESIGN_HEAD
    factors = ["[[factor]]\n" + FACTORS[n] for n in names]
    extra_top = ""
    if mutate:
        what = rng.choice(["edit", "replace", "factor", "factor", "garble", "garble-file", "path"])
        if what == "edit":
            line, label = _choice(rng, DESIGN_EDITS)
            extra_top = line + "\n"
            case.mark(f"design {line!r}", label)
        elif what == "replace":
            old, new, label = _choice(rng, DESIGN_REPLACE)
            if new == 'bridge = "garbled.toml"':
                data, lab2, desc = mutate_toml(rng, BRIDGE_SS, "design-bridge")
                case.files["garbled.toml"] = data
                label = lab2
                case.mark(f"design bridge file {desc}", label)
            else:
                case.mark(f"design {old!r} -> {new!r}", label)
            head = head.replace(old, new)
        elif what == "factor":
            body, label = _choice(rng, FACTOR_EDITS)
            if 'parameter = "EI"' in body or body.startswith('name = "EI"'):
                if "EI" not in names:  # the edit repeats the EI factor's parameter or name
                    names.insert(0, "EI")
                    factors.insert(0, "[[factor]]\n" + FACTORS["EI"])
            if body == "unicode-name":
                factors[0] = re.sub('name = "[^"]*"', 'name = "üñí"', factors[0], count=1)
            else:
                factors.append("[[factor]]\n" + body + "\n")
            case.mark(f"design factor {body!r}", label)
        elif what == "garble":
            text = (head + "\n".join(factors)).format(bridge=bridge, train=train)
            data, label, desc = mutate_toml(rng, text, "design")
            case.files["design.toml"] = data
            case.mark(desc, label)
            return "{c}/design.toml"
        elif what == "garble-file":  # a garbled bridge or train file named in a valid design
            if rng.random() < 0.5:
                data, label, desc = mutate_toml(rng, BRIDGE_SS, "design-bridge-file")
                case.files["b.toml"] = data
                bridge = "b.toml"
            else:
                data, label, desc = mutate_csv(rng)
                case.files["t.csv"] = data
                train = "t.csv"
            case.mark(desc, label)
        else:
            p, label = _choice(
                rng,
                [
                    ("{c}/missing.toml", "bad"),
                    ("{c}", "bad"),
                    ("", "bad"),
                    ("{in}/bridge.toml", "bad"),
                    ("{in}/train.csv", "bad"),
                    ("{c}/" + "d" * 300 + ".toml", "bad"),
                    ("/dev/null", "bad"),
                    ("{c}/design.json", "dubious"),
                ],
            )
            text = (head + "\n".join(factors)).format(bridge=bridge, train=train)
            case.files["design.json"] = text.encode()
            case.mark(f"design path {p!r}", label)
            return p
    text = (head + extra_top + "\n".join(factors)).format(bridge=bridge, train=train)
    case.files["design.toml"] = text.encode()
    return "{c}/design.toml"


# --------------------------------------------------------------------------------------------
# sub-commands


class _Slots:
    """Which of a command's slots are mutated: k of them, drawn at random."""

    def __init__(self, rng, names):
        k = rng.choices([0, 1, 2, 3], weights=[15, 55, 20, 10])[0]
        self.mutated = set(rng.sample(names, min(k, len(names))))

    def __call__(self, name):
        return name in self.mutated


def _num(rng, case, flag, valid, mutate, extra_bad=(), relabel=None):
    if mutate:
        value, label = _choice(rng, BAD_NUMBERS + list(extra_bad))
        label = (relabel or {}).get(value, label)
    else:
        value, label = rng.choice(valid), "ok"
    case.mark(f"{flag} {value!r}", label)
    return [flag, value]


def _bridge(rng, case, mutate):
    if not mutate:
        return rng.choice(BRIDGE_OK)
    r = rng.random()
    if r < 0.35:  # a garbled bridge file
        base = rng.choice([BRIDGE_SS, BRIDGE_SPRING])
        data, label, desc = mutate_toml(rng, base, "bridge")
        case.files["bridge.toml"] = data
        case.mark(desc, label)
        return "{c}/bridge.toml"
    value, label = _choice(rng, BRIDGE_BAD)
    case.mark(f"bridge {value[:40]!r}", label)
    return value


def _train(rng, case, mutate, need_vehicle=False):
    """Returns (argv value, has vehicle data)."""
    if not mutate:
        if need_vehicle or rng.random() < 0.4:
            t = rng.choice(VEHICLE_TRAINS)
            return t, True
        return rng.choice(MF_TRAINS), False
    r = rng.random()
    if r < 0.2:
        data, label, desc = mutate_toml(rng, TRAIN_TOML, "train")
        case.files["train.toml"] = data
        case.mark(desc, label)
        return "{c}/train.toml", True
    if r < 0.4:
        data, label, desc = mutate_csv(rng)
        case.files["train.csv"] = data
        case.mark(desc, label)
        if need_vehicle:
            case.mark("csv train has no vehicle data", "bad")
        return "{c}/train.csv", False
    value, label = _choice(rng, TRAIN_BAD)
    if need_vehicle and value != "ice2":
        label = "bad"
    case.mark(f"train {value[:40]!r}", label)
    return value, value == "ice2"


def _modes_opts(rng, case, mutate):
    if not mutate:
        r = rng.random()
        if r < 0.3:
            return ["--n-modes", rng.choice(["1", "2", "3", "4"])]
        if r < 0.5:
            return ["--fmax", rng.choice(["30", "50", "100"])]
        return []
    which = rng.choice(["n", "fmax", "both"])
    if which == "both":
        case.mark("--n-modes with --fmax", "bad")
        return ["--n-modes", "2", "--fmax", "30"]
    if which == "n":
        v, label = _choice(
            rng,
            [
                ("0", "bad"),
                ("-1", "bad"),
                ("x", "bad"),
                ("1.5", "bad"),
                ("1000000", "bad"),
                ("99999999999999999999", "bad"),
                ("", "bad"),
                ("200", "dubious"),
                ("nan", "bad"),
            ],
        )
        case.mark(f"--n-modes {v!r}", label)
        return ["--n-modes", v]
    v, label = _choice(
        rng,
        [
            ("0", "bad"),
            ("-5", "bad"),
            ("nan", "bad"),
            ("inf", "bad"),
            ("1", "bad"),
            ("1e12", "bad"),
            ("abc", "bad"),
            ("", "bad"),
            ("5000", "dubious"),
            ("1e308", "bad"),
        ],
    )
    case.mark(f"--fmax {v!r}", label)
    return ["--fmax", v]


def _cmd_listing(rng, case):
    cmd = case.command
    if rng.random() < 0.3:
        case.argv += [cmd, "--json"]
    else:
        case.argv += [cmd]
    if rng.random() < 0.4:
        junk, label = _choice(
            rng,
            [
                ("--bogus", "bad"),
                ("extra", "bad"),
                ("--json=1", "bad"),
                ("-x", "bad"),
                ("—json", "bad"),
                ("--js", "ok"),
            ],
        )
        case.argv.append(junk)
        case.mark(f"junk {junk!r}", label)


def _cmd_modes(rng, case):
    s = _Slots(rng, ["bridge", "modes", "plot"])
    case.argv += ["modes", _bridge(rng, case, s("bridge"))]
    case.argv += _modes_opts(rng, case, s("modes"))
    if rng.random() < 0.4:
        case.argv.append("--json")
    if s("plot") or rng.random() < 0.3:
        case.argv += _path_slot(rng, case, "--plot", PLOT_OK, s("plot"), "modes")
    _maybe_force(rng, case)


def _maybe_force(rng, case):
    if "--force" not in case.argv and rng.random() < 0.2:
        case.argv.append("--force")
    # an existing file is bad only without --force
    if case.force:
        case.tags = [t.replace(" existing ", " existing+force ") for t in case.tags]


def _models_for(rng, vehicle, mutate, case, flag, many):
    if not mutate:
        if vehicle and rng.random() < 0.5:
            pool = TBI_MODELS
            if many:
                return ",".join(["MF"] + rng.sample(pool, rng.randint(1, 2)))
            return rng.choice(pool)
        return "MF"
    v, label = _choice(
        rng,
        [
            ("XYZ", "bad"),
            ("", "bad" if not many else "bad"),
            (",", "bad"),
            ("mf", "dubious"),
            ("MF,MF", "dubious"),
            ("SIM" if not vehicle else "SMI", "bad"),
            ("MF,", "dubious"),
            ("MF;SIM", "bad"),
            ("M F", "bad"),
            ("RB3", "bad"),
            ("🚂", "bad"),
        ],
    )
    case.mark(f"{flag} {v!r}", label)
    return v


def _cmd_run_sweep(rng, case):
    cmd = case.command
    names = [
        "bridge",
        "train",
        "speed",
        "model",
        "modes",
        "zeta",
        "points",
        "spp",
        "method",
        "out",
        "plot",
    ]
    s = _Slots(rng, names)
    case.argv.append(cmd)
    case.argv.append(_bridge(rng, case, s("bridge")))
    train, vehicle = _train(rng, case, s("train"))
    case.argv.append(train)
    if cmd == "run":
        case.argv += _num(rng, case, "--speed", ["150", "200", "250.5", "300"], s("speed"))
        model = _models_for(rng, vehicle, s("model"), case, "--model", many=False)
        if model != "MF" or rng.random() < 0.3:
            case.argv += ["--model", model]
        if s("method") or (model in TBI_MODELS and train != "ICE2" and rng.random() < 0.2):
            if s("method"):
                v, label = _choice(
                    rng, [("rk4", "bad"), ("", "bad"), ("IVP", "bad"), ("fixed", "bad")]
                )
                case.mark(f"--method {v!r}", label)
            else:
                v = "ivp"
            case.argv += ["--method", v]
    else:
        if s("speed"):
            v, label = _choice(rng, SPEEDS_BAD)
            case.mark(f"--speeds {v!r}", label)
        else:
            v = rng.choice(SPEEDS_OK)
        case.argv += ["--speeds", v]
        models = _models_for(rng, vehicle, s("model"), case, "--models", many=True)
        if models != "MF" or rng.random() < 0.3:
            case.argv += ["--models", models]
    case.argv += _modes_opts(rng, case, s("modes"))
    if s("zeta") or rng.random() < 0.2:
        case.argv += _num(
            rng,
            case,
            "--delta-zeta",
            ["0", "0.5", "2"],
            s("zeta"),
            extra_bad=[("50", "bad"), ("80", "bad"), ("49.9", "dubious")],
            relabel={
                "0": "ok",
                "1e-300": "ok",
                "1e12": "bad",
                "1e308": "bad",
                "٣": "dubious",
                "١٢٠": "bad",
            },
        )
    if s("points") or rng.random() < 0.2:
        if s("points"):
            v, label = _choice(
                rng,
                [
                    ("-1", "bad"),
                    ("1000", "bad"),
                    ("a,b", "bad"),
                    (",", "dubious"),
                    ("", "dubious"),
                    ("nan", "bad"),
                    ("inf", "bad"),
                    ("1e308", "bad"),
                    ("1;2", "bad"),
                    ("0", "dubious"),
                    (",".join(["1"] * 5000), "dubious"),
                ],
            )
            case.mark(f"--points {v[:30]!r}", label)
        else:
            v = rng.choice(["1,3", "2.5", "1, 2, 3"])
        case.argv += ["--points", v]
    if rng.random() < 0.15:
        case.argv.append("--deck-max")
    if s("spp") or rng.random() < 0.1:
        case.argv += _num(
            rng,
            case,
            "--steps-per-period",
            ["10", "20"],
            s("spp"),
            extra_bad=[("1e6", "dubious"), ("0.5", "dubious")],
        )
    for flag in ("--no-convective", "--no-sim-wheel-mass", "--json"):
        if rng.random() < 0.15:
            case.argv.append(flag)
    if s("out") or rng.random() < 0.3:
        case.argv += _path_slot(rng, case, "--out", OUT_FORMATS[cmd], s("out"), cmd)
    if s("plot") or rng.random() < 0.15:
        case.argv += _path_slot(rng, case, "--plot", PLOT_OK, s("plot"), cmd + "-fig")
    _maybe_force(rng, case)


def _cmd_fit(rng, case):
    s = _Slots(rng, ["bridge", "train", "model", "speeds", "criterion", "modes"])
    case.argv.append("fit-damping")
    case.argv.append(_bridge(rng, case, s("bridge")))
    train, _ = _train(rng, case, s("train"), need_vehicle=True)
    case.argv.append(train)
    if s("model"):
        v, label = _choice(
            rng,
            [("XYZ", "bad"), ("", "bad"), ("MF", "bad"), ("sim", "dubious"), ("SIM,RB2", "bad")],
        )
        case.mark(f"--model {v!r}", label)
        case.argv += ["--model", v]
    elif rng.random() < 0.3:
        case.argv += ["--model", rng.choice(["SIM", "RB2"])]
    if s("speeds"):
        v, label = _choice(rng, SPEEDS_BAD)
        case.mark(f"--speeds {v!r}", label)
    else:
        v = rng.choice(["200:210:5", "180:200:10"])
    case.argv += ["--speeds", v]
    if s("criterion"):
        v, label = _choice(rng, [("best", "bad"), ("", "bad"), ("Highest-Peak", "bad")])
        case.mark(f"--criterion {v!r}", label)
        case.argv += ["--criterion", v]
    elif rng.random() < 0.3:
        case.argv += ["--criterion", rng.choice(["highest-peak", "per-resonance", "envelope"])]
    case.argv += _modes_opts(rng, case, s("modes"))
    if rng.random() < 0.3:
        case.argv.append("--json")


SPANS_BAD = [
    ("0", "bad"),
    ("-5", "bad"),
    ("a", "bad"),
    ("10:5:1", "bad"),
    ("1e12", "bad"),
    ("nan", "bad"),
    ("2:3:1", "bad"),
    ("", "bad"),
    ("10:10:0", "bad"),
    ("inf", "bad"),
    ("1:1e9:1", "bad"),
    ("10,", "dubious"),
    ("1e-300", "bad"),
    ("200", "dubious"),
]


def _batch_common(rng, case, s, cmd):
    if s("spans"):
        v, label = _choice(rng, SPANS_BAD)
        case.mark(f"--spans {v!r}", label)
    else:
        v = rng.choice(["10", "8", "8:10:2"])
    case.argv += ["--spans", v]
    if s("speeds"):
        v, label = _choice(rng, SPEEDS_BAD)
        case.mark(f"--speeds {v!r}", label)
    else:
        v = rng.choice(["200:220:10", "200:210:5"])
    case.argv += ["--speeds", v]
    if s("bridge-type"):
        v, label = _choice(
            rng,
            [
                ("steel", "bad"),
                ("", "bad"),
                ("Prestressed-Concrete", "dubious"),
                ("reinforced concrete", "dubious"),
                ("ü", "bad"),
            ],
        )
        case.mark(f"--bridge-type {v!r}", label)
        case.argv += ["--bridge-type", v]
    elif rng.random() < 0.3:
        case.argv += [
            "--bridge-type",
            rng.choice(["steel-composite", "prestressed-concrete", "reinforced-concrete"]),
        ]
    if s("workers"):
        v, label = _choice(
            rng,
            [
                ("0", "bad"),
                ("-3", "bad"),
                ("two", "bad"),
                ("100000", "bad"),
                ("1.5", "bad"),
                ("", "bad"),
                ("257", "bad"),
            ],
        )
        case.mark(f"--workers {v!r}", label)
        case.argv += ["--workers", v]
    else:
        case.argv += ["--workers", "1"]
    if s("scheduler"):
        v, label = _choice(
            rng,
            [
                ("", "bad"),
                ("tcp://a b:1", "bad"),
                ("nohost", "bad"),
                ("tcp://127.0.0.1:9", "bad"),
                ("tcp://", "bad"),
                ("tcp://[::1", "bad"),
                ("http://x:1", "bad"),
            ],
        )
        case.mark(f"--scheduler {v!r}", label)
        case.argv += ["--scheduler", v]
    if s("out") or rng.random() < 0.3:
        case.argv += _path_slot(rng, case, "--out", OUT_FORMATS[cmd], s("out"), cmd)
    if s("plot") or rng.random() < 0.15:
        case.argv += _path_slot(rng, case, "--plot", PLOT_OK, s("plot"), cmd + "-fig")
    if rng.random() < 0.3:
        case.argv.append("--json")
    if rng.random() < 0.5:
        case.argv.append("--quiet")


def _cmd_damping_curve(rng, case):
    names = [
        "spans",
        "speeds",
        "bridge-type",
        "workers",
        "scheduler",
        "out",
        "plot",
        "trains",
        "model",
        "frequencies",
        "masses",
        "criterion",
    ]
    s = _Slots(rng, names)
    case.argv.append("damping-curve")
    _batch_common(rng, case, s, "damping-curve")
    if s("trains"):
        v, label = _choice(
            rng,
            [
                ("", "bad"),
                (",", "bad"),
                ("XYZ", "bad"),
                ("regular:3,20,170", "bad"),
                ("ICE2,ICE3", "bad"),
                ("{c}/missing.toml", "bad"),
                ("HSLM-A1", "bad"),
            ],
        )
        case.mark(f"--trains {v!r}", label)
        case.argv += ["--trains", v]
    elif rng.random() < 0.3:
        case.argv += ["--trains", rng.choice(["ICE2", "{in}/car.toml"])]
    if s("model"):
        v, label = _choice(rng, [("XYZ", "bad"), ("", "bad"), ("MF", "bad"), ("SIM,RB2", "bad")])
        case.mark(f"--model {v!r}", label)
        case.argv += ["--model", v]
    if s("frequencies"):
        v, label = _choice(
            rng,
            [
                ("0", "bad"),
                ("-1", "bad"),
                ("x", "bad"),
                ("1000000", "bad"),
                ("1.5", "bad"),
                ("", "bad"),
            ],
        )
        case.mark(f"--frequencies {v!r}", label)
        case.argv += ["--frequencies", v]
    else:
        case.argv += ["--frequencies", "1"]
    if s("masses"):
        v, label = _choice(
            rng,
            [
                ("", "bad"),
                ("abc", "bad"),
                ("-1", "bad"),
                ("0", "bad"),
                ("nan", "bad"),
                ("1e30", "bad"),
                ("inf", "bad"),
                ("10000,", "bad"),
                ("1e-300", "bad"),
            ],
        )
        case.mark(f"--masses {v!r}", label)
        case.argv += ["--masses", v]
    else:
        case.argv += ["--masses", rng.choice(["10000", "20000"])]
    if s("criterion"):
        case.argv += ["--criterion", "best"]
        case.mark("--criterion 'best'", "bad")
    _maybe_force(rng, case)


def _cmd_span_sweep(rng, case):
    names = [
        "spans",
        "speeds",
        "bridge-type",
        "workers",
        "scheduler",
        "out",
        "plot",
        "train",
        "models",
        "mass",
    ]
    s = _Slots(rng, names)
    case.argv.append("span-sweep")
    _batch_common(rng, case, s, "span-sweep")
    train, vehicle = _train(rng, case, s("train"))
    case.argv += ["--train", train]
    models = _models_for(rng, vehicle, s("models"), case, "--models", many=True)
    case.argv += ["--models", models]
    case.argv += _num(
        rng, case, "--mass", ["15000", "10000"], s("mass"), extra_bad=[("1e30", "bad")]
    )
    _maybe_force(rng, case)


def _cmd_screen(rng, case):
    s = _Slots(rng, ["design", "plot", "scheduler"])
    case.argv += ["screen", _design(rng, case, s("design"))]
    if s("plot") or rng.random() < 0.2:
        case.argv += _path_slot(rng, case, "--plot", PLOT_OK, s("plot"), "screen")
    if s("scheduler"):
        v, label = _choice(
            rng,
            [
                ("", "bad"),
                ("tcp://a b:1", "bad"),
                ("nohost", "bad"),
                ("tcp://127.0.0.1:9", "dubious"),
            ],
        )
        case.mark(f"--scheduler {v!r}", label)
        case.argv += ["--scheduler", v]
    if rng.random() < 0.4:
        case.argv.append("--json")
    if rng.random() < 0.4:
        case.argv.append("--quiet")
    _maybe_force(rng, case)


def _cmd_usage(rng, case):
    """Whole-command-line mistakes: misspelt commands, missing values, stray dashes."""
    forms = [
        (["sweeep", "ava", "ICE2"], "bad"),
        (["mode", "ava"], "bad"),
        (["Run", "ava", "ICE2", "--speed", "200"], "bad"),
        ([], "bad"),
        (["--"], "bad"),
        (["run", "ava", "ICE2", "--speed"], "bad"),
        (["sweep", "ava", "ICE2", "--speeds"], "bad"),
        (["sweep", "ava", "ICE2", "—speeds", "200"], "bad"),
        (["run", "ava", "ICE2", "--speed=", "200"], "bad"),
        (["run", "ava", "--speed", "200"], "bad"),
        (["modes"], "bad"),
        (["screen"], "bad"),
        (["fit-damping", "ava"], "bad"),
        (["run", "ava", "ICE2", "ICE2", "--speed", "200"], "bad"),
        (["--json", "bridges"], "bad"),
        (["modes", "ava", "--n-modes"], "bad"),
        (["span-sweep", "--spans"], "bad"),
        (["damping-curve", "--criterion"], "bad"),
        (["run", "ava", "ICE2", "--speed", "200", "--speed", "210"], "ok"),
        (["modes", "ava", "--plot"], "bad"),
        (["\x7f"], "bad"),
        (["🚄"], "bad"),
        (["modes", "ava", "-h"], "ok"),
        (["sweep", "--help"], "ok"),
        (["--version"], "ok"),
        (["run", "ava", "regular:3,20,170", "--speed", "-200"], "bad"),  # negative as option
        (["run", "ava", "regular:3,20,170", "--speed", "-1e5"], "bad"),
        (["modes", "-ava"], "bad"),
        (["modes", "ava", "--fmax", "-inf"], "bad"),
    ]
    argv, label = _choice(rng, forms)
    case.argv += list(argv)
    case.mark(f"usage {argv!r}", label)


COMMANDS = [
    ("bridges", _cmd_listing, 2),
    ("trains", _cmd_listing, 2),
    ("modes", _cmd_modes, 8),
    ("run", _cmd_run_sweep, 20),
    ("sweep", _cmd_run_sweep, 20),
    ("fit-damping", _cmd_fit, 8),
    ("damping-curve", _cmd_damping_curve, 9),
    ("span-sweep", _cmd_span_sweep, 9),
    ("screen", _cmd_screen, 14),
    ("usage", _cmd_usage, 6),
]


EXTREMES = [
    "1e-300",
    "5e-324",
    "1e-200",
    "1e-100",
    "1e100",
    "1e200",
    "1e308",
    "1.7976931348623157e308",
    "1e-12",
]

#: valid base command lines, {x} is where the extreme value goes
EXTREME_BASES = [
    ("run", ["run", "ava", "regular:3,20,170", "--speed", "{x}"]),
    (
        "run",
        [
            "run",
            "erri-d214-10m",
            "ICE2",
            "--speed",
            "200",
            "--model",
            "SIM",
            "--steps-per-period",
            "{x}",
        ],
    ),
    ("run", ["run", "ava", "regular:3,20,170", "--speed", "200", "--delta-zeta", "{x}"]),
    ("run", ["run", "ava", "regular:3,20,170", "--speed", "200", "--points", "{x}"]),
    ("run", ["run", "ava", "regular:3,{x},170", "--speed", "200"]),
    ("run", ["run", "ava", "regular:3,20,{x}", "--speed", "200"]),
    ("sweep", ["sweep", "ava", "regular:3,20,170", "--speeds", "{x}"]),
    ("sweep", ["sweep", "ava", "regular:3,20,170", "--speeds", "200:210:{x}"]),
    ("sweep", ["sweep", "ava", "regular:3,20,170", "--speeds", "200", "--fmax", "{x}"]),
    ("modes", ["modes", "ava", "--fmax", "{x}"]),
    ("modes", ["modes", "{c}/bridge.toml"]),
    ("sweep", ["sweep", "{c}/bridge.toml", "regular:3,20,170", "--speeds", "200:210:5"]),
    ("run", ["run", "erri-d214-10m", "{c}/train.toml", "--speed", "200", "--model", "SIM"]),
    ("run", ["run", "erri-d214-10m", "{c}/train.csv", "--speed", "200"]),
    (
        "span-sweep",
        [
            "span-sweep",
            "--spans",
            "8",
            "--speeds",
            "200:210:5",
            "--workers",
            "1",
            "--models",
            "MF",
            "--mass",
            "{x}",
            "--quiet",
        ],
    ),
    (
        "damping-curve",
        [
            "damping-curve",
            "--spans",
            "8",
            "--speeds",
            "200:210:5",
            "--workers",
            "1",
            "--frequencies",
            "1",
            "--masses",
            "{x}",
            "--quiet",
        ],
    ),
    (
        "fit-damping",
        ["fit-damping", "erri-d214-10m", "ICE2", "--speeds", "200:210:5", "--fmax", "{x}"],
    ),
    ("screen", ["screen", "{c}/design.toml"]),
]
BRIDGE_FIELDS = ["span_m", "EI_Nm2", "mass_kg_per_m", "damping_percent"]
TRAIN_FIELDS = [
    "car_body_mass_kg",
    "bogie_mass_kg",
    "wheelset_mass_kg",
    "primary_stiffness_kN_per_m",
    "secondary_damping_kNs_per_m",
]


def _extreme(rng, case: Case) -> None:
    """A valid command line with one number of an extreme magnitude (tiny, huge, subnormal):
    either outcome is acceptable (a result or a one-line refusal), a crash or hang is not."""
    name, base = rng.choice(EXTREME_BASES)
    x = rng.choice(EXTREMES)
    case.command = name
    what = f"extreme {x}"
    if "{c}/bridge.toml" in base:
        key = rng.choice(BRIDGE_FIELDS)
        case.files["bridge.toml"] = re.sub(
            rf"^{key} = .*$", f"{key} = {x}", BRIDGE_SS, flags=re.M
        ).encode()
        what += f" in bridge {key}"
    elif "{c}/train.toml" in base:
        key = rng.choice(TRAIN_FIELDS)
        case.files["train.toml"] = re.sub(
            rf"^{key} = .*$", f"{key} = {x}", TRAIN_TOML, flags=re.M
        ).encode()
        what += f" in train {key}"
    elif "{c}/train.csv" in base:
        case.files["train.csv"] = f"position_m,load_kN\n0,{x}\n3,150\n".encode()
        what += " as a CSV load"
    elif name == "screen":
        body = rng.choice(
            [
                f'name = "m"\nparameter = "mass_per_length"\nlow = {x}\nhigh = 20000.0',
                f'name = "l"\nparameter = "axle_load"\nlow = 1.0\nhigh = {x}',
                f'name = "E"\nparameter = "EI"\nrelative = {x if float(x) < 1 else 0.5}',
            ]
        )
        case.files["design.toml"] = (
            DESIGN_HEAD.format(bridge="erri-d214-10m", train="regular:3,20,170")
            + "[[factor]]\n"
            + body
            + "\n"
        ).encode()
        what += " in a design level"
    case.argv += [a.replace("{x}", x) for a in base]
    case.mark(what, "dubious")


def make_case(seed: int, i: int) -> Case:
    rng = random.Random(f"modal-tbi-campaign:{seed}:{i}")
    family = random.Random(f"modal-tbi-campaign:{seed}:{i}:family")
    if family.random() < 0.15:  # an own stream: the other cases do not change
        case = Case(id=i, command="extreme", argv=[])
        _extreme(family, case)
        return case
    name, builder, _ = rng.choices(COMMANDS, weights=[w for *_, w in COMMANDS])[0]
    case = Case(id=i, command=name, argv=[])
    builder(rng, case)
    # an existing output is bad input only without --force
    if case.existing and not case.force:
        case.mark("existing output without --force", "bad")
    if case.force and case.expect == "bad":
        bad = [t for t in case.tags if t.endswith("[bad]") and " existing+force " not in t]
        if not bad:  # the only bad thing was an existing file, and --force is given
            case.expect = "dubious" if any(t.endswith("[dubious]") for t in case.tags) else "ok"
    return case


def generate(seed: int, n: int) -> list[Case]:
    return [make_case(seed, i) for i in range(n)]
