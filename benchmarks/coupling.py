"""Unit steps of the adaptive master against the fixed-step Jacobi master, at one error target.

The system: the biped in split mode (``backend="compiled"``) and the tendon-motor unit, coupled
by tension one way and excursion (and its rate) the other, at the packaged tendon stiffness
(20 kN/m); the tracking unit plays the designed path through the plant's own inverse map (the
perfect map) as PWM sampled every 5 ms (a unit of rate 5 ms / base step), in the air (hip at
0.60 m), for ``--duration`` s (default 10). Reference: the monolithic plant (tendons inside) at
a 0.1 ms step with the same 5 ms PWM. Error: the largest joint-angle difference (rad) at every
communication point of a run, against the reference interpolated there.

1. Fixed-step Jacobi, zero-order hold: the largest step h = 5 ms / n that meets the target
   ``--target`` (default 1e-3 rad), by bisection over n; ``fixed_steps`` counts its unit steps
   (plant and tendons every h, tracker every 5 ms).
2. Adaptive Jacobi (linear extrapolation of the tension and the excursion rate; the excursion,
   which the tendon unit carries on with its rate, at its value at each step's start; the
   sampled PWM held; base and minimum step 0.1 ms, maximum 5 ms): the loosest ``rtol`` of the
   series 1e-1, 7e-2, 4.9e-2, ... (factor 0.7) that meets the target;
   ``adaptive_steps`` counts every unit step it took, rolled-back attempts included;
   ``adaptive_max_error_rad`` is its error.
3. ``overhead_per_step_us``: the adaptive bookkeeping (state save, histories, error estimate)
   per macro step on a trivial system (two units y = u + 1) run with every step accepted at the
   base step, against the fixed-step master on the same system; best of ``--repeats``.

With ``--json`` the last line is one JSON object with ``fixed_steps``, ``adaptive_steps``,
``ratio`` (adaptive / fixed), ``adaptive_max_error_rad``, ``overhead_per_step_us`` and the
details (``fixed_step_s``, ``fixed_max_error_rad``, ``adaptive_rtol``, ``adaptive_accepted``,
``adaptive_rejected``, ``adaptive_forced``, ``adaptive_median_step_s``).

    python benchmarks/coupling.py [--json] [--duration 10] [--target 1e-3] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from controllers.tracking import TrackingUnit  # noqa: E402
from controllers.trajectory import TrajectorySpec, design_trajectory  # noqa: E402
from cosim.coupling import StepControl  # noqa: E402
from cosim.master import Master  # noqa: E402
from cosim.parameters import load_parameters  # noqa: E402
from cosim.recorder import Recorder  # noqa: E402
from cosim.system import System  # noqa: E402
from cosim.unit import PythonUnit  # noqa: E402
from models import PAPER_BIPED  # noqa: E402
from models.biped import MOTORS, BipedPlant  # noqa: E402
from models.perfect_map import PlantInverseMap  # noqa: E402
from models.tendon_motor import TendonMotorUnit  # noqa: E402

CONTROL_STEP = 0.005  # s, the tracker's PWM period
REFERENCE_STEP = 1e-4  # s
BASE = 1e-4  # s, base and minimum step of the adaptive runs
MAX_STEP = 0.005  # s
START = {"hip_height": 0.6, "backend": "compiled"}
ANGLES = [f"plant.q_{j}_{leg}" for leg in ("l", "r") for j in ("hip", "knee")]


class Drive:
    """The designed path and the plant's inverse maps, made once."""

    def __init__(self) -> None:
        self.trajectory = design_trajectory(load_parameters(PAPER_BIPED), TrajectorySpec())
        plant = BipedPlant("plant", **START)
        plant.enter_initialization_mode(0.0)
        plant.exit_initialization_mode()
        self.physical = plant.physical_parameters
        plant.terminate()

    def tracker(self) -> TrackingUnit:
        maps = {leg: PlantInverseMap(self.physical, leg) for leg in ("l", "r")}
        return TrackingUnit("tracker", self.trajectory, maps)


def monolithic(drive: Drive, duration: float) -> Recorder:
    s = System("monolithic")
    s.add_unit(drive.tracker(), rate=round(CONTROL_STEP / REFERENCE_STEP))
    s.add_unit(BipedPlant("plant", **START))
    for m in MOTORS:
        s.connect(f"tracker.pwm_{m}", f"plant.pwm_{m}")
    return _run(Master(s.build(REFERENCE_STEP)), duration)


def split(drive: Drive, h: float, control: StepControl | None = None) -> System:
    s = System("split")
    s.add_unit(drive.tracker(), rate=round(CONTROL_STEP / h))
    s.add_unit(BipedPlant("plant", mode="split", **START))
    s.add_unit(TendonMotorUnit("tendons"))
    for m in MOTORS:
        s.connect(f"tracker.pwm_{m}", f"tendons.pwm_{m}")
        s.connect(f"tendons.tension_{m}", f"plant.tension_{m}")
        s.connect(f"plant.excursion_{m}", f"tendons.excursion_{m}")
        s.connect(f"plant.excursion_rate_{m}", f"tendons.excursion_rate_{m}")
    if control is not None:
        s.set_extrapolation("linear")
        s.set_step_control(control)
    return s


