"""Sprung-mass benchmark of Yang & Wu (2001) against an independent finite-element reference.

Benchmark (domain brief section 2; Yang Y.B., Wu Y.S., Eng. Struct. 23 (2001) 452-469):
simply supported Euler-Bernoulli beam, L = 25 m, EI = 2.87 GPa x 2.90 m^4 = 8.323e9 N m^2,
m = 2303 kg/m, undamped; one sprung mass m_v = 5750 kg on k = 1595 kN/m, no damping, no wheel
mass, static load P = m_v g (g = 9.81), entering at x = 0 at t = 0 in static equilibrium and
crossing at 100 km/h (crossing time L/v = 0.9 s); output at midspan.

Reference sharing no code with ``modal_tbi`` (``tests/references/fe.py``)
------------------------------------------------------------------------
* Beam: Hermite cubic elements, consistent mass (the exact element integrals, e.g. Przemieniecki,
  *Theory of Matrix Structural Analysis*, 1968), pinned ends (both end translations removed),
  assembled vectorised.
* Coupling: the wheel follows the beam (no loss of contact) at x_c = v t; its displacement is
  ``w_c = N(x_c) . d`` with ``N`` the Hermite shape functions of the element containing x_c. With
  z the sprung-mass displacement from static equilibrium (downward positive) the spring is
  compressed by ``z - w_c`` beyond its static value, so the wheel-deck force is
  ``F = P + k (z - w_c)`` (the brief wrote ``k (w_c - z)``; with that sign the spring would pull
  the mass away from the deck). Equations of the coupled system (beam DOFs d, vehicle z)::

      [M 0; 0 m_v] [d''; z''] + (blockdiag(K, 0) + k g g^T) [d; z] = [P N; 0],  g = [N; -1]

  The spring's stiffness ``k g g^T`` is re-assembled at every step from the contact point's shape
  functions; off the span ``g = [0; -1]`` and the load vanishes (rigid ground). Without wheel mass
  and damping only ``w_c`` enters (no wheel velocity or acceleration, hence no convective terms).
* Time integration: Newmark average acceleration (trapezoidal rule, beta = 1/4, gamma = 1/2) on
  the coupled system, equilibrium at t_{n+1} with the matrix of t_{n+1}. The effective matrix
  ``B0 + k g g^T`` (``B0 = blockdiag(K + 4M/h^2, 4 m_v/h^2)``, constant) is solved by the
  Sherman-Morrison formula with ``B0^-1`` computed once; every run checks the residual of the
  assembled equations of motion at every step (relative to the inertia term; measured <= 6e-15).
* After the vehicle leaves, the beam's free vibration is the exact superposition of the FE modes
  from its state at exit (undamped), followed for 20 periods of mode 1; it never exceeds the
  peaks of the crossing here (free |w| <= 0.169 mm).
* "Truncated FE": the same FE beam projected on its lowest N FE eigenvectors (mass normalised),
  the same coupling (``g = [Phi_N^T N; -1]``) and the same Newmark scheme.
* Peaks of sampled signals: parabola through the largest sample and its neighbours.

Closed-form checks of the reference (test_fe_reference_closed_forms): static deflection under a
point load at and between nodes (P a^2 b^2 / (3 EI L)), simply supported frequencies
(n pi / L)^2 sqrt(EI/m) within the Hermite error estimate (beta h)^4 / 1440.

Convergence of the FE reference (test_convergence_study, slow): peaks over the crossing of the
midspan deflection w, the sprung-mass acceleration z'', the raw midspan acceleration w'' and
w'' after the 75 Hz low-pass described below (fine steps only).

===== ========== ============ ============ =========== ============
n_el  dt [s]     max w [mm]   max |z''|    max |w''|   w'' 75 Hz
===== ========== ============ ============ =========== ============
20    1e-3       2.4069135    0.1480119    0.44577     --
20    2.5e-4     2.4072989    0.1479759    0.44884     --
20    6.25e-5    2.4073216    0.1479606    0.46932     0.348369
40    1e-3       2.4069012    0.1480128    0.44863     --
40    5e-4       2.4073649    0.1479464    0.47988     --
40    2.5e-4     2.4072825    0.1479827    0.44651     --
40    1.25e-4    2.4072995    0.1479698    0.46143     0.348262
40    6.25e-5    2.4072998    0.1479677    0.48784     0.348337
80    1e-3       2.4069016    0.1480125    0.44849     --
80    5e-4       2.4073663    0.1479459    0.45507     --
80    2.5e-4     2.4072838    0.1479834    0.45980     --
80    1.25e-4    2.4073013    0.1479701    0.46369     0.348297
80    6.25e-5    2.4073017    0.1479679    0.47386     0.348373
===== ========== ============ ============ =========== ============

Deflection and vehicle acceleration converge: 40 -> 80 elements changes them by <= 8e-7 and
<= 2e-6 at every step; dt 2.5e-4 -> 6.25e-5 s by 7e-6 and 1.0e-4 (dt 1e-3: 1.7e-4 and 3e-4;
Newmark's period error is (omega h)^2/12). The low-passed deck acceleration converges (1e-4
between 40 and 80 elements, 2e-4 between the two finest steps). The raw deck acceleration does
not converge (0.445 ... 0.488 m/s^2 without a trend), see below.

Modal truncation (``modal_tbi``, QC, default fixed-step; peaks including the exact free
vibration after exit, all of them during the crossing):

======== ============ ============ ============ ============
n_modes  max w [mm]   max |w''|    max |z''|    w'' 75 Hz
======== ============ ============ ============ ============
3        2.4097445    0.351971     0.148678     0.351474
5        2.4082636    0.374857     0.148085     0.349100
10       2.4075606    0.405058     0.148024     0.348496
20       2.4073013    0.413882     0.147973     0.348409
40       2.4073155    0.440545     0.147967     0.348412
======== ============ ============ ============ ============

Deflection and sprung-mass acceleration converge (10 modes within 1.1e-4 and 3.9e-4 of the FE,
20 modes within 2e-7 and 3.4e-5); so does the low-passed deck acceleration (20 modes within 1e-4
of the FE). The undamped raw deck acceleration at a point does not: it keeps growing, roughly
like log N. That is a property of the continuum model, not of either solver: a point load
entering the span excites every mode n with a free-vibration acceleration amplitude ~
(2P/(mL)) Omega_n/omega_n = 0.228/n m/s^2 at the antinodes (Frýba's single-force solution,
brief section 3), a harmonic-like series; the package's exact MF solution shows the same
growth (0.361, 0.429, 0.440, 0.451, 0.472 m/s^2 for 3, 10, 20, 40, 80 modes). So no mode count
gives a converged undamped deck acceleration, and the raw full-FE value depends on mesh and
step (its high modes are distorted by h and by Newmark). The deck acceleration is therefore
compared in two well-posed ways, both within the issue's 1 %:

1. the same truncation on both sides: ``modal_tbi`` with N modes vs the FE truncated to its N
   lowest modes (test_deck_acceleration_truncated). Converged truncated FE (Richardson from
   T_N/160 and T_N/320, 80-160 elements): 0.351991 (N = 3), 0.375035 (N = 5); ``modal_tbi``'s ivp
   and its fixed-step at 48 steps per period give 0.351989 and 0.375033, i.e. the modal
   equations are solved right to 6e-6. With 40 elements the truncated FE is 1e-4 ... 4e-4 off
   (the FE frequency error (beta h)^4/1440 = 1.6e-5 of mode 5 shifts its phase by 4e-3 rad at the
   peak), so the truncated reference uses 80 elements. ``modal_tbi`` at its default step is
   within 1.2e-4 (N = 3), 5e-4 (N = 5) of the converged values.
2. the same low-pass on both sides: zero-phase Butterworth (order 4, applied forward-backward, at
   75 Hz: passes modes 1 and 3 at 4.8 and 43 Hz, removes modes 5 at 119.5 Hz and above; mode 4
   has a node at midspan), the FE filtered on its own fine grid before subsampling (otherwise its
   high modes alias), compared up to 0.1 s before the exit (the filter's end effect)
   (test_histories_and_lowpassed_deck_acceleration).

Tolerances: the issue asks for 1 % on the peaks; each test states the measured agreement. The
ivp / fixed-step comparison uses 0.5 % (the issue's tolerance between the two integrators).
The literature value (maximum midspan deflection read from Yang & Wu's figure) is not asserted:
it is not digitised with known accuracy; the FE reference is the check. Here max w = 2.4073 mm,
1.091 x the static P L^3 / (48 EI) = 2.2062 mm.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal
from scipy.linalg import eigh

import modal_tbi as mt
from tests.references import fe as fe_ref

# --------------------------------------------------------------------------------------------
# Benchmark data (Yang & Wu 2001, as in the domain brief section 2), SI units
# --------------------------------------------------------------------------------------------
L = 25.0
EI = 2.87e9 * 2.90  # 8.323e9 N m^2
MU = 2303.0
M_V = 5750.0
K_V = 1595e3
P = M_V * 9.81
V = 100 / 3.6
T_CROSS = L / V  # 0.9 s
OMEGA_1 = (math.pi / L) ** 2 * math.sqrt(EI / MU)
OMEGA_V = math.sqrt(K_V / M_V)  # vehicle bounce on rigid ground, 2.6507 Hz
BRIDGE, VEHICLE = "yang-wu-2001", "yang-wu-2001-vehicle"
MID = 0.5 * L

N_EL = 40  # elements of the full FE reference (converged, see the module docstring)
N_EL_TRUNC = 80  # elements of the truncated FE (mode-5 frequency error 1e-6, module docstring)
N_MODES = 10  # modal_tbi modes for deflection and vehicle acceleration (converged to 4e-4)
RTOL = 0.01  # the requirement on the peaks
RTOL_METHODS = 0.005  # the requirement between method="ivp" and "fixed-step"
RES_TOL = 1e-12  # equations-of-motion residual, relative (rounding: measured <= 6e-15)
DT_FE = 6.25e-5  # FE step for history comparisons (mode-3 phase error (w h)^2/12 = 2.4e-5)
F_LOWPASS = 75.0  # Hz, between modes 3 (43 Hz) and 5 (119.5 Hz); mode 4 has a node at midspan
LOWPASS_EDGE = 0.1  # s: low-passed signals compared up to L/v - this (end effect of the filter)

# --------------------------------------------------------------------------------------------
# The finite-element reference (tests/references/fe.py) on the benchmark data
# --------------------------------------------------------------------------------------------
Beam = fe_ref.PinnedBeam
FEResult = fe_ref.FEPassage
_peak = fe_ref.sampled_peak


def beam(n_el: int) -> Beam:
    """The benchmark beam as a pinned-pinned Hermite FE beam of `n_el` elements."""
    return fe_ref.pinned_beam(L, EI, MU, n_el)


def fe_passage(n_el: int, dt: float, n_modes: int | None = None) -> FEResult:
    """The coupled FE / Newmark solution over the crossing (see the module docstring).

    ``n_modes`` truncates the FE beam to its lowest FE modes (mass normalised) first.
    """
    return fe_ref.sprung_mass_passage(beam(n_el), M_V, K_V, P, V, dt, n_modes, res_tol=RES_TOL)


def lowpass(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Zero-phase Butterworth low-pass at F_LOWPASS (order 4, forward-backward)."""
    fs = 1.0 / (t[1] - t[0])
    sos = signal.butter(4, F_LOWPASS, fs=fs, output="sos")
    return signal.sosfiltfilt(sos, y)


