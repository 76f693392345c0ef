"""Tracking error between the desired and the obtained motion of one leg.

Two views: the time-aligned RMS error of the joint angles (rad) and of the foot position (m),
sample by sample; and the RMS distance of the obtained foot samples to the closed desired foot
path (m), which ignores timing (how far the foot strays from the path's shape).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from experiments.errors import MetricInputError
from experiments.metrics._checks import finite_points
from experiments.metrics.spread import check_closed_path


@dataclass(frozen=True)
class JointError:
    """RMS joint-angle errors (rad) over the run: hip, knee."""

    hip_rad: float
    knee_rad: float


def joint_angle_rms_error(q_desired: object, q_obtained: object) -> JointError:
    """Time-aligned RMS error of (hip, knee) angles; both arrays (n, 2) in rad, same samples."""
    desired = finite_points("q_desired", q_desired)
    obtained = finite_points("q_obtained", q_obtained)
    _same_length(desired, obtained, "q_obtained", "q_desired")
    rms = np.sqrt(np.mean((obtained - desired) ** 2, axis=0))
    return JointError(float(rms[0]), float(rms[1]))


def foot_rms_error(foot_desired: object, foot_obtained: object) -> float:
    """Time-aligned RMS distance (m) between desired and obtained foot positions, (n, 2) each."""
    desired = finite_points("foot_desired", foot_desired)
    obtained = finite_points("foot_obtained", foot_obtained)
    _same_length(desired, obtained, "foot_obtained", "foot_desired")
    return float(np.sqrt(np.mean(np.sum((obtained - desired) ** 2, axis=1))))


def path_deviation_rms(foot_obtained: object, desired_path: object) -> float:
    """RMS distance (m) from each obtained foot sample to the nearest point of the closed path."""
    points = finite_points("foot_obtained", foot_obtained)
    path = check_closed_path("desired path", desired_path)
    ab = np.roll(path, -1, axis=0) - path
    length2 = np.maximum(np.sum(ab**2, axis=1), 1e-300)
    return float(np.sqrt(_nearest_squared(points, path, ab, length2).mean()))


@njit(cache=True, error_model="numpy")
def _nearest_squared(points: np.ndarray, a: np.ndarray, ab: np.ndarray,
                     length2: np.ndarray) -> np.ndarray:
    """Squared distance (m^2) of each point to the nearest of the segments a -> a + ab; compiled:
    in numpy the (points x segments) temporaries made this a third of a trial's run time."""
    out = np.empty(points.shape[0])
    for i in range(points.shape[0]):
        px, pz = points[i, 0], points[i, 1]
        best = np.inf
        for j in range(a.shape[0]):
            t = ((px - a[j, 0]) * ab[j, 0] + (pz - a[j, 1]) * ab[j, 1]) / length2[j]
            t = min(max(t, 0.0), 1.0)
            dx = a[j, 0] + t * ab[j, 0] - px
            dz = a[j, 1] + t * ab[j, 1] - pz
            d2 = dx * dx + dz * dz
            if d2 < best:
                best = d2
        out[i] = best
    return out


def _same_length(a: np.ndarray, b: np.ndarray, name_b: str, name_a: str) -> None:
    if len(a) != len(b):
        raise MetricInputError(f"{name_b}: {len(b)} samples but {name_a} has {len(a)}")
