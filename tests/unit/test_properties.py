"""Property tests (hypothesis) of every input format (issue 13): arbitrary TOML structures and
values for bridge, train and design files, arbitrary train CSV text and arbitrary speed text
give either a valid result or a one-line input error (`InvalidModelError`), never another
exception.  Files are written by a small TOML writer below, so any structure TOML can hold is
reachable: wrong types, nested tables and arrays, NaN and infinities, odd strings, near-miss
keys.  Screening runs are replaced by a stand-in (the checks before the runs are what is tested).
"""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from modal_tbi.analysis.speeds import parse_speeds
from modal_tbi.bridges import bridge_from_toml
from modal_tbi.bridges.beams import SimplySupportedBeam, SpringSupportedBeam
from modal_tbi.errors import InvalidModelError
from modal_tbi.studies import factorial
from modal_tbi.trains import Train, train_from_csv, train_from_toml, write_train_toml

SETTINGS = settings(
    max_examples=200,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)


# --------------------------------------------------------------------------------------------
# a TOML writer for arbitrary structures (inline tables and arrays)
# --------------------------------------------------------------------------------------------


def _string(text: str) -> str:
    out = []
    for ch in text:
        c = ord(ch)
        if ch in '"\\':
            out.append("\\" + ch)
        elif 0x20 <= c < 0x7F:
            out.append(ch)
        elif c <= 0xFFFF:
            out.append(f"\\u{c:04X}")
        else:
            out.append(f"\\U{c:08X}")
    return '"' + "".join(out) + '"'


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    return "{" + ", ".join(f"{_string(k)} = {_value(x)}" for k, x in v.items()) + "}"


def dumps(doc: dict) -> str:
    return "".join(f"{_string(k)} = {_value(v)}\n" for k, v in doc.items())


text = st.text(st.characters(exclude_categories=["Cs"]), max_size=12)
scalars = (
    st.booleans()
    | st.integers(min_value=-(2**63), max_value=2**63 - 1)
    | st.floats(allow_nan=True, allow_infinity=True)
    | text
)
values = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(text, inner, max_size=4),
    max_leaves=12,
)


def doc_near(schema: dict, required: tuple[str, ...] = (), plausible=None) -> st.SearchStrategy:
    """Documents near the schema: a plausible document (every `required` key, the others
    optional, values from `schema`) with up to two mutations (a key dropped, a value replaced by
    an arbitrary one, an arbitrary key added); or, less often, an arbitrary document."""
    if plausible is None:
        plausible = st.fixed_dictionaries(
            {k: schema[k] for k in required},
            optional={k: v for k, v in schema.items() if k not in required},
        )
    keys = st.sampled_from(sorted(schema)) | text
    mutation = st.tuples(st.sampled_from(["drop", "replace"]), keys, values)

    def mutate(doc, ops):
        doc = dict(doc)
        for op, key, value in ops:
            if op == "drop":
                doc.pop(key, None)
            else:
                doc[key] = value
        return doc

    near = st.builds(mutate, plausible, st.lists(mutation, max_size=2))
    anything = st.dictionaries(keys, values, max_size=6)
    return st.one_of(plausible, near, near, anything)


_TMP = tempfile.TemporaryDirectory(prefix="modal-tbi-prop-")  # removed at exit
_COUNT = iter(range(10**9))


def _new_folder() -> Path:
    d = Path(_TMP.name) / str(next(_COUNT))
    d.mkdir()
    return d


def _roundtrip_file(doc: dict, suffix: str = ".toml") -> Path:
    p = _new_folder() / f"file{suffix}"
    p.write_text(dumps(doc), encoding="utf-8")
    return p


def _one_line_input_error(exc: InvalidModelError) -> None:
    msg = str(exc)
    assert msg and "\n" not in msg.strip() and len(msg) < 2000, msg


pos = st.floats(min_value=1e-3, max_value=1e12)
support = st.fixed_dictionaries(
    {},
    optional={
        "k_v_N_per_m": pos | values,
        "k_phi_Nm_per_rad": pos | values,
        "mass_kg": pos | values,
        "mass_length_m": st.floats(0, 1) | values,
    },
)
BRIDGE = {
    "name": text,
    "type": st.sampled_from(["simply-supported", "spring-supported"]),
    "span_m": st.floats(1, 100),
    "EI_Nm2": pos,
    "mass_kg_per_m": pos,
    "damping_percent": st.floats(0, 60),
    "source": text,
    "left": support,
    "right": support,
}


@SETTINGS
@given(doc_near(BRIDGE, ("type", "span_m", "EI_Nm2", "mass_kg_per_m", "damping_percent")))
def test_bridge_files(doc):
    p = _roundtrip_file(doc)
    try:
        b = bridge_from_toml(p)
    except InvalidModelError as exc:
        _one_line_input_error(exc)
    else:
        assert isinstance(b, SimplySupportedBeam | SpringSupportedBeam)
        assert b.span > 0 and b.EI > 0 and b.mass_per_length > 0


