"""The sub-commands of ``modal-tbi``: text in, files out; no physics, no file formats.

Units at the command line: speeds in km/h, damping in percent, positions in m, frequencies in
Hz.  Each command validates its flags, calls one API function and prints or writes the result
with the result object's own writers.
"""

from __future__ import annotations

import importlib.util
import math
import os
import sys
import tempfile
from pathlib import Path
from typing import Any, cast

import numpy as np

from .. import _json
from .._validate import positive
from ..analysis.speeds import parse_range, parse_speeds
from ..errors import InvalidModelError, MissingDependencyError, bad_value
from ..units import KMH, KMH_PER_MS
from .warmup import cmd_warmup


def _points(text: str | None) -> np.ndarray | None:
    if text is None:
        return None
    try:
        return np.array([float(p) for p in text.split(",") if p.strip()])
    except ValueError:
        raise bad_value(
            "--points", text, "give positions in m separated by commas, e.g. 2.5,5"
        ) from None


#: figure formats written by ``--plot`` (matplotlib's ``savefig`` formats)
PLOT_FORMATS: tuple[str, ...] = (
    ".png",
    ".pdf",
    ".svg",
    ".svgz",
    ".eps",
    ".ps",
    ".jpg",
    ".jpeg",
    ".tif",
    ".tiff",
)
PLOT_FORMATS += (".webp", ".pgf")
RUN_FORMATS = (".csv", ".json", ".npz")
SWEEP_FORMATS = (".json", ".csv", ".npz", ".nc")
CURVE_FORMATS = (".csv", ".json", ".nc")
SPAN_FORMATS = (".csv", ".json")
FIT_FORMATS = (".json", ".csv")


def _check_out(
    path: str | None, force: bool, flag: str, formats: tuple[str, ...] = PLOT_FORMATS
) -> Path | None:
    """Validate an output path before any computation: its format (extension), that it is not
    a folder or a broken link, that it does not exist (unless --force), and that its folder
    exists and can be written."""
    if path is None:
        return None
    if not path.strip():
        raise bad_value(flag, path, f"give a file name, e.g. result{formats[0]}")
    p = Path(path)
    suffix = p.suffix.lower()
    if p.name and suffix not in formats:
        what = f"extension {suffix!r}" if suffix else "no extension"
        raise bad_value(flag, path, f"{what}: use one of {', '.join(formats)}")
    if p.is_dir():
        raise bad_value(
            flag, path, f"is a folder: give a file name inside it, e.g. {p / 'out'}{formats[0]}"
        )
    if p.is_symlink() and not p.exists():
        raise bad_value(
            flag, path, "is a broken (or looping) symbolic link: remove it or choose another name"
        )
    if p.exists() and not p.is_file():  # a named pipe or a device: writing it would block
        raise bad_value(flag, path, "is not a regular file: choose a file name")
    if p.exists() and not force:
        raise bad_value(
            flag, path, "the file exists: choose another name or add --force to overwrite"
        )
    parent = p.parent
    if parent.exists() and not parent.is_dir():
        raise bad_value(flag, path, f"{str(parent)!r} is a file, not a folder: check the path")
    if not parent.is_dir():
        raise bad_value(flag, path, f"the folder {str(parent)!r} does not exist: create it first")
    if p.exists() and not os.access(p, os.W_OK):
        raise bad_value(flag, path, "the file is read-only: choose another name")
    try:  # a real write probe: also catches read-only file systems (os.access does not, as root)
        fd, probe = tempfile.mkstemp(dir=parent, prefix=".modal-tbi-write-test-")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise bad_value(
            flag,
            path,
            f"cannot write in the folder {str(parent)!r} ({reason}): choose another folder",
        ) from None
    if suffix == ".nc" and importlib.util.find_spec("xarray") is None:
        raise MissingDependencyError(
            f"{flag}={path!r} needs the xarray extra for .nc: pip install 'modal-tbi[xarray]', "
            "or write .json or .csv"
        )
    return p


def _check_source(text: str, what: str) -> str:
    """A bridge or train argument: not empty, not a folder (catalogue names pass through)."""
    if not text.strip():
        raise bad_value(
            what, text, f"give a catalogue name (modal-tbi {what}s lists them) or a file path"
        )
    p = Path(text)
    if p.is_dir():
        raise bad_value(what, text, "is a folder, not a file: give a catalogue name or a file")
    return text


