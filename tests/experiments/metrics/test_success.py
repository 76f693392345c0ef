"""Walking success, time to 0.40 m and speed from hand-made hip series."""

from __future__ import annotations

import math

import numpy as np
import pytest

from experiments.errors import MetricInputError
from experiments.metrics.success import walking_outcome


def test_steady_walk_reaches_forty_centimetres_at_the_hand_computed_time():
    t = np.arange(0.0, 60.0, 0.005)
    outcome = walking_outcome(t, 0.1 + 0.02 * t, time_limit_s=60.0)
    assert outcome.success
    assert outcome.time_to_target_s == pytest.approx(20.0, abs=1e-9)
    assert outcome.speed_m_s == pytest.approx(0.02, rel=1e-9)


def test_crossing_time_is_interpolated_between_samples():
    outcome = walking_outcome([0.0, 10.0, 20.0], [0.0, 0.3, 0.5])
    assert outcome.time_to_target_s == pytest.approx(15.0)
    assert outcome.speed_m_s == pytest.approx(0.4 / 15.0)


def test_walk_slower_than_the_limit_fails_and_reports_its_best_displacement():
    t = np.arange(0.0, 60.0, 0.005)
    outcome = walking_outcome(t, 0.005 * t, time_limit_s=30.0)
    assert not outcome.success
    assert math.isnan(outcome.time_to_target_s) and math.isnan(outcome.speed_m_s)
    assert outcome.max_displacement_m == pytest.approx(0.15, abs=1e-4)


def test_backward_travel_is_not_walking():
    t = np.arange(0.0, 60.0, 0.005)
    assert not walking_outcome(t, -0.02 * t).success


def test_shuffling_back_and_forth_below_the_distance_fails():
    t = np.arange(0.0, 60.0, 0.005)
    assert not walking_outcome(t, 0.39 * np.sin(t) ** 2).success


def test_time_and_hip_series_of_different_lengths_are_refused():
    with pytest.raises(MetricInputError, match="hip_x: 3 samples but time has 2"):
        walking_outcome([0.0, 1.0], [0.0, 0.1, 0.2])


def test_nan_in_hip_series_is_refused():
    with pytest.raises(MetricInputError, match="hip_x: 1 non-finite"):
        walking_outcome([0.0, 1.0, 2.0], [0.0, np.nan, 0.2])


def test_time_that_does_not_increase_is_refused():
    with pytest.raises(MetricInputError, match="time: must increase strictly"):
        walking_outcome([0.0, 1.0, 1.0], [0.0, 0.1, 0.2])


def test_empty_series_is_refused():
    with pytest.raises(MetricInputError, match="time: needs at least 2 samples, got 0"):
        walking_outcome([], [])
