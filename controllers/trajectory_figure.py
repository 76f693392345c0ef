"""The desired-trajectory figure (like the paper's Figure 4): joint profiles over one period, the
joint-space path inside the joint limits and margins, and the foot path in the hip frame with the
ground line of each condition's hip height. Matplotlib is imported only when a figure is drawn."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from controllers.trajectory import Trajectory
from models.leg import knee_position

CONDITION_HIP_HEIGHTS_M: dict[str, float] = {
    "C1 in the air": 0.60,
    "C2 slight contact": 0.40,
    "C3 1 cm under": 0.39,
}
"""Hip height above the ground (m) per condition; the conditions move the hip, never the path."""

_COLOURS = ("tab:green", "tab:orange", "tab:red", "tab:purple", "tab:brown")


def plot_trajectory(
    trajectory: Trajectory,
    path: str | Path,
    hip_heights_m: Mapping[str, float] = CONDITION_HIP_HEIGHTS_M,
) -> Path:
    """Write the figure as a PNG at ``path`` (parent directories created); returns the path."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig = Figure(figsize=(14, 9), layout="constrained")
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(2, 3, width_ratios=(1, 1, 0.8))
    _joint_profiles(fig.add_subplot(grid[0, 0]), trajectory)
    _joint_space(fig.add_subplot(grid[0, 1]), trajectory)
    _foot_path(fig.add_subplot(grid[:, 2]), trajectory, hip_heights_m, whole_leg=True)
    _foot_path(fig.add_subplot(grid[1, :2]), trajectory, hip_heights_m, whole_leg=False)
    s = trajectory.spec
    fig.suptitle(
        f"Desired trajectory: period {trajectory.period_s} s, stance depth "
        f"{trajectory.stance_depth_m:.3f} m, stride {s.stride_length_m} m, back/front swing "
        f"{s.back_swing_height_m}/{s.front_swing_height_m} m, margin {s.joint_margin_rad} rad"
    )
    fig.savefig(path, dpi=110)
    return path


def _shade_stance(ax, trajectory: Trajectory) -> None:
    t_end = trajectory.t[trajectory.stance][-1]
    ax.axvspan(0.0, t_end, color="0.9", label="stance")


def _joint_profiles(ax, trajectory: Trajectory) -> None:
    t = np.append(trajectory.t, trajectory.period_s)
    q = np.vstack([trajectory.q, trajectory.q[:1]])
    _shade_stance(ax, trajectory)
    ax.plot(t, q[:, 0], label="hip")
    ax.plot(t, q[:, 1], label="knee")
    ax.set(xlabel="time (s)", ylabel="angle (rad)", title="A  joint profiles over one period")
    ax.legend(loc="best", fontsize="small")


def _joint_space(ax, trajectory: Trajectory) -> None:
    limits = trajectory.leg.geometry.joint_limits_rad
    margin = trajectory.spec.joint_margin_rad
    _box(ax, limits, "k-", "joint limits")
    _box(ax, limits + np.array([margin, -margin]), "k--", f"margin {margin} rad")
    q = np.vstack([trajectory.q, trajectory.q[:1]])
    ax.plot(q[:, 0], q[:, 1], color="tab:blue", label="desired")
    stance = trajectory.q[trajectory.stance]
    ax.plot(stance[:, 0], stance[:, 1], color="tab:blue", lw=3, alpha=0.5, label="stance")
    ax.set(xlabel="hip angle (rad)", ylabel="knee angle (rad)",
           title="B  joint-space path inside the limits")
    ax.legend(loc="best", fontsize="small")


def _box(ax, limits: np.ndarray, style: str, label: str) -> None:
    (h0, h1), (k0, k1) = limits
    ax.plot([h0, h1, h1, h0, h0], [k0, k0, k1, k1, k0], style, lw=1, label=label)


def _foot_path(ax, trajectory: Trajectory, hip_heights_m: Mapping[str, float],
               whole_leg: bool) -> None:
    from matplotlib.patches import Circle

    polygon = trajectory.foot_polygon()
    radius = trajectory.leg.geometry.foot_radius_m
    ax.plot(polygon[:, 0], polygon[:, 1], color="tab:blue", label="foot centre (desired)")
    stance = trajectory.foot[trajectory.stance]
    ax.plot(stance[:, 0], stance[:, 1], color="tab:blue", lw=3, alpha=0.5, label="stance")
    mid_stance = trajectory.foot[np.flatnonzero(trajectory.stance)[len(trajectory.t) // 4]]
    ax.add_patch(Circle(tuple(mid_stance), radius, fill=False, color="tab:blue", ls="--",
                        label=f"foot (radius {radius} m)"))
    x_lo, x_hi = polygon[:, 0].min(), polygon[:, 0].max()
    if whole_leg:
        _draw_leg(ax, trajectory)
        x_span = np.array([min(x_lo, -0.1) - 0.05, max(x_hi, 0.1) + 0.05])
    else:
        x_span = np.array([x_lo - 0.01, x_hi + 0.01])
    z_lo = polygon[:, 1].min() - radius
    for (name, height), colour in zip(hip_heights_m.items(), _COLOURS, strict=False):
        if whole_leg or -height > z_lo - 0.03:
            ax.plot(x_span, [-height, -height], color=colour, lw=2,
                    label=f"ground, {name} (hip {height} m)")
        else:
            ax.plot([], [], color=colour, lw=2,
                    label=f"ground, {name} (hip {height} m): below this view")
    if whole_leg:
        ax.set_aspect("equal")
    ax.set(xlabel="x in the hip frame (m)", ylabel="z in the hip frame (m)",
           title="C  foot path and the leg" if whole_leg
           else "C  foot path (zoom, vertical scale stretched)")
    if whole_leg:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), fontsize="small")
    else:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")


def _draw_leg(ax, trajectory: Trajectory) -> None:
    for index, style in ((len(trajectory.t) // 3, "0.6"), (0, "k-")):
        knee_point = knee_position(trajectory.leg.geometry, trajectory.q[index])
        foot = trajectory.foot[index]
        ax.plot([0, knee_point[0], foot[0]], [0, knee_point[1], foot[1]], style, lw=2,
                marker="o", ms=4)
    ax.plot([0], [0], "ks", ms=8, label="hip")


def main(argv: list[str] | None = None) -> None:
    """``python -m controllers.trajectory_figure PARAMS.toml OUT.png``: design the default
    trajectory from a parameter file and draw it."""
    import argparse

    from controllers.trajectory import TrajectorySpec, design_trajectory
    from cosim.parameters import load_parameters

    parser = argparse.ArgumentParser(description=main.__doc__)
    parser.add_argument("params", type=Path)
    parser.add_argument("out", type=Path)
    args = parser.parse_args(argv)
    trajectory = design_trajectory(load_parameters(args.params), TrajectorySpec())
    print(plot_trajectory(trajectory, args.out))


if __name__ == "__main__":
    main()