def lowpass_peak(t: np.ndarray, y: np.ndarray) -> float:
    """max |low-passed y| up to L/v - LOWPASS_EDGE (clear of the filter's end effect)."""
    return float(np.abs(lowpass(t, y)[t <= T_CROSS - LOWPASS_EDGE]).max())


def simulate(n_modes: int, method: str = "fixed-step"):
    """The passage up to the vehicle's exit at L/v (the FE reference's window; the history
    would otherwise go on with the bridge's free vibration)."""
    return mt.simulate(
        BRIDGE, VEHICLE, V, model="QC", n_modes=n_modes, points=[MID], method=method, t_end=T_CROSS
    )


def modal_grid(r) -> tuple[np.ndarray, float]:
    """modal_tbi's output times (uniform, from dt to L/v) with t = 0 prepended, and dt."""
    t = np.concatenate([[0.0], r.t])
    dt = float(r.t[1] - r.t[0])
    assert np.allclose(np.diff(t), dt, rtol=1e-9, atol=0) and abs(t[-1] - T_CROSS) < 1e-9
    return t, dt


@pytest.fixture(scope="module")
def modal10():
    return simulate(N_MODES)


@pytest.fixture(scope="module")
def fe_on_modal_grid(modal10):
    """The FE reference at a step dividing modal_tbi's output step, and the subsampling."""
    _, dt = modal_grid(modal10)
    sub = max(1, math.ceil(dt / DT_FE - 1e-9))
    return fe_passage(N_EL, dt / sub), sub


