"""CLI contract: sub-commands, JSON keys, exit codes, one-line errors."""

from __future__ import annotations

import json

import pytest

from modal_tbi.analysis.speeds import parse_speeds
from modal_tbi.cli import main


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_bridges_and_trains_listing(capsys):
    rc, out, _ = run(capsys, "bridges", "--json")
    assert rc == 0
    names = [b["name"] for b in json.loads(out)["bridges"]]
    # the catalogue is discovered from data/bridges/*.toml and listed in alphabetical order
    assert names == [
        "ava",
        "ava-fe",
        "bryngean",
        "erri-d214-10m",
        "norra-kungsvagen",
        "orrvik",
        "sbd-three-span",
        "series-3x10m",
        "yang-wu-2001",
    ]
    rc, out, _ = run(capsys, "trains")
    assert rc == 0 and "HSLM-A10" in out and "ICE2" in out and "regular:N,d,P" in out


def test_modes_json_contract(capsys):
    rc, out, _ = run(capsys, "modes", "bryngean", "--json")
    assert rc == 0
    doc = json.loads(out)
    assert doc["bridge"] == "bryngean"
    assert [m["n"] for m in doc["modes"]] == [1, 2, 3]
    assert set(doc["modes"][0]) == {"n", "f_hz", "modal_mass_kg"}
    assert doc["modes"][0]["f_hz"] == pytest.approx(2.05, abs=0.005)
    rc, out, _ = run(capsys, "modes", "erri-d214-10m", "--n-modes", "5", "--json")
    assert len(json.loads(out)["modes"]) == 5
    rc, out, _ = run(capsys, "modes", "erri-d214-10m", "--fmax", "50", "--json")
    assert len(json.loads(out)["modes"]) == 2


def test_run_json_and_csv(capsys, tmp_path):
    out_csv = tmp_path / "r.csv"
    rc, out, _ = run(
        capsys, "run", "erri-d214-10m", "ICE2", "--speed", "200", "--json", "--out", str(out_csv)
    )
    assert rc == 0
    doc = json.loads(out)
    # the keys of issue 2, plus the run metadata of issue 13 ("info", added, not renamed)
    assert set(doc) == {
        "bridge",
        "train",
        "speed_kmh",
        "model",
        "max_acc_ms2",
        "max_disp_m",
        "info",
    }
    assert doc["info"]["n_modes"] == 3 and doc["info"]["damping_percent"] == [1.0, 1.0, 1.0]
    assert doc["speed_kmh"] == pytest.approx(200.0)
    head = out_csv.read_text().splitlines()[0]
    assert head.startswith("t_s,disp_m@x=5")


def test_sweep_json_contract_envelope(capsys, tmp_path):
    plot = tmp_path / "s.png"
    rc, out, _ = run(
        capsys,
        "sweep",
        "erri-d214-10m",
        "HSLM-A",
        "--speeds",
        "300:320:5",
        "--json",
        "--plot",
        str(plot),
    )
    assert rc == 0 and plot.stat().st_size > 1000
    doc = json.loads(out)
    assert doc["bridge"] == "erri-d214-10m" and doc["train"] == "HSLM-A"
    assert doc["speeds_kmh"] == [300.0, 305.0, 310.0, 315.0, 320.0]
    mf = doc["results"]["MF"]
    for key in ("max_acc_ms2", "max_disp_m", "peak_acc_ms2", "critical_speed_kmh", "per_train"):
        assert key in mf
    assert len(mf["per_train"]) == 10
    assert mf["peak_acc_ms2"] == pytest.approx(max(mf["max_acc_ms2"]))
    assert mf["peak_acc_ms2"] == pytest.approx(
        max(t["peak_acc_ms2"] for t in mf["per_train"].values())
    )


def test_sweep_outputs_by_extension(capsys, tmp_path):
    for ext in ("json", "csv", "npz"):
        f = tmp_path / f"s.{ext}"
        rc, _, _ = run(capsys, "sweep", "bryngean", "ICE2", "--speeds", "150,200", "--out", str(f))
        assert rc == 0 and f.exists()


