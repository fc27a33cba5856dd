"""Moving-force solver against closed forms, static limits and resonance theory.

References
----------
L. Frýba, Vibration of Solids and Structures under Moving Loads, 3rd ed., Thomas Telford 1999,
ch. 1 (single moving force on a simply supported beam).
Y.-B. Yang, J.-D. Yau, L.-C. Hsu (1997), Vibration of simple beams due to trains moving at high
speeds, Eng. Struct. 19(11), 936–944 (resonance and cancellation conditions).
"""

from __future__ import annotations

import numpy as np
import pytest

import modal_tbi as mt
from tests.references.moving_force import EI, MU, L, single_force_closed_form


def _norm_err(y, ref, rtol, atol):
    """scipy-style normalised error max |y - ref| / (atol + rtol |ref|)."""
    return float(np.max(np.abs(y - ref) / (atol + rtol * np.abs(ref))))


@pytest.mark.parametrize("zeta", [0.0, 0.01, 0.05])
@pytest.mark.parametrize("v_kmh", [72.0, 250.0, 400.0])
def test_single_force_whole_history(zeta, v_kmh):
    """Full time history (forced and free phase) of a single force vs the closed form.

    Reference: Frýba (1999) eq. for q_n (undamped) and its damped generalisation above,
    3 modes, midspan and quarter point.  The solver is exact (no time step), so the tolerance
    is round-off: rtol 1e-9 with atol 1e-9 x the peak (scipy-style normalised error < 5).
    """
    P, v = 100e3, v_kmh / 3.6
    b = mt.SimplySupportedBeam(L, EI, MU, zeta)
    tr = mt.regular_train(1, 1.0, P)
    r = mt.simulate(b, tr, v, n_modes=3, points=[2.5, 5.0])
    q_ref = np.zeros_like(r.q)
    a_ref = np.zeros((2, r.t.size))
    w_ref = np.zeros((2, r.t.size))
    for n in range(1, 4):
        q, _, qdd = single_force_closed_form(r.t, n, P, v, zeta)
        q_ref[n - 1] = q
        ph = np.sin(n * np.pi * np.array([2.5, 5.0]) / L)
        w_ref += ph[:, None] * q
        a_ref += ph[:, None] * qdd
    assert r.t[-1] > L / v + 0.2  # free phase included
    for y, ref in ((r.displacement, w_ref), (r.acceleration, a_ref)):
        scale = np.abs(ref).max()
        assert _norm_err(y, ref, 1e-9, 1e-9 * scale) < 5


@pytest.mark.parametrize("zeta", [0.0, 0.01])
def test_single_force_peaks_within_0p1_percent(zeta):
    """Peak displacement and acceleration (exact search) vs a very dense closed-form sampling.

    The issue asks for 0.1 %; the closed form is sampled at 2e5 points per second of
    passage (>2000 per period of the highest mode), so its own peak error is < 1e-6.
    """
    P, v = 100e3, 180 / 3.6
    b = mt.SimplySupportedBeam(L, EI, MU, zeta)
    r = mt.simulate(b, mt.regular_train(1, 1.0, P), v, n_modes=3)
    t = np.linspace(0, r.t[-1], int(2e5 * r.t[-1]))
    a = np.zeros_like(t)
    w = np.zeros_like(t)
    for n in range(1, 4):
        q, _, qdd = single_force_closed_form(t, n, P, v, zeta)
        a += np.sin(n * np.pi / 2) * qdd
        w += np.sin(n * np.pi / 2) * q
    assert r.peak_displacement.value == pytest.approx(np.abs(w).max(), rel=1e-3)
    assert r.peak_acceleration.value == pytest.approx(np.abs(a).max(), rel=1e-3)
    # and in fact far tighter: the search works on the exact solution
    assert r.peak_acceleration.value == pytest.approx(np.abs(a).max(), rel=1e-6)


def test_undamped_frýba_formula_forced_phase():
    """Undamped forced phase equals Frýba's q_n = (2P/(mu L))/(w^2-Om^2)[sin Om t - (Om/w) sin w t]."""
    P, v = 80e3, 60.0
    b = mt.SimplySupportedBeam(L, EI, MU, 0.0)
    r = mt.simulate(b, mt.regular_train(1, 1.0, P), v, n_modes=1, t_end=L / v)
    w = (np.pi / L) ** 2 * np.sqrt(EI / MU)
    Om = np.pi * v / L
    ref = (2 * P / (MU * L)) / (w**2 - Om**2) * (np.sin(Om * r.t) - Om / w * np.sin(w * r.t))
    np.testing.assert_allclose(r.q[0], ref, rtol=0, atol=1e-10 * np.abs(ref).max())