def _truncated_dt(n_modes: int, steps_per_period: float) -> float:
    """A Newmark step dividing L/v with at least `steps_per_period` steps per period of mode N."""
    f_n = (n_modes * np.pi / L) ** 2 * math.sqrt(EI / MU) / (2 * np.pi)
    return T_CROSS / math.ceil(T_CROSS * steps_per_period * f_n)


def _rel(a: float, b: float) -> float:
    return abs(a / b - 1.0)


# --------------------------------------------------------------------------------------------
# Tests
# --------------------------------------------------------------------------------------------


def test_catalogue_data_is_the_benchmark():
    """The package's catalogue entries are Yang & Wu's data (domain brief section 2); exact."""
    br = mt.load_bridge(BRIDGE)
    assert (br.span, br.mass_per_length, br.damping_ratio) == (L, MU, 0.0)
    assert br.EI == pytest.approx(EI, rel=1e-12)
    tr = mt.load_train(VEHICLE)
    assert tr.n_axles == 1 and tr.axle_loads[0] == pytest.approx(P, rel=1e-12)
    d = tr.vehicles[0].data
    assert (d.sprung_mass, d.suspension_stiffness) == (M_V, K_V)
    assert not d.unsprung_mass and not d.suspension_damping


def test_fe_reference_closed_forms():
    """FE reference vs closed forms of Euler-Bernoulli beam theory (e.g. Timoshenko & Gere).

    Static deflection under P at the load point, P a^2 b^2 / (3 EI L): at midspan (a node;
    Hermite elements are nodally exact) tolerance 1e-10 (rounding; measured 3e-12); inside an
    element 1e-5 (the shear jump under the load is not in the element's cubic: error
    O(P h^3 / EI), measured 3.2e-6 with 40 elements). Frequencies of modes 1-5 vs
    (n pi/L)^2 sqrt(EI/m): the Hermite consistent-mass error is ~ (beta h)^4/1440
    (beta h = n pi / n_el), asserted as 0 < error < 1.2 x that estimate (measured 0.996-1.014
    x, 2.7e-8 ... 1.6e-5). f1 = 4.778 Hz; the vehicle's sqrt(k/m)/2pi = 2.6507 Hz.
    """
    bm = beam(N_EL)
    for a, tol in ((MID, 1e-10), (MID + 0.37 * bm.h, 1e-5)):
        Nv = bm.shapes(np.array([a]))[0]
        d = np.linalg.solve(bm.K, P * Nv)
        exact = P * a**2 * (L - a) ** 2 / (3 * EI * L)
        assert _rel(Nv @ d, exact) < tol
    om = np.sqrt(eigh(bm.K, bm.M, eigvals_only=True)[:5])
    n = np.arange(1, 6)
    err = om / ((n * np.pi / L) ** 2 * math.sqrt(EI / MU)) - 1
    bound = (n * np.pi / N_EL) ** 4 / 1440
    assert np.all(err > 0) and np.all(err < 1.2 * bound), (err, bound)
    assert OMEGA_1 / (2 * np.pi) == pytest.approx(4.7779, abs=1e-4)
    assert OMEGA_V / (2 * np.pi) == pytest.approx(2.6507, abs=1e-4)