axles = st.lists(st.floats(-1, 100, allow_nan=False), min_size=0, max_size=6)
vehicle = st.fixed_dictionaries(
    {},
    optional={
        "name": text,
        "n_axles": st.integers(-1, 5),
        "wheelset_mass_kg": pos,
        "primary_stiffness_kN_per_m": pos,
        "bogie_mass_kg": pos | values,
        "nonsense_kg": pos,
    },
)
TRAIN = {
    "name": text,
    "source": text,
    "notes": text,
    "approximate": st.booleans(),
    "axle_positions_m": axles.map(lambda xs: [0.0] + sorted(set(xs))),
    "axle_loads_kN": st.lists(st.floats(-10, 300), max_size=7),
    "vehicle": st.lists(vehicle, max_size=3),
    "catalogue": values,
    "catalogue_order": values,
}


@st.composite
def good_train(draw):
    n = draw(st.integers(1, 6))
    gaps = draw(st.lists(st.floats(0.5, 30), min_size=n - 1, max_size=n - 1))
    doc = draw(
        st.fixed_dictionaries(
            {},
            optional={
                k: TRAIN[k] for k in ("name", "source", "notes", "approximate", "catalogue_order")
            },
        )
    )
    doc["axle_positions_m"] = [0.0, *np.cumsum(gaps).tolist()]
    doc["axle_loads_kN"] = draw(st.lists(st.floats(1, 300), min_size=n, max_size=n))
    if draw(st.booleans()):
        split = draw(st.integers(1, n))
        doc["vehicle"] = [
            {
                "name": "a",
                "n_axles": split,
                **draw(
                    vehicle.map(
                        lambda t: {k: v for k, v in t.items() if k not in ("name", "n_axles")}
                    )
                ),
            },
        ] + ([{"n_axles": n - split}] if n > split else [])
    return doc


@SETTINGS
@given(doc_near(TRAIN, ("axle_positions_m", "axle_loads_kN"), plausible=good_train()))
def test_train_files(doc):
    p = _roundtrip_file(doc)
    try:
        t = train_from_toml(p)
    except InvalidModelError as exc:
        _one_line_input_error(exc)
    else:
        assert isinstance(t, Train) and t.n_axles >= 1
        assert np.all(np.isfinite(t.axle_positions)) and np.all(t.axle_loads > 0)


@SETTINGS
@given(
    name=text.filter(lambda s: s.strip()),
    source=text,
    notes=text,
    approximate=st.booleans(),
    gaps=st.lists(st.floats(0.01, 50), min_size=0, max_size=6),
    loads=st.lists(st.floats(0.1, 400), min_size=7, max_size=7),
)
def test_write_train_toml_round_trips(name, source, notes, approximate, gaps, loads):
    positions = np.concatenate([[0.0], np.cumsum(gaps)])
    doc = {"name": name, "source": source, "notes": notes, "approximate": approximate}
    doc["axle_positions_m"] = positions.tolist()
    doc["axle_loads_kN"] = loads[: positions.size]
    p = _roundtrip_file(doc)
    try:
        t = train_from_toml(p)
    except InvalidModelError as exc:  # e.g. two positions closer than the tolerance
        _one_line_input_error(exc)
        return
    out = write_train_toml(t, p.with_name("out.toml"))
    back = train_from_toml(out)
    assert (back.name, back.source, back.notes) == (name, source, notes)
    assert back.approximate == t.approximate == approximate
    np.testing.assert_array_equal(back.axle_positions, t.axle_positions)
    np.testing.assert_allclose(back.axle_loads, t.axle_loads, rtol=1e-15)


csv_cell = st.one_of(
    st.floats(-5, 300).map(repr), st.sampled_from(["", "nan", "inf", "x", "1e400"]), text
)


@SETTINGS
@given(
    header=st.sampled_from(["position_m,load_kN", "load_kN,position_m", "pos,load", ""]),
    rows=st.lists(st.tuples(csv_cell, csv_cell), max_size=5),
    junk=st.lists(text, max_size=2),
)
def test_train_csv_text(header, rows, junk):
    lines = [header] + [f"{a},{b}" for a, b in rows] + junk
    p = _new_folder() / "t.csv"
    p.write_text("\n".join(lines), encoding="utf-8")
    try:
        t = train_from_csv(p)
    except InvalidModelError as exc:
        _one_line_input_error(exc)
    else:
        assert t.n_axles >= 1 and np.all(t.axle_loads > 0)


