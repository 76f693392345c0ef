"""The coupling study's figures, from its ``coupling_study.json``.

- ``coupling_error.png``: the largest joint-angle error against the macro step, one panel per
  tendon stiffness, one line per scheme and extrapolation (native tendon-motor unit), squares
  for the same points with the unit as an FMU; an unstable point is a cross at the top of its
  panel.
- ``coupling_stability.png``: the stiffness-step plane, each fixed-step point of ZOH Jacobi
  (left of its stiffness) and of ZOH Gauss-Seidel (right) stable (circle) or unstable (cross:
  the run stopped on a non-finite value, or its joint error reached 1 rad).
- ``coupling_adaptive_steps.png``: the steps the adaptive master chose over the track, per
  stiffness, at the loosest tolerance of the study.

    python -m experiments.presentation.coupling_report experiments/configs/coupling_study.toml \
        [--workers N] [--dask ADDRESS] [--out DIR]

The points run on the batch runner (SQLite store in the run directory: a second run resumes).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from experiments.studies.coupling import load_study, run_study  # noqa: E402

STYLES = {("jacobi", "zoh"): ("C0", "-"), ("jacobi", "linear"): ("C0", "--"),
          ("jacobi", "quadratic"): ("C0", ":"), ("gauss-seidel", "zoh"): ("C1", "-"),
          ("gauss-seidel", "linear"): ("C1", "--"), ("gauss-seidel", "quadratic"): ("C1", ":")}


def _native(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [r for r in rows if r.get("tendon_unit", "native") == "native"]


def error_figure(rows: list[dict[str, Any]], path: Path) -> Path:
    fmu = [r for r in rows if "step_s" in r and r.get("tendon_unit") == "fmu"
           and not r["unstable"]]
    fixed = [r for r in _native(rows) if "step_s" in r]
    stiffnesses = sorted({r["stiffness_n_per_m"] for r in fixed})
    fig, axes = plt.subplots(1, len(stiffnesses), figsize=(3.2 * len(stiffnesses), 3.4),
                             sharey=True, squeeze=False)
    for ax, k in zip(axes[0], stiffnesses, strict=True):
        top = 1.0
        for (alg, ext), (colour, line) in STYLES.items():
            pts = sorted((r["step_s"], r) for r in fixed if r["stiffness_n_per_m"] == k
                         and r["algorithm"] == alg and r["extrapolation"] == ext)
            if not pts:
                continue
            ok = [(h * 1e3, r["max_joint_error_rad"]) for h, r in pts if not r["unstable"]]
            bad = [h * 1e3 for h, r in pts if r["unstable"]]
            if ok:
                ax.loglog(*zip(*ok, strict=True), color=colour, linestyle=line, marker="o",
                          markersize=3, label=f"{alg}, {ext}")
            if bad:
                ax.loglog(bad, [top] * len(bad), "x", color=colour, markersize=7)
            squares = [(r["step_s"] * 1e3, r["max_joint_error_rad"]) for r in fmu
                       if r["stiffness_n_per_m"] == k and r["algorithm"] == alg
                       and r["extrapolation"] == ext]
            if squares:
                ax.loglog(*zip(*squares, strict=True), "s", color=colour, markersize=6,
                          markerfacecolor="none")
        ax.set_title(f"k = {k:g} N/m", fontsize=9)
        ax.set_xlabel("macro step (ms)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("max joint error (rad); x: unstable")
    axes[0][-1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def stability_figure(rows: list[dict[str, Any]], path: Path) -> Path:
    rows = _native(rows)
    fig, ax = plt.subplots(figsize=(7.2, 3.8))
    for alg, colour, shift in (("jacobi", "C0", 0.9), ("gauss-seidel", "C1", 1.1)):
        pts = [r for r in rows if "step_s" in r and r["algorithm"] == alg
               and r["extrapolation"] == "zoh"]
        for unstable, marker in ((False, "o"), (True, "x")):
            sel = [r for r in pts if r["unstable"] is unstable]
            if sel:
                ax.scatter([r["stiffness_n_per_m"] * shift for r in sel],
                           [r["step_s"] * 1e3 for r in sel], marker=marker, color=colour,
                           s=22 if marker == "o" else 40, facecolors="none" if marker == "o"
                           else colour, label=f"{alg}, {'unstable' if unstable else 'stable'}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("tendon stiffness (N/m)")
    ax.set_ylabel("macro step (ms)")
    ax.set_title("ZOH coupling of the split biped: stable or not", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def adaptive_figure(rows: list[dict[str, Any]], path: Path) -> Path | None:
    adaptive = [r for r in _native(rows) if "rtol" in r and not r["unstable"]]
    if not adaptive:
        return None
    loosest = max(r["rtol"] for r in adaptive)
    fig, ax = plt.subplots(figsize=(6.4, 3.4))
    for r in adaptive:
        if r["rtol"] == loosest:
            ax.semilogy(r["step_times_s"], np.array(r["step_sizes_s"]) * 1e3, linewidth=0.7,
                        label=f"k = {r['stiffness_n_per_m']:g} N/m ({r['unit_steps']} unit "
                              "steps)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("accepted macro step (ms)")
    ax.set_title(f"Adaptive Jacobi, linear extrapolation, rtol {loosest:g}", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def draw(result: Path) -> list[Path]:
    """Every figure of the study whose results are in ``result`` (its JSON), beside it."""
    rows = json.loads(result.read_text())["points"]
    folder = result.parent
    made = [error_figure(rows, folder / "coupling_error.png"),
            stability_figure(rows, folder / "coupling_stability.png"),
            adaptive_figure(rows, folder / "coupling_adaptive_steps.png")]
    return [p for p in made if p is not None]


def main() -> None:
    parser = argparse.ArgumentParser(description="Run the coupling study and draw its figures.")
    parser.add_argument("config", type=Path, help="the study's TOML file")
    parser.add_argument("--workers", type=int, default=None,
                        help="local worker processes (default: the file's workers; 0: here)")
    parser.add_argument("--dask", default=None, help="scheduler address of a Dask cluster")
    parser.add_argument("--out", type=Path, default=None,
                        help="run directory (default: <output_dir>/<name>)")
    args = parser.parse_args()
    study = load_study(args.config)
    out = args.out or Path(study.output_dir) / study.name
    result = run_study(study, out, workers=args.workers, dask_address=args.dask,
                       show_progress=True)
    for path in draw(result):
        print(path)


if __name__ == "__main__":
    main()
