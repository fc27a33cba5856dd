"""Unit tests (T1) of the compiled fixed-step kernel (`solvers.interaction._compiled`).

The reference is the numpy loop of `fixed_step` (``compiled=False``), itself verified against
the exact MF limit and the ``ivp`` integrator elsewhere.  Both evaluate the same arithmetic in a
different summation order, so they agree to rounding: measured 2e-12 relative at most (the
car-body acceleration, a difference of nearly equal Newmark terms); tolerance 1e-10.  A kernel
bug (a missing convective term, a unit coupled to the wrong wheel, a tracker neighbour off by
one step) changes results by 1e-4 or more.
"""

from __future__ import annotations

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.errors import SolverError
from modal_tbi.solvers.interaction import CoupledProblem, fixed_step
from modal_tbi.solvers.vehicle_models import build_vehicle_system

pytest.importorskip("numba")

RTOL = 1e-10
FIELDS = (
    "acceleration",
    "displacement",
    "acceleration_time",
    "displacement_time",
    "min_contact_ratio",
    "min_contact_x",
    "max_body_acc",
)


def _three_cars() -> mt.Train:
    """ICE 2 power car and two carriages (units in and out of the window in turn)."""
    return mt.Train("ICE2-3", mt.ice2().vehicles[:3])


@pytest.mark.parametrize(
    ("bridge", "model", "convective"),
    [
        ("erri-d214-10m", "MM", True),
        ("erri-d214-10m", "QC", True),
        ("erri-d214-10m", "SIM", True),
        ("erri-d214-10m", "RB1", True),
        ("erri-d214-10m", "RB2", True),
        ("erri-d214-10m", "RB2", False),
        ("orrvik", "RB2", True),
        ("ava", "SIM", True),
    ],
)
def test_compiled_kernel_equals_numpy_loop(bridge, model, convective):
    """Every output of `fixed_step` (peaks and their times at two points, contact minimum,
    its axle and position, car-body acceleration, steps) is the numpy loop's, on simply and
    spring-supported spans (phi(0) != 0: the wheel path starts on a moving deck end) and with
    the convective terms off."""
    ms = mt.load_bridge(bridge).modes(n_modes=4)
    vs = build_vehicle_system(_three_cars(), model)
    pb = CoupledProblem(ms, vs, ms.damping_ratio, convective=convective)
    v = np.array([45.0, 70.0, 83.0])
    phi_obs = ms.phi([0.5 * ms.span, 0.3 * ms.span]).T
    ref = fixed_step(pb, v, phi_obs, compiled=False)
    got = fixed_step(pb, v, phi_obs, compiled=True)
    for name in FIELDS:
        a, b = getattr(ref, name), getattr(got, name)
        if a is None:
            assert b is None, name
            continue
        np.testing.assert_allclose(b, a, rtol=RTOL, atol=0, err_msg=name)
    np.testing.assert_array_equal(got.min_contact_axle, ref.min_contact_axle)
    assert got.n_steps == ref.n_steps


def test_compiled_kernel_across_chunks():
    """The kernel runs chunk by chunk of moving-force states: a chunk boundary (forced small
    here) must carry the state, the trackers' pending neighbours included."""
    from modal_tbi.solvers.interaction import fixed_step as fs_mod

    ms = mt.load_bridge("erri-d214-10m").modes(n_modes=3)
    vs = build_vehicle_system(_three_cars(), "RB2")
    pb = CoupledProblem(ms, vs, ms.damping_ratio)
    v = np.array([60.0, 85.0])
    phi_obs = ms.phi([5.0]).T
    ref = fixed_step(pb, v, phi_obs, compiled=False)
    module = __import__(fs_mod.__module__, fromlist=["_MFStates"])
    orig = module._MFStates.__init__

    def small_chunks(self, *a, **k):
        orig(self, *a, **k)
        self.chunk = 7

    module._MFStates.__init__ = small_chunks
    try:
        got = fixed_step(pb, v, phi_obs, compiled=True)
    finally:
        module._MFStates.__init__ = orig
    for name in FIELDS:
        np.testing.assert_allclose(getattr(got, name), getattr(ref, name), rtol=RTOL, err_msg=name)


def test_compiled_refuses_history():
    """A recorded history is the numpy loop's job: asking for both is a clear error."""
    ms = mt.load_bridge("erri-d214-10m").modes(n_modes=2)
    pb = CoupledProblem(ms, build_vehicle_system(_three_cars(), "SIM"), ms.damping_ratio)
    with pytest.raises(SolverError, match="compiled=True"):
        fixed_step(pb, np.array([50.0]), ms.phi([5.0]).T, compiled=True, record=True)