factor_table = st.fixed_dictionaries(
    {
        "name": st.sampled_from(["A", "B", "C", "x*y", ""]) | text,
        "parameter": st.sampled_from(
            [
                "EI",
                "mass_per_length",
                "damping_ratio",
                "k_phi",
                "axle_load",
                "model",
                "train",
                "primary_stiffness",
                "E1",
            ]
        ),
    },
    optional={
        "low": st.floats(-1, 3) | st.sampled_from(["MF", "SIM", "ICE2", "HSLM-A1"]) | values,
        "high": st.floats(-1, 3) | st.sampled_from(["MF", "SIM", "ICE2", "Eurostar"]) | values,
        "relative": st.floats(-0.5, 1.5) | values,
        "relativ": values,
    },
)
good_factor = st.one_of(
    st.fixed_dictionaries(
        {
            "parameter": st.sampled_from(["EI", "mass_per_length", "axle_load", "k_v"]),
            "relative": st.floats(0.01, 0.5),
        }
    ),
    st.fixed_dictionaries(
        {"parameter": st.just("model"), "low": st.just("MF"), "high": st.just("SIM")}
    ),
    st.fixed_dictionaries(
        {
            "parameter": st.just("damping_ratio"),
            "low": st.floats(0.001, 0.02),
            "high": st.floats(0.021, 0.05),
        }
    ),
)
good_factors = st.lists(
    good_factor, min_size=2, max_size=4, unique_by=lambda t: t["parameter"]
).map(lambda ts: [{"name": f"f{i}", **t} for i, t in enumerate(ts)])


DESIGN = {
    "bridge": st.sampled_from(["orrvik", "orrvik", "erri-d214-10m", "nosuch", "../b.toml", ""]),
    "train": st.sampled_from(["ICE2", "ICE2", "HSLM-A", "regular:3,10,100", "t.csv"]),
    "speeds_kmh": st.sampled_from(["280:300:10", "280:300:10", "300:280:1", "nan", "250"])
    | st.lists(st.floats(-10, 400) | values, max_size=3),
    "response": st.sampled_from(["acceleration", "displacement", "reduction", "respons"]),
    "model": st.sampled_from(["MF", "SIM", "sim", "SMI"]),
    "generators": st.sampled_from(["C=AB", "D=ABC", "C=AAB", "C=B", "E=ABCD", "c=ab", "I=AB"])
    | values,
    "workers": st.integers(-1, 3),
    "scheduler": text,
    "log": st.booleans(),
    "factor": good_factors | st.lists(factor_table, max_size=4),
}


good_design = st.fixed_dictionaries(
    {
        "bridge": st.sampled_from(["orrvik", "erri-d214-10m"]),
        "train": st.sampled_from(["ICE2", "Eurostar"]),
        "factor": good_factors,
    },
    optional={
        "speeds_kmh": st.sampled_from(["280:300:10", "250", "200,300"]),
        "response": st.sampled_from(["acceleration", "displacement"]),
        "model": st.sampled_from(["MF", "SIM", "sim"]),
        "log": st.booleans(),
        "workers": st.integers(1, 3),
    },
).map(
    lambda d: {**d, "generators": "C=AB"} if len(d["factor"]) == 3 and d.get("log") is True else d
)


@pytest.fixture
def fake_runs(monkeypatch):
    """Screening runs replaced by distinct positive responses (the checks are under test)."""

    def run_tasks(tasks, func, **kwargs):
        return [
            {
                "key": t["key"],
                "value": 1.0 + i + 0.1 * i * i,
                "edge": False,
                "speed": t["speeds"][0],
            }
            for i, t in enumerate(tasks)
        ]

    monkeypatch.setattr(factorial, "run_tasks", run_tasks)


@SETTINGS
@given(
    doc=doc_near(DESIGN, ("bridge", "train", "factor")),
    scheduler=st.sampled_from([None, "tcp://127.0.0.1:1"]),
)
def test_design_files(doc, scheduler, fake_runs):
    p = _roundtrip_file(doc)
    try:
        design = factorial.load_design(p, scheduler=scheduler)
        r = factorial.run_design(design)
    except InvalidModelError as exc:
        _one_line_input_error(exc)
    else:
        if "scheduler" in doc:
            assert scheduler is not None  # a file's address is never used on its own
        assert design.scheduler == scheduler
        json.dumps(r.to_dict(), allow_nan=False)  # standard JSON
        assert len(r.y) == r.design.shape[0] and r.design.shape[1] == len(r.names)


speed_text = st.one_of(
    st.text(st.sampled_from("0123456789.:,-+einfa "), max_size=6),
    st.builds(
        lambda a, b, c: f"{a:g}:{b:g}:{c:g}",
        st.floats(-50, 500),
        st.floats(-50, 500),
        st.floats(-1, 50),
    ),
    st.lists(st.floats(-100, 500) | st.sampled_from([math.nan, math.inf]), max_size=5).map(
        lambda xs: ",".join(f"{x:g}" for x in xs)
    ),
)


@SETTINGS
@given(speed_text)
def test_speed_text(s):
    try:
        v = parse_speeds(s)
    except InvalidModelError as exc:
        _one_line_input_error(exc)
    else:
        assert v.ndim == 1 and v.size >= 1


@SETTINGS
@given(speed_text)
def test_speed_text_at_the_command_line(s):
    from modal_tbi.cli import parse_speeds as command_line_speeds

    try:
        v = command_line_speeds(s)
    except InvalidModelError as exc:
        _one_line_input_error(exc)
    else:
        assert v.size >= 1 and np.all(np.isfinite(v)) and np.all(v > 0)