def test_deflection_and_vehicle_acceleration_vs_fe(modal10, fe_on_modal_grid):
    """modal_tbi (QC, 10 modes) peaks vs the converged FE reference (40 elements).

    Reference: the FE/Newmark model of this module at a step of about 5e-5 s (converged to ~1e-6
    in deflection and ~2e-5 in vehicle acceleration, module docstring). Tolerance: the issue's
    1 %. Measured: peak midspan deflection 2.407561 (modal) vs 2.407306 mm (FE), 1.1e-4; peak
    sprung-mass acceleration 0.148024 vs 0.147967 m/s^2, 3.9e-4 (both the truncation at 10
    modes: 20 modes give 2e-7 and 3.4e-5, slow test). The peaks occur during the crossing (the
    FE's exact free vibration after exit reaches 0.169 mm). Contact force >= 0.985 P on both.
    """
    r, (fe, _) = modal10, fe_on_modal_grid
    w_fe = _peak(fe.w)
    assert fe.free_w < w_fe and r.peak_displacement.t <= T_CROSS
    assert _rel(r.peak_displacement.value, w_fe) < RTOL
    assert _rel(r.max_body_acc, _peak(fe.zdd)) < RTOL
    static = P * L**3 / (48 * EI)  # dynamic amplification 1.091 at this speed
    assert 1.0 < w_fe / static < 1.1
    assert r.min_contact_ratio > 0 and fe.force.min() > 0  # no loss of contact


