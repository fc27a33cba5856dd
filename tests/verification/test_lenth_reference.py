"""Lenth's method against its published constants and a hand computation.

Lenth, R. V. (1989), Quick and easy analysis of unreplicated factorials, Technometrics 31(4),
469-473: s0 = 1.5 median |c|, PSE = 1.5 median{|c| : |c| < 2.5 s0}, ME = t(0.975; m/3) PSE,
SME = t(gamma; m/3) PSE, gamma = (1 + 0.95^(1/m)) / 2.  For m = 15 contrasts the paper (and
Montgomery, Design and Analysis of Experiments, sec. 6.5) quotes ME = 2.57 PSE and
SME = 5.22 PSE.
"""

from __future__ import annotations

import pytest

from modal_tbi.stats.doe import lenth


def _effects():
    # 15 contrasts chosen so that every constant of the method matters: median |c| = 8, so
    # s0 = 12 and the cut 2.5 s0 = 30 keeps 27 but drops 60 (a cut at 2 s0 = 24 would drop 27)
    values = list(range(1, 14)) + [27, 60]
    return {f"E{i:02d}": float(v) for i, v in enumerate(values)} | {"mean": 1000.0}


def test_pse_by_hand():
    """PSE = 1.5 x median(1..13, 27) = 1.5 x 7.5 = 11.25 exactly (the mean is not an effect)."""
    assert lenth(_effects()).pse == 11.25


def test_published_me_and_sme_factors_for_15_contrasts():
    """ME / PSE = 2.57 and SME / PSE = 5.22 for m = 15 (Lenth 1989), to the 3 digits quoted."""
    L = lenth(_effects())
    assert L.me / L.pse == pytest.approx(2.57, abs=0.005)
    assert L.sme / L.pse == pytest.approx(5.22, abs=0.005)


def test_significance_against_me():
    """Only |c| = 60 exceeds ME = 2.57 x 11.25 = 28.9; 27 does not (it is just below)."""
    L = lenth(_effects())
    assert L.significant == ("E14",)
