"""Bridge models, catalogue, TOML files and mode selection."""

from __future__ import annotations

import math

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.errors import DataFileError, InvalidModelError


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(span=-1, EI=1e9, mass_per_length=1e4), "span"),
        (dict(span=10, EI=0, mass_per_length=1e4), "EI"),
        (dict(span=10, EI=1e9, mass_per_length=float("nan")), "mass_per_length"),
        (dict(span=10, EI=1e9, mass_per_length=1e4, damping_ratio=2.0), "fraction"),
        (dict(span=10, EI=1e9, mass_per_length=1e4, damping_ratio=-0.1), "damping_ratio"),
    ],
)
def test_validation(kwargs, match):
    with pytest.raises(InvalidModelError, match=match):
        mt.SimplySupportedBeam(**kwargs)


def test_support_validation_and_mechanism():
    with pytest.raises(InvalidModelError, match="k_v"):
        mt.Support(k_v=-1)
    free = mt.Support(k_v=0.0, k_phi=0.0)
    b = mt.SpringSupportedBeam(10, 1e9, 1e4, 0.01, free, free)
    with pytest.raises(InvalidModelError, match="mechanism"):
        b.modes(n_modes=2)
    with pytest.raises(InvalidModelError, match="mass_length"):
        mt.SpringSupportedBeam(
            10, 1e9, 1e4, 0.01, mt.Support(mass=1, mass_length=6), mt.Support(mass=1, mass_length=6)
        )


def test_support_rejects_an_infinite_mass_length():
    """A support's `mass_length` is a length over which the mass is spread: it must be finite
    (``inf`` is allowed for the stiffnesses only, as the docstring and the error say).

    Reference: the documented contract of `Support` (no tolerance: an exception or not)."""
    import math

    with pytest.raises(mt.InvalidModelError, match="mass_length"):
        mt.Support(mass=1.0, mass_length=math.inf)
    with pytest.raises(mt.InvalidModelError, match="mass="):
        mt.Support(mass=math.inf, mass_length=1.0)


def test_support_rejects_a_non_number():
    """A non-numeric support value is an `InvalidModelError` naming it (not a TypeError raised
    while building the message). Reference: the documented contract (no tolerance)."""
    with pytest.raises(mt.InvalidModelError, match="k_v='stiff'"):
        mt.Support(k_v="stiff")


def test_bridge_values_that_would_overflow_are_refused():
    """span 1e200 overflowed in the mode solver (OverflowError, exit 1), mass 1e-100 gave
    negative repeat counts in the peak search."""
    with pytest.raises(InvalidModelError, match="span=1e\\+200"):
        mt.SimplySupportedBeam(span=1e200, EI=1e10, mass_per_length=1e4, damping_ratio=0.01)
    with pytest.raises(InvalidModelError, match="mass_per_length"):
        mt.SimplySupportedBeam(span=10, EI=1e10, mass_per_length=1e-100, damping_ratio=0.01)


def test_en_mode_rule():
    """Default modes: every mode up to max(30 Hz, 1.5 f1, f3) (EN 1991-2, 6.4.6.5(3))."""
    ms = mt.load_bridge("erri-d214-10m").modes()
    assert ms.n_modes == 3  # f3 = 87.2 Hz sets the cut-off
    ms = mt.load_bridge("bryngean").modes()
    assert ms.n_modes == 3 and ms.f[-1] < 30  # f4 = 32.8 Hz > 30 Hz
    ms = mt.load_bridge("orrvik").modes()
    assert (
        ms.n_modes == 4 and ms.f[-1] < 30 and mt.load_bridge("orrvik").modes(n_modes=5).f[-1] > 30
    )


def test_modes_by_cutoff_and_count():
    b = mt.load_bridge("bryngean")
    assert b.modes(fmax=40).n_modes == 4
    assert b.modes(n_modes=7).n_modes == 7
    with pytest.raises(InvalidModelError, match="n_modes"):
        b.modes(n_modes=0)
    with pytest.raises(InvalidModelError, match="one of them"):
        b.modes(n_modes=2, fmax=30)


def test_normalisation_and_shapes():
    ms = mt.load_bridge("ava").modes(n_modes=6)
    x = np.linspace(0, 6.5, 20001)
    np.testing.assert_allclose(np.abs(ms.phi(x)).max(axis=1), 1.0, rtol=1e-7)
    with pytest.raises(InvalidModelError, match="outside the deck"):
        ms.phi([7.0])


