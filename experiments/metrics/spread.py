"""Spread of babbling data: the fraction of the area inside the desired foot path the foot visited.

The paper ("Data analysis (Spread calculation)"): the area within the desired trajectory is cut
into 1 x 1 mm pixels; spread = occupied pixels / all pixels. Here a pixel is *inside* when its
centre lies inside the closed desired path, and *visited* when the foot-centre path (straight
segments between consecutive samples, so fast motion skips no pixel) passes through it. Pixels
are cells of a grid aligned to the hip-frame origin: cell (i, j) = [i p, (i+1) p) x [j p, (j+1) p).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from matplotlib.path import Path

from experiments.errors import MetricInputError
from experiments.metrics._checks import finite_points

PIXEL_SIZE_M = 1e-3
"""Pixel edge of the paper's spread calculation: 1 mm."""


@dataclass(frozen=True)
class SpreadResult:
    """Spread of one leg's babbling: ``visited`` of ``total`` inside pixels, and their ratio."""

    fraction: float
    visited: int
    total: int
    pixel_size_m: float


def check_closed_path(name: str, path_xy: object, *, closure_tol_m: float = 1e-3) -> np.ndarray:
    """Return an (n, 2) closed path; refuse one whose end is farther from its start than a step.

    A periodic path sampled over one period ends one sample short of its start: the path is
    closed when that gap is at most ``max(closure_tol_m, 1.5 x the longest step between samples)``.
    """
    path = finite_points(name, path_xy, min_points=3)
    steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
    gap = float(np.linalg.norm(path[-1] - path[0]))
    allowed = max(closure_tol_m, 1.5 * float(steps.max()))
    if gap > allowed:
        raise MetricInputError(
            f"{name}: the path is open, its end is {gap * 1e3:.3g} mm from its start "
            f"(at most {allowed * 1e3:.3g} mm allowed); pass one closed period of the path"
        )
    return path


def inside_pixels(path_xy: object, pixel_size_m: float = PIXEL_SIZE_M) -> np.ndarray:
    """Integer (i, j) indices, shape (k, 2), of pixels whose centre lies inside the closed path."""
    path = check_closed_path("desired path", path_xy)
    _check_pixel_size(pixel_size_m)
    low = np.floor(path.min(axis=0) / pixel_size_m).astype(np.int64)
    high = np.floor(path.max(axis=0) / pixel_size_m).astype(np.int64)
    ii, jj = np.meshgrid(
        np.arange(low[0], high[0] + 1), np.arange(low[1], high[1] + 1), indexing="ij"
    )
    cells = np.column_stack([ii.ravel(), jj.ravel()])
    centres = (cells + 0.5) * pixel_size_m
    inside = Path(path, closed=False).contains_points(centres)
    if not inside.any():
        raise MetricInputError(
            f"desired path: encloses no {pixel_size_m * 1e3:g} mm pixel centre "
            "(degenerate or too small a path)"
        )
    return cells[inside]


def visited_pixels(foot_xy: object, pixel_size_m: float = PIXEL_SIZE_M) -> np.ndarray:
    """Unique (i, j) pixel indices, shape (k, 2), crossed by the polyline through the foot samples.

    Exact grid traversal: every crossing of a pixel boundary by a segment splits it, and the
    pixel under the midpoint of each piece is visited (vectorised over all segments).
    """
    points = finite_points("foot path", foot_xy, min_points=1)
    _check_pixel_size(pixel_size_m)
    start, delta = points[:-1], np.diff(points, axis=0)
    pieces_t, pieces_seg = [np.zeros(len(start))], [np.arange(len(start))]
    for axis in (0, 1):
        t, seg = _boundary_crossings(start[:, axis], delta[:, axis], pixel_size_m)
        pieces_t.append(t)
        pieces_seg.append(seg)
    t, seg = np.concatenate(pieces_t), np.concatenate(pieces_seg)
    order = np.lexsort((t, seg))
    t, seg = t[order], seg[order]
    t_next = np.append(t[1:], 1.0)
    t_next[np.append(seg[1:] != seg[:-1], True)] = 1.0
    mid = start[seg] + ((t + t_next) / 2.0)[:, None] * delta[seg]
    cells = np.floor(np.vstack([mid, points[-1:]]) / pixel_size_m).astype(np.int64)
    return np.unique(cells, axis=0)


def spread(
    foot_xy: object, desired_path_xy: object, pixel_size_m: float = PIXEL_SIZE_M
) -> SpreadResult:
    """Spread of one leg: fraction of the pixels inside the desired path that the foot visited.

    Both arguments are (n, 2) hip-frame foot-centre positions (x, z) in m: the babbling samples,
    and one closed period of the desired foot path.
    """
    inside = inside_pixels(desired_path_xy, pixel_size_m)
    visited = visited_pixels(foot_xy, pixel_size_m)
    hit = np.isin(_keys(inside), _keys(visited))
    return SpreadResult(
        fraction=float(hit.sum()) / len(inside),
        visited=int(hit.sum()),
        total=int(len(inside)),
        pixel_size_m=pixel_size_m,
    )


def spread_per_leg(
    foot_xy_by_leg: Mapping[str, object],
    desired_path_xy: object,
    pixel_size_m: float = PIXEL_SIZE_M,
) -> dict[str, SpreadResult]:
    """Spread of each leg's babbling (``{"l": (n, 2), "r": (n, 2)}``) against one desired path."""
    if not foot_xy_by_leg:
        raise MetricInputError("foot paths by leg: no legs given")
    return {leg: spread(xy, desired_path_xy, pixel_size_m) for leg, xy in foot_xy_by_leg.items()}


def _boundary_crossings(
    x0: np.ndarray, dx: np.ndarray, pixel: float
) -> tuple[np.ndarray, np.ndarray]:
    """Segment parameters t in (0, 1] where segments x0 + t dx cross grid lines x = k * pixel."""
    i0 = np.floor(x0 / pixel).astype(np.int64)
    i1 = np.floor((x0 + dx) / pixel).astype(np.int64)
    count = np.abs(i1 - i0)
    seg = np.repeat(np.arange(len(x0)), count)
    rank = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    up = (i1 > i0)[seg]
    line = np.where(up, i0[seg] + 1 + rank, i0[seg] - rank)
    t = (line * pixel - x0[seg]) / dx[seg]
    return np.clip(t, 0.0, 1.0), seg


def _keys(cells: np.ndarray) -> np.ndarray:
    """One int64 key per (i, j) pixel, for fast set membership (|i|, |j| < 2**31)."""
    return cells[:, 0] * (1 << 32) + cells[:, 1]


def _check_pixel_size(pixel_size_m: float) -> None:
    if not (np.isfinite(pixel_size_m) and pixel_size_m > 0):
        raise MetricInputError(f"pixel_size_m: must be a positive length in m, got {pixel_size_m}")