def _run(master: Master, duration: float) -> Recorder:
    rec = master.record(ANGLES)
    master.initialize(0.0)
    master.run(duration)
    master.terminate()
    return rec


def max_error(rec: Recorder, ref: Recorder) -> float:
    return max(float(np.max(np.abs(rec[a] - np.interp(rec.time, ref.time, ref[a]))))
               for a in ANGLES)


def fixed(drive: Drive, ref: Recorder, duration: float, target: float) -> tuple[float, float]:
    """(largest h = 5 ms / n meeting ``target``, its error), bisection over n."""
    errors: dict[int, float] = {}

    def error(n: int) -> float:
        if n not in errors:
            h = CONTROL_STEP / n
            errors[n] = max_error(_run(Master(split(drive, h).build(h)), duration), ref)
            print(f"fixed h = {h * 1e3:.3f} ms: {errors[n]:.3g} rad", file=sys.stderr)
        return errors[n]

    lo, hi = 1, round(CONTROL_STEP / BASE)  # hi meets the target (checked), lo may not
    if error(hi) > target:
        raise SystemExit(f"fixed Jacobi misses {target} rad even at {CONTROL_STEP / hi} s")
    if error(lo) <= target:
        return CONTROL_STEP, errors[lo]
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if error(mid) <= target:
            hi = mid
        else:
            lo = mid
    return CONTROL_STEP / hi, errors[hi]


def adaptive(drive: Drive, ref: Recorder, duration: float, target: float) -> dict:
    """The loosest rtol of 1e-1, 7e-2, ... meeting ``target``, and what it took."""
    rtol = 1e-1
    while rtol > 1e-5:
        control = StepControl(rtol=rtol, atol=1e-9, min_step=BASE, max_step=MAX_STEP)
        master = Master(split(drive, BASE, control).build(BASE))
        error = max_error(_run(master, duration), ref)
        a = master.adaptive
        print(f"adaptive rtol {rtol:g}: {error:.3g} rad, {a.unit_steps} unit steps",
              file=sys.stderr)
        if error <= target:
            return {"adaptive_steps": a.unit_steps, "adaptive_max_error_rad": error,
                    "adaptive_rtol": rtol, "adaptive_accepted": a.accepted,
                    "adaptive_rejected": a.rejected, "adaptive_forced": a.forced,
                    "adaptive_median_step_s": float(np.median([h for _, h in a.steps]))}
        rtol *= 0.7
    raise SystemExit(f"the adaptive master misses {target} rad down to rtol {rtol:g}")


class Increment(PythonUnit):
    """y = u + 1 at every step."""

    def declare(self) -> None:
        self.input("u", 0.0)
        self.output("y", 0.0)

    def step(self, current_time: float, step_size: float) -> None:
        self.values[1] = self.values[0] + 1.0


def overhead_per_step_us(repeats: int, steps: int = 20_000) -> float:
    """Adaptive minus fixed-step master, per macro step (us), on two trivial units."""
    def timed(control: StepControl | None) -> float:
        s = System("trivial")
        s.add_unit(Increment("a"))
        s.add_unit(Increment("b"))
        s.connect("a.y", "b.u")
        s.set_step_control(control)
        master = Master(s.build(BASE))
        master.initialize()
        start = time.perf_counter()
        master.run(steps * BASE)
        return time.perf_counter() - start

    every_step = StepControl(rtol=1.0, atol=1e9, min_step=BASE, max_step=BASE)
    best_fixed = best_adaptive = float("inf")
    for _ in range(repeats):  # interleaved
        best_fixed = min(best_fixed, timed(None))
        best_adaptive = min(best_adaptive, timed(every_step))
    return (best_adaptive - best_fixed) / steps * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="one JSON object on the last line")
    parser.add_argument("--duration", type=float, default=10.0, help="track length, s")
    parser.add_argument("--target", type=float, default=1e-3, help="max joint error, rad")
    parser.add_argument("--repeats", type=int, default=3, help="overhead timing repeats")
    args = parser.parse_args()
    drive = Drive()
    ref = monolithic(drive, args.duration)
    h, fixed_error = fixed(drive, ref, args.duration, args.target)
    fixed_steps = round(2 * args.duration / h + args.duration / CONTROL_STEP)
    out = {"fixed_steps": fixed_steps, "fixed_step_s": h, "fixed_max_error_rad": fixed_error}
    out.update(adaptive(drive, ref, args.duration, args.target))
    out["ratio"] = out["adaptive_steps"] / fixed_steps
    out["overhead_per_step_us"] = overhead_per_step_us(args.repeats)
    if args.json:
        print(json.dumps(out))
    else:
        for key, value in out.items():
            print(f"{key}: {value}")


if __name__ == "__main__":
    main()