def test_static_limit_one_mode_and_convergence():
    """Quasi-static crossing: peak midspan deflection -> sum of odd-mode static terms.

    One mode: q1 = 2 P L^3 / (pi^4 EI) (exact for one mode); n modes: increasing towards
    P L^3 / (48 EI).  At v = 0.05 m/s the dynamic part is of relative order Om/w ~ 3e-5
    (speed parameter), so the tolerance is 2e-4.
    """
    P, v = 100e3, 0.05
    b = mt.SimplySupportedBeam(L, EI, MU, 0.02)
    tr = mt.regular_train(1, 1.0, P)
    vals = []
    for n in (1, 3, 5, 7):
        res = mt.sweep(b, tr, [v], n_modes=n)
        vals.append(res.peak("MF", "displacement"))
    static1 = 2 * P * L**3 / (np.pi**4 * EI)
    assert vals[0] == pytest.approx(static1, rel=2e-4)
    expect = [
        sum(2 * P * L**3 / (k**4 * np.pi**4 * EI) for k in range(1, n + 1, 2)) for n in (1, 3, 5, 7)
    ]
    np.testing.assert_allclose(vals, expect, rtol=2e-4)
    assert np.all(np.diff(vals) > 0)
    assert vals[-1] < P * L**3 / (48 * EI)
    assert vals[-1] == pytest.approx(P * L**3 / (48 * EI), rel=2e-3)


def test_resonance_of_regular_train():
    """Peaks of a regular train at v_k = d f1 / k (Yang, Yau & Hsu 1997).

    30 axles at d = 15 m on the 10 m beam (one mode; L/d = 2/3 is no cancellation case).
    The sweep maxima near k = 2, 3 lie within 1 % of d f1/k: the resonance peak of a
    30-axle train with 1 % damping has a relative half-width of about 1/(k N) and its
    maximum is shifted by the quasi-static part by less than that.
    """
    b = mt.SimplySupportedBeam(L, EI, MU, 0.01)
    d = 15.0
    tr = mt.regular_train(30, d, 100e3)
    f1 = b.modes(n_modes=1).f[0]
    for k in (2, 3):
        vk = d * f1 / k
        v = np.linspace(0.9 * vk, 1.1 * vk, 401)
        res = mt.sweep(b, tr, v, n_modes=1)
        assert res.critical_speed() == pytest.approx(vk, rel=0.01)
        env = res.envelope()
        assert env.max() > 5 * env[0]  # a true resonance peak, not the range edge


def test_cancellation_first_mode():
    """At L/d = (2i-1)/(2k) the k-th resonance of the first mode vanishes (Yang et al. 1997).

    d chosen so that L/d = 3/2 (i = 2, k = 1): the free vibration left by each axle is
    proportional to cos(w L / 2v), zero at v = d f1.  Compared with a non-cancelling spacing
    (L/d = 1.25) at its own resonance speed, the response stays more than 10x smaller; the
    residual is the quasi-static response of the axles on the span.
    """
    b = mt.SimplySupportedBeam(L, EI, MU, 0.01)
    f1 = b.modes(n_modes=1).f[0]
    out = {}
    for ratio in (1.5, 1.25):
        d = L / ratio
        tr = mt.regular_train(40, d, 100e3)
        v1 = d * f1
        res = mt.sweep(b, tr, np.linspace(0.97 * v1, 1.03 * v1, 61), n_modes=1)
        out[ratio] = res.peak()
    assert out[1.5] < 0.1 * out[1.25]


def test_linearity():
    """Twice the axle loads give twice the response (linear MF model), to round-off."""
    tr = mt.hslm_a(3)
    v = np.array([150.0, 250.0, 330.0, 400.0]) / 3.6
    r1 = mt.sweep("erri-d214-10m", tr, v)
    r2 = mt.sweep("erri-d214-10m", tr.scaled(2.0), v)
    for q in ("acceleration", "displacement"):
        np.testing.assert_allclose(r2.envelope(quantity=q), 2 * r1.envelope(quantity=q), rtol=1e-9)


def test_simply_supported_frequencies_exact():
    """omega_n = (n pi / L)^2 sqrt(EI/mu), modal mass mu L / 2 (closed form), rtol 1e-12."""
    b = mt.SimplySupportedBeam(L, EI, MU, 0.01)
    ms = b.modes(n_modes=25)
    n = np.arange(1, 26)
    np.testing.assert_allclose(ms.omega, (n * np.pi / L) ** 2 * np.sqrt(EI / MU), rtol=1e-12)
    np.testing.assert_allclose(ms.modal_mass, MU * L / 2, rtol=1e-12)


def test_delta_zeta_reduces_resonance():
    """Extra damping lowers a resonance peak roughly in proportion 1/zeta for long trains."""
    v = np.arange(410, 425, 0.5) / 3.6
    r0 = mt.sweep("erri-d214-10m", "HSLM-A7", v)
    r1 = mt.sweep("erri-d214-10m", "HSLM-A7", v, delta_zeta=0.01)
    assert r1.peak() < 0.8 * r0.peak()
    assert r1.info.damping_ratio[0] == pytest.approx(0.02)