def _band(text: str | None, trains) -> np.ndarray:
    """The study band: ``--speeds`` if given, else 150-350 km/h (ERRI D214) or, when every
    train is a freight train, 40-160 km/h, at 1 km/h."""
    if text is None:
        from ..analysis.speeds import default_band_kmh

        text = "{:g}:{:g}:1".format(*default_band_kmh(trains))
    return parse_speeds(text)


def _profile(text: str | None) -> str | None:
    """--profile: a profile file (checked to exist here; read by the analysis) or the name of
    a shipped example profile."""
    if text is None:
        return None
    from ..excitation.io import catalogue_profiles

    if text in catalogue_profiles():
        return text
    if not Path(text).is_file():
        raise bad_value(
            "--profile",
            text,
            "no such file: give a .toml or .csv profile file or a shipped profile "
            f"({', '.join(catalogue_profiles())})",
        )
    return text


def _wavelengths(text: str) -> tuple[float, float]:
    try:
        lo, hi = (float(x) for x in text.split(","))
    except ValueError:
        raise bad_value("--wavelengths", text, "give MIN,MAX in m, e.g. 1,80") from None
    return lo, hi


def _delta_zeta_pct(pct: float) -> float:
    if not math.isfinite(pct) or pct < 0 or pct >= 50:
        raise bad_value(
            "--delta-zeta", pct, "give the additional damping in percent, 0 <= PCT < 50, e.g. 0.5"
        )
    return pct / 100.0


#: the shared flags of the analysis commands -> (AnalysisOptions field, text -> value): the one
#: place where the command line becomes `AnalysisOptions` (each command has the flags its
#: parser gave it; `modal_tbi.cli.parser` builds them from shared groups)
_OPTION_FLAGS = {
    "n_modes": ("n_modes", lambda x: x),
    "fmax": ("fmax", lambda x: x),
    "delta_zeta": ("delta_zeta", lambda x: _delta_zeta_pct(x)),
    "points": ("points", lambda x: _points(x)),
    "method": ("method", lambda x: x),
    "no_convective": ("convective", lambda x: not x),
    "no_sim_wheel_mass": ("sim_wheel_mass", lambda x: not x),
    "steps_per_period": ("steps_per_period", lambda x: x),
    "approach_length": ("approach_length", lambda x: x),
    "profile": ("irregularity", lambda x: _profile(x)),
    "lead_in": ("lead_in", lambda x: x),
    "contact_stiffness": ("contact_stiffness", lambda x: x),
    "rail_bending": ("rail_bending", lambda x: x),
    "unilateral": ("unilateral_contact", lambda x: x),
    "refine": ("refine", lambda x: x),
    "workers": ("workers", lambda x: x),
}


def _options(a, **fixed):
    """The `AnalysisOptions` of a command from the shared flags it has, and `fixed` fields."""
    from ..analysis.options import AnalysisOptions

    fields = {
        name: convert(getattr(a, flag))
        for flag, (name, convert) in _OPTION_FLAGS.items()
        if hasattr(a, flag) and name not in fixed
    }
    return AnalysisOptions(**fields, **fixed)


def _kmh(value: float, flag: str, fix: str) -> float:
    """A positive speed given in km/h at `flag`, in m/s."""
    return positive(flag, value, "km/h", fix) * KMH


def _cmd_bridges(a) -> int:
    from ..bridges import list_bridges

    rows = list_bridges()
    if a.json:
        print(_json.dumps({"bridges": [{"name": n, "description": d} for n, d in rows]}))
    else:
        for n, d in rows:
            print(f"{n:20s} {d}")
    return 0


def _cmd_trains(a) -> int:
    from ..trains.catalogue import catalogue_table, shorthand_help

    rows = catalogue_table()
    if a.json:
        print(_json.dumps({"trains": rows}))
        return 0
    for r in rows:
        flags = [str(r["category"])] if r["category"] == "freight" else []
        if r["approximate"]:
            flags.append("approximate")
        tag = f" [{', '.join(flags)}]" if flags else ""
        print(f"{r['name']:16s} {r['description']}{tag}")
        if a.sources and r["source"]:
            print(f"{'':16s}   source: {r['source']}")
    for pattern, text in shorthand_help():
        print(f"{pattern:16s} {text}")
    return 0


