"""Tracking error: joint-angle and foot RMS errors, distance to the desired path."""

from __future__ import annotations

import numpy as np
import pytest

from experiments.errors import MetricInputError
from experiments.metrics.tracking_error import (
    foot_rms_error,
    joint_angle_rms_error,
    path_deviation_rms,
)


def test_constant_joint_offsets_give_their_size_as_rms_error():
    q = np.column_stack([np.sin(np.linspace(0, 6, 500)), np.cos(np.linspace(0, 6, 500))])
    error = joint_angle_rms_error(q, q + [0.1, -0.2])
    assert error.hip_rad == pytest.approx(0.1) and error.knee_rad == pytest.approx(0.2)


def test_foot_error_is_the_rms_euclidean_distance():
    desired = np.zeros((4, 2))
    obtained = np.array([[0.03, 0.04], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    assert foot_rms_error(desired, obtained) == pytest.approx(np.sqrt(0.05**2 / 4))


def test_foot_on_a_larger_circle_deviates_by_the_radius_difference():
    theta = np.linspace(0, 2 * np.pi, 720, endpoint=False)
    circle = np.column_stack([np.cos(theta), np.sin(theta)])
    assert path_deviation_rms(1.01 * circle[::7], circle) == pytest.approx(0.01, rel=1e-3)


def test_foot_on_the_path_but_late_has_zero_path_deviation_yet_a_foot_error():
    theta = np.linspace(0, 2 * np.pi, 360, endpoint=False)
    circle = np.column_stack([np.cos(theta), np.sin(theta)])
    late = np.roll(circle, 30, axis=0)
    assert path_deviation_rms(late, circle) == pytest.approx(0.0, abs=1e-12)
    assert foot_rms_error(circle, late) > 0.5


def test_mismatched_lengths_are_refused_naming_both():
    with pytest.raises(MetricInputError, match="q_obtained: 3 samples but q_desired has 2"):
        joint_angle_rms_error(np.zeros((2, 2)), np.zeros((3, 2)))


def test_nan_in_obtained_angles_is_refused():
    q = np.zeros((5, 2))
    q[2, 1] = np.nan
    with pytest.raises(MetricInputError, match="q_obtained: 1 non-finite.*sample 2"):
        joint_angle_rms_error(np.zeros((5, 2)), q)
