"""Walking success: the hip travels 0.40 m forward (+x) within the time limit; time and speed.

The paper ("Hardware experiments steps"): a trial in which the biped displaces its body 40 cm is
a successful walking trial; speed = 40 cm / the time taken.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from experiments.errors import MetricInputError
from experiments.metrics._checks import finite_series

SUCCESS_DISTANCE_M = 0.40
"""Hip displacement that counts as walking (paper: 40 cm)."""


@dataclass(frozen=True)
class WalkingOutcome:
    """Success, time (s) to reach the distance and speed (m/s) (NaN if not reached), and the
    largest forward displacement (m) reached within the limit."""

    success: bool
    time_to_target_s: float
    speed_m_s: float
    max_displacement_m: float
    distance_m: float


def walking_outcome(
    time_s: object,
    hip_x_m: object,
    *,
    distance_m: float = SUCCESS_DISTANCE_M,
    time_limit_s: float | None = None,
) -> WalkingOutcome:
    """Outcome of one tracking run from its hip x series (m, world, +x forward) and times (s).

    Displacement is measured from the first sample; the crossing time is linearly interpolated
    between samples; samples after ``time_limit_s`` (measured from the first sample) are ignored.
    """
    t = finite_series("time", time_s, min_length=2)
    x = finite_series("hip_x", hip_x_m, min_length=2)
    if len(t) != len(x):
        raise MetricInputError(f"hip_x: {len(x)} samples but time has {len(t)}")
    if np.any(np.diff(t) <= 0):
        raise MetricInputError(
            f"time: must increase strictly, first bad step at sample "
            f"{int(np.argmax(np.diff(t) <= 0)) + 1}"
        )
    if not distance_m > 0:
        raise MetricInputError(f"distance_m: must be positive, got {distance_m}")
    elapsed = t - t[0]
    if time_limit_s is not None:
        if not time_limit_s > 0:
            raise MetricInputError(f"time_limit_s: must be positive, got {time_limit_s}")
        keep = elapsed <= time_limit_s + 1e-12
        elapsed, x = elapsed[keep], x[keep]
    displacement = x - x[0]
    reached = np.nonzero(displacement >= distance_m)[0]
    if reached.size == 0:
        return WalkingOutcome(False, math.nan, math.nan, float(displacement.max()), distance_m)
    k = int(reached[0])
    d0, d1 = displacement[k - 1], displacement[k]
    crossing = elapsed[k - 1] + (distance_m - d0) / (d1 - d0) * (elapsed[k] - elapsed[k - 1])
    return WalkingOutcome(
        True, float(crossing), distance_m / float(crossing), float(displacement.max()), distance_m
    )
