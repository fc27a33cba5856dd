"""The per-resonance Δζ criterion assigns each order its own Δζ and reports the order of the
highest MF peak (issue 13: the only test had the same Δζ at every order, so picking the wrong
order passed).

Synthetic target: MF itself at zeta + 0.3 % below 270 km/h (the k = 4 resonance of ICE 2 on the
ERRI 10 m beam, d f1 / 4 ~ 230 km/h) and at zeta + 0.6 % above (k = 3, ~307 km/h, the highest
MF peak).  Exact target, so the tolerance is the root finder's (xtol 1e-7): 2e-6 absolute.
"""

from __future__ import annotations

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.studies.damping_fit import fit_additional_damping


def test_each_order_gets_its_own_delta_zeta():
    v = np.arange(200, 326, 1.0) / 3.6
    b = mt.load_bridge("erri-d214-10m")
    low = mt.sweep(b, "ICE2", v, delta_zeta=0.003).envelope()
    high = mt.sweep(b, "ICE2", v, delta_zeta=0.006).envelope()
    target = np.where(v * 3.6 < 270.0, low, high)
    f = fit_additional_damping(b, "ICE2", speeds=v, criterion="per-resonance", tbi_envelope=target)
    ks = {r.k: r for r in f.per_resonance}
    assert ks[4].delta_zeta == pytest.approx(0.003, abs=2e-6)
    assert ks[3].delta_zeta == pytest.approx(0.006, abs=2e-6)
    assert ks[3].peak_mf > ks[4].peak_mf  # k = 3 holds the highest MF peak ...
    assert f.delta_zeta == pytest.approx(0.006, abs=2e-6)  # ... and stands for the case
    assert f.resonance_order == 3
    doc = f.to_dict()
    by_k = {r["k"]: r["delta_zeta_percent"] for r in doc["per_resonance"]}
    assert by_k[4] == pytest.approx(0.3, abs=2e-4) and by_k[3] == pytest.approx(0.6, abs=2e-4)
