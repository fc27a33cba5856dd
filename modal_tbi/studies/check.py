"""The EN 1991-2 / EN 1990 Annex A2 dynamic design check of a railway bridge: `check`.

One call does what the code asks around the dynamic analysis, each step traceable:

1. whether a dynamic analysis is required (EN 1991-2 6.4.4, Figure 6.9, taken conservatively:
   `codes.en1991_2.dynamic_analysis_decision`), with L_Phi, Phi2 and Phi3 (6.4.5.2);
2. the load models: HSLM-A and/or HSLM-B by Table 6.4 (`codes.en1991_2.hslm_selection`;
   HSLM-B as its whole admissible family, `trains.hslm_b_family`, because the Figure 6.14
   reading was not found in a citable source), the user's real trains, and LM71 x alpha
   (static); optionally every axle load over three sleepers (6.3.6.1);
3. speeds from 40 m/s to 1.2 x line speed (6.4.6.2) every `speed_step_kmh`, every local
   maximum refined in speed (`sweep(..., refine=True)`);
4. damping from Table 6.6 for the bridge type (or the bridge's own value) plus Delta zeta of
   eq. (6.13) for a simply supported span under 30 m with moving forces (no Delta zeta with an
   interaction model); the EN mode rule; every mass x stiffness variant (6.4.6.3.2);
5. deck acceleration over the whole deck (`deck_max="envelope"`), deflections, bending moments
   at the sections by mode acceleration (`analysis.load_effects`), end rotations;
6. phi'_dyn (6.4.6.5) per section against the slow passage, phi'' (Annex C), and the design
   comparison max[(1 + phi'_dyn + w phi'') x train] against Phi x (LM71 x alpha) (w = 1/2 for
   carefully maintained track, 1 for standard maintenance);
7. the limits of EN 1990 A2.4.4: deck acceleration, L/600 under LM71 x Phi, the comfort
   deflection of Figure A2.3, and the car-body acceleration against b_v where an interaction
   model with a car body is run.

Every assumption the code leaves to the user or that this package could not source is in the
result's `notes`.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, cast

import numpy as np

from .._lazy import lazy_module
from .._validate import boolean, fraction, positive
from .._version import __version__
from ..analysis import load_effects, sweep
from ..analysis.load_effects import lm71_static
from ..analysis.options import AnalysisOptions, refuse_unused, split_options
from ..analysis.setup import MAX_PLAUSIBLE_SPEED, check_positions
from ..bridges import (
    Bridge,
    ContinuousBeam,
    ModalTable,
    SimplySupportedBeam,
    SpanSeries,
    load_bridge,
)
from ..codes import en1990_a2 as a2
from ..codes import en1991_2 as ec
from ..errors import SpeedRangeEdgeWarning, bad_value
from ..results.design import CheckItem, CheckResult
from ..solvers.vehicle_models import TBI_MODELS
from ..trains import Train, TrainSet, hslm_a_set, load_train
from ..trains.formations import hslm_b_family
from ..units import KMH, KMH_PER_MS
from .damping_fit import fit_additional_damping

optimize = lazy_module("scipy.optimize")  # imported at first use (issue 24: fast import)

TRACKS = {"ballasted": a2.ACC_LIMIT_BALLASTED, "direct-fastening": a2.ACC_LIMIT_DIRECT_FASTENED}
#: interaction models with a car body (the comfort check b_v needs one)
BODY_MODELS = ("QC", "RB1", "RB2")
#: lowest speed of the dynamic check, EN 1991-2 6.4.6.2(1) [m/s]
V_MIN = 40.0
#: points of the deck along which the LM71 deflection is searched
_DEFLECTION_POINTS = 21


@dataclass(frozen=True)
class CheckOptions:
    """The design inputs of `check` beside the analysis settings (`AnalysisOptions`).

    Parameters
    ----------
    track : {"ballasted", "direct-fastening"}
        Deck acceleration limit 3.5 / 5 m/s^2 (EN 1990 A2.4.4.2.1).
    trains : sequence of train names, files or objects
        Real trains to check besides the HSLM (each with moving forces, and with
        `vehicle_models` where it has vehicle data).
    vehicle_models : sequence of str
        Interaction models to run for the real trains with vehicle data (e.g. ``["RB2"]``).
    bridge_type : str, optional
        For Table 6.6 damping (``steel-composite``, ``prestressed-concrete``,
        ``reinforced-concrete``); None: the bridge's own damping, said so in the notes.
    maintenance : {"careful", "standard"}
        Track maintenance: Phi2 with phi''/2, or Phi3 with phi''.
    load_models : sequence of str, optional
        Override Table 6.4: any of ``"HSLM-A"``, ``"HSLM-B"`` (real trains go in `trains`).
    delta_zeta : float, optional
        Additional damping Delta zeta of the moving-force runs [-] (fraction: 0.005 = 0.5 %);
        None: eq. (6.13) for a simply supported span.
    mass_factors, stiffness_factors : sequence of float
        Variants of the deck's mass per length and EI (6.4.6.3.2); all combinations are run.
    sections : sequence of float, optional
        Sections for moments and deflections [m] (default midspan).
    torsion_frequency : float, optional
        First torsional frequency n_T [Hz] (flow chart).
    annex_f_limit : float, optional
        (v/n0)_lim of Annex F [m] (flow chart).
    determinant_length : float, optional
        L_Phi [m] (default Table 6.2).
    force_dynamic : bool
        Run the dynamic analysis even where the flow chart does not require it.
    sleepers : float, optional
        Sleeper spacing [m]: spread every axle load of the moving forces and LM71 over three
        sleepers (6.3.6.1).
    alpha : float
        Classification factor of LM71 in the design comparison (6.3.2(3)); the deflection
        limits use alpha = 1 (A2.4.4.2.3).
    comfort_level : {"very good", "good", "acceptable"}
        b_v = 1.0 / 1.3 / 2.0 m/s^2 (A2.4.4.3.1).
    speed_step : float
        Step of the speed grid [m/s] (default 1 km/h).
    v_min : float
        Lowest check speed [m/s] (6.4.6.2: 40 m/s).
    end_rotation_limit : float, optional
        A limit for the end rotation [rad]; None: reported without one.
    fit_delta_zeta : str, optional
        An interaction model (e.g. ``"SIM"``): Delta zeta of the moving-force runs fitted
        against it (`fit_additional_damping`, highest peak over the check's speeds) with the
        first of `trains` that has vehicle data, instead of eq. (6.13); a negative or
        undefined fit (no resonance in the range) gives 0.
    """

    track: str = "ballasted"
    trains: tuple = ()
    vehicle_models: tuple[str, ...] = ()
    bridge_type: str | None = None
    maintenance: str = "careful"
    load_models: tuple[str, ...] | None = None
    delta_zeta: float | None = None
    mass_factors: tuple[float, ...] = (1.0,)
    stiffness_factors: tuple[float, ...] = (1.0,)
    sections: tuple[float, ...] | None = None
    torsion_frequency: float | None = None
    annex_f_limit: float | None = None
    determinant_length: float | None = None
    force_dynamic: bool = False
    sleepers: float | None = None
    alpha: float = 1.0
    comfort_level: str = "very good"
    speed_step: float = KMH
    v_min: float = V_MIN
    end_rotation_limit: float | None = None
    fit_delta_zeta: str | None = None

    def __post_init__(self) -> None:
        for name in (
            "trains",
            "vehicle_models",
            "load_models",
            "mass_factors",
            "stiffness_factors",
            "sections",
        ):
            value = getattr(self, name)
            if value is None:
                continue
            if isinstance(value, str | Path | Train | TrainSet):
                raise bad_value(name, value, f"give a sequence, e.g. [{value!r}]")
            object.__setattr__(self, name, tuple(value))
        object.__setattr__(self, "force_dynamic", boolean("force_dynamic", self.force_dynamic))


#: the analysis settings the check takes (the rest follow EN 1991-2: modes, output points)
_ANALYSIS_FIELDS = ("refine", "workers")
#: the check refines every maximum in speed unless told not to
CHECK_ANALYSIS = AnalysisOptions(refine=True)


def _check_inputs(design, options, fields) -> tuple[CheckOptions, AnalysisOptions]:
    """The design inputs and the analysis settings of a check, keyword `fields` routed by
    name; analysis settings the check does not take are refused."""
    d, o = split_options(design, CheckOptions, "design", options, fields, "check", CHECK_ANALYSIS)
    why = (
        "sets it by EN 1991-2 (modes by the mode rule, the whole deck, moving forces and the "
        "given vehicle models)"
    )
    refuse_unused(o, _ANALYSIS_FIELDS, "the design check", why, CHECK_ANALYSIS)
    return d, o


def _kmh(name: str, speed, fix: str) -> float:
    """A positive speed [m/s] as km/h, rounded to 1e-9 km/h (see `_line_speed_kmh`)."""
    return round(positive(name, speed, "m/s", fix) * KMH_PER_MS, 9)


def _line_speed_kmh(line_speed) -> float:
    """The line speed [m/s] as km/h for the code rules (rounded to 1e-9 km/h, so that a speed
    given in km/h and converted comes back as given); implausible speeds refused."""
    v = positive("line_speed", line_speed, "m/s", "give the maximum line speed in m/s")
    if v > MAX_PLAUSIBLE_SPEED:
        raise bad_value(
            "line_speed",
            f"{v:g} m/s ({v * KMH_PER_MS:.4g} km/h)",
            "the API takes m/s: pass the line speed in km/h x modal_tbi.units.KMH, e.g. "
            f"{v:g} * KMH",
        )
    return round(v * KMH_PER_MS, 9)


# long function: the check's inputs, each validated where it enters, in the order of the steps
def check(
    bridge: Bridge | str | Path,
    line_speed: float,
    design: CheckOptions | None = None,
    options: AnalysisOptions | None = None,
    *,
    command: str = "",
    **fields: Any,
) -> CheckResult:
    """The EN 1991-2 dynamic design check of `bridge` for a line speed (module docstring).

    Parameters
    ----------
    bridge : bridge object, catalogue name or TOML path
    line_speed : float
        Maximum line speed V [m/s].
    design : CheckOptions, optional
        The design inputs (track, trains, damping class, maintenance, variants, flow-chart
        inputs, limits, speed grid); defaults there.
    options : AnalysisOptions, optional
        Only `refine` (default True here: every local maximum refined in speed) and `workers`
        (parallel workers of the sweeps); the rest is set by the code.
    command : str
        The command line that reproduces the check (for the report).
    **fields
        Fields of `CheckOptions` or of those two `AnalysisOptions` given as keywords.
    """
    d, o = _check_inputs(design, options, fields)
    line_speed_kmh = _line_speed_kmh(line_speed)
    track, trains, tbi, bridge_type = d.track, d.trains, d.vehicle_models, d.bridge_type
    maintenance, load_models, mass_factors = d.maintenance, d.load_models, d.mass_factors
    stiffness_factors, sections, sleepers, alpha = (
        d.stiffness_factors,
        d.sections,
        d.sleepers,
        d.alpha,
    )
    torsion_frequency_hz, annex_f_limit_m = d.torsion_frequency, d.annex_f_limit
    determinant_length_m, force_dynamic = d.determinant_length, d.force_dynamic
    comfort_level, end_rotation_limit_rad = d.comfort_level, d.end_rotation_limit
    fit_delta_zeta, refine, workers = d.fit_delta_zeta, o.refine, o.workers
    delta_zeta_percent = None if d.delta_zeta is None else _percent(d.delta_zeta)
    speed_step_kmh = _kmh("speed_step", d.speed_step, "give the speed step in m/s, e.g. 1 km/h")
    v_min_kmh = _kmh("v_min", d.v_min, "give the lowest check speed in m/s (EN: 40 m/s)")
    br = load_bridge(bridge)
    if isinstance(br, ModalTable):
        raise bad_value(
            "bridge",
            br.name or "ModalTable",
            "the design check needs the structure (its type for the dynamic factor and L_phi, "
            "and its statics for LM71): check the beam model of the deck; a modal table "
            "gives accelerations and displacements in sweep",
        )
    if isinstance(br, SpanSeries):
        raise bad_value(
            "bridge",
            br.name or "SpanSeries",
            "the design check takes one structure: check each deck of the series (its "
            "deck-to-deck interaction effects are in sweep)",
        )
    V = line_speed_kmh
    if track not in TRACKS:
        raise bad_value("track", track, f"use one of {', '.join(TRACKS)}")
    if comfort_level not in a2.COMFORT_BV:
        raise bad_value("comfort_level", comfort_level, f"use one of {', '.join(a2.COMFORT_BV)}")
    for m in tbi:
        if m not in TBI_MODELS:
            raise bad_value(
                "vehicle_models", m, f"use interaction models from {', '.join(TBI_MODELS)}"
            )
    structure = _structure(br)
    spans = list(getattr(br, "spans", [br.span]))
    L = max(spans)  # the longest span: Figure 6.10, Table 6.4
    n0 = float(br.modes(3).f[0])
    L_phi = (
        ec.determinant_length(spans, continuous=len(spans) > 1)
        if determinant_length_m is None
        else positive("determinant_length_m", determinant_length_m, "m", "give L_Phi in m")
    )
    Phi, w_irr = ec.maintenance_factors(L_phi, maintenance)
    required, decision = ec.dynamic_analysis_decision(
        V, L, n0, structure, torsion_hz=torsion_frequency_hz, annex_f_limit_m=annex_f_limit_m
    )
    notes = _structure_notes(br, structure, determinant_length_m)
    x = _sections(br, sections)
    lm71 = _lm71(br, x, sleepers)
    checks = _static_checks(br, V, Phi, lm71, comfort_level, end_rotation_limit_rad, notes)
    run = required or bool(force_dynamic)
    zeta_pct, dz_pct = _damping(br, bridge_type, delta_zeta_percent, structure, notes)
    inputs = {
        "bridge": br.name,
        "bridge_source": getattr(br, "source", ""),
        "structure": structure,
        "span_m": L,
        "spans_m": spans,
        "track": track,
        "maintenance": maintenance,
        "bridge_type": bridge_type,
        "alpha": alpha,
        "comfort_level": comfort_level,
        "sleepers_m": sleepers,
        "mass_factors": list(map(float, mass_factors)),
        "stiffness_factors": list(map(float, stiffness_factors)),
        "sections_m": x.tolist(),
        "n0_hz": n0,
        "trains": [str(getattr(t, "name", t)) for t in trains],
        "tbi": list(tbi),
    }
    base: dict[str, Any] = dict(
        bridge=br.name,
        line_speed_kmh=V,
        dynamic_analysis_required=required,
        dynamic_analysis_run=run,
        decision=tuple(decision),
        L_Phi_m=L_phi,
        Phi2=ec.dynamic_factor_Phi2(L_phi),
        Phi3=ec.dynamic_factor_Phi3(L_phi),
        damping_percent=zeta_pct,
        delta_zeta_percent=dz_pct,
        version=__version__,
        command=command,
        inputs=inputs,
        modes=_modes_table(br.with_damping(zeta_pct / 100.0)),
    )
    if not run:
        notes.append("no dynamic analysis run: the checks are those of the static analysis")
        return CheckResult(
            load_models=("LM71",),
            speeds_kmh=None,
            checks=tuple(checks),
            notes=tuple(notes),
            **base,
        )
    if force_dynamic and not required:
        decision.append("dynamic analysis run on request (--force-dynamic)")
        base["decision"] = tuple(decision)
    names = _load_model_names(load_models, L, structure, decision)
    base["decision"] = tuple(decision)
    v = ec.check_speeds_kmh(V, speed_step_kmh, v_min_kmh) * KMH
    if fit_delta_zeta is not None:
        dz_pct = _fitted_delta_zeta(
            br.with_damping(zeta_pct / 100.0), trains, fit_delta_zeta, v, refine, notes
        )
        base["delta_zeta_percent"] = dz_pct
    dyn = _Dynamic(
        variants=_variants(br, zeta_pct / 100.0, mass_factors, stiffness_factors),
        speeds=v,
        sections=x,
        lm71=lm71,
        Phi=Phi,
        w_irr=w_irr,
        L_phi=L_phi,
        alpha=positive("alpha", alpha, "-", "give the classification factor, e.g. 1.0 or 1.33"),
        dz=dz_pct / 100.0,
        refine=bool(refine),
        workers=workers,
        acc_limit=TRACKS[track],
        b_v=a2.COMFORT_BV[comfort_level],
    )
    models = _train_models(names, trains, sleepers, notes)
    inputs["load_model_sources"] = {n: t.source or "-" for n, _, t in models}
    inputs["load_model_sources"]["LM71"] = "EN 1991-2:2003, 6.3.2, Figure 6.1"
    dyn.run(models, tuple(tbi), notes)
    checks = _with_dynamic_rotation(_with_dynamic_deflection(checks, dyn.checks()), dyn.effects)
    return CheckResult(
        load_models=tuple(names) + tuple(m for m, _, _ in models[len(names) :]) + ("LM71",),
        speeds_kmh=(float(v[0] * KMH_PER_MS), float(v[-1] * KMH_PER_MS)),
        checks=tuple(checks),
        cases=dyn.cases,
        effects=dyn.effects,
        curves=dyn.curves,
        notes=tuple(notes),
        **base,
    )


def _percent(delta_zeta: float) -> float:
    """A damping fraction as the percentage the rules take (checked like every fraction)."""
    # rounded: a percentage typed at the command line comes back as typed
    return round(100.0 * fraction("delta_zeta", delta_zeta, "0.005 for 0.5 %", "0.005 = 0.5 %"), 12)


def _structure(br) -> str:
    if isinstance(br, SimplySupportedBeam):
        return "simple"
    if isinstance(br, ContinuousBeam) and br.n_spans > 1:
        return "continuous"
    return "complex"


def _structure_notes(br, structure: str, L_phi_given) -> list[str]:
    notes = []
    if structure == "continuous":
        notes.append(
            f"{br.name}: a continuous beam of {br.n_spans} spans (Table 6.4, Figure 6.9); "
            "L_Phi by Table 6.2 case 5.1 (k L_mean, at least the longest span)"
        )
    elif structure != "simple":
        notes.append(
            f"{br.name} is not one simply supported span on rigid bearings (a "
            f"{type(br).__name__}): treated as a complex structure (Table 6.4, Figure 6.9)"
        )
        if L_phi_given is None:
            notes.append(
                "L_Phi taken as the span (Table 6.2 case 4.1); Table 6.2's frame and other "
                "cases are not applied: give determinant_length where one applies"
            )
    return notes


def _sections(br, sections) -> np.ndarray:
    """The sections: given, or every midspan and every inner support."""
    L = br.span
    if sections is None:
        xs = np.asarray(getattr(br, "support_positions", [0.0, L]), dtype=float)
        sections = np.sort(np.concatenate([0.5 * (xs[1:] + xs[:-1]), xs[1:-1]]))
    return check_positions("sections", sections, L)


def _lm71(br, x, sleepers) -> dict:
    """LM71 (alpha = 1) extremes: the deflection along the deck; the moment and deflection
    at the sections and the shear at the supports (``<q>_at(x)`` look them up); the rotations
    at both ends."""
    xs = np.asarray(getattr(br, "support_positions", [0.0, br.span]), dtype=float)
    deck = np.unique(
        np.concatenate(
            [np.linspace(a, b, _DEFLECTION_POINTS) for a, b in zip(xs[:-1], xs[1:], strict=True)]
        )
    )
    ends = [0.0, br.span]

    def values(q, where):
        return np.abs(lm71_static(br, where, q, sleepers=sleepers)["value"])

    table = {
        "moment": dict(zip(x, values("moment", x), strict=True)),
        "deflection": dict(zip(x, values("deflection", x), strict=True)),
        "shear": dict(zip(ends, values("shear", ends), strict=True)),
        "rotation": dict(zip(ends, values("rotation", ends), strict=True)),
    }
    out: dict[str, Any] = {f"{q}_at": (lambda xx, t=t: t[float(xx)]) for q, t in table.items()}
    out.update(
        deck_x=deck,
        deck_deflection=np.abs(values("deflection", deck)),
        rotation=values("rotation", ends),
    )
    return out


def _static_checks(br, V, Phi, lm71, level, rot_limit, notes) -> list[CheckItem]:
    """L/600 and the comfort deflection under LM71 x Phi (alpha = 1) in every span (each
    against its own span; the governing one is reported), the end rotations."""
    L = br.span
    xs = np.asarray(getattr(br, "support_positions", [0.0, L]), dtype=float)
    n_spans = xs.size - 1
    continuous = n_spans > 1
    k = int(np.argmax(lm71["deck_deflection"] / np.diff(xs)[_span_index(xs, lm71["deck_x"])]))
    Ls = float(np.diff(xs)[_span_index(xs, lm71["deck_x"][k : k + 1])[0]])
    delta = Phi * float(lm71["deck_deflection"][k])
    xd = float(lm71["deck_x"][k])
    out = [
        CheckItem(
            "deflection",
            delta * 1e3,
            Ls / a2.DEFLECTION_SPAN_RATIO * 1e3,
            "mm",
            "LM71 x Phi",
            x_m=xd,
            note=f"A2.4.4.2.3: LM71 x Phi, alpha = 1, one track; span {Ls:g} m",
        )
    ]
    if V <= 350.0 and Ls <= 120.0:
        ratio = a2.comfort_span_to_deflection(
            Ls, V, n_spans=n_spans, continuous=continuous, level=level
        )
        what = f"{n_spans} {'continuous ' if continuous else ''}span{'s' if n_spans > 1 else ''}"
        out.append(
            CheckItem(
                "comfort_deflection",
                delta * 1e3,
                Ls / ratio * 1e3,
                "mm",
                "LM71 x Phi",
                speed_kmh=V,
                x_m=xd,
                note=f"A2.4.4.3: L/delta >= {ratio:.0f} (Figure A2.3, {what}, b_v {level})",
            )
        )
    else:
        notes.append(
            "comfort deflection not checked: Figure A2.3 covers V <= 350 km/h and L <= 120 m "
            "(run an interaction model with a car body for b_v)"
        )
    for xe, th in zip((0.0, L), lm71["rotation"], strict=True):
        out.append(
            CheckItem(
                "end_rotation",
                Phi * float(th),
                rot_limit,
                "rad",
                "LM71 x Phi",
                x_m=xe,
                note=""
                if rot_limit is not None
                else "no limit given (end_rotation_limit_rad): "
                "the EN 1991-2 6.5.4 limits depend on the track-bridge interaction case",
            )
        )
    return out


def _with_dynamic_rotation(checks: list[CheckItem], effects: list[dict]) -> list[CheckItem]:
    """Each end rotation takes the larger of LM71 x Phi and the dynamic design rotation
    (1 + phi'_dyn + w phi'') x train at that end (conservative, as the deflection)."""
    out = []
    for c in checks:
        rows = [e for e in effects if e["quantity"] == "rotation" and e["x_m"] == c.x_m]
        worst = max(rows, key=lambda e: e["design"], default=None)
        if c.check == "end_rotation" and worst is not None and worst["design"] > c.value:
            c = replace(
                c,
                value=worst["design"],
                train=worst["train"],
                speed_kmh=worst["speed_kmh"],
                variant=worst["variant"],
                note=f"the dynamic design rotation (above LM71 x Phi = {c.value:.4g} rad) "
                f"governs; {worst['load_model']}: phi'_dyn = {worst['phi_dyn']:.4f}"
                + ("" if c.limit is not None else "; no limit given (end_rotation_limit_rad)"),
            )
        out.append(c)
    return out


def _span_index(supports: np.ndarray, x) -> np.ndarray:
    """Index of the span holding each x (a support belongs to the span on its left)."""
    n = supports.size - 1
    return np.clip(np.searchsorted(supports, np.asarray(x, dtype=float), side="left") - 1, 0, n - 1)


def _with_dynamic_deflection(static: list[CheckItem], dynamic: list[CheckItem]):
    """The L/600 check takes the larger of LM71 x Phi and the dynamic design deflection
    (1 + phi'_dyn + w phi'') x train at the sections: conservative, where a dynamic analysis
    is run its design values count as well."""
    dyn = [c for c in dynamic if c.check == "dynamic_factor_deflection"]
    out = []
    for c in static:
        worst = max(dyn, key=lambda d: d.value, default=None)
        if c.check == "deflection" and worst is not None and worst.value > c.value:
            c = replace(
                c,
                value=worst.value,
                train=worst.train,
                speed_kmh=worst.speed_kmh,
                x_m=worst.x_m,
                variant=worst.variant,
                note=f"A2.4.4.2.3 (conservative): the dynamic design deflection (above LM71 x Phi = "
                f"{c.value:.4g} mm) governs; {worst.note.split(';')[0]}",
            )
        out.append(c)
    return out + dynamic


def _damping(br, bridge_type, dz_given, structure, notes) -> tuple[float, float]:
    L = max(getattr(br, "spans", [br.span]))  # Table 6.6 with the longest span: the lowest
    if bridge_type is None:
        zeta = 100.0 * float(br.damping_ratio)
        notes.append(
            f"damping {zeta:g} % is the bridge's own value: give bridge_type for the lower "
            "bound of EN 1991-2 Table 6.6"
        )
    else:
        zeta = ec.lower_bound_damping_percent(L, bridge_type)
    if dz_given is not None:  # a percentage checked as a fraction by `_percent`
        return zeta, float(dz_given)
    if structure == "simple":
        return zeta, ec.additional_damping_percent(L)
    notes.append(
        "no Delta zeta (eq. 6.13): it was calibrated for simply supported spans only; give "
        "delta_zeta (e.g. a value fitted with fit_additional_damping) to use one"
    )
    return zeta, 0.0


def _fitted_delta_zeta(br, trains, model, speeds, refine, notes) -> float:
    """Delta zeta [%] fitted against `model` with the first real train having vehicle data."""
    if model not in TBI_MODELS:
        raise bad_value("fit_delta_zeta", model, f"use one of {', '.join(TBI_MODELS)}")
    for t in trains:
        tr = load_train(t)
        if isinstance(tr, Train) and all(v.data is not None for v in tr.vehicles):
            break
    else:
        raise bad_value(
            "fit_delta_zeta", model, "needs a real train with vehicle data in trains, e.g. ICE2"
        )
    fit = fit_additional_damping(br, tr, model, speeds, refine=refine)
    dz = 100.0 * float(fit.delta_zeta)
    if not (math.isfinite(dz) and dz > 0):
        notes.append(
            f"Delta zeta fitted with {model} on {tr.name}: {fit.message or dz} -> 0 used "
            "(a negative or undefined fit gives no additional damping)"
        )
        return 0.0
    notes.append(
        f"Delta zeta {dz:.3g} % fitted with {model} on {tr.name} over the check's speeds "
        f"(highest peak: MF {fit.peak_mf:.4g} -> TBI {fit.peak_tbi:.4g} m/s^2), instead of "
        "eq. (6.13)"
    )
    return dz


def _modes_table(br) -> list[dict]:
    ms = br.modes()
    return [
        {"mode": i + 1, "f_hz": float(f), "modal_mass_kg": float(m)}
        for i, (f, m) in enumerate(zip(ms.f, ms.modal_mass, strict=True))
    ]


def _load_model_names(given, L, structure, decision) -> list[str]:
    names: tuple[str, ...] | list[str]
    if given is None:
        names, reason = ec.hslm_selection(L, structure)
        decision.append(f"load models: {reason}")
        return list(names)
    names = list(given)
    for n in names:
        if n not in ("HSLM-A", "HSLM-B"):
            raise bad_value("load_models", n, "use HSLM-A and/or HSLM-B (real trains go in trains)")
    decision.append(f"load models given by the user: {', '.join(names)}")
    return names


def _variants(br, zeta, mass_factors, stiffness_factors) -> list[tuple[str, Bridge]]:
    out: list[tuple[str, Bridge]] = []
    fm_all = [
        positive("mass_factors", f, "-", "give factors > 0, e.g. 0.9,1.1") for f in mass_factors
    ]
    fs_all = [
        positive("stiffness_factors", f, "-", "give factors > 0, e.g. 1.0,1.2")
        for f in stiffness_factors
    ]
    if not fm_all or not fs_all:
        raise bad_value("mass_factors", mass_factors, "give at least one factor (1.0: nominal)")
    for fm in fm_all:
        for fs in fs_all:
            label = f"mass x{fm:g}, EI x{fs:g}"
            name = br.name if (fm, fs) == (1.0, 1.0) else f"{br.name} ({label})"
            if isinstance(br, ContinuousBeam):
                b = replace(br.scaled(fm, fs), damping_ratio=zeta, name=name)
            else:
                b = replace(
                    br,
                    EI=br.EI * fs,
                    mass_per_length=br.mass_per_length * fm,
                    damping_ratio=zeta,
                    name=name,
                )
            out.append((label, b))
    return out


def _train_models(
    names, trains, sleepers, notes
) -> list[tuple[str, Train | TrainSet, Train | TrainSet]]:
    """(name, train or set for the moving forces, the same as given for the interaction
    models) for the HSLM load models and the user's trains."""
    out: list[tuple[str, Train | TrainSet]] = []
    for n in names:
        if n == "HSLM-A":
            out.append((n, hslm_a_set()))
        else:
            out.append((n, hslm_b_family()))
            notes.append(
                "HSLM-B: the whole admissible family N = 10...20, d = 2.5...3.5 m (121 trains) "
                "is enveloped: Figure 6.14's N(L), d(L) reading was not found in a citable "
                "source (conservative)"
            )
    for t in trains:
        tr = load_train(t)
        out.append((tr.name, tr))
    if sleepers is None:
        return [(n, t, t) for n, t in out]
    notes.append(
        f"axle loads over three sleepers at a = {sleepers:g} m (6.3.6.1) for the moving "
        "forces and LM71; the interaction models keep one contact per wheel"
    )
    return [(n, _on_sleepers(t, sleepers), t) for n, t in out]


def _on_sleepers(t, a):
    if isinstance(t, TrainSet):
        return TrainSet(t.name, tuple(tr.on_sleepers(a) for tr in t.trains), t.source)
    return t.on_sleepers(a)


@dataclass(eq=False)
class _Dynamic:
    """The dynamic analysis over variants and load models, and its checks."""

    variants: list[tuple[str, Bridge]]
    speeds: np.ndarray  # [m/s]
    sections: np.ndarray  # [m]
    lm71: dict
    Phi: float
    w_irr: float  # the weight of phi'' (1/2 careful, 1 standard maintenance)
    L_phi: float
    alpha: float
    dz: float  # Delta zeta of the moving-force runs [-]
    refine: bool
    workers: int | None
    acc_limit: float  # [m/s^2]
    b_v: float  # [m/s^2]

    def __post_init__(self) -> None:
        self.cases: list[dict] = []
        self.effects: list[dict] = []
        self.curves: dict[str, list] = {
            "deck_acceleration": [],
            "dynamic_factor_moment": [],
            "dynamic_factor_deflection": [],
        }
        self._items: list[CheckItem] = []

    def run(self, models, tbi, notes) -> None:
        for label, b in self.variants:
            n0 = float(b.modes(3).f[0])
            phi_double_prime = ec.irregularity_factor(self.L_phi, n0, float(self.speeds.min()))
            for name, tr, tr_tbi in models:
                self._mf_case(label, b, name, tr, phi_double_prime)
                if tbi:
                    self._tbi_cases(label, b, name, tr_tbi, tbi, notes)

    def _sweep(self, b, tr, models, delta_zeta, **kw):
        with warnings.catch_warnings():  # the EN range is the range: a peak at its end is one
            warnings.simplefilter("ignore", SpeedRangeEdgeWarning)
            return sweep(
                b,
                tr,
                self.speeds,
                models,
                delta_zeta=delta_zeta,
                deck_max="envelope",
                refine=self.refine,
                workers=self.workers,
                **kw,
            )

    def _mf_case(self, label, b, name, tr, phi_double_prime) -> None:
        r = self._sweep(b, tr, ("MF",), self.dz)
        acc = _governing(r, "MF", "acceleration")
        self._add_acc(label, name, "MF", r, acc, f"MF, Delta zeta {100 * self.dz:.3g} %")
        extra = [p.speed for p in r.refined_peaks("MF", "displacement")]
        v_le = np.union1d(self.speeds, np.asarray(extra, dtype=float))
        # the sections, and the left support for the shear
        # the sections, the left support for the shear, both ends for the end rotations
        le = load_effects(b, tr, v_le, np.append(self.sections, [0.0, b.span]), delta_zeta=self.dz)
        n = self.sections.size
        refiner = _EffectRefiner(b, tr, le, self.dz) if self.refine else None
        for q, key, idx in (
            ("moment", "dynamic_factor_moment", range(n)),
            ("deflection", "dynamic_factor_deflection", range(n)),
            ("shear", None, [n]),
            ("rotation", None, [n, n + 1]),
        ):
            self._design(label, name, le, q, key, list(idx), phi_double_prime, refiner)

    def _add_acc(self, label, name, model, r, acc, how) -> None:
        value, train, v, x = acc
        self.cases.append(
            {
                "variant": label,
                "load_model": name,
                "model": model,
                "how": how,
                "peak_acc_ms2": value,
                "train": train,
                "speed_kmh": v * KMH_PER_MS,
                "x_m": x,
                "peak_disp_m": r.peak(model, "displacement"),
                "step_check_acc_rel_change": r.info.extra.get("step_check", {})
                .get("by_model", {})
                .get(model, {})
                .get("max_acc_rel_change"),
            }
        )
        self.curves["deck_acceleration"].append(
            {
                "label": f"{name} {model} ({label})",
                "speed_kmh": (r.speed * KMH_PER_MS).tolist(),
                "value": np.nan_to_num(r.envelope(model)).tolist(),
            }
        )
        self._items.append(
            CheckItem(
                "deck_acceleration",
                value,
                self.acc_limit,
                "m/s^2",
                train,
                v * KMH_PER_MS,
                x,
                label,
                note=f"{name}, {how}; whole deck, modes up to the EN cut-off",
            )
        )

    def _tbi_cases(self, label, b, name, tr, tbi, notes) -> None:
        trains = tr.trains if isinstance(tr, TrainSet) else (tr,)
        if not all(all(v.data is not None for v in t.vehicles) for t in trains):
            if not name.startswith("HSLM"):
                notes.append(f"{name}: no vehicle data, so no interaction model was run")
            return
        r = self._sweep(b, tr, tbi, 0.0)
        for m in tbi:
            self._add_acc(
                label, name, m, r, _governing(r, m, "acceleration"), f"{m}, no Delta zeta"
            )
            body = r.results[m].max_body_acc
            if m in BODY_MODELS and body is not None:
                it, iv = np.unravel_index(int(np.nanargmax(body)), body.shape)
                self._items.append(
                    CheckItem(
                        "body_acceleration",
                        float(body[it, iv]),
                        self.b_v,
                        "m/s^2",
                        r.train_names[it],
                        float(r.speed[iv] * KMH_PER_MS),
                        None,
                        label,
                        note=f"{name}, {m}: car-body acceleration against b_v (A2.4.4.3.1)",
                    )
                )

    def _design(self, label, name, le, q, key, idx, phi_double_prime, refiner=None) -> None:
        """(1 + phi'_dyn + w phi'') x train against Phi x LM71 x alpha (6.4.6.5(3)) at the
        sections `idx` of `le`: a check item (`key`; None: a design row only) and a row of
        `effects` each, and the curve of phi'_dyn at the first.  With a `refiner` the
        maximum over speed of the governing train (`REFINE_FRACTION`) is located between the grid
        speeds (the checks and rows; the curves stay on the grid)."""
        dyn, stat = getattr(le, q), getattr(le, f"{q}_static")  # (n_t, n_v, n_s), (n_t, n_s)
        design = dyn.max(axis=1) + self.w_irr * phi_double_prime * stat  # (n_t, n_s)
        unit, scale = {
            "moment": ("kN m", 1e-3),
            "shear": ("kN", 1e-3),
            "rotation": ("rad", 1.0),
        }.get(q, ("mm", 1e3))
        for i in idx:
            x = float(le.sections[i])
            peak = {
                t: (float(le.speed[np.argmax(dyn[t, :, i])]), float(dyn[t, :, i].max()))
                for t in range(dyn.shape[0])
            }
            if refiner is not None and key is not None:
                for t in np.flatnonzero(design[:, i] >= REFINE_FRACTION * design[:, i].max()):
                    peak[int(t)] = max(peak[int(t)], refiner(int(t), i, q), key=lambda p: p[1])
            design_i = (
                np.array([peak[t][1] for t in range(dyn.shape[0])])
                + self.w_irr * phi_double_prime * stat[:, i]
            )
            it = int(np.argmax(design_i))
            v_peak, y_peak = peak[it]
            phi_dyn = y_peak / stat[it, i] - 1.0 if stat[it, i] > 0 else math.nan
            limit = self.Phi * self.alpha * float(self.lm71[f"{q}_at"](x))
            row = {
                "quantity": q,
                "variant": label,
                "load_model": name,
                "x_m": x,
                "unit": unit,
                "design": float(design_i[it]) * scale,
                "Phi_LM71": limit * scale,
                "utilisation": float(design_i[it]) / limit if limit > 0 else None,
                "phi_dyn": phi_dyn,
                "phi_double_prime": phi_double_prime,
                "train": le.train_names[it],
                "speed_kmh": v_peak * KMH_PER_MS,
            }
            self.effects.append(row)
            if key is None or not limit > 0:  # e.g. the deflection over a rigid support
                continue
            self._items.append(
                CheckItem(
                    key,
                    row["design"],
                    row["Phi_LM71"],
                    unit,
                    row["train"],
                    row["speed_kmh"],
                    x,
                    label,
                    note=f"{name}: phi'_dyn = {phi_dyn:.4f}, phi'' = {phi_double_prime:.4f}; limit Phi x "
                    f"LM71 x alpha; above 1: the dynamic value governs the design",
                )
            )
        if key is None:
            return
        i0 = idx[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            phi = (dyn[:, :, i0] / stat[:, None, i0]).max(axis=0) - 1.0
        self.curves[key].append(
            {
                "label": f"{name} x = {le.sections[i0]:g} m ({label})",
                "speed_kmh": (le.speed * KMH_PER_MS).tolist(),
                "value": np.nan_to_num(phi).tolist(),
            }
        )

    def checks(self) -> list[CheckItem]:
        """The governing item of each check (per section for the dynamic factors)."""
        best: dict[tuple, CheckItem] = {}
        for c in self._items:
            key = (c.check, c.x_m) if c.check.startswith("dynamic_factor") else (c.check,)
            if key not in best or (c.utilisation or 0.0) > (best[key].utilisation or 0.0):
                best[key] = c
        return list(best.values())


#: trains whose grid design value at a section comes within this fraction of the top are
#: refined: 1.0, the governing train only (measured on the ERRI beam at 300 km/h: refining
#: every train within 5 % changed the design moment by 0.02 % for 3x the check's time; a
#: 1 km/h grid misses a peak by well under 1 %, a 4 km/h grid by up to ~7 %)
REFINE_FRACTION = 1.0


class _EffectRefiner:
    """The maximum over speed of a load effect of one train at one section, located between
    the grid speeds around the grid's maximum by a bounded Brent search to 0.01 km/h, with
    the grid's sampling in train position (the same `ds`, so values are comparable)."""

    def __init__(self, bridge, train, le, delta_zeta):
        self.bridge, self.le, self.delta_zeta = bridge, le, delta_zeta
        self.trains = train.trains if isinstance(train, TrainSet) else (train,)
        self.spp = float(le.info["samples_per_period"]) / float(le.speed.min())

    def __call__(self, it: int, i: int, q: str) -> tuple[float, float]:
        v = self.le.speed
        y = getattr(self.le, q)[it, :, i]
        iv = int(np.argmax(y))
        lo, hi = float(v[max(iv - 1, 0)]), float(v[min(iv + 1, v.size - 1)])
        if not hi > lo:
            return float(v[iv]), float(y[iv])
        x = [float(self.le.sections[i])]

        def neg(speed: float) -> float:
            one = load_effects(
                self.bridge,
                self.trains[it],
                [speed],
                x,
                delta_zeta=self.delta_zeta,
                history_samples_per_period=self.spp * speed,
            )
            return -float(getattr(one, q)[0, 0, 0])

        res = optimize.minimize_scalar(
            neg, bounds=(lo, hi), method="bounded", options={"xatol": 0.01 * KMH}
        )
        return float(res.x), -float(res.fun)


def _governing(r, model, quantity) -> tuple[float, str, float, float]:
    """(value, train, speed [m/s], x [m]) of the largest value of a sweep."""
    best = None
    for name in r.train_names:
        value, v, x = r.best(model, quantity, name)
        if best is None or value > best[0]:
            best = (value, name, v, x)
    return cast("tuple[float, str, float, float]", best)