def test_existing_output_is_not_overwritten(capsys, tmp_path):
    f = tmp_path / "keep.json"
    f.write_text("mine")
    rc, out, err = run(capsys, "sweep", "bryngean", "ICE2", "--speeds", "150,200", "--out", str(f))
    assert rc == 2 and "--force" in err and f.read_text() == "mine"
    rc, _, _ = run(
        capsys, "sweep", "bryngean", "ICE2", "--speeds", "150,200", "--out", str(f), "--force"
    )
    assert rc == 0 and f.read_text() != "mine"


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["run", "erri-d214-10m", "ICE3", "--speed", "200"], "did you mean 'ICE2'"),
        (["run", "erri-d214-1Om", "ICE2", "--speed", "200"], "did you mean 'erri-d214-10m'"),
        (["run", "erri-d214-10m", "ICE2", "--speed", "0"], "--speed"),
        (["sweep", "erri-d214-10m", "ICE2", "--speeds", "300:200:1"], "empty"),
        (["sweep", "erri-d214-10m", "ICE2", "--speeds", "abc"], "START:STOP:STEP"),
        (["modes", "bryngean", "--fmax", "1"], "below the first natural frequency"),
        (["sweep", "erri-d214-10m", "ICE2", "--speeds", "150:160:5", "--models", "XYZ"], "model"),
        (
            ["sweep", "erri-d214-10m", "ICE2", "--speeds", "150:160:5", "--delta-zeta", "-1"],
            "--delta-zeta",
        ),
        (["run", "erri-d214-10m", "ICE2", "--speed", "200", "--points", "11"], "points"),
        (["run", "erri-d214-10m", "HSLM-A", "--speed", "200"], "one train"),
        (["modes", "missing.toml"], "file not found"),
        (
            [
                "run",
                "erri-d214-10m",
                "ICE2",
                "--speed",
                "200",
                "--model",
                "SIM",
                "--steps-per-period",
                "0",
            ],
            "steps_per_period",
        ),
        (
            ["sweep", "erri-d214-10m", "ICE2", "--speeds", "150:160:5", "--delta-zeta", "80"],
            "percent",
        ),
        (["damping-curve", "--spans", "2:3:1"], "span=2.0"),
    ],
)
def test_bad_input_exit_2_one_line(capsys, argv, needle):
    rc, out, err = run(capsys, *argv)
    assert rc == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], err
    assert "Traceback" not in err


def test_usage_error_exit_2(capsys):
    rc, _, err = run(capsys, "sweep", "erri-d214-10m")
    assert rc == 2 and "error" in err


def test_parse_speeds_inclusive():
    v = parse_speeds("150:350:1") * 3.6
    assert v.size == 201 and v[0] == pytest.approx(150) and v[-1] == pytest.approx(350)


def test_bridge_toml_file(capsys, tmp_path):
    f = tmp_path / "b.toml"
    f.write_text(
        'name = "my-frame"\ntype = "spring-supported"\nspan_m = 12.0\nEI_Nm2 = 5e9\n'
        "mass_kg_per_m = 15000.0\ndamping_percent = 2.0\n"
        "[left]\nk_v_N_per_m = 1.5e9\nk_phi_Nm_per_rad = 1e9\nmass_kg = 3e5\nmass_length_m = 0.1\n"
        "[right]\nk_v_N_per_m = 1.5e9\nk_phi_Nm_per_rad = 1e9\nmass_kg = 3e5\nmass_length_m = 0.1\n"
    )
    rc, out, _ = run(capsys, "modes", str(f), "--json")
    assert rc == 0 and json.loads(out)["bridge"] == "my-frame"


