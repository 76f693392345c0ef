"""Input checks shared by the metric functions: each failure names the argument and the problem."""

from __future__ import annotations

import numpy as np

from experiments.errors import MetricInputError


def finite_series(name: str, values: object, *, min_length: int = 1) -> np.ndarray:
    """Return ``values`` as a 1-D float array, refusing empty, too short, or non-finite input."""
    array = np.asarray(values, dtype=float)
    if array.ndim != 1:
        raise MetricInputError(f"{name}: expected a 1-D series, got shape {array.shape}")
    if array.size < min_length:
        raise MetricInputError(
            f"{name}: needs at least {min_length} samples, got {array.size}"
            + (" (empty series)" if array.size == 0 else "")
        )
    _refuse_non_finite(name, array)
    return array


def finite_points(name: str, values: object, *, min_points: int = 1) -> np.ndarray:
    """Return ``values`` as an (n, 2) float array of (x, z) points, refusing bad shape or NaN."""
    array = np.asarray(values, dtype=float)
    if array.ndim != 2 or array.shape[1] != 2:
        raise MetricInputError(
            f"{name}: expected an (n, 2) array of (x, z) points, got {array.shape}"
        )
    if array.shape[0] < min_points:
        raise MetricInputError(
            f"{name}: needs at least {min_points} points, got {array.shape[0]}"
            + (" (empty path)" if array.shape[0] == 0 else "")
        )
    _refuse_non_finite(name, array)
    return array


def _refuse_non_finite(name: str, array: np.ndarray) -> None:
    bad = ~np.isfinite(array)
    if bad.any():
        first = int(np.argwhere(bad)[0][0])
        raise MetricInputError(
            f"{name}: {int(bad.sum())} non-finite value(s) (NaN or inf), first at sample {first}"
        )
