"""The MF peak search follows the free vibration long enough with several modes.

With one mode (or a simply supported beam, f_n = n^2 f1: a free vibration periodic in 1/f1)
the largest free-vibration value comes within one period of the exit.  A portal frame's close
modes 2 and 3 (Orrvik: 9.72 and 10.97 Hz) beat with a period of 0.8 s, so lightly damped the
maximum can come four periods of f1 after the train has left: a shortened tail would miss it.
Reference: the exact closed-form history sampled densely (60 samples per period of the highest
mode over 10 s after exit); a sampled maximum is low by at most (pi/60)^2/2 = 1.4e-3 relative,
the peak search's Newton-polished value must be at least it and within 2e-3.
"""

from __future__ import annotations

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.solvers.moving_forces import solve_modal, time_history
from modal_tbi.solvers.peaks import peaks


@pytest.mark.parametrize(("x_rel", "speed_kmh"), [(0.4, 110.0), (0.3, 80.0)])
def test_late_free_vibration_peak_is_found(x_rel, speed_kmh):
    bridge = mt.load_bridge("orrvik")
    ms = bridge.modes(n_modes=3).with_damping(0.002)
    train = mt.regular_train(2, 3.0, 100e3)
    v = np.array([speed_kmh / 3.6])
    sol = solve_modal(ms, train.axle_positions, train.axle_loads, v, ms.damping_ratio)
    phi = ms.phi(np.array([x_rel * bridge.span])).T
    found = peaks(sol, phi)[2]
    t_exit = (bridge.span + 3.0) / v[0]
    t = np.arange(0.0, t_exit + 10.0, 1.0 / (60.0 * ms.f.max()))
    _, qdd = time_history(sol, 0, t, (0, 2))
    a = np.abs(phi @ qdd)[0]
    i = int(np.argmax(a))
    assert (t[i] - t_exit) * ms.f[0] > 3.0  # the case really is a late peak
    assert found.value[0, 0] >= a[i] * (1 - 1e-12)
    assert found.value[0, 0] == pytest.approx(a[i], rel=2e-3)
    assert found.time[0, 0] == pytest.approx(t[i], abs=2.0 / (60.0 * ms.f.max()))