def test_histories_and_lowpassed_deck_acceleration(modal10, fe_on_modal_grid):
    """Whole histories over the crossing vs the FE reference, and the deck acceleration after
    the same low-pass.

    Reference: the FE of this module at a step dividing modal_tbi's output step (the FE samples
    at modal_tbi's output times are compared). Normalised error ||y - y_FE||_2 / ||y_FE||_2,
    tolerance 1 % (the issue's figure); measured 8.0e-5 (midspan deflection), 7.5e-4 (contact
    force minus P, i.e. m_v z''). Deck acceleration: each signal low-passed at 75 Hz by the same
    zero-phase Butterworth on its own grid (the FE before subsampling, so that its high modes do
    not alias), up to 0.1 s before the exit; peak 0.348496 (modal) vs 0.348337 m/s^2 (FE),
    4.6e-4, history 2.6e-3; tolerance 1 %.
    """
    r, (fe, sub) = modal10, fe_on_modal_grid
    t, _ = modal_grid(r)
    assert np.allclose(t, fe.t[::sub], rtol=0, atol=1e-12)

    def norm_err(y, ref):
        return float(np.linalg.norm(y - ref) / np.linalg.norm(ref))

    w = np.concatenate([[0.0], r.displacement[0]])
    assert norm_err(w, fe.w[::sub]) < RTOL
    F = np.concatenate([[P], r.contact_forces[0]])
    assert norm_err(F - P, fe.force[::sub] - P) < RTOL
    assert np.abs(P - F).max() / M_V == pytest.approx(r.max_body_acc, rel=1e-6)  # F = P - m z''
    inner = t <= T_CROSS - LOWPASS_EDGE
    a_lp = lowpass(t, np.concatenate([[0.0], r.acceleration[0]]))[inner]
    afe_lp = lowpass(fe.t, fe.a)[::sub][inner]
    assert _rel(np.abs(a_lp).max(), np.abs(afe_lp).max()) < RTOL
    assert norm_err(a_lp, afe_lp) < RTOL