def _cmd_modes(a) -> int:
    from ..bridges import load_bridge

    plot = _check_out(a.plot, a.force, "--plot")
    b = load_bridge(_check_source(a.bridge, "bridge"))
    ms = b.modes(n_modes=a.n_modes, fmax=a.fmax)
    doc: dict[str, Any] = {
        "bridge": b.name,
        "modes": [
            {"n": i + 1, "f_hz": float(f), "modal_mass_kg": float(m)}
            for i, (f, m) in enumerate(zip(ms.f, ms.modal_mass, strict=True))
        ],
    }
    if a.json:
        print(_json.dumps(doc))
    else:
        print(f"{b.name}: {ms.n_modes} modes")
        for row in doc["modes"]:
            print(f"  {row['n']:3d}  {row['f_hz']:10.4f} Hz  {row['modal_mass_kg']:14.1f} kg")
    if plot:
        from ..plotting import plot_modes, save

        save(plot_modes(ms), plot)
    return 0


def _cmd_run(a) -> int:
    from ..analysis import simulate

    out = _check_out(a.out, a.force, "--out", RUN_FORMATS)
    plot = _check_out(a.plot, a.force, "--plot")
    speed = _kmh(a.speed, "--speed", "give a positive speed in km/h")
    r = simulate(
        _check_source(a.bridge, "bridge"),
        _check_source(a.train, "train"),
        speed,
        model=a.model,
        options=_options(a, deck_max=a.deck_max),
    )
    if out:
        r.write(out)
    if plot:
        from ..plotting import plot_passage, save

        save(plot_passage(r)[0], plot)
    if a.json:
        print(_json.dumps(r.to_dict()))
    else:
        pa, pd = r.peak_acceleration, r.peak_displacement
        print(f"{r.bridge} / {r.train} / {r.model} at {a.speed:g} km/h ({r.info.n_modes} modes)")
        print(f"  max |a| = {pa.value:.4g} m/s^2 at x = {pa.x:g} m, t = {pa.t:.4f} s")
        print(f"  max |w| = {pd.value * 1e3:.4g} mm at x = {pd.x:g} m, t = {pd.t:.4f} s")
        if r.min_contact_ratio is not None:
            print(f"  min contact force / static load = {r.min_contact_ratio:.3f}")
        if r.max_body_acc is not None:
            print(f"  max car-body acceleration = {r.max_body_acc:.4g} m/s^2")
        if r.max_load_ratio is not None:
            print(f"  max Delta Q / Q = {r.max_load_ratio.max():.3f}")
        if r.separations:
            longest = max((x["duration_s"] or 0.0) for x in r.separations)
            print(f"  {len(r.separations)} lift-off(s), the longest {longest * 1e3:.3g} ms")
        if not r.info.success:
            print(f"  WARNING: {r.info.message}")
    return 0


def _cmd_sweep(a) -> int:
    from ..analysis import sweep

    out = _check_out(a.out, a.force, "--out", SWEEP_FORMATS)
    plot = _check_out(a.plot, a.force, "--plot")
    v = parse_speeds(a.speeds)
    models = [m.strip() for m in a.models.split(",") if m.strip()]
    r = sweep(
        _check_source(a.bridge, "bridge"),
        _check_source(a.train, "train"),
        v,
        models=models,
        options=_options(a, deck_max="envelope" if a.deck_max else False),
    )
    if out:
        r.write(out)
    if plot:
        from ..plotting import plot_sweep, save

        save(plot_sweep(r, per_train=True), plot)
    doc = r.to_dict()
    if a.json:
        print(_json.dumps(doc))
    else:
        print(
            f"{r.bridge} / {r.train}: {v.size} speeds {v[0] * KMH_PER_MS:g}-{v[-1] * KMH_PER_MS:g} km/h, "
            f"{r.info.n_modes} modes (f <= {r.info.f_max_hz:.1f} Hz)"
        )
        if not r.info.success:
            print(f"  WARNING: {r.info.message}")
        for m in r.models:
            where = ""
            if "x_peak_acc_m" in doc["results"][m]:
                where = f" (x = {doc['results'][m]['x_peak_acc_m']:g} m)"
            print(
                f"  {m}: peak |a| = {r.peak(m):.4g} m/s^2 at {r.critical_speed(m) * KMH_PER_MS:.1f} km/h"
                f"{where}; peak |w| = {r.peak(m, 'displacement') * 1e3:.4g} mm"
            )
            if r.refined:
                g, gv, _ = r.best(m, grid=True)
                n_max = len(r.refined_peaks(m))
                print(
                    f"      refined in speed ({n_max} maxim{'um' if n_max == 1 else 'a'} located); the grid's peak: "
                    f"{g:.4g} m/s^2 at {gv * KMH_PER_MS:.1f} km/h"
                )
            res = r.results[m]
            if res.min_contact_ratio is not None:
                print(f"      min contact force / static load = {res.min_contact_ratio.min():.3f}")
            if res.max_body_acc is not None:
                print(f"      max car-body acceleration = {res.max_body_acc.max():.4g} m/s^2")
            if res.max_load_ratio is not None:
                print(f"      max Delta Q / Q = {res.max_load_ratio.max():.3f}")
            if "reduction_vs_mf" in doc["results"][m]:
                print(f"      reduction vs MF = {100 * doc['results'][m]['reduction_vs_mf']:.1f} %")
            if len(r.train_names) > 1:
                for name in r.train_names:
                    pk, vk, _ = r.best(m, "acceleration", name)
                    print(f"      {name:10s} {pk:8.4g} m/s^2 at {vk * KMH_PER_MS:6.1f} km/h")
    return 0


