"""Cost of one 5 ms communication step of the Exudyn backend, against the compiled backend side by
side in one process, and where the Exudyn backend's time goes.

Both backends step the same random PWM in interleaved blocks of ``--block`` chunks, ``--repeats``
times; the figures are medians over blocks, in process CPU time (on a shared machine wall time
mostly measures the load; wall medians are given too). The largest difference of their signals
is reported (the same equations: rounding only). A breakdown of one Exudyn chunk follows: Exudyn
alone (tree, mass matrix, factorisation, RK44, with a force function that returns a constant:
the floor any callback sits on), one stage call through numba's dispatcher and through the
compiled entry point the backend uses, and the end-of-chunk bookkeeping (state read,
accelerations).

    python benchmarks/exudyn_stage_cost.py [--json] [--repeats 12] [--block 100]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from models import PAPER_BIPED, load_biped_parameters  # noqa: E402
from models.compiled_physics import CompiledPhysics  # noqa: E402
from models.exudyn_callback import W_CALLS, W_NEXT_STEP, stage, stage_call  # noqa: E402
from models.exudyn_physics import ExudynPhysics  # noqa: E402
from models.plant_physics import PlantPhysics  # noqa: E402

STEP = 0.005
HOLD = 0.1  # s each motor holds a uniform random PWM
START = np.array([0.0, 0.0, 0.3, 0.6, -0.2, 0.4] + [0.0] * 6)


def plant(backend: type[PlantPhysics], hip_height: float) -> PlantPhysics:
    params = load_biped_parameters(PAPER_BIPED).with_values(hip_height=hip_height)
    physics = backend(params)
    physics.set_initial(START)
    return physics


def chunk_costs(plants: dict[str, PlantPhysics], repeats: int, block: int, seed: int,
                ) -> tuple[dict[str, list[float]], dict[str, list[float]], float]:
    """CPU and wall us per chunk of each plant, per block; the largest signal difference."""
    rng = np.random.default_rng(seed)
    per_hold = int(round(HOLD / STEP))
    volts = next(iter(plants.values())).params.pwm_max_voltage / 255.0
    cpu = {name: [] for name in plants}
    wall = {name: [] for name in plants}
    signals = {name: [] for name in plants}
    for _ in range(repeats):
        levels = [rng.uniform(0.0, 255.0, 6).tolist() for _ in range(block // per_hold + 1)]
        for name, physics in plants.items():
            rows = signals[name]
            w0, c0 = time.perf_counter(), time.process_time()
            for k in range(block):
                physics.set_raw_inputs(levels[k // per_hold], 255.0, volts)
                physics.advance(STEP)
                rows.append(physics.signals().copy())
            cpu[name].append((time.process_time() - c0) / block * 1e6)
            wall[name].append((time.perf_counter() - w0) / block * 1e6)
    first, *others = (np.array(rows) for rows in signals.values())
    scale = np.maximum(1.0, np.abs(first).max(axis=0))
    return cpu, wall, max(float((np.abs(first - other) / scale).max()) for other in others)


def exudyn_floor(hip_height: float, chunks: int) -> float:
    """CPU us per chunk of SolveSteps alone with a force function that returns a constant."""
    physics = plant(ExudynPhysics, hip_height)
    forces = physics._f.copy()
    mbs = physics._mbs
    generic = next(i for i in range(mbs.systemData.NumberOfObjects())
                   if mbs.GetObject(i)["objectType"] == "GenericODE2")
    mbs.SetObjectParameter(generic, "forceUserFunction", lambda *args: forces)
    it, n = physics._it, physics.steps_for(STEP)
    it.numberOfSteps, it.maxStepSize, it.currentStepSize = n, STEP / n, STEP / n
    physics._settings.timeIntegration.numberOfSteps = n
    best = []
    for _ in range(5):
        c0 = time.process_time()
        for _ in range(chunks):
            t = physics.time
            it.startTime, it.endTime, it.currentTime = t, t + STEP, t
            physics._solver.SolveSteps(mbs, physics._settings)
            physics.time += STEP
        best.append((time.process_time() - c0) / chunks * 1e6)
    return statistics.median(best)


def per_call(fn, calls: int = 20000) -> float:
    """Median CPU us of ``fn()`` over 5 batches."""
    out = []
    for _ in range(5):
        c0 = time.process_time()
        for _ in range(calls):
            fn()
        out.append((time.process_time() - c0) / calls * 1e6)
    return statistics.median(out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    parser.add_argument("--repeats", type=int, default=12)
    parser.add_argument("--block", type=int, default=100, help="chunks per timed block")
    parser.add_argument("--hip-height", type=float, default=0.39, help="m (0.39: feet in contact)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})  # one core

    plants = {"exudyn": plant(ExudynPhysics, args.hip_height),
              "compiled": plant(CompiledPhysics, args.hip_height)}
    chunk_costs(plants, 1, 20, args.seed + 1)  # warm-up
    cpu, wall, difference = chunk_costs(plants, args.repeats, args.block, args.seed)
    exudyn, compiled = statistics.median(cpu["exudyn"]), statistics.median(cpu["compiled"])

    physics = plants["exudyn"]
    q, qd = physics.coordinates().tolist(), physics.velocities().tolist()
    entry_force = physics._force_function()
    physics._work[W_NEXT_STEP] = -1.0  # no anchor moves during the timing
    entry, work, ctx = stage_call(), physics._work, physics._ctx
    breakdown = {
        "exudyn_floor_us_per_chunk": exudyn_floor(args.hip_height, args.block),
        "stage_call_dispatcher_us": per_call(lambda: stage(tuple(q), tuple(qd), work, ctx)),
        "stage_call_entry_us": per_call(lambda: entry_force(None, 0.0, 0, q, qd)),
        "stage_body_entry_point_us": per_call(lambda: entry(tuple(q), tuple(qd), work, ctx)),
        "read_state_us": per_call(physics._read_state),
        "refresh_us": per_call(physics._refresh, 5000),
    }
    work[W_CALLS] = 0.0
    result = {
        "us_per_chunk_exudyn": exudyn,
        "us_per_chunk_compiled": compiled,
        "ratio": exudyn / compiled,
        "wall_us_per_chunk_exudyn": statistics.median(wall["exudyn"]),
        "wall_us_per_chunk_compiled": statistics.median(wall["compiled"]),
        "rtf_cpu_exudyn": STEP * 1e6 / exudyn,
        "rtf_cpu_compiled": STEP * 1e6 / compiled,
        "max_relative_signal_difference": difference,
        "chunks_timed": args.repeats * args.block,
        **breakdown,
    }
    print(f"5 ms chunk, CPU us (median of {args.repeats} blocks of {args.block}): "
          f"exudyn {exudyn:.0f}, compiled {compiled:.0f}, ratio {exudyn / compiled:.2f}; "
          f"RTF {result['rtf_cpu_exudyn']:.1f}, {result['rtf_cpu_compiled']:.1f}; "
          f"largest relative signal difference {difference:.1e}")
    for key, value in breakdown.items():
        print(f"  {key:28s} {value:8.2f}")
    if args.json:
        print(json.dumps(result))


if __name__ == "__main__":
    main()
