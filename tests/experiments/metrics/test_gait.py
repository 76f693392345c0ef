"""Gait summary: forward travel per cycle of the path, stance shares, stepping against pushing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from experiments.errors import MetricInputError
from experiments.metrics.gait import gait_summary

PERIOD = 1.3
T = np.arange(0.0, 10 * PERIOD + 0.6, 0.005)  # 10 whole cycles and a part


def alternating_loads(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Left foot loaded in the first 40 % of each cycle, right in 50-90 %, none otherwise."""
    phase = (t / PERIOD) % 1.0
    return (np.where(phase < 0.4, 20.0, 0.0), np.where((phase >= 0.5) & (phase < 0.9), 20.0, 0.0))


def test_steady_steps_advance_every_cycle_and_count_as_stepping():
    left, right = alternating_loads(T)
    g = gait_summary(T, 0.01 * T / PERIOD, left, right, PERIOD)
    assert (g.cycles, g.forward_cycles) == (10, 10)
    assert g.largest_cycle_share == pytest.approx(0.1)
    cycles = T[-1] / PERIOD  # 10.46: the part cycle loads the left foot only (to a sample)
    assert g.stance_l == pytest.approx(4.4 / cycles, abs=0.01)
    assert g.stance_r == pytest.approx(4.0 / cycles, abs=0.01)
    assert g.double_support == 0.0 and g.flight == pytest.approx(1 - 8.4 / cycles, abs=0.01)
    assert g.stepping


def test_one_push_gives_most_of_the_travel_in_one_cycle_and_is_not_stepping():
    hip = np.where(T > 3.5 * PERIOD, 0.4, 0.0)
    g = gait_summary(T, hip, np.full_like(T, 20.0), np.zeros_like(T), PERIOD)
    assert g.forward_cycles == 1 and g.largest_cycle_share == pytest.approx(1.0)
    assert g.stance_l == 1.0 and g.stance_r == 0.0 and not g.stepping


def test_no_net_travel_leaves_the_largest_share_undefined():
    g = gait_summary(T, -0.001 * T, np.zeros_like(T), np.zeros_like(T), PERIOD)
    assert math.isnan(g.largest_cycle_share) and g.forward_cycles == 0 and g.flight == 1.0
    assert not g.stepping


def test_run_shorter_than_a_cycle_has_no_cycles():
    t = np.arange(0.0, 1.0, 0.005)
    g = gait_summary(t, t, np.zeros_like(t), np.zeros_like(t), PERIOD)
    assert g.cycles == 0 and math.isnan(g.largest_cycle_share) and not g.stepping


def test_series_of_another_length_is_named():
    with pytest.raises(MetricInputError, match="normal_r: 3 samples but time has"):
        gait_summary(T, T, T, np.zeros(3), PERIOD)


def test_non_positive_period_is_refused():
    with pytest.raises(MetricInputError, match="period_s"):
        gait_summary(T, T, T, T, 0.0)