def test_published_frequencies():
    """Catalogue bridges vs the published frequencies of domain.md.

    Bryngean: 2.05, 8.21, 18.46 Hz (closed form; tolerance: the published rounding, 0.5 units
    of the last digit).  Portal frames with the foundation mass spread over 0.1 m: within 1 %
    (the issue's requirement; measured: Ava -0.21/-0.22/-0.70 %, Orrvik -0.23/-0.21/-0.24 %,
    Norra Kungsvagen -0.08/-0.16/-0.10 %).
    """
    f = mt.load_bridge("bryngean").modes().f
    np.testing.assert_allclose(f[:3], [2.05, 8.21, 18.46], atol=0.005)
    ref = {
        "ava": [9.59, 10.55, 22.25],
        "orrvik": [5.88, 9.74, 11.0],
        "norra-kungsvagen": [8.09, 9.9, 13.68],
    }
    for name, fr in ref.items():
        f = mt.load_bridge(name).modes().f[:3]
        np.testing.assert_allclose(f, fr, rtol=0.01, err_msg=name)


def test_point_mass_idealisation_of_ava_is_about_4_percent_low():
    """domain.md: as a point mass per support, Ava's third frequency comes out about 4 % low."""
    b = mt.load_bridge("ava")
    pm = mt.SpringSupportedBeam(
        b.span,
        b.EI,
        b.mass_per_length,
        b.damping_ratio,
        mt.Support(b.left.k_v, b.left.k_phi, b.left.mass, 0.0),
        mt.Support(b.right.k_v, b.right.k_phi, b.right.mass, 0.0),
    )
    f3 = pm.modes(n_modes=3).f[2]
    assert f3 / 22.25 - 1 == pytest.approx(-0.0365, abs=0.003)


def test_stiff_springs_tend_to_simply_supported():
    """k_v -> inf with k_phi = 0 and no end mass tends to the SS closed form.

    First-order perturbation (two equal end springs, alpha = k L^3 / EI):
    f/f_SS - 1 = -2 (n pi)^2 / alpha; checked to 10 % of that term (the next order is
    O(((n pi)^2/alpha)^2), far below it here).
    """
    ss = mt.SimplySupportedBeam(10, 3.8e9, 1e4, 0.01).modes(n_modes=5)
    n = np.arange(1, 6)
    for k in (1e12, 1e14):
        sp = mt.SpringSupportedBeam(
            10, 3.8e9, 1e4, 0.01, mt.Support(k, 0.0), mt.Support(k, 0.0)
        ).modes(n_modes=5)
        first = -2 * (n * np.pi) ** 2 * 3.8e9 / (k * 10**3)
        np.testing.assert_allclose(sp.f / ss.f - 1, first, rtol=0.1)
    rigid = mt.SpringSupportedBeam(
        10, 3.8e9, 1e4, 0.01, mt.Support(math.inf, 0.0), mt.Support(math.inf, 0.0)
    )
    np.testing.assert_allclose(rigid.modes(n_modes=5).f, ss.f, rtol=1e-12)


def test_bridge_toml_errors(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('type = "simply-supported"\nspan_m = 10\nEI_Nm2 = 1e9\ndamping_percent = 1\n')
    with pytest.raises(DataFileError, match="mass_kg_per_m"):
        mt.load_bridge(f)
    f.write_text('type = "arch"\n')
    with pytest.raises(DataFileError, match="type"):
        mt.load_bridge(f)
    f.write_text(
        'type = "simply-supported"\nspan_m = -3\nEI_Nm2 = 1e9\nmass_kg_per_m = 1e4\ndamping_percent = 1\n'
    )
    with pytest.raises(DataFileError, match="span"):
        mt.load_bridge(f)
    f.write_text(
        'type = "simply-supported"\nspan_m = 10\nEI_Nm2 = 1e9\nmass_kg_per_m = 1e4\ndamping_percent = 1\nspan = 3\n'
    )
    with pytest.raises(DataFileError, match="unknown field"):
        mt.load_bridge(f)
    f.write_text(
        'type = "simply-supported"\nspan_m = 10\nEI_Nm2 = 1e9\nmass_kg_per_m = 1e4\ndamping_percent = 150\n'
    )
    with pytest.raises(DataFileError, match="damping_percent"):
        mt.load_bridge(f)


def test_catalogue_unknown_name():
    with pytest.raises(InvalidModelError, match="did you mean 'bryngean'"):
        mt.load_bridge("bryngan")