def test_vehicle_is_a_2_65_hz_oscillator_on_the_wheel_path(modal10):
    """The sprung mass of modal_tbi responds as the 2.65 Hz oscillator driven by the wheel path.

    Reference: the base-excited oscillator z'' + w_v^2 z = w_v^2 u, w_v = sqrt(k/m) (2.6507 Hz),
    with the wheel path u(t) = sum_n sin(n pi v t / L) q_n(t) rebuilt from modal_tbi's modal
    coordinates and solved by `scipy.signal.lsim` (exact for u linear between samples); then
    z'' = w_v^2 (u - z) must match modal_tbi's sprung-mass acceleration (P - F)/m_v. Tolerance
    1e-3 normalised (room for the linear interpolation of u between output samples), measured
    5.9e-6; with the frequency off by -5 % / +5 % the error is 0.31 / 0.29, so the check resolves
    the bounce frequency (asserted > 10x the tolerance).
    """
    r = modal10
    t, _ = modal_grid(r)
    n = np.arange(1, r.q.shape[0] + 1)
    q = np.concatenate([np.zeros((n.size, 1)), r.q], axis=1)
    u = np.einsum("nt,nt->t", np.sin(np.outer(n, np.pi * V * t / L)), q)
    zdd = np.concatenate([[0.0], (P - r.contact_forces[0]) / M_V])

    def err(om):
        _, z, _ = signal.lsim(signal.lti([om**2], [1.0, 0.0, om**2]), u, t)
        return np.linalg.norm(zdd - om**2 * (u - z)) / np.linalg.norm(zdd)

    assert err(OMEGA_V) < 1e-3
    assert min(err(0.95 * OMEGA_V), err(1.05 * OMEGA_V)) > 1e-2


@pytest.mark.parametrize("n_modes", [3, 5])
def test_deck_acceleration_truncated(n_modes):
    """Deck acceleration: modal_tbi with N modes vs the FE model truncated to its N lowest modes.

    Reference: the FE beam (80 elements) projected on its N lowest FE modes, coupled and
    integrated exactly as the full FE (Newmark, 160 steps per period of mode N). Tolerance: the
    issue's 1 %. Measured peak midspan acceleration, modal (default step) vs this FE: N = 3:
    0.351971 vs 0.352050 (2.3e-4), N = 5: 0.374857 vs 0.374508 (9.3e-4); against the converged
    truncated FE (module docstring) 5.7e-5 and 4.7e-4. Deflection and sprung-mass acceleration
    of the same runs agree to <= 4e-5 and <= 2e-4.
    """
    r = simulate(n_modes)
    fe = fe_passage(N_EL_TRUNC, _truncated_dt(n_modes, 160), n_modes=n_modes)
    a_fe = _peak(fe.a)
    assert fe.free_a < a_fe and r.peak_acceleration.t <= T_CROSS
    assert _rel(r.peak_acceleration.value, a_fe) < RTOL
    assert _rel(r.peak_displacement.value, _peak(fe.w)) < RTOL
    assert _rel(r.max_body_acc, _peak(fe.zdd)) < RTOL


