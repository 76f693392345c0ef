"""Real-time factor and accuracy of the biped plant under random PWM (issue #3, item 7).

Four measurements, all through the unit interface at a 5 ms communication step, one process:
1. accuracy at the parameter file's ``simulation.internal_step`` h (chosen by the energy test,
   tests/models/test_biped_physics.py): the largest joint-angle error over
   ``--accuracy-duration`` s (default 3) against the same model at h/10, for ``--seeds`` random
   PWM schedules (default 3) in each ground condition: in the air (hip at 0.60 m), Condition 2
   (0.40 m) and Condition 3 (0.39 m). ``max_joint_error_rad`` is the worst case of them all;
2. convergence table behind the step: the same error for each candidate step, first seed, in
   the air and at ``--hip-height``;
3. RTF (simulated s / wall s) of ``--duration`` s (default 120) with that step and the
   compiled backend (``backend="compiled"``): the JSON key ``rtf`` is this one;
4. the default Exudyn backend (same model; tests/models/test_compiled_physics.py) over
   ``--peer-duration`` s, side by side (``rtf_exudyn``), and the ratio.
Both RTFs are also given against process CPU time (``*_cpu``): on a shared, loaded machine the
wall-clock figure mostly measures the load.

Random PWM: every motor holds a uniform random value in 0..255 for 0.77 s (naive babbling at
1.3 Hz), seeded. Hip at ``--hip-height`` (default 0.40 m: Condition 2, feet reach the ground).

    python benchmarks/plant_rtf.py [--json] [--duration 120] [--peer-duration 10] [--seeds 3]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
from tqdm import tqdm  # noqa: E402

from models.biped import MOTORS, BipedPlant  # noqa: E402

STEP = 0.005
CANDIDATES = (0.002, 0.001, 0.0005, 0.00025)
AIR = 0.60
CONDITIONS = (("air", AIR), ("C2", 0.40), ("C3", 0.39))  # ground conditions of the paper
TOLERANCE = 0.01
ANGLES = ("q_hip_l", "q_knee_l", "q_hip_r", "q_knee_r")


def random_pwm(seconds: float, seed: int, hold: float = 0.77) -> np.ndarray:
    """(n, 6) PWM, each motor holding a uniform value for ``hold`` s."""
    rng = np.random.default_rng(seed)
    n = int(round(seconds / STEP))
    per = int(round(hold / STEP))
    return np.repeat(rng.uniform(0.0, 255.0, size=(n // per + 1, 6)), per, axis=0)[:n]


def run(pwm: np.ndarray, backend: str, internal_step: float, hip_height: float,
        label: str, cpu: list[float] | None = None) -> tuple[np.ndarray, float]:
    """Joint angles after every step (n, 4) and the wall time of the stepping loop (s); the
    process CPU time of the loop is appended to ``cpu`` if given."""
    plant = BipedPlant("plant", backend=backend, internal_step=internal_step,
                       hip_height=hip_height, start_q_knee_l=0.3, start_q_knee_r=0.3)
    plant.enter_initialization_mode(0.0)
    plant.exit_initialization_mode()
    in_vrs = [plant.vr(f"pwm_{m}") for m in MOTORS]
    out_vrs = [plant.vr(a) for a in ANGLES]
    angles = np.empty((len(pwm), 4))
    t = 0.0
    start, start_cpu = time.perf_counter(), time.process_time()
    for k, row in enumerate(tqdm(pwm, desc=label, leave=False, mininterval=1.0)):
        plant.set_real(in_vrs, row.tolist())
        plant.do_step(t, STEP)
        t += STEP
        angles[k] = plant.get_real(out_vrs)
    wall = time.perf_counter() - start
    if cpu is not None:
        cpu.append(time.process_time() - start_cpu)
    return angles, wall


def joint_error(pwm: np.ndarray, h: float, hip_height: float) -> float:
    """Largest joint-angle error (rad) of step h against h/10."""
    coarse, _ = run(pwm, "compiled", h, hip_height, f"h={h * 1e3:g} ms, hip {hip_height} m")
    fine, _ = run(pwm, "compiled", h / 10, hip_height, f"h={h * 1e2:g} ms (reference)")
    return float(np.abs(coarse - fine).max())


def convergence(seconds: float, seed: int, hip_height: float) -> list[dict]:
    """Largest joint-angle error against h/10, per candidate internal step, air and contact."""
    pwm = random_pwm(seconds, seed + 1)
    return [{"internal_step_s": h, "air_error_rad": joint_error(pwm, h, AIR),
             "contact_error_rad": joint_error(pwm, h, hip_height)} for h in CANDIDATES]


def accuracy(seconds: float, seeds: list[int], h: float) -> list[dict]:
    """Largest joint-angle error of step h against h/10 per seed and ground condition."""
    cases = []
    for seed in seeds:
        pwm = random_pwm(seconds, seed)
        for name, hip in CONDITIONS:
            cases.append({"seed": seed, "condition": name, "hip_height_m": hip,
                          "error_rad": joint_error(pwm, h, hip)})
    return cases


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    parser.add_argument("--duration", type=float, default=120.0)
    parser.add_argument("--peer-duration", type=float, default=10.0)
    parser.add_argument("--accuracy-duration", type=float, default=3.0)
    parser.add_argument("--hip-height", type=float, default=0.40)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--seeds", type=int, default=3,
                        help="PWM schedules of the accuracy table: seed + 1 .. seed + SEEDS")
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})  # one core

    table = convergence(args.accuracy_duration, args.seed, args.hip_height)
    h = BipedPlant().get("internal_step")
    chosen = next((r for r in table if r["internal_step_s"] == h), None)
    seeds = [args.seed + 1 + i for i in range(args.seeds)]
    cases = accuracy(args.accuracy_duration, seeds, h)
    worst = max(cases, key=lambda c: c["error_rad"])

    cpu: list[float] = []
    run(random_pwm(1.0, args.seed), "compiled", h, args.hip_height, "warm-up")
    run(random_pwm(1.0, args.seed), "exudyn", h, args.hip_height, "warm-up")
    _, wall = run(random_pwm(args.duration, args.seed), "compiled", h, args.hip_height,
                  "compiled", cpu)
    rtf, rtf_cpu = args.duration / wall, args.duration / cpu[-1]
    _, wall_air = run(random_pwm(args.duration, args.seed), "compiled", 0.001, AIR, "air, 1 ms")
    rtf_air = args.duration / wall_air
    _, peer_wall = run(random_pwm(args.peer_duration, args.seed), "exudyn", h, args.hip_height,
                       "exudyn", cpu)
    peer_rtf, peer_rtf_cpu = args.peer_duration / peer_wall, args.peer_duration / cpu[-1]

    print(f"largest joint-angle error over {args.accuracy_duration:g} s against step/10 "
          f"(tolerance {TOLERANCE} rad), seed {args.seed + 1}")
    print(f"{'internal step':>14} {'in the air':>12} {'in contact':>12}")
    for r in table:
        mark = "  <- parameter file" if r is chosen else ""
        print(f"{r['internal_step_s'] * 1e3:11.2f} ms {r['air_error_rad']:8.2e} rad "
              f"{r['contact_error_rad']:8.2e} rad{mark}")
    print(f"accuracy at h = {h * 1e3:g} ms: largest joint-angle error over "
          f"{args.accuracy_duration:g} s against h/10 (rad)")
    print(f"{'seed':>5}" + "".join(f" {f'{n} {hip:.2f} m':>12}" for n, hip in CONDITIONS))
    for seed in seeds:
        row = [c["error_rad"] for c in cases if c["seed"] == seed]
        print(f"{seed:>5}" + "".join(f" {e:12.2e}" for e in row))
    verdict = "within" if worst["error_rad"] <= TOLERANCE else "ABOVE"
    print(f"worst: {worst['error_rad']:.2e} rad (seed {worst['seed']}, {worst['condition']}), "
          f"{verdict} the {TOLERANCE} rad tolerance")
    print(f"backends side by side (RK44, h = {h * 1e3:g} ms, hip at {args.hip_height} m, "
          f"5 ms communication step; 'rtf' in the JSON is the compiled backend's)")
    print(f"{'backend':>10} {'simulated':>10} {'wall':>9} {'RTF wall':>9} {'RTF CPU':>8}")
    print(f"{'compiled':>10} {args.duration:8.1f} s {wall:7.2f} s {rtf:9.1f} {rtf_cpu:8.1f}")
    print(f"{'exudyn':>10} {args.peer_duration:8.1f} s {peer_wall:7.2f} s {peer_rtf:9.1f} "
          f"{peer_rtf_cpu:8.1f}")
    print(f"compiled / exudyn = {rtf / peer_rtf:.1f}x (wall), {rtf_cpu / peer_rtf_cpu:.1f}x (CPU)")
    print(f"compiled backend, in the air at h = 1 ms (babbling): RTF {rtf_air:.1f}")
    result = {
        "rtf": rtf,
        "rtf_backend": "compiled",
        "rtf_cpu": rtf_cpu,
        "rtf_compiled": rtf,
        "rtf_exudyn": peer_rtf,
        "rtf_exudyn_cpu": peer_rtf_cpu,
        "internal_step_s": h,
        "max_joint_error_rad": worst["error_rad"],
        "max_joint_error_air_rad": max(c["error_rad"] for c in cases if c["condition"] == "air"),
        "max_joint_error_case": worst,
        "accuracy_tolerance_rad": TOLERANCE,
        "accuracy_cases": cases,
        "solver": "RK44 fixed step",
        "backend": "compiled",
        "exudyn_rtf": peer_rtf,
        "rtf_air_1ms": rtf_air,
        "ratio_compiled_over_exudyn": rtf / peer_rtf,
        "communication_step_s": STEP,
        "duration_s": args.duration,
        "hip_height_m": args.hip_height,
        "convergence": table,
    }
    if args.json:
        print(json.dumps(result))


if __name__ == "__main__":
    main()
