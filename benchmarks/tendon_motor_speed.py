"""Speed of the six-motor tendon-motor unit: numba kernel and CasADi step function vs a Python RK4.

All three integrate the same law with the same sub-steps (the Python RK4 loops over the
compiled law, ``rk4_reference``) over the same random
PWM/excursion inputs at a 5 ms step, side by side in this process; the ratios are what count.
With ``--json`` the last line is one JSON object, per electrical model (``quasi_static``,
``inductive``): ``rtf_numba``, ``rtf_casadi``, ``rtf_numpy`` (simulated s per wall s),
``numba_over_numpy``, ``casadi_over_numpy``, ``substeps``, ``max_state_difference``.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from models.tendon_motor import CHANNELS, TendonMotorUnit, rk4_reference

STEP = 0.005


def inputs(rng: np.random.Generator, steps: int) -> np.ndarray:
    """(steps, 3, 6): PWM held ~0.75 s, excursion rates in +-0.3 m/s."""
    out = np.empty((steps, 3, len(CHANNELS)))
    pwm = rng.uniform(0, 255, len(CHANNELS))
    rate = rng.uniform(-0.3, 0.3, len(CHANNELS))
    exc = np.zeros(len(CHANNELS))
    for k in range(steps):
        if k % 150 == 0:
            pwm = rng.uniform(0, 255, len(CHANNELS))
            rate = rng.uniform(-0.3, 0.3, len(CHANNELS))
        out[k] = pwm, exc, rate
        exc = exc + rate * STEP
    return out


def run_unit(u: np.ndarray, inductive: bool, backend: str) -> tuple[float, np.ndarray, int]:
    unit = TendonMotorUnit("tendons", inductive=inductive, backend=backend)
    unit.enter_initialization_mode(0.0)
    unit.exit_initialization_mode()
    vrs = [unit.vr(f"{n}_{ch}") for n in ("pwm", "excursion", "excursion_rate") for ch in CHANNELS]
    unit.do_step(0.0, STEP)  # builds / compiles the step function outside the timing
    unit.reset()
    unit.enter_initialization_mode(0.0)
    unit.exit_initialization_mode()
    t0 = time.perf_counter()
    for k in range(len(u)):
        unit.set_real(vrs, list(u[k].ravel()))
        unit.do_step(k * STEP, STEP)
    wall = time.perf_counter() - t0
    return wall, unit.motor_states(), unit.substeps_for(STEP)


def run_numpy(u: np.ndarray, inductive: bool, substeps: int) -> tuple[float, np.ndarray]:
    unit = TendonMotorUnit("tendons", inductive=inductive)
    p = unit.motor_parameters().vector()
    x = unit.motor_states()
    t0 = time.perf_counter()
    for k in range(len(u)):
        x = rk4_reference(x, u[k], p, STEP, substeps)
    return time.perf_counter() - t0, x


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seconds", type=float, default=5.0, help="simulated time per run (s)")
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    args = parser.parse_args()
    steps = round(args.seconds / STEP)
    u = inputs(np.random.default_rng(0), steps)
    report: dict[str, dict[str, float]] = {}
    for label, inductive in (("quasi_static", False), ("inductive", True)):
        wall_nb, _, n = run_unit(u, inductive, "numba")
        wall_ca, _, _ = run_unit(u, inductive, "casadi")
        numpy_steps = steps if not inductive else max(1, steps // 20)  # Python is slow: subset
        wall_np, x_np = run_numpy(u[:numpy_steps], inductive, n)
        diff = max(float(np.abs(run_unit(u[:numpy_steps], inductive, b)[1] - x_np).max())
                   for b in ("numba", "casadi"))
        rtf = {"numba": args.seconds / wall_nb, "casadi": args.seconds / wall_ca,
               "numpy": numpy_steps * STEP / wall_np}
        report[label] = {
            "rtf_numba": rtf["numba"], "rtf_casadi": rtf["casadi"], "rtf_numpy": rtf["numpy"],
            "numba_over_numpy": rtf["numba"] / rtf["numpy"],
            "casadi_over_numpy": rtf["casadi"] / rtf["numpy"],
            "substeps": n, "max_state_difference": diff,
        }
        print(f"{label:13s} substeps/step {n:4d}  real-time factor: numba {rtf['numba']:8.1f}  "
              f"casadi {rtf['casadi']:7.1f}  numpy {rtf['numpy']:6.2f}  "
              f"max |x - x_numpy| {diff:.1e}")
    if args.json:
        print(json.dumps(report))


if __name__ == "__main__":
    main()