def test_ivp_matches_fixed_step():
    """method="ivp" (solve_ivp DOP853, the package's reference path) vs the default fixed-step.

    3 modes (the EN 1991-2 default for this bridge, max(30 Hz, 1.5 f1, f3) = 43 Hz; more modes
    make the ivp run slow: 7 s for 5 modes). Tolerance: 0.5 % (the issue's requirement between
    the two integrators). Measured: deflection 7e-6, deck acceleration 5.7e-5, sprung-mass
    acceleration 1.8e-4 (5 modes: 3e-7, 4.7e-4, 5e-6).
    """
    a, b = simulate(3), simulate(3, method="ivp")
    assert _rel(a.peak_displacement.value, b.peak_displacement.value) < RTOL_METHODS
    assert _rel(a.peak_acceleration.value, b.peak_acceleration.value) < RTOL_METHODS
    assert _rel(a.max_body_acc, b.max_body_acc) < RTOL_METHODS


@pytest.mark.slow
def test_convergence_study():
    """Convergence of the FE reference in elements and time step, and of modal_tbi in modes.

    References and tolerances (from the measured tables of the module docstring, with margin):
    full FE peaks change < 1e-5 from 40 to 80 elements at every step (measured <= 2e-6); from
    dt 2.5e-4 to 6.25e-5 s < 1e-4 in deflection (7e-6) and < 5e-4 in vehicle acceleration
    (1.0e-4); the 75 Hz low-passed deck acceleration < 1e-3 from 40 to 80 elements (1e-4).
    modal_tbi with 20 modes within the issue's 1 % of the finest FE in deflection (2e-7), vehicle
    acceleration (3.4e-5) and low-passed deck acceleration (1e-4); its raw deck acceleration at
    10 modes within 1 % of the truncated FE (80 elements, T_N/160). The truncated FE converged by
    Richardson extrapolation of Newmark's O(h^2) error (T_N/160, T_N/320) vs modal_tbi's ivp at
    3 modes: tolerance 1e-4 (measured 6e-6), and vs the default fixed-step at 3 and 5 modes: 1 %
    (measured 5.7e-5, 4.7e-4).
    """
    dts = (1e-3, 5e-4, 2.5e-4, 1.25e-4, 6.25e-5)
    runs = {(ne, dt): fe_passage(ne, dt) for ne in (40, 80) for dt in dts}
    wmax = {k: _peak(r.w) for k, r in runs.items()}
    zmax = {k: _peak(r.zdd) for k, r in runs.items()}
    for dt in dts:
        assert _rel(wmax[40, dt], wmax[80, dt]) < 1e-5
        assert _rel(zmax[40, dt], zmax[80, dt]) < 1e-5
    assert _rel(wmax[80, 2.5e-4], wmax[80, 6.25e-5]) < 1e-4
    assert _rel(zmax[80, 2.5e-4], zmax[80, 6.25e-5]) < 5e-4
    lp = {ne: lowpass_peak(runs[ne, 6.25e-5].t, runs[ne, 6.25e-5].a) for ne in (40, 80)}
    assert _rel(lp[40], lp[80]) < 1e-3
    r20 = simulate(20)
    t20, _ = modal_grid(r20)
    assert _rel(r20.peak_displacement.value, wmax[80, 6.25e-5]) < RTOL
    assert _rel(r20.max_body_acc, zmax[80, 6.25e-5]) < RTOL
    a20 = lowpass_peak(t20, np.concatenate([[0.0], r20.acceleration[0]]))
    assert _rel(a20, lp[80]) < RTOL
    fe10 = fe_passage(N_EL_TRUNC, _truncated_dt(10, 160), n_modes=10)
    assert _rel(simulate(10).peak_acceleration.value, _peak(fe10.a)) < RTOL
    for n_modes in (3, 5):
        a_h = [
            _peak(fe_passage(N_EL_TRUNC, _truncated_dt(n_modes, s), n_modes=n_modes).a)
            for s in (160, 320)
        ]
        a_conv = a_h[1] + (a_h[1] - a_h[0]) / 3
        assert _rel(simulate(n_modes).peak_acceleration.value, a_conv) < RTOL
        if n_modes == 3:
            assert _rel(simulate(3, method="ivp").peak_acceleration.value, a_conv) < 1e-4
