"""Share of babbling time a joint spends beyond its limit (inside its compliant stop).

The paper: "The limits of rotation of each of the joints were never reached with natural
babbling". A sample is *at a stop* when a joint angle lies outside its closed range
``[lower, upper]`` (rad). On a uniformly sampled series the share of samples is the share of time.
``any`` counts a sample once when several joints are at a stop together, so it can be smaller
than ``hip + knee``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from experiments.errors import MetricInputError
from experiments.metrics._checks import finite_series

JOINTS = ("hip", "knee")


@dataclass(frozen=True)
class StopShare:
    """Shares (0..1) of samples with some joint at a stop: any joint, any hip, any knee."""

    any: float
    hip: float
    knee: float
    samples: int


def beyond_limits(angle_rad: object, lower_rad: float, upper_rad: float,
                  name: str = "joint angle") -> np.ndarray:
    """Boolean mask of the samples of one joint angle series outside ``[lower, upper]`` (rad)."""
    q = finite_series(name, angle_rad)
    if not (np.isfinite(lower_rad) and np.isfinite(upper_rad) and lower_rad < upper_rad):
        raise MetricInputError(f"{name}: limits must be finite with lower < upper, "
                               f"got [{lower_rad}, {upper_rad}] rad")
    return (q < lower_rad) | (q > upper_rad)


def stop_share(angles: Mapping[tuple[str, str], object],
               limits: Mapping[str, tuple[float, float]]) -> StopShare:
    """Stop shares of a babbling run.

    ``angles``: ``{(joint, leg): series (rad)}`` with joint "hip" or "knee", all the same length;
    ``limits``: ``{"hip": (lower, upper), "knee": (lower, upper)}`` in rad.
    """
    if not angles:
        raise MetricInputError("joint angles: no series given")
    masks: dict[str, list[np.ndarray]] = {j: [] for j in JOINTS}
    length = None
    for (joint, leg), series in angles.items():
        if joint not in JOINTS:
            raise MetricInputError(f"joint angles: unknown joint '{joint}' (known: hip, knee)")
        if joint not in limits:
            raise MetricInputError(f"joint limits: no limits for the {joint}")
        mask = beyond_limits(series, *limits[joint], name=f"{joint} angle, leg {leg}")
        if length is not None and mask.size != length:
            raise MetricInputError(f"{joint} angle, leg {leg}: {mask.size} samples, the other "
                                   f"series have {length}")
        length = mask.size
        masks[joint].append(mask)
    assert length is not None
    per_joint = {j: np.logical_or.reduce(m) if m else np.zeros(length, bool)
                 for j, m in masks.items()}
    either = per_joint["hip"] | per_joint["knee"]
    return StopShare(any=float(either.mean()), hip=float(per_joint["hip"].mean()),
                     knee=float(per_joint["knee"].mean()), samples=int(length))