def _cmd_fit_damping(a) -> int:
    from ..studies.damping_fit import fit_additional_damping

    out = _check_out(a.out, a.force, "--out", FIT_FORMATS)
    plot = _check_out(a.plot, a.force, "--plot")
    f = fit_additional_damping(
        _check_source(a.bridge, "bridge"),
        _check_source(a.train, "train"),
        model=a.model,
        speeds=_band(a.speeds, [_check_source(a.train, "train")]),
        criterion=a.criterion,
        n_modes=a.n_modes,
        fmax=a.fmax,
        refine=not a.no_refine,
        approach_length=a.approach_length,
    )
    if out:
        f.write(out)
    if plot:
        from ..plotting import plot_damping_fit, save

        save(plot_damping_fit(f), plot)
    if a.json:
        print(_json.dumps(f.to_dict()))
        return 0
    d = f.to_dict()
    print(
        f"{a.bridge} / {a.train}: MF + dzeta vs {f.model} ({f.criterion}), "
        f"zeta = {d['zeta_percent']:.3g} %, d = {f.characteristic_length:g} m"
    )
    if f.resonance_in_band:
        print(f"  resonance k = {f.resonance_order} at {d['critical_speed_kmh']:.1f} km/h (MF)")
    print(f"  MF {f.peak_mf:.4g} m/s^2, {f.model} {f.peak_tbi:.4g} m/s^2")
    if d["delta_zeta_percent"] is None:
        print(f"  no additional damping: {f.message}")
    else:
        print(
            f"  dzeta = {d['delta_zeta_percent']:.4g} %  (MF at zeta + dzeta: "
            f"{f.peak_mf_fitted:.4g} m/s^2, residual {100 * f.residual:.2g} %)"
        )
        if f.message != "ok":
            print(f"  note: {f.message}")
    for r in d.get("per_resonance", []):
        dz = "excluded" if r["delta_zeta_percent"] is None else f"{r['delta_zeta_percent']:.4g} %"
        print(f"    k = {r['k']}: {r['speed_kmh']:.1f} km/h  dzeta = {dz}")
    return 0


