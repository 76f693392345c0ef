"""Gait of one tracking run: how the hip's forward travel is spread over the path's cycles, and
which feet carry load.

The paper's success rule (the hip travels 40 cm within the limit) is also met by a single push
and a slide. Travel made by stepping shows up differently: many cycles of the foot path each add
a little. The cycles are whole periods of the desired path counted from the run's start; a foot
is in stance while its normal force exceeds ``load_n``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from experiments.errors import MetricInputError
from experiments.metrics._checks import finite_series

FORWARD_CYCLE_M = 0.005
"""A cycle advances the hip when it adds at least this much forward travel (m)."""

LOAD_N = 0.5
"""A foot is in stance while its ground normal force exceeds this (N)."""

STEPPING_FORWARD_SHARE = 0.5
"""Stepping: at least this share of the cycles advance the hip ..."""

STEPPING_LARGEST_SHARE = 0.25
"""... and no single cycle gives more than this share of the net travel."""


@dataclass(frozen=True)
class GaitSummary:
    """Cycles of the run, those that advanced the hip, the largest one-cycle share of the net
    travel over whole cycles (NaN when that travel is not positive), and the time shares (0-1)
    with the left / right foot loaded, both loaded, and neither."""

    cycles: int
    forward_cycles: int
    largest_cycle_share: float
    stance_l: float
    stance_r: float
    double_support: float
    flight: float

    @property
    def stepping(self) -> bool:
        """Travel spread over the cycles, as a gait gives it, not concentrated in one push."""
        return (self.cycles >= 2
                and self.forward_cycles >= STEPPING_FORWARD_SHARE * self.cycles
                and self.largest_cycle_share <= STEPPING_LARGEST_SHARE)


def gait_summary(
    time_s: object,
    hip_x_m: object,
    normal_l_n: object,
    normal_r_n: object,
    period_s: float,
    *,
    forward_cycle_m: float = FORWARD_CYCLE_M,
    load_n: float = LOAD_N,
) -> GaitSummary:
    """The gait summary of one run from its times (s), hip x (m, +x forward) and the feet's
    normal forces (N); ``period_s`` is the desired path's period."""
    t = finite_series("time", time_s, min_length=2)
    series = {name: finite_series(name, values, min_length=2) for name, values in
              (("hip_x", hip_x_m), ("normal_l", normal_l_n), ("normal_r", normal_r_n))}
    for name, values in series.items():
        if len(values) != len(t):
            raise MetricInputError(f"{name}: {len(values)} samples but time has {len(t)}")
    if not period_s > 0:
        raise MetricInputError(f"period_s: must be positive, got {period_s}")
    elapsed = t - t[0]
    cycles = int(math.floor(elapsed[-1] / period_s + 1e-9))
    edges = np.interp(np.arange(cycles + 1) * period_s, elapsed, series["hip_x"])
    advances = np.diff(edges)
    net = float(edges[-1] - edges[0])
    largest = float(advances.max()) / net if cycles and net > 0 else math.nan
    left, right = series["normal_l"] > load_n, series["normal_r"] > load_n
    return GaitSummary(
        cycles=cycles,
        forward_cycles=int(np.sum(advances >= forward_cycle_m)),
        largest_cycle_share=largest,
        stance_l=float(np.mean(left)),
        stance_r=float(np.mean(right)),
        double_support=float(np.mean(left & right)),
        flight=float(np.mean(~left & ~right)),
    )
