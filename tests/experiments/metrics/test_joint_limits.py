"""Stop share: the fraction of samples with a joint beyond its limit, against hand-made series."""

from __future__ import annotations

import numpy as np
import pytest

from experiments.errors import MetricInputError
from experiments.metrics.joint_limits import beyond_limits, stop_share

LIMITS = {"hip": (-1.0, 1.2), "knee": (-0.05, 2.2)}


def test_a_sample_on_the_limit_is_inside_and_one_past_it_is_beyond():
    mask = beyond_limits([-1.0, -1.0001, 1.2, 1.2001, 0.0], -1.0, 1.2)
    assert mask.tolist() == [False, True, False, True, False]


def test_shares_count_hip_knee_and_any_over_both_legs():
    # 10 samples: left hip beyond at 0-1, right hip at 1-2, left knee at 2 and 5, right knee never
    hip_l = np.zeros(10)
    hip_l[[0, 1]] = 1.5
    hip_r = np.zeros(10)
    hip_r[[1, 2]] = -1.3
    knee_l = np.full(10, 1.0)
    knee_l[[2, 5]] = -0.1
    knee_r = np.full(10, 1.0)
    s = stop_share({("hip", "l"): hip_l, ("hip", "r"): hip_r,
                    ("knee", "l"): knee_l, ("knee", "r"): knee_r}, LIMITS)
    assert s.hip == pytest.approx(0.3)  # samples 0, 1, 2
    assert s.knee == pytest.approx(0.2)  # samples 2, 5
    assert s.any == pytest.approx(0.4)  # samples 0, 1, 2, 5: sample 2 counted once
    assert s.samples == 10


def test_a_run_inside_every_limit_has_zero_share():
    t = np.linspace(0, 10, 2001)
    s = stop_share({("hip", "l"): 0.9 * np.sin(t), ("knee", "l"): 1.0 + np.sin(t)}, LIMITS)
    assert (s.any, s.hip, s.knee) == (0.0, 0.0, 0.0)


def test_series_of_different_lengths_are_refused_naming_the_series():
    with pytest.raises(MetricInputError, match="knee angle, leg l: 3 samples"):
        stop_share({("hip", "l"): [0.0, 0.0], ("knee", "l"): [0.0, 0.0, 0.0]}, LIMITS)


def test_non_finite_angles_and_inverted_limits_are_refused():
    with pytest.raises(MetricInputError, match="non-finite"):
        beyond_limits([0.0, np.nan], -1.0, 1.0)
    with pytest.raises(MetricInputError, match="lower < upper"):
        beyond_limits([0.0], 1.0, -1.0)
