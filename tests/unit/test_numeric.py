"""The shared numerical building blocks (`modal_tbi._numeric`): the inclusive grid and the
parabola through a sampled maximum.  Exact expectations (pure arithmetic), or a parabola's
vertex recovered to rounding (rel 1e-12) where the samples are exact."""

from __future__ import annotations

import numpy as np
import pytest

from modal_tbi._numeric import grid, grid_size, parabola_vertex, parabolic_peak, sampled_maximum


def test_grid_includes_the_stop_to_rounding_and_nothing_beyond():
    np.testing.assert_array_equal(grid(150.0, 350.0, 1.0), np.arange(150.0, 351.0))
    np.testing.assert_array_equal(grid(100.0, 111.0, 5.0), [100.0, 105.0, 110.0])
    assert grid(0.0, 0.3, 0.1)[-1] == pytest.approx(0.3)  # 0.3 / 0.1 = 2.9999999999999996
    assert grid(5.0, 5.0, 1.0).tolist() == [5.0] and grid(5.0, 4.0, 1.0).size == 0
    assert grid_size(0.0, 1.0, 1e-320) == float("inf")


def test_sampled_maximum_inner_and_at_an_end():
    """The largest sample refined by the parabola through it and its neighbours (the samples
    of a parabola give its vertex); at an end of the axis it stays the sample."""
    t = np.arange(11.0)
    y = np.stack([5.0 - (t - 4.3) ** 2, t])  # inner maximum near 4.3; increasing: the end
    i, value, shift = sampled_maximum(y, axis=1)
    assert i.tolist() == [4, 10] and shift[1] == 0.0 and value[1] == 10.0
    assert 4 + shift[0] == pytest.approx(4.3, rel=1e-12) and value[0] == pytest.approx(5.0)
    # along axis 0 the same, and the same as parabolic_peak on the three samples
    i0, v0, s0 = sampled_maximum(y.T, axis=0)
    assert i0.tolist() == i.tolist() and v0.tolist() == value.tolist()
    ref, sh = parabolic_peak(y[0, 3:4], y[0, 4:5], y[0, 5:6], np.array([True]))
    assert (v0[0], s0[0]) == (ref[0], sh[0])


def test_parabola_vertex_at_any_spacing_is_clipped_to_the_points():
    x = np.array([1.0, 2.0, 4.0])
    xv, _ = parabola_vertex(x, -((x - 9.0) ** 2))  # vertex far right of the points
    assert xv == 4.0