def _cmd_damping_curve(a) -> int:
    from ..studies.damping_curve import bridge_family, damping_curve

    out = _check_out(a.out, a.force, "--out", CURVE_FORMATS)
    plot = _check_out(a.plot, a.force, "--plot")
    trains = [_check_source(t, "train") for t in _train_list(a.trains)]
    if not trains:
        raise bad_value("--trains", a.trains, "give at least one train, e.g. ICE2")
    speeds = _band(a.speeds, trains)
    try:
        masses = [float(x) for x in a.masses.split(",")]
    except ValueError:
        raise bad_value(
            "--masses", a.masses, "give masses per length in kg/m, e.g. 10000,20000"
        ) from None
    fam = bridge_family(
        parse_range(a.spans, "--spans"),
        a.frequencies,
        masses,
        a.bridge_type,
        kind=a.kind,
        n_spans=a.n_spans,
    )
    ck = Path(str(out) + ".progress.jsonl") if out else None
    res = damping_curve(
        fam,
        trains=trains,
        model=a.model,
        speeds=speeds,
        criterion=a.criterion,
        refine=not a.no_refine,
        executor=a.scheduler,
        workers=a.workers,
        checkpoint=ck,
        progress=_progress(a),
    )
    if out:
        res.write(out)
        if ck and ck.exists():
            ck.unlink()
    if plot:
        from ..plotting import plot_damping_curve, save

        save(plot_damping_curve(res), plot)
    if a.json:
        print(_json.dumps({"rows": list(res.rows), "fits": res.fits}))
    else:
        n_ok = res.fits.get("n_fitted", 0)
        print(
            f"{len(res.rows)} analyses ({res.model}, {res.criterion}), {n_ok} with a resonance in the band"
        )
        if "by_span" in res.fits:
            f = res.fits["by_span"]
            print(
                f"  by span: dz = {f['a']:.4g} L + {f['b']:.4g} L^2 [%], scatter {f['rms_scatter_percent']:.3g} %,"
                f" RMS vs EN {f['rms_vs_en_percent']:.3g} %, below EN {100 * f['fraction_below_en']:.0f} %"
            )
    return 0


def _cmd_span_sweep(a) -> int:
    from ..studies.span_sweep import span_sweep, write_span_rows

    out = _check_out(a.out, a.force, "--out", SPAN_FORMATS)
    plot = _check_out(a.plot, a.force, "--plot")
    rows = span_sweep(
        parse_range(a.spans, "--spans"),
        train=_check_source(a.train, "train"),
        models=[m.strip() for m in a.models.split(",") if m.strip()],
        speeds=_band(a.speeds, [_check_source(a.train, "train")]),
        bridge_type=a.bridge_type,
        mass_per_length=a.mass,
        kind=a.kind,
        n_spans=a.n_spans,
        executor=a.scheduler,
        workers=a.workers,
        progress=_progress(a),
    )
    if out:
        write_span_rows(rows, out)
    if plot:
        from ..plotting import plot_span_sweep, save

        save(plot_span_sweep(rows)[0], plot)
    if a.json:
        print(_json.dumps({"rows": rows}))
    else:
        for r in rows:
            vals = ", ".join(
                f"{k.split('_')[0]} {v:.3g}" for k, v in r.items() if k.endswith("_peak_acc_ms2")
            )
            print(f"  L = {r['span_m']:g} m, f1 = {r['f1_hz']:.2f} Hz: {vals} m/s^2")
    return 0


def _progress(a) -> bool | None:
    """Progress bars: off with --quiet, else on when stderr is a terminal (run_tasks decides)."""
    return False if a.quiet else None


def _contact_runs(r) -> str:
    """'n of N' runs that lost contact, which ones, and whether effects exist without them."""
    text = f"{r.n_contact_loss} of {len(r.y)}"
    if not r.n_contact_loss:
        return text
    runs = ", ".join(str(i) for i in np.nonzero(r.contact_loss)[0])
    text += f" (run(s) {runs}: responses invalid; "
    try:
        r.effects_without_contact_loss()
    except InvalidModelError:
        return text + "too few runs left to estimate the effects without them)"
    return text + "effects without them: --json key effects_without_contact_loss)"


def _cmd_screen(a) -> int:
    from ..studies.factorial import load_design, run_design

    plot = _check_out(a.plot, a.force, "--plot")
    design = load_design(a.design, scheduler=a.scheduler)
    for w in design.warnings:  # said before the runs start, and kept in the result
        print(f"modal-tbi: warning: {w}", file=sys.stderr)
    r = run_design(design, progress=_progress(a))
    if plot:
        from ..plotting import save

        save(r.plot(), plot)
    if a.json:
        print(_json.dumps(r.to_dict()))
        return 0
    print(
        f"{len(r.y)} runs, response: {r.response} (max over the speed range), mean {r.effects['mean']:.4g}"
    )
    print(f"  Lenth PSE = {r.lenth.pse:.3g}, ME = {r.lenth.me:.3g}, SME = {r.lenth.sme:.3g}")
    if r.contact_loss is not None:
        print(f"  runs that lost wheel-rail contact: {_contact_runs(r)}")
    for k, v in sorted(
        ((k, v) for k, v in r.effects.items() if k != "mean"), key=lambda kv: -abs(kv[1])
    ):
        star = " *" if k in r.lenth.significant else ""
        print(f"  {k:24s} {v:+.4g}{star}")
    for w in r.warnings:
        if w not in design.warnings:  # those were printed on stderr before the runs
            print(f"  warning: {w}")
    return 0


