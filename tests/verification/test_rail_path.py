"""The rail path (`modal_tbi.modes.rail`): the wheels on rails that bend over the deck ends.

References and tolerances:

- each rail image is the deck shape convolved with the Hetenyi kernel of a beam on a Winkler
  layer, ``(1/2l) exp(-|u|/l)(cos(u/l) + sin(|u|/l))`` (Hetenyi 1946, ch. II): against
  adaptive quadrature (`scipy.integrate.quad`, split at the supports and the kernel's kink,
  absolute tolerance 1e-13) on four bridges with fixed, moving and inner supports: 1e-10 of
  the shape's maximum (the quadrature's accuracy);
- the images are C2 (the path has no kink anywhere), while the deck shapes' slopes jump at the
  ends: jumps across every node below 1e-6 of the derivative scale for a 1e-9 m offset;
- moving forces are still solved exactly on the images (5 exponential terms per segment):
  against a solve_ivp integration of the modal equations written here, with the images by
  Gauss quadrature on a 5 mm grid and a cubic spline on 1 cm (rtol 1e-10): 1e-6 of the peaks;
- the contact spring -> infinity recovers the constrained model for the whole train once the
  path is smooth (issue 14): ICE 2 at its resonance on the ERRI 10 m beam (SIM), within the
  package's 0.5 % at 1.5e10 and 1.5e11 N/m (measured -0.08 %, -0.04 % at 10 steps per period;
  -0.49 % at 1.5e9), while on the deck-only path the deck acceleration grows with the stiffness
  (measured +26 %, +81 %, +303 %: the issue's pitfall);
- the fixed step against solve_ivp on the rail path (ICE 2's power car and a coach at
  304 km/h, SIM, with and without the Hertz spring): the package's 0.5 % (measured 1.2e-5 with
  the spring, 1.3e-4 without; Delta Q/Q 0.154 both);
- the options reach the rails: `approach_length` sets l (and the lead), the step in train
  position stays below l / 4, `select` and `with_damping` act on the deck modes.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.interpolate import CubicSpline

import modal_tbi as mt
from modal_tbi.errors import AccuracyWarning, ContactLossWarning, InvalidModelError
from modal_tbi.modes.approach import DEFAULT_APPROACH_LENGTH
from modal_tbi.modes.rail import REACH, RailPath, rail_path
from modal_tbi.units import KMH

ELL = DEFAULT_APPROACH_LENGTH


def _kernel(u, ell=ELL):
    a = np.abs(u) / ell
    return np.exp(-a) * (np.cos(a) + np.sin(a)) / (2 * ell)


def _image_by_quad(ms, n: int, x: float) -> float:
    L = ms.span
    pts = sorted({*(float(p) for p in ms.nodes), min(max(x, 0.0), L)})

    def f(s):
        return _kernel(x - s) * ms.phi(np.array([s]))[n, 0]

    return quad(f, 0.0, L, points=pts[1:-1] or None, limit=400, epsabs=1e-13)[0]


@pytest.mark.parametrize("bridge", ["erri-d214-10m", "bryngean", "series-3x10m", "sbd-three-span"])
def test_images_are_the_rail_on_layer_convolution(bridge):
    ms = mt.load_bridge(bridge).modes(n_modes=4)
    rp = rail_path(ms, ELL)
    L = ms.span
    x = np.array([-3.0, -0.4, 0.0, 0.3, 0.37 * L, 0.5 * L, L - 0.1, L, L + 1.0, L + 6.0])
    ref = np.array([[_image_by_quad(ms, n, xi) for xi in x] for n in range(ms.n_modes)])
    got = rp.phi(x + rp.lead)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-10)
    # the images differ from the deck shapes (else the test could not fail on an identity)
    assert np.abs(got - ms.phi(np.clip(x, 0, L))).max() > 1e-3


@pytest.mark.parametrize("bridge", ["erri-d214-10m", "bryngean", "series-3x10m"])
def test_images_have_no_kink(bridge):
    ms = mt.load_bridge(bridge).modes(n_modes=4)
    rp = rail_path(ms, ELL)
    inner = rp.nodes[1:-1]
    e = 1e-9
    for fn in (rp.phi, rp.dphi, rp.d2phi):
        scale = np.abs(fn(np.linspace(0, rp.span, 400))).max()
        np.testing.assert_allclose(fn(inner + e), fn(inner - e), rtol=0, atol=1e-6 * scale)
    # the deck shapes' slope jumps at the entry (rigid embankment -> rotating deck end)
    assert np.abs(ms.dphi(np.array([0.0]))).max() > 0.1
    # derivatives against central differences of the values
    x, h = np.linspace(1.0, rp.span - 1.0, 9), 1e-5
    np.testing.assert_allclose(
        (rp.phi(x + h) - rp.phi(x - h)) / (2 * h), rp.dphi(x), rtol=0, atol=1e-8
    )
    np.testing.assert_allclose(
        (rp.dphi(x + h) - rp.dphi(x - h)) / (2 * h), rp.d2phi(x), rtol=0, atol=1e-7
    )


def _images_on_grid(ms, x_grid):
    """Images on `x_grid` by composite 8-point Gauss quadrature on a 5 mm deck grid."""
    g, w = np.polynomial.legendre.leggauss(8)
    edges = np.unique(np.concatenate([np.arange(0.0, ms.span, 5e-3), ms.nodes]))
    a, b = edges[:-1], edges[1:]
    s = (0.5 * (b - a)[:, None] * (g[None] + 1) + a[:, None]).ravel()
    ws = (0.5 * (b - a)[:, None] * w[None]).ravel()
    phi = ms.phi(s)  # (n_m, n_s)
    out = np.empty((ms.n_modes, x_grid.size))
    for i0 in range(0, x_grid.size, 200):
        xi = x_grid[i0 : i0 + 200]
        out[:, i0 : i0 + 200] = (phi * ws) @ _kernel(xi[None, :] - s[:, None])
    return out


def test_moving_forces_exact_on_the_rail_path():
    """Three 170 kN axles 3 m apart at 300 km/h on the ERRI 10 m beam (4 modes)."""
    br = mt.load_bridge("erri-d214-10m")
    ms = br.modes(n_modes=4)
    tr = mt.load_train("regular:3,3,170")
    v = 300 * KMH
    r = mt.simulate(br, tr, v, "MF", n_modes=4, rail_bending=True)
    assert r.info.extra["rail_bending"] is True
    X = REACH * ELL
    xg = np.arange(-X, ms.span + X + 1e-2, 1e-2)
    spl = CubicSpline(xg, _images_on_grid(ms, xg), axis=1)
    a, P = tr.axle_positions, tr.axle_loads
    zeta, w = ms.damping_ratio, ms.omega

    def rhs(t, y):
        q, dq = y[: ms.n_modes], y[ms.n_modes :]
        x = v * t - a  # deck coordinate of each axle (first at 0 at t = 0)
        on = (x >= -X) & (x <= ms.span + X)
        f = spl(np.clip(x, -X, ms.span + X)) @ (P * on) / ms.modal_mass
        return np.concatenate([dq, f - 2 * zeta * w * dq - w**2 * q])

    t0 = -X / v
    t_eval = r.t[r.t >= t0]
    sol = solve_ivp(
        rhs,
        (t0, t_eval[-1]),
        np.zeros(2 * ms.n_modes),
        t_eval=t_eval,
        rtol=1e-10,
        atol=1e-16,
        max_step=2e-3 / v * 10,
    )
    q, dq = sol.y[: ms.n_modes], sol.y[ms.n_modes :]
    acc = np.array([rhs(t, y)[ms.n_modes :] for t, y in zip(sol.t, sol.y.T, strict=True)]).T
    phi = ms.phi(r.x_obs)
    disp_ref = np.abs(phi.T @ q).max()
    acc_ref = np.abs(phi.T @ acc).max()
    assert dq.shape == q.shape
    assert r.peak_displacement.value == pytest.approx(disp_ref, rel=1e-6)
    # the exact peak is the true maximum; the samples of the reference are a lower bound
    assert r.peak_acceleration.value >= acc_ref * (1 - 1e-6)
    assert r.peak_acceleration.value == pytest.approx(acc_ref, rel=2e-3)
    np.testing.assert_allclose(
        r.acceleration[:, r.t >= t0], phi.T @ acc, rtol=0, atol=1e-6 * acc_ref
    )


V_RES = 304 * KMH  # the SIM resonance of ICE 2 on the ERRI beam (4 km/h grid)


def _sim_peak(**kw) -> float:
    return mt.sweep("erri-d214-10m", "ICE2", [V_RES], ["SIM"], step_check=False, **kw).peak("SIM")


def test_contact_spring_converges_to_the_constrained_model_on_the_rail_path():
    ref = _sim_peak(rail_bending=True)
    for k, tol in ((1.5e9, 1e-2), (1.5e10, 5e-3), (1.5e11, 5e-3)):
        assert _sim_peak(rail_bending=True, contact_stiffness=k) == pytest.approx(ref, rel=tol)
    # on the deck-only path the kink at the deck ends rings the wheels: no convergence
    deck = _sim_peak()
    with pytest.warns(ContactLossWarning):  # the rung wheels even pull on the rail
        assert _sim_peak(contact_stiffness=1.5e10) > 1.3 * deck
    assert ref < deck  # the rails spread the loads: the smooth path lowers the peak


@pytest.mark.parametrize(
    "contact", [pytest.param(False, marks=pytest.mark.slow), True], ids=["constrained", "hertz"]
)
def test_fixed_step_against_solve_ivp_on_the_rail_path(contact):
    from modal_tbi.solvers.interaction.contact import hertz_stiffness

    tr = mt.Train("ICE2-2", mt.ice2().vehicles[:2])
    kw = dict(rail_bending=True, contact_stiffness=hertz_stiffness(170e3) if contact else None)
    fixed = mt.simulate("erri-d214-10m", tr, V_RES, "SIM", **kw)
    ivp = mt.simulate("erri-d214-10m", tr, V_RES, "SIM", method="ivp", **kw)
    assert fixed.peak_acceleration.value == pytest.approx(ivp.peak_acceleration.value, rel=5e-3)
    assert fixed.peak_displacement.value == pytest.approx(ivp.peak_displacement.value, rel=5e-3)
    np.testing.assert_allclose(fixed.max_load_ratio, ivp.max_load_ratio, rtol=0, atol=5e-3)
    assert fixed.t[0] < 0  # the history starts with the first axle on the rail line


def test_rail_path_object():
    ms = mt.load_bridge("erri-d214-10m").modes(n_modes=5)
    rp = rail_path(ms, 0.5)
    assert isinstance(rp, RailPath) and rp.lead == pytest.approx(REACH * 0.5)
    assert rp.span == pytest.approx(ms.span + 2 * rp.lead)
    np.testing.assert_array_equal(rp.omega, ms.omega)
    np.testing.assert_array_equal(rp.modal_mass, ms.modal_mass)
    np.testing.assert_allclose(rp.subset(3).phi([4.0, 7.0]), rp.phi([4.0, 7.0])[:3])
    assert rp.EI([0.1])[0] == 0.0 and rp.EI([rp.lead + 1.0])[0] == ms.EI([1.0])[0]
    assert np.all(rp.phi([-1.0, rp.span + 1.0]) == 0.0)
    lam, C, at_end = rp.exp_terms()
    assert lam.shape == C.shape == (5, ms.nodes.size + 1, 5) and at_end.shape == (5,)
    with pytest.raises(InvalidModelError, match="approach_length"):
        rail_path(ms, 0.0)


@pytest.mark.parametrize(
    "bad", [dict(rail_bending="yes"), dict(rail_bending=True, approach_length=0.0)]
)
def test_bad_rail_bending(bad):
    with pytest.raises(InvalidModelError) as e:
        mt.sweep("erri-d214-10m", "ICE2", [60.0], **bad)
    assert "\n" not in str(e.value)
    assert ("rail_bending" in str(e.value)) or ("approach_length" in str(e.value))


def test_monte_carlo_checks_rail_bending():
    from modal_tbi.studies.monte_carlo import monte_carlo

    with pytest.raises(InvalidModelError, match="rail_bending") as e:
        monte_carlo("erri-d214-10m", "ICE2", [80.0], "SIM", n_realisations=2, rail_bending="no")
    assert "\n" not in str(e.value)


def test_cli_rail_bending(capsys):
    from modal_tbi.cli import main

    assert main(["run", "erri-d214-10m", "ICE2", "--speed", "200", "--json", "--rail-bending"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["info"]["rail_bending"] is True
    assert main(["sweep", "erri-d214-10m", "ICE2", "--speeds", "200:210:10", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert "rail_bending" not in doc["info"]


def test_short_characteristic_length_over_a_long_deck():
    """l = 0.05 m under Bryngean's 48 m deck (960 l per segment: every term must be referenced
    where it is largest, or exp(L/l) overflows); far from the ends the image is the deck shape
    times 1 / (1 + (beta l)^4 / 4) = 1 - 2e-9."""
    ms = mt.load_bridge("bryngean").modes(n_modes=2)
    rp = rail_path(ms, 0.05)
    x = np.array([3.0, 12.0, 24.0, 45.0])  # >= 60 l from the ends
    got = rp.phi(x + rp.lead)
    assert np.all(np.isfinite(got))
    np.testing.assert_allclose(got, ms.phi(x), rtol=0, atol=1e-6 * np.abs(ms.phi(x)).max())


def test_damping_and_mode_selection_on_the_rail_path():
    ms = mt.load_bridge("erri-d214-10m").modes(n_modes=4)
    rp = rail_path(ms, ELL)
    rd = rp.with_damping(0.03)
    np.testing.assert_array_equal(rd.damping_ratio, ms.with_damping(0.03).damping_ratio)
    assert not np.array_equal(rd.damping_ratio, rp.damping_ratio)
    np.testing.assert_array_equal(rd.phi([4.0, 7.0]), rp.phi([4.0, 7.0]))
    mask = np.array([True, False, True, False])
    sel = rp.select(mask)
    x = np.array([1.0, rp.lead + 3.0, rp.lead + 5.0])
    assert sel.n_modes == 2
    np.testing.assert_allclose(sel.phi(x), rp.phi(x)[mask], rtol=0, atol=1e-15)
    # at midspan only the symmetric modes count: the MF sweep selects them on the rail path
    v, kw = 300 * KMH, dict(n_modes=4, rail_bending=True, points=[5.0])
    sw = mt.sweep("erri-d214-10m", "regular:3,3,170", [v], ["MF"], **kw)
    r = mt.simulate("erri-d214-10m", "regular:3,3,170", v, "MF", **kw)
    assert sw.peak("MF") == pytest.approx(r.peak_acceleration.value, rel=1e-9)


def test_fixed_step_bounded_by_the_rail_length():
    """One mode: the frequency bound on the step in train position (0.42 m at 304 km/h) is
    above l / 4, so the rail sets it (`RailPath.path_scale`)."""
    tr = mt.Train("ICE2-3", mt.ice2().vehicles[:3])
    with pytest.warns(AccuracyWarning):  # one mode is below the EN 1991-2 rule
        r = mt.simulate("erri-d214-10m", tr, V_RES, "SIM", n_modes=1, rail_bending=True)
    assert r.info.extra["dt"] * V_RES <= 0.25 * ELL * (1 + 1e-12)


def test_approach_length_reaches_the_rails():
    v = 300 * KMH
    r = mt.simulate(
        "erri-d214-10m", "regular:3,3,170", v, "MF", rail_bending=True, approach_length=2.0
    )
    assert r.t[0] == pytest.approx(-REACH * 2.0 / v)
    r0 = mt.simulate("erri-d214-10m", "regular:3,3,170", v, "MF", rail_bending=True)
    assert r.peak_displacement.value < r0.peak_displacement.value * (1 - 1e-2)


@pytest.mark.parametrize("ell", [True, math.inf])
def test_approach_length_checked_with_rail_bending(ell):
    with pytest.raises(InvalidModelError, match="approach_length"):
        mt.sweep("erri-d214-10m", "ICE2", [60.0], rail_bending=True, approach_length=ell)


def test_no_rail_bending_key_on_a_moving_end_deck(capsys):
    from modal_tbi.cli import main

    assert main(["run", "ava", "ICE2", "--speed", "200", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert "approach_length_m" in doc["info"]  # the track line is in use ...
    assert "rail_bending" not in doc["info"]  # ... but the rails do not bend
