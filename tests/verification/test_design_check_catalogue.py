"""The design check end to end on the catalogue bridges (issue 9), slow tier (~1 min): the
cases the issue names, each at the EN defaults.  What is asserted is what the code and the
package's own independent paths fix: the flow chart's path (V > 200 km/h), the structure's
classification and the load models of Table 6.4 as read, Delta zeta only for the simply
supported spans under 30 m (eq. 6.13), and the deck acceleration of the check equal to a plain
`sweep` of the same case (the ERRI beam; the closing note of issue 9 quotes every bridge's
governing cases)."""

from __future__ import annotations

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.codes import en1991_2 as ec
from modal_tbi.units import KMH

pytestmark = pytest.mark.slow

CASES = [
    ("erri-d214-10m", 300.0, "simple", ("HSLM-A", "LM71")),
    ("bryngean", 250.0, "simple", ("HSLM-A", "LM71")),
    ("ava", 250.0, "complex", ("HSLM-A", "HSLM-B", "LM71")),
    ("orrvik", 250.0, "complex", ("HSLM-A", "LM71")),
]


@pytest.mark.parametrize("bridge, speed, structure, models", CASES)
def test_catalogue_check(bridge, speed, structure, models):
    r = mt.check(bridge, speed * KMH)
    assert r.dynamic_analysis_required and "> 200 km/h" in r.decision[0]
    assert r.inputs["structure"] == structure and r.load_models == models
    assert r.speeds_kmh == pytest.approx((144.0, 1.2 * speed))
    L = mt.load_bridge(bridge).span
    dz = ec.additional_damping_percent(L) if structure == "simple" else 0.0
    assert r.delta_zeta_percent == pytest.approx(dz)
    names = {c.check for c in r.checks}
    assert {"deck_acceleration", "deflection", "dynamic_factor_moment"} <= names
    if bridge == "erri-d214-10m":  # the cross-check against a plain sweep of the same case
        s = mt.sweep(
            bridge,
            "HSLM-A",
            np.arange(144.0, 360.5, 1.0) * KMH,
            delta_zeta=dz / 100,
            deck_max="envelope",
            refine=True,
        )
        assert r.governing("deck_acceleration").value == pytest.approx(s.peak(), rel=1e-12)