def _factors(text: str, flag: str) -> list[float]:
    try:
        out = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        out = []
    if not out or not all(math.isfinite(f) and f > 0 for f in out):
        raise bad_value(flag, text, "give positive factors separated by commas, e.g. 0.9,1.1")
    return out


def _names(text: str | None) -> list[str]:
    return [] if text is None else [t.strip() for t in text.split(",") if t.strip()]


def _train_list(text: str | None) -> list[str]:
    """Comma-separated trains; a ``regular:N,d,P`` or ``freight:WAGON,N[,LOCO]`` keeps its own
    commas (LOCO is taken when it names a locomotive, e.g. ``TRAXX-F140AC`` or ``2xEN-loco-5``)."""
    from ..trains.freight import LOCO_PATTERN, locomotive_names

    locos = {n.lower() for n in locomotive_names()}
    tokens, out = _names(text), []
    i = 0
    while i < len(tokens):
        low = tokens[i].lower().replace(" ", "")
        take = 3 if low.startswith("regular:") else 2 if low.startswith("freight:") else 1
        if take == 2 and i + 2 < len(tokens):
            m = LOCO_PATTERN.match(tokens[i + 2].replace(" ", ""))
            if m and m.group(2).lower() in locos:
                take = 3
        out.append(",".join(tokens[i : i + take]))
        i += take
    return out


def _cmd_check(a) -> int:
    import shlex

    from ..analysis.options import AnalysisOptions
    from ..studies.check import CheckOptions, check

    report = _check_out(a.report, a.force, "--report", (".html", ".htm"))
    out = _check_out(a.out, a.force, "--out", (".json",))
    design = CheckOptions(
        track=a.track,
        trains=tuple(_check_source(t, "train") for t in _train_list(a.trains)),
        vehicle_models=tuple(_names(a.tbi)),
        bridge_type=a.bridge_type,
        maintenance=a.maintenance,
        load_models=tuple(_names(a.load_models)) if a.load_models is not None else None,
        delta_zeta=None if a.delta_zeta is None else _delta_zeta_pct(a.delta_zeta),
        mass_factors=tuple(_factors(a.mass_factors, "--mass-factors")),
        stiffness_factors=tuple(_factors(a.stiffness_factors, "--stiffness-factors")),
        sections=cast(Any, _points(a.sections)),  # (CheckOptions makes it a tuple)
        torsion_frequency=a.torsion_frequency,
        annex_f_limit=a.annex_f_limit,
        determinant_length=a.determinant_length,
        force_dynamic=a.force_dynamic,
        sleepers=a.sleepers,
        alpha=a.alpha,
        comfort_level=a.comfort,
        speed_step=_kmh(a.speed_step, "--speed-step", "give the speed step in km/h, e.g. 1"),
        v_min=_kmh(a.v_min, "--v-min", "give the lowest check speed in km/h (EN: 144)"),
        end_rotation_limit=a.end_rotation_limit,
        fit_delta_zeta=a.fit_delta_zeta,
    )
    r = check(
        _check_source(a.bridge, "bridge"),
        _kmh(a.line_speed, "--line-speed", "give the maximum line speed in km/h"),
        design,
        AnalysisOptions(refine=not a.no_refine, workers=a.workers),
        command=shlex.join(["modal-tbi", *a.argv]),
    )
    doc = r.to_dict()
    if out:
        out.write_text(_json.dumps(doc) + "\n", encoding="utf-8")
    if report:
        from ..plotting import check_report_html

        report.write_text(check_report_html(r), encoding="utf-8")
    if a.json:
        print(_json.dumps(doc))
        return 0
    print(
        f"{r.bridge}, line speed {r.line_speed_kmh:g} km/h: {'PASSED' if r.passed else 'NOT PASSED'}"
    )
    for line in r.decision:
        print(f"  - {line}")
    print(f"  L_Phi = {r.L_Phi_m:.3g} m, Phi2 = {r.Phi2:.3f}, Phi3 = {r.Phi3:.3f}")
    if r.speeds_kmh is not None:
        print(
            f"  load models {', '.join(r.load_models)}; speeds {r.speeds_kmh[0]:g}-"
            f"{r.speeds_kmh[1]:g} km/h; damping {r.damping_percent:.3g} % + Delta zeta "
            f"{r.delta_zeta_percent:.3g} %"
        )
    for c in r.checks:
        u = "" if c.utilisation is None else f" utilisation {c.utilisation:.3f}"
        verdict = {True: "ok", False: "FAIL", None: "(no limit)"}[c.passed]
        lim = "" if c.limit is None else f" / {c.limit:.4g}"
        where = "" if c.speed_kmh is None else f" at {c.speed_kmh:.1f} km/h"
        print(f"  {c.check:26s} {c.value:.4g}{lim} {c.unit}{u} {verdict} ({c.train}{where})")
    for n in r.notes:
        print(f"  note: {n}")
    if report:
        print(f"  report: {report}")
    return 0


