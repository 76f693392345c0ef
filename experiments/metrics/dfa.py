"""Detrended fluctuation analysis (DFA): the fractal scaling exponent alpha of a time series.

Steps as in the paper ("Data analysis (Detrended Fluctuation Analysis)", after Peng et al. 1995):
integrate the mean-removed series (the profile); cut it into non-overlapping windows of n
samples; fit and remove a first-degree polynomial in each window; take the root-mean-square
fluctuation F(n); repeat for log-spaced n; alpha is the least-squares slope of log F(n) against
log n. White noise gives alpha ~ 0.5, its cumulative sum (a random walk) alpha ~ 1.5.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from experiments.errors import MetricInputError
from experiments.metrics._checks import finite_points, finite_series

MIN_WINDOW = 4
"""Smallest window (samples): a line fitted to fewer points says little (Hardstone et al. 2012)."""
MAX_WINDOW_FRACTION = 0.1
"""Largest window as a fraction of the series, so that every scale averages >= 10 windows."""


@dataclass(frozen=True)
class DFAResult:
    """alpha (slope of log F vs log n), the intercept, and the curve: windows n, fluctuations F."""

    alpha: float
    intercept: float
    window_sizes: np.ndarray
    fluctuations: np.ndarray


def log_spaced_window_sizes(
    n_samples: int,
    *,
    min_window: int = MIN_WINDOW,
    max_fraction: float = MAX_WINDOW_FRACTION,
    count: int = 20,
) -> np.ndarray:
    """Up to ``count`` distinct window sizes, log-spaced from ``min_window`` to N x fraction."""
    largest = int(n_samples * max_fraction)
    if largest <= min_window:
        raise MetricInputError(
            f"series: {n_samples} samples are too few for DFA (the largest window "
            f"{n_samples} x {max_fraction} must exceed the smallest, {min_window})"
        )
    sizes = np.geomspace(min_window, largest, count)
    return np.unique(np.round(sizes).astype(np.int64))


def dfa(
    series: object,
    window_sizes: object | None = None,
    *,
    aggregate: Literal["rms", "mean"] = "rms",
) -> DFAResult:
    """DFA of a 1-D series with linear detrending in non-overlapping windows.

    ``aggregate="rms"`` (default) pools all windows' squared residuals before the root, as Peng
    et al. and nolds do; ``"mean"`` averages the per-window RMS values, as the paper's step 4 reads.
    """
    x = finite_series("series", series, min_length=2 * MIN_WINDOW + 1)
    sizes = _check_window_sizes(window_sizes, len(x))
    profile = np.cumsum(x - x.mean())
    fluct = np.array([_fluctuation(profile, int(n), aggregate) for n in sizes])
    if np.any(fluct <= 0.0):
        raise MetricInputError(
            "series: zero fluctuation at some window size (constant or exactly linear series); "
            "alpha is undefined"
        )
    slope, intercept = np.polyfit(np.log(sizes), np.log(fluct), 1)
    return DFAResult(float(slope), float(intercept), sizes, fluct)


def dfa_alpha(series: object, window_sizes: object | None = None) -> float:
    """The DFA scaling exponent alpha of a series (see :func:`dfa`)."""
    return dfa(series, window_sizes).alpha


def foot_hip_distance(foot_hip_frame_xz: object) -> np.ndarray:
    """Hip-to-foot-centre distance (m) per sample, from hip-frame (x, z) positions, shape (n, 2)."""
    xz = finite_points("foot position (hip frame)", foot_hip_frame_xz)
    return np.hypot(xz[:, 0], xz[:, 1])


def _fluctuation(profile: np.ndarray, n: int, aggregate: str) -> float:
    windows = profile[: len(profile) // n * n].reshape(-1, n)
    t = np.arange(n, dtype=float) - (n - 1) / 2.0
    centred = windows - windows.mean(axis=1, keepdims=True)
    slope = centred @ t / (t @ t)
    residual = centred - slope[:, None] * t
    mean_square = np.mean(residual**2, axis=1)
    if aggregate == "rms":
        return float(np.sqrt(mean_square.mean()))
    if aggregate == "mean":
        return float(np.sqrt(mean_square).mean())
    raise MetricInputError(f"aggregate: must be 'rms' or 'mean', got {aggregate!r}")


def _check_window_sizes(window_sizes: object | None, n_samples: int) -> np.ndarray:
    if window_sizes is None:
        return log_spaced_window_sizes(n_samples)
    sizes = np.asarray(window_sizes)
    if sizes.ndim != 1 or sizes.size < 2 or len(np.unique(sizes)) != sizes.size:
        raise MetricInputError(f"window_sizes: need at least two distinct sizes, got {sizes}")
    if not np.all(sizes == np.round(sizes)) or sizes.min() < 3 or sizes.max() > n_samples // 2:
        raise MetricInputError(
            f"window_sizes: must be integers from 3 to half the series ({n_samples // 2}), "
            f"got {sizes.min()}..{sizes.max()}"
        )
    return sizes.astype(np.int64)