CAR_TOML = """
name = "one ICE2 carriage"
axle_positions_m = [0.0, 2.5, 19.0, 21.5]
axle_loads_kN = [112.0, 112.0, 112.0, 112.0]
source = "ERRI D214 via Arvidsson (2014)"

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


def test_tbi_run_and_sweep_json(capsys, tmp_path):
    """Interaction models at the CLI: the added JSON keys of the issue."""
    f = tmp_path / "car.toml"
    f.write_text(CAR_TOML)
    rc, out, _ = run(
        capsys, "run", "erri-d214-10m", str(f), "--speed", "250", "--model", "RB2", "--json"
    )
    assert rc == 0
    doc = json.loads(out)
    assert (
        doc["model"] == "RB2"
        and 0 < doc["min_contact_ratio"] <= 1.5
        and doc["max_body_acc_ms2"] > 0
    )
    rc, out, _ = run(
        capsys,
        "sweep",
        "erri-d214-10m",
        str(f),
        "--speeds",
        "240:260:10",
        "--models",
        "MF,SIM,RB2",
        "--json",
    )
    assert rc == 0
    res = json.loads(out)["results"]
    assert "min_contact_ratio" not in res["MF"] and "max_body_acc_ms2" not in res["MF"]
    for m in ("SIM", "RB2"):
        assert res[m]["reduction_vs_mf"] == pytest.approx(
            1 - res[m]["peak_acc_ms2"] / res["MF"]["peak_acc_ms2"]
        )
        assert 0 < res[m]["min_contact_ratio"] < 1.5
    assert "max_body_acc_ms2" in res["RB2"] and "max_body_acc_ms2" not in res["SIM"]


def test_tbi_model_without_data_exit_2(capsys):
    rc, _, err = run(capsys, "run", "erri-d214-10m", "HSLM-A1", "--speed", "300", "--model", "SIM")
    assert rc == 2 and "needs vehicle data" in err and len(err.strip().splitlines()) == 1


def test_version_flag(capsys):
    """`modal-tbi --version` prints the package version and exits 0."""
    import modal_tbi

    rc = main(["--version"])
    out, _ = capsys.readouterr()
    assert rc == 0 and out.strip() == f"modal-tbi {modal_tbi.__version__}"


def test_internal_error_exits_1_with_one_line(capsys, monkeypatch):
    """A bug (any exception that is not the package's own input error) is not bad input: it
    exits 1 with one 'internal error' line naming the exception, never code 2; --debug
    re-raises it with its traceback.  Guards against mapping every ValueError to exit 2."""
    import modal_tbi.cli.commands as commands

    def broken(_args):
        raise ValueError("operands could not be broadcast together")

    monkeypatch.setitem(commands.COMMANDS, "bridges", broken)
    rc, out, err = run(capsys, "bridges")
    assert rc == 1 and out == ""
    assert err.startswith("modal-tbi: internal error: ValueError: operands could not")
    assert len(err.strip().splitlines()) == 1
    with pytest.raises(ValueError):
        main(["--debug", "bridges"])


def test_solver_error_exits_1(capsys, monkeypatch):
    """A solver failure (`SolverError`) exits 1 with a one-line 'solver error'."""
    import modal_tbi.cli.commands as commands
    from modal_tbi.errors import SolverError

    def broken(_args):
        raise SolverError("solve_ivp failed at t = 0.1 s")

    monkeypatch.setitem(commands.COMMANDS, "trains", broken)
    rc, _, err = run(capsys, "trains")
    assert rc == 1 and err.strip() == "modal-tbi: solver error: solve_ivp failed at t = 0.1 s"


def test_output_into_missing_folder_exits_2(capsys, tmp_path):
    """--out into a folder that does not exist is bad input (exit 2, names the flag and the
    folder) and is caught before any computation."""
    target = tmp_path / "no" / "such" / "sweep.json"
    rc, _, err = run(
        capsys, "sweep", "erri-d214-10m", "ICE2", "--speeds", "150:160:5", "--out", str(target)
    )
    assert rc == 2
    assert "--out" in err and "does not exist" in err and len(err.strip().splitlines()) == 1


def test_span_sweep_writes_table_and_figure(capsys, tmp_path, mplcleanup):
    """`span-sweep` writes its rows through `studies.span_sweep.write_span_rows` (.csv, .json;
    anything else is bad input) and its figure through `plotting.plot_span_sweep`."""
    import csv

    base = ["span-sweep", "--spans", "8", "--models", "MF", "--speeds", "150:350:50"]
    out, png = tmp_path / "spans.csv", tmp_path / "spans.png"
    rc, _, _ = run(capsys, *base, "--workers", "1", "--out", str(out), "--plot", str(png))
    assert rc == 0 and png.stat().st_size > 0
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 1 and float(rows[0]["span_m"]) == 8.0 and "key" not in rows[0]
    assert float(rows[0]["MF_peak_acc_ms2"]) > 0
    rc, out_json, _ = run(capsys, *base, "--workers", "1", "--json")
    assert json.loads(out_json)["rows"][0]["MF_peak_acc_ms2"] == float(rows[0]["MF_peak_acc_ms2"])
    rc, _, err = run(capsys, *base, "--workers", "1", "--out", str(tmp_path / "spans.txt"))
    assert rc == 2 and "--out" in err


# --- issue 13: outputs checked before computing, file-system errors, Ctrl-C, --help, dask ---


def test_bad_output_extension_leaves_no_progress_file(capsys, tmp_path):
    """damping-curve used to create FILE.progress.jsonl and compute before rejecting the
    extension of --out; now nothing is written and nothing computed."""
    out = tmp_path / "curve.xyz"
    assert main(["damping-curve", "--spans", "10", "--out", str(out)]) == 2
    assert "use one of .csv, .json, .nc" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_read_only_output_file_and_folder(capsys, tmp_path, monkeypatch):
    import os
    import tempfile

    target = tmp_path / "modes.png"
    target.write_bytes(b"x")
    real_access = os.access
    monkeypatch.setattr(
        os, "access", lambda p, mode: False if str(p) == str(target) else real_access(p, mode)
    )
    assert main(["modes", "ava", "--plot", str(target), "--force"]) == 2
    assert "the file is read-only" in capsys.readouterr().err
    monkeypatch.setattr(os, "access", real_access)

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    assert main(["modes", "ava", "--plot", str(tmp_path / "new.png")]) == 2
    err = capsys.readouterr().err
    assert "cannot write in the folder" in err and "Permission denied" in err


def test_file_system_error_during_a_command_is_one_line_exit_2(capsys, monkeypatch):
    import modal_tbi.cli.commands as commands

    def boom(a):
        raise PermissionError(13, "Permission denied", "/somewhere/out.json")

    monkeypatch.setitem(commands.COMMANDS, "bridges", boom)
    assert main(["bridges"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == (
        "modal-tbi: error: /somewhere/out.json: Permission denied: check the path and its "
        "permissions"
    )


def test_ctrl_c_exits_130_without_traceback(capsys, monkeypatch):
    import modal_tbi.cli.commands as commands

    def interrupted(a):
        raise KeyboardInterrupt

    monkeypatch.setitem(commands.COMMANDS, "bridges", interrupted)
    assert main(["bridges"]) == 130
    assert capsys.readouterr().err.strip() == "modal-tbi: interrupted"


def test_help_shows_every_default(capsys):
    """Every option with a default shows it in --help (argparse formatter of the package)."""
    import argparse

    from modal_tbi.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, p in sub.choices.items():
        text = "".join(p.format_help().split())  # wrapping may split a value at a hyphen
        for action in p._actions:
            if action.option_strings and action.default not in (None, False, argparse.SUPPRESS):
                assert action.help, (name, action.option_strings)
                if "default" not in action.help:
                    want = "".join(f"(default: {action.default})".split())
                    assert want in text, (name, action.option_strings)
    assert main(["run", "--help"]) == 0
    assert "(default: fixed-step)" in " ".join(capsys.readouterr().out.split())


def test_usage_error_names_the_command_once(capsys):
    assert main([]) == 2
    err = capsys.readouterr().err
    assert "(see modal-tbi --help)" in err and "modal-tbi modal-tbi" not in err
    assert main(["sweep", "ava"]) == 2
    assert "(see modal-tbi sweep --help)" in capsys.readouterr().err


def _fake_screen_runs(monkeypatch, calls):
    from modal_tbi.studies import factorial

    def run_tasks(tasks, func, **kwargs):
        calls.append(kwargs)
        return [
            {"key": t["key"], "value": 1.0 + i * i, "edge": False, "speed": t["speeds"][0]}
            for i, t in enumerate(tasks)
        ]

    monkeypatch.setattr(factorial, "run_tasks", run_tasks)


SCREEN = """bridge = "{bridge}"
train = "ICE2"
speeds_kmh = "280:300:10"
{extra}
[[factor]]
name = "EI"
parameter = "EI"
relative = 0.05
[[factor]]
name = "load"
parameter = "axle_load"
low = 1.0
high = 2.0
"""


def test_screen_scheduler_only_from_the_command_line(capsys, tmp_path, monkeypatch):
    """A design file naming a dask scheduler is refused (dask exchanges pickled data) unless the
    address is given with --scheduler; then the command line's address is the one used."""
    calls = []
    _fake_screen_runs(monkeypatch, calls)
    f = tmp_path / "d.toml"
    f.write_text(SCREEN.format(bridge="erri-d214-10m", extra='scheduler = "tcp://10.1.2.3:8786"'))
    assert main(["screen", str(f)]) == 2
    err = capsys.readouterr().err
    assert f"modal-tbi screen {f} --scheduler tcp://10.1.2.3:8786" in err
    assert len(err.strip().splitlines()) == 1 and calls == []
    assert main(["screen", str(f), "--scheduler", "tcp://127.0.0.1:8786", "--json"]) == 0
    assert calls[-1]["executor"] == "tcp://127.0.0.1:8786"
    f.write_text(SCREEN.format(bridge="erri-d214-10m", extra="workers = 2"))
    assert main(["screen", str(f), "--json"]) == 0
    assert calls[-1]["executor"] is None and calls[-1]["workers"] == 2
    doc = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert doc["factors"] == ["EI", "load"]


def test_screen_paths_relative_to_the_design_and_reported_outside(capsys, tmp_path, monkeypatch):
    """Bridge files named in a design resolve from the design file's folder (not the working
    directory); one outside that folder is reported by a warning line before the runs."""
    calls = []
    _fake_screen_runs(monkeypatch, calls)
    bridge = (
        'type = "simply-supported"\nspan_m = 10.0\nEI_Nm2 = 7.694e9\nmass_kg_per_m = 10000.0\n'
        "damping_percent = 1.0\n"
    )
    (tmp_path / "designs").mkdir()
    (tmp_path / "designs" / "b.toml").write_text(bridge)
    (tmp_path / "shared").mkdir()
    (tmp_path / "shared" / "b.toml").write_text(bridge)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    inside = tmp_path / "designs" / "in.toml"
    inside.write_text(SCREEN.format(bridge="b.toml", extra=""))
    assert main(["screen", str(inside), "--json"]) == 0
    cap = capsys.readouterr()
    assert "warning" not in cap.err and json.loads(cap.out)["warnings"] == []
    outside = tmp_path / "designs" / "out.toml"
    outside.write_text(SCREEN.format(bridge="../shared/b.toml", extra=""))
    assert main(["screen", str(outside), "--json"]) == 0
    cap = capsys.readouterr()
    assert (
        cap.err.startswith("modal-tbi: warning: ") and "outside the design file's folder" in cap.err
    )
    assert "outside the design file's folder" in json.loads(cap.out)["warnings"][0]


def test_warnings_are_one_line_at_the_command_line(capsys, monkeypatch):
    """While a command runs, warnings display as one line without the source location (the
    Python default shows file:line and the source line); recording them is unchanged."""
    import sys
    import warnings

    import modal_tbi.cli.commands as commands

    def warns(a):
        sys.stderr.write(warnings.formatwarning("first part\nsecond", UserWarning, "f.py", 3))
        warnings.warn("recorded", UserWarning, stacklevel=1)
        return 0

    monkeypatch.setitem(commands.COMMANDS, "bridges", warns)
    before = warnings.formatwarning
    with pytest.warns(UserWarning, match="recorded"):
        assert main(["bridges"]) == 0
    assert capsys.readouterr().err == "modal-tbi: warning: first part second\n"
    assert warnings.formatwarning is before


def test_quiet_flag_turns_progress_off(monkeypatch, capsys):
    """Batch commands show a progress bar on a terminal (run_tasks decides: progress=None) and
    none with --quiet (progress=False); the flag reaches the study call."""
    import modal_tbi.studies.span_sweep as span_module

    seen = []

    def fake_span_sweep(spans, **kwargs):
        seen.append(kwargs["progress"])
        return [{"span_m": 8.0, "f1_hz": 12.0, "train": "ICE2", "MF_peak_acc_ms2": 1.0}]

    monkeypatch.setattr(span_module, "span_sweep", fake_span_sweep)
    assert main(["span-sweep", "--spans", "8", "--models", "MF", "--json"]) == 0
    assert main(["span-sweep", "--spans", "8", "--models", "MF", "--json", "--quiet"]) == 0
    capsys.readouterr()
    assert seen == [None, False]
    from modal_tbi.cli.parser import build_parser

    for argv in (["damping-curve", "--quiet"], ["screen", "d.toml", "--quiet"]):
        assert build_parser().parse_args(argv).quiet is True
