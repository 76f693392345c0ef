"""Draw the pictures of the README and the docs into docs/images/.

``python docs/make_images.py`` draws ``overview.png``: the biped (by the project's own renderer,
from the packaged parameter file) beside a block diagram of one trial's units and connections.
``python docs/make_images.py --report results/paper`` also takes ``report.png``, a screenshot of
that run's HTML report in headless Chromium (1200 x 2000 px).
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from models import PAPER_BIPED, BipedPose  # noqa: E402
from models.render import BipedDrawing, BipedGeometry  # noqa: E402

IMAGES = Path(__file__).resolve().parent / "images"
POSE = BipedPose(hip_x=0.0, hip_z=0.40, q_hip_l=0.35, q_knee_l=0.55, q_hip_r=-0.25,
                 q_knee_r=0.25, tensions={"l1": 4.0, "l2": 0.0, "l3": 2.0, "r1": 0.0, "r2": 3.0,
                                          "r3": 1.0})
"""A walking-like pose with the hip at Condition 2's height (m, rad) and some slack tendons."""

# Block diagram: unit name -> (x, y) centre in axes fraction, label.
BLOCKS = {
    "babbler": ((0.22, 0.80), "babbling unit\nnaive | natural"),
    "tracker": ((0.22, 0.38), "tracking unit\ndesired path -> inverse map\n(one per leg)"),
    "plant": ((0.72, 0.58), "plant unit\nbiped on its gantry\n6 tendon-motors, contact"),
    "maps": ((0.72, 0.14), "inverse-map training\n(offline, between stages)"),
}
ARROWS = [
    ("babbler", "plant", "pwm_l1 ... pwm_r3\n(babbling, in the air)"),
    ("tracker", "plant", "pwm_l1 ... pwm_r3\n(tracking, Conditions 1-3)"),
    ("plant", "maps", "recorded q, dq, ddq\nand PWM"),
    ("maps", "tracker", "one map per leg"),
]


def overview(out: Path) -> Path:
    """The biped and the block diagram of its units, side by side, as one PNG."""
    fig, (ax_b, ax_d) = plt.subplots(
        1, 2, figsize=(11.0, 4.6), gridspec_kw={"width_ratios": [1.0, 1.45]}
    )
    geom = BipedGeometry.from_parameters(PAPER_BIPED)
    reach = geom.leg.thigh_length_m + geom.leg.shank_length_m + geom.leg.foot_radius_m + 0.05
    BipedDrawing(ax_b, geom, POSE, (-reach, reach))
    ax_b.set(xlim=(-reach, reach), ylim=(-0.05, 0.62), aspect="equal", xlabel="x (m)",
             ylabel="z (m)")
    ax_b.set_title("The biped: hip on a gantry, 3 tendon-driven motors per leg", fontsize=10)
    ax_b.grid(True, lw=0.3, alpha=0.5)
    _diagram(ax_d)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out


def _diagram(ax: plt.Axes) -> None:
    ax.set_axis_off()
    ax.set(xlim=(0, 1), ylim=(0, 1))
    ax.set_title("One trial: units and connections (a System stepped by a Master)", fontsize=10)
    boxes = {}
    for name, ((x, y), label) in BLOCKS.items():
        w, h = 0.36, 0.19
        colour = "#dbe9f6" if name != "maps" else "#eeeeee"
        ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle="round,pad=0.01",
                                    fc=colour, ec="0.3"))
        ax.text(x, y, label, ha="center", va="center", fontsize=9)
        boxes[name] = (x, y, w, h)
    for src, dst, label in ARROWS:
        (x0, y0, w0, h0), (x1, y1, w1, h1) = boxes[src], boxes[dst]
        start = (x0 + w0 / 2 * _sign(x1 - x0), y0) if abs(x1 - x0) > 0.1 else (x0, y0 - h0 / 2)
        end = (x1 - w1 / 2 * _sign(x1 - x0), y1) if abs(x1 - x0) > 0.1 else (x1, y1 + h1 / 2)
        ax.add_patch(FancyArrowPatch(start, end, arrowstyle="-|>", mutation_scale=14, lw=1.2,
                                     color="0.2"))
        mid = ((start[0] + end[0]) / 2, (start[1] + end[1]) / 2)
        ax.text(mid[0], mid[1] + 0.03, label, ha="center", va="bottom", fontsize=7.5,
                color="0.15", bbox={"fc": "white", "ec": "none", "alpha": 0.85, "pad": 1.0})


def _sign(value: float) -> float:
    return 1.0 if value >= 0 else -1.0


def report_screenshot(run_dir: Path, out: Path, size: tuple[int, int] = (1200, 2000)) -> Path:
    """A screenshot of ``run_dir``'s report page (written by ``tendon-cosim report``)."""
    page = Path(run_dir) / "report" / "index.html"
    if not page.is_file():
        raise SystemExit(f"{page}: no such file (run `tendon-cosim report {run_dir}` first)")
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        raise SystemExit("chromium is not installed (apt-get install -y chromium)")
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
             "--no-first-run", "--disable-background-networking", "--disable-component-update",
             "--disable-sync", f"--user-data-dir={profile}", f"--screenshot={out}",
             f"--window-size={size[0]},{size[1]}", page.resolve().as_uri()],
            check=True, capture_output=True, timeout=120,
        )
    return out


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--report", type=Path, metavar="RUN_DIR",
                        help="also screenshot this run's report into report.png")
    args = parser.parse_args(argv)
    print(overview(IMAGES / "overview.png"))
    if args.report is not None:
        print(report_screenshot(args.report, IMAGES / "report.png"))


if __name__ == "__main__":
    main()