def _cmd_monte_carlo(a) -> int:
    from ..studies.monte_carlo import MonteCarloOptions, monte_carlo

    out = _check_out(a.out, a.force, "--out", (".json", ".npz"))
    plot = _check_out(a.plot, a.force, "--plot")
    v = parse_speeds(a.speeds)
    r = monte_carlo(
        _check_source(a.bridge, "bridge"),
        _check_source(a.train, "train"),
        v,
        model=a.model,
        spectrum=a.spectrum,
        n_realisations=a.realisations,
        seed=a.seed,
        study=MonteCarloOptions(
            wavelengths=_wavelengths(a.wavelengths),
            n_waves=a.n_waves,
            fractile=a.fractile,
            confidence=a.confidence,
            maintenance=a.maintenance,
            executor=a.scheduler,
            checkpoint=a.checkpoint,
            progress=_progress(a),
        ),
        options=_options(a),
    )
    if out:
        r.write(out)
    if plot:
        from ..plotting import plot_monte_carlo, save

        save(plot_monte_carlo(r), plot)
    if a.json:
        print(_json.dumps(r.to_dict()))
        return 0
    _print_monte_carlo(r)
    return 0


def _print_monte_carlo(r) -> None:
    kmh = r.speed * KMH_PER_MS
    print(
        f"{r.bridge} / {r.train} / {r.model} on {r.spectrum} track: {r.n_realisations} "
        f"profiles (seed {r.seed}), {kmh.size} speeds {kmh[0]:g}-{kmh[-1]:g} km/h"
    )
    labels = {
        "acceleration": ("deck |a|", "m/s^2"),
        "displacement": ("deck |w|", "m"),
        "body_acceleration": ("car body |a|", "m/s^2"),
        "load_ratio": ("Delta Q / Q", "-"),
    }
    for q, (label, unit) in labels.items():
        if q not in r.samples:
            continue
        st = r.statistics(q)
        i = int(np.argmax(st.fractile))
        print(
            f"  {label}: smooth {r.smooth[q].max():.4g}, mean {st.mean[i]:.4g} "
            f"[{st.mean_low[i]:.4g}, {st.mean_high[i]:.4g}], std {st.std[i]:.3g}, "
            f"{100 * st.p:g} % fractile {st.fractile[i]:.4g} {unit} at {kmh[i]:g} km/h"
        )
    chk = r.phi_double_prime_check()
    if chk["conservative"] is None:
        print("  EN 1991-2 Annex C: no comparison for a series of decks (no one L_Phi)")
        return
    verdict = "covers" if chk["conservative"] else "does NOT cover"
    print(
        f"  EN 1991-2 Annex C: {chk['weight']:g} phi'' = {np.max(chk['allowance']):.3f} "
        f"{verdict} the simulated increase (up to {np.max(chk['simulated']):.3f} of the static "
        f"displacement, worst at {chk['worst_speed_kmh']:g} km/h)"
    )


COMMANDS = {
    "bridges": _cmd_bridges,
    "trains": _cmd_trains,
    "modes": _cmd_modes,
    "run": _cmd_run,
    "sweep": _cmd_sweep,
    "fit-damping": _cmd_fit_damping,
    "screen": _cmd_screen,
    "damping-curve": _cmd_damping_curve,
    "span-sweep": _cmd_span_sweep,
    "check": _cmd_check,
    "monte-carlo": _cmd_monte_carlo,
    "warmup": cmd_warmup,
}
