"""EN 1991-2 rules used by the analyses: mode cut-off, additional damping, damping table,
first-frequency limits, check speeds, determinant length, dynamic factors Phi2/Phi3, the
irregularity factor phi'', the sleeper distribution of axle loads and the HSLM-B family.

References
----------
EN 1991-2:2003, Actions on structures – Part 2: Traffic loads on bridges, clause 6.4.6.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import cast

import numpy as np

from .._numeric import grid
from ..errors import bad_value
from ..units import KMH, KMH_PER_MS
from .en1990_a2 import ACC_LIMIT_BALLASTED, ACC_LIMIT_DIRECT_FASTENED  # noqa: F401 (re-export)


def mode_cutoff_hz(frequencies_hz: Sequence[float] | np.ndarray) -> float:
    """Highest frequency to include: max(30 Hz, 1.5 f1, f3) (EN 1991-2, 6.4.6.5(3)).

    Parameters
    ----------
    frequencies_hz : sequence of float
        At least the first three natural frequencies, ascending [Hz].

    Returns
    -------
    float
        The cut-off frequency [Hz]; all modes with f <= cut-off are used.
    """
    f = list(frequencies_hz)
    if len(f) < 3:
        raise ValueError("mode_cutoff_hz needs the first three frequencies")
    return max(30.0, 1.5 * f[0], f[2])


def additional_damping_percent(span: float) -> float:
    """Additional damping for MF analyses of simply supported spans, EN 1991-2 eq. (6.13) [%].

    ``dz = (0.0187 L - 0.00064 L^2) / (1 - 0.0441 L - 0.0044 L^2 + 0.000255 L^3)`` for
    L < 30 m, 0 for L >= 30 m (ERRI D214 calibration, see domain notes).

    Parameters
    ----------
    span : float
        Span L [m], > 0.

    Returns
    -------
    float
        Additional damping [%] (0.16 % at 6.5 m, 0.65 % at 15.25 m).
    """
    L = _span(span)
    if L >= 30.0:
        return 0.0
    dz = (0.0187 * L - 0.00064 * L**2) / (1.0 - 0.0441 * L - 0.0044 * L**2 + 0.000255 * L**3)
    # the numerator L (0.0187 - 0.00064 L) changes sign at L = 29.22 m: the curve of EN 1991-2
    # Figure 6.15 is zero there, not slightly negative (-0.005 % at 29.9 m)
    return max(dz, 0.0)


#: lower-bound structural damping (EN 1991-2 Table 6.6): (value at L >= 20 m, slope per m below)
_DAMPING_TABLE = {
    "steel-composite": (0.5, 0.125),
    "prestressed-concrete": (1.0, 0.07),
    "reinforced-concrete": (1.5, 0.07),
}
_DAMPING_ALIASES = {
    "steel": "steel-composite",
    "composite": "steel-composite",
    "steel-and-composite": "steel-composite",
    "prestressed": "prestressed-concrete",
    "filler-beam": "reinforced-concrete",
    "filler-beam-reinforced-concrete": "reinforced-concrete",
    "concrete": "reinforced-concrete",
}


def lower_bound_damping_percent(span: float, bridge_type: str) -> float:
    """Lower-bound structural damping for design, EN 1991-2 Table 6.6 [%].

    Parameters
    ----------
    span : float
        Span L [m].
    bridge_type : str
        ``"steel-composite"``, ``"prestressed-concrete"`` or ``"reinforced-concrete"``
        (filler beam and reinforced concrete); a few aliases are accepted.

    Returns
    -------
    float
        Damping [%]: e.g. steel and composite 0.5 + 0.125 (20 - L) for L < 20 m, 0.5 above.
    """
    key = str(bridge_type).strip().lower().replace(" ", "-").replace("_", "-")
    key = _DAMPING_ALIASES.get(key, key)
    if key not in _DAMPING_TABLE:
        raise bad_value("bridge_type", bridge_type, f"use one of {', '.join(_DAMPING_TABLE)}")
    base, slope = _DAMPING_TABLE[key]
    L = _span(span)
    return base + slope * (20.0 - L) if L < 20.0 else base


def first_frequency_limits_hz(span: float) -> tuple[float, float]:
    """Lower and upper limits of the first natural frequency, EN 1991-2 Fig. 6.10 [Hz].

    Upper ``94.76 L^-0.748``; lower ``80 / L`` for 4 m <= L <= 20 m and ``23.58 L^-0.592`` for
    20 m < L <= 100 m.

    Parameters
    ----------
    span : float
        Span L [m], 4 <= L <= 100.

    Returns
    -------
    (float, float)
        (lower, upper) [Hz].
    """
    L = _span(span)
    if not 4.0 <= L <= 100.0:
        raise bad_value("span", span, "the EN 1991-2 frequency limits cover 4 m <= L <= 100 m")
    upper = 94.76 * L**-0.748
    lower = 80.0 / L if L <= 20.0 else 23.58 * L**-0.592
    return lower, upper


def max_check_speed(line_speed: float) -> float:
    """Highest speed of the dynamic check: 1.2 x the maximum line speed (EN 1991-2 6.4.6.2) [m/s].

    Parameters
    ----------
    line_speed : float
        Maximum line speed [m/s], > 0.
    """
    v = float(line_speed)
    if not v > 0:
        raise bad_value("line_speed", line_speed, "give a positive speed in m/s")
    return 1.2 * v


def check_speeds(line_speed: float, step: float = KMH, v_min: float = 40.0):
    """Speeds of an EN 1991-2 check: from `v_min` (40 m/s) to 1.2 x line speed every `step`,
    1.2 x line speed included [m/s] (`check_speeds_kmh` on the speeds in km/h, rounded to
    1e-9 km/h so that a speed given in km/h comes back as given).

    Parameters
    ----------
    line_speed : float
        Maximum line speed [m/s].
    step : float
        Speed step [m/s] (default 1 km/h).
    v_min : float
        Lowest speed [m/s] (EN 1991-2: 40 m/s).
    """
    kmh = []
    for name, v in (("line_speed", line_speed), ("step", step), ("v_min", v_min)):
        x = float(v)
        if not (x > 0 and math.isfinite(x)):
            raise bad_value(name, v, "give a positive speed in m/s")
        kmh.append(round(x * KMH_PER_MS, 9))
    return check_speeds_kmh(*kmh) * KMH


def check_speeds_kmh(line_speed_kmh: float, step_kmh: float, v_min_kmh: float):
    """The check speeds of 6.4.6.2 in km/h: `v_min_kmh` to 1.2 x `line_speed_kmh` every
    `step_kmh` (all > 0), 1.2 x line speed appended where the steps do not reach it."""
    v_max = 1.2 * line_speed_kmh
    if v_max < v_min_kmh:
        raise bad_value(
            "line_speed",
            f"{line_speed_kmh:g} km/h",
            f"1.2 x line speed = {v_max:g} km/h is below the lowest check speed {v_min_kmh:g} "
            "km/h (EN 1991-2 6.4.6.2: 40 m/s): give a lower v_min (--v-min)",
        )
    v = grid(v_min_kmh, v_max, step_kmh)
    if v[-1] < v_max - 1e-9:
        v = np.append(v, v_max)
    return v


def _span(span: float) -> float:
    try:
        L = float(span)
    except (TypeError, ValueError):
        L = float("nan")
    if not (L > 0) or L == float("inf"):
        raise bad_value("span", span, "give a positive span in m")
    return L


#: factor k of the determinant length of n continuous spans, EN 1991-2 Table 6.2 case 5.1:
#: L_Phi = k L_mean, not less than the longest span (n >= 5: 1.5)
_LPHI_K = {2: 1.2, 3: 1.3, 4: 1.4}


def determinant_length(spans: Sequence[float], continuous: bool = False) -> float:
    """Determinant length L_Phi, EN 1991-2 Table 6.2 [m].

    One span (case 4.1, main girders simply supported): L_Phi = L.  n continuous spans (case
    5.1): L_Phi = k L_mean with k = 1.2, 1.3, 1.4, 1.5 for n = 2, 3, 4, >= 5, and not less
    than the longest span.  Independent simply supported spans: each its own (pass one span).

    Parameters
    ----------
    spans : sequence of float
        The span lengths [m] (one for a single span).
    continuous : bool
        The spans form one continuous beam (needed for more than one span).
    """
    L = [_span(cast(float, x)) for x in ([spans] if np.ndim(spans) == 0 else list(spans))]
    if not L:
        raise bad_value("spans", spans, "give at least one span length in m")
    if len(L) == 1:
        return L[0]
    if not continuous:
        raise bad_value(
            "continuous",
            continuous,
            "several spans need continuous=True (Table 6.2 case 5.1); give independent "
            "simply supported spans one at a time",
        )
    k = _LPHI_K.get(len(L), 1.5)
    return max(k * float(np.mean(L)), max(L))


def dynamic_factor_Phi2(determinant_length_m: float) -> float:
    """Dynamic factor for carefully maintained track, EN 1991-2 eq. (6.4), 6.4.5.2(2):
    Phi2 = 1.44 / (sqrt(L_Phi) - 0.2) + 0.82, within [1.00, 1.67]."""
    root = np.sqrt(_span(determinant_length_m))
    return float(np.clip(1.44 / (root - 0.2) + 0.82, 1.0, 1.67)) if root > 0.2 else 1.67


def dynamic_factor_Phi3(determinant_length_m: float) -> float:
    """Dynamic factor for standard maintenance, EN 1991-2 eq. (6.5), 6.4.5.2(2):
    Phi3 = 2.16 / (sqrt(L_Phi) - 0.2) + 0.73, within [1.00, 2.00]."""
    root = np.sqrt(_span(determinant_length_m))
    return float(np.clip(2.16 / (root - 0.2) + 0.73, 1.0, 2.0)) if root > 0.2 else 2.0


def irregularity_factor(determinant_length_m: float, n0_hz: float, speed: float) -> float:
    """phi'' of track irregularities, EN 1991-2 Annex C, eq. (C.4); the dynamic factor adds it
    as ``1 + phi' + phi''/2`` on carefully maintained track and ``1 + phi' + phi''`` with
    standard maintenance (`maintenance_factors`):

    ``phi'' = (alpha / 100) [56 exp(-(L_Phi / 10)^2) + 50 (L_Phi n0 / 80 - 1) exp(-(L_Phi /
    20)^2)]``, ``alpha = v / 22`` for v <= 22 m/s, 1 above; phi'' >= 0.

    Parameters
    ----------
    determinant_length_m : float
        L_Phi [m].
    n0_hz : float
        First natural frequency of the loaded bridge [Hz].
    speed : float
        Speed [m/s].
    """
    L = _span(determinant_length_m)
    n0 = float(n0_hz)
    if not n0 > 0:
        raise bad_value("n0_hz", n0_hz, "give the first natural frequency in Hz (> 0)")
    v = float(speed)
    if not v >= 0:
        raise bad_value("speed", speed, "give a speed in m/s (>= 0)")
    alpha = min(v / 22.0, 1.0)
    value = (alpha / 100.0) * (
        56.0 * np.exp(-((L / 10.0) ** 2))
        + 50.0 * (L * n0 / 80.0 - 1.0) * np.exp(-((L / 20.0) ** 2))
    )
    return float(max(value, 0.0))


#: axle-load distribution by the rail and the sleepers, EN 1991-2 6.3.6.1(1) and Fig. 6.4:
#: the fractions of an axle load at -a, 0, +a along the track, a = sleeper spacing
SLEEPER_SHARES = (0.25, 0.5, 0.25)
SLEEPER_SPACING_M = 0.6  # the usual spacing (a user input where the track differs)

#: HSLM-B (EN 1991-2 6.4.6.1.1(6), Annex E; Figures 6.13/6.14): N point forces of 170 kN at
#: uniform spacing d, with N and d read from Figure 6.14 as functions of the span.  That reading
#: was not found in a citable source (domain notes; one public digitisation calls itself
#: unverified), so a check envelopes the whole admissible family below.
HSLM_B_FORCE_N = 170e3
HSLM_B_N_RANGE = (10, 20)
HSLM_B_D_RANGE_M = (2.5, 3.5)

#: Load Model 71, EN 1991-2 6.3.2(3) and Fig. 6.1: four axle loads Qvk = 250 kN at 1.6 m and
#: a distributed qvk = 80 kN/m beyond 0.8 m on either side of the group (unlimited length,
#: placed where it is unfavourable), times the classification factor alpha (6.3.2(3)P).
LM71_AXLE_N = 250e3
LM71_AXLE_OFFSETS_M = (-2.4, -0.8, 0.8, 2.4)  # about the group's centre
LM71_UDL_N_PER_M = 80e3
LM71_GROUP_HALF_LENGTH_M = 3.2  # the distributed load stops 0.8 m beyond the outer axles

#: the speed above which EN 1991-2 6.4.4 (Figure 6.9) always requires a dynamic analysis [km/h]
DYNAMIC_ANALYSIS_SPEED_KMH = 200.0
#: the torsion criterion of Figure 6.9: a torsional frequency above 1.2 n0
TORSION_RATIO = 1.2
#: structural configurations of Table 6.4 / Figure 6.9 as this package names them
STRUCTURES = ("simple", "continuous", "complex")


def dynamic_analysis_decision(
    line_speed_kmh: float,
    span: float,
    n0_hz: float,
    structure: str = "simple",
    *,
    torsion_hz: float | None = None,
    annex_f_limit_m: float | None = None,
) -> tuple[bool, list[str]]:
    """Whether a dynamic analysis is required, EN 1991-2 6.4.4 and Figure 6.9, taken
    conservatively: ``(required, path)``, the path one line per decision taken.

    What is applied (each as stated in 6.4.4 and Figure 6.9's criteria as the project's
    issue and domain notes quote them): a line speed above 200 km/h always requires it; a
    continuous or complex structure (anything but one simply supported span) is not exempted
    here, because Figure 6.9's branches for it were not verified against the code text; for a
    simple span the first natural frequency must lie within Figure 6.10's limits
    (`first_frequency_limits_hz`, 4 m <= L <= 100 m), a given torsional frequency must exceed
    1.2 n0, and v/n0 must not exceed the limit of Annex F (Tables F.1/F.2).  Those tables were
    not found in a citable source, so the limit is a user input (`annex_f_limit_m`, [m], read
    from the code for the bridge's mass, damping and span); without it the analysis is
    required.  Every undecidable step therefore ends in "required": a dynamic analysis is
    always admissible, an exemption only where every criterion is met.

    Parameters
    ----------
    line_speed_kmh : float
        Maximum line speed [km/h].
    span : float
        Span L [m].
    n0_hz : float
        First natural (bending) frequency of the loaded bridge [Hz].
    structure : {"simple", "continuous", "complex"}
        ``"simple"``: one simply supported span on rigid bearings (Table 6.4 note).
    torsion_hz : float, optional
        First torsional frequency n_T [Hz]; not given: the beam model has none, said so.
    annex_f_limit_m : float, optional
        (v/n0)_lim of Annex F Table F.1/F.2 for this bridge [m].
    """
    V = float(line_speed_kmh)
    if not (math.isfinite(V) and V > 0):
        raise bad_value("line_speed_kmh", line_speed_kmh, "give the line speed in km/h (> 0)")
    if structure not in STRUCTURES:
        raise bad_value("structure", structure, f"use one of {', '.join(STRUCTURES)}")
    L, n0 = _span(span), float(n0_hz)
    if not n0 > 0:
        raise bad_value("n0_hz", n0_hz, "give the first natural frequency in Hz (> 0)")
    limit = DYNAMIC_ANALYSIS_SPEED_KMH
    if V > limit:
        return True, [f"V = {V:g} km/h > {limit:g} km/h: dynamic analysis required (6.4.4)"]
    path = [f"V = {V:g} km/h <= {limit:g} km/h"]
    if structure != "simple":
        path.append(
            f"{structure} structure: Figure 6.9's branches for it are not applied here (not "
            "verified against the code text): dynamic analysis required (conservative)"
        )
        return True, path
    if not 4.0 <= L <= 100.0:
        path.append(f"L = {L:g} m outside Figure 6.10 (4-100 m): dynamic analysis required")
        return True, path
    lo, hi = first_frequency_limits_hz(L)
    if not lo <= n0 <= hi:
        path.append(
            f"n0 = {n0:.3f} Hz outside Figure 6.10's limits [{lo:.3f}, {hi:.3f}] Hz: "
            "dynamic analysis required"
        )
        return True, path
    path.append(f"n0 = {n0:.3f} Hz within Figure 6.10's limits [{lo:.3f}, {hi:.3f}] Hz")
    if torsion_hz is None:
        path.append("no torsional frequency given (a beam model has none): assumed n_T > 1.2 n0")
    elif not float(torsion_hz) > TORSION_RATIO * n0 * (1 + 1e-12):  # equality: not exempt
        path.append(
            f"n_T = {float(torsion_hz):.3f} Hz <= 1.2 n0 = {TORSION_RATIO * n0:.3f} Hz: "
            "dynamic analysis required"
        )
        return True, path
    else:
        path.append(f"n_T = {float(torsion_hz):.3f} Hz > 1.2 n0 = {TORSION_RATIO * n0:.3f} Hz")
    ratio = V / KMH_PER_MS / n0
    if annex_f_limit_m is None:
        path.append(
            f"v/n0 = {ratio:.3f} m: no (v/n0)_lim given (Annex F Tables F.1/F.2 were not found "
            "in a citable source: give the limit read from the code): dynamic analysis "
            "required (conservative)"
        )
        return True, path
    lim = float(annex_f_limit_m)
    if not (math.isfinite(lim) and lim > 0):
        raise bad_value("annex_f_limit_m", annex_f_limit_m, "give (v/n0)_lim in m (> 0)")
    if ratio > lim:
        path.append(f"v/n0 = {ratio:.3f} m > (v/n0)_lim = {lim:g} m: dynamic analysis required")
        return True, path
    path.append(
        f"v/n0 = {ratio:.3f} m <= (v/n0)_lim = {lim:g} m (Annex F): dynamic analysis not "
        "required; the static analysis with Phi (6.4.5) covers the dynamic effects"
    )
    return False, path


def hslm_selection(span: float, structure: str = "simple") -> tuple[tuple[str, ...], str]:
    """The HSLM load models of Table 6.4 (6.4.6.1.1(5)): ``(names, reason)``.

    Reading used (domain notes, marked unverified there): a simple structure with L < 7 m
    HSLM-B, with L >= 7 m HSLM-A (all ten trains here: the single critical train of Annex E
    is not taken); a continuous or complex structure HSLM-A1 ... A10.  Because the reading is
    unverified, a continuous or complex structure shorter than 7 m gets HSLM-B as well
    (conservative: an extra envelope, never a missing one).
    """
    L = _span(span)
    if structure not in STRUCTURES:
        raise bad_value("structure", structure, f"use one of {', '.join(STRUCTURES)}")
    if structure == "simple":
        if L < 7.0:
            return ("HSLM-B",), f"simple structure, L = {L:g} m < 7 m: HSLM-B (Table 6.4)"
        return ("HSLM-A",), f"simple structure, L = {L:g} m >= 7 m: HSLM-A1...A10 (Table 6.4)"
    reason = f"{structure} structure: HSLM-A1...A10 (Table 6.4)"
    if L < 7.0:
        return ("HSLM-A", "HSLM-B"), (
            reason + f"; L = {L:g} m < 7 m: HSLM-B as well (the Table 6.4 reading is "
            "unverified: both envelopes, conservative)"
        )
    return ("HSLM-A",), reason


def maintenance_factors(determinant_length_m: float, maintenance: str = "careful"):
    """``(Phi, phi''-weight)`` for the track maintenance: carefully maintained track Phi2 and
    1 + phi' + phi''/2; standard maintenance Phi3 and 1 + phi' + phi'' (6.4.5.2, Annex C)."""
    if maintenance == "careful":
        return dynamic_factor_Phi2(determinant_length_m), 0.5
    if maintenance == "standard":
        return dynamic_factor_Phi3(determinant_length_m), 1.0
    raise bad_value("maintenance", maintenance, "use 'careful' (Phi2) or 'standard' (Phi3)")
