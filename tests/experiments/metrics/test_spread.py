"""Spread: pixel counting inside the desired path and exact traversal of the foot path."""

from __future__ import annotations

import numpy as np
import pytest

from experiments.errors import MetricInputError
from experiments.metrics.spread import inside_pixels, spread, spread_per_leg, visited_pixels

MM = 1e-3
SQUARE = np.array([[0.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 20.0]]) * MM


def _even_row_sweep() -> np.ndarray:
    """Corners of a foot sweeping every even pixel row of SQUARE, turning outside the square."""
    corners = []
    for k, row in enumerate(range(0, 20, 2)):
        z = row + 0.5
        xs = (-5.0, 25.0) if k % 2 == 0 else (25.0, -5.0)
        corners += [(xs[0], z), (xs[1], z)]
    return np.array(corners) * MM


def test_sweep_over_every_other_row_gives_exactly_half():
    result = spread(_even_row_sweep(), SQUARE)
    assert (result.visited, result.total) == (200, 400)
    assert result.fraction == 0.5


def test_densely_sampled_sweep_gives_the_same_half():
    corners = _even_row_sweep()
    dense = np.vstack(
        [
            np.linspace(a, b, 200, endpoint=False)
            for a, b in zip(corners[:-1], corners[1:], strict=True)
        ]
    )
    assert spread(dense, SQUARE).fraction == 0.5


def test_a_fast_diagonal_step_visits_every_pixel_it_crosses():
    cells = visited_pixels(np.array([[0.5, 0.5], [3.5, 1.9]]) * MM)
    assert sorted(map(tuple, cells)) == [(0, 0), (1, 0), (1, 1), (2, 1), (3, 1)]


def test_foot_resting_in_one_pixel_visits_only_that_pixel():
    still = np.tile([[4.2 * MM, 7.7 * MM]], (100, 1))
    assert spread(still, SQUARE).visited == 1


def test_foot_outside_the_path_gives_zero():
    outside = np.array([[30.0, 30.0], [40.0, 35.0]]) * MM
    assert spread(outside, SQUARE).fraction == 0.0


@pytest.mark.parametrize(("radius_mm", "centre_mm"), [(50.0, (0.0, 0.0)), (20.0, (3.3, -1.7))])
def test_pixels_inside_a_circle_match_its_area(radius_mm, centre_mm):
    theta = np.linspace(0.0, 2 * np.pi, 2000, endpoint=False)
    circle = (np.column_stack([np.cos(theta), np.sin(theta)]) * radius_mm + centre_mm) * MM
    assert len(inside_pixels(circle)) == pytest.approx(np.pi * radius_mm**2, rel=0.01)


def test_spread_per_leg_reports_each_leg():
    result = spread_per_leg({"l": _even_row_sweep(), "r": SQUARE}, SQUARE)
    assert result["l"].fraction == 0.5
    assert 0.0 < result["r"].fraction < 0.2  # the perimeter only: 76 of 400 pixels


def test_open_path_is_refused_naming_the_gap():
    corners = np.array([[0.0, 20.0], [0.0, 0.0], [20.0, 0.0], [20.0, 20.0]]) * MM
    u_shape = np.vstack(
        [np.linspace(a, b, 100) for a, b in zip(corners[:-1], corners[1:], strict=True)]
    )
    with pytest.raises(MetricInputError, match="desired path: the path is open, its end is 20 mm"):
        spread(SQUARE, u_shape)


def test_nan_in_the_foot_path_is_refused_naming_the_sample():
    foot = _even_row_sweep()
    foot[3, 1] = np.nan
    with pytest.raises(MetricInputError, match="foot path: 1 non-finite value.*sample 3"):
        spread(foot, SQUARE)


def test_empty_foot_path_is_refused():
    with pytest.raises(MetricInputError, match="foot path.*empty path"):
        spread(np.empty((0, 2)), SQUARE)


def test_path_with_wrong_shape_is_refused():
    with pytest.raises(MetricInputError, match=r"desired path: expected an \(n, 2\)"):
        spread(SQUARE, np.zeros((5, 3)))
