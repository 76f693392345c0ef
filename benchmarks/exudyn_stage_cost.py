"""Cost of one 5 ms communication step of the Exudyn plant: the previous force-callback route
(``callback="dispatch"``) against the current one (``"entry"``), side by side in one process.

Both plants step the same random PWM in interleaved blocks of ``--block`` chunks, ``--repeats``
times; the figures are medians over blocks, in process CPU time (on a shared machine wall time
mostly measures the load; wall medians are given too). The signals of the two runs must be
bit-identical, which is checked and reported. A breakdown of one chunk of the current route
follows: Exudyn alone (tree, mass matrix, factorisation, RK44, with a force function that returns
a constant: the floor any callback sits on), one stage call made from Python, and the
end-of-chunk bookkeeping (state read, accelerations).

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
from models.biped_physics import BipedPhysics  # noqa: E402
from models.exudyn_callback import W_CALLS, W_NEXT_STEP, stage_call  # noqa: E402

STEP = 0.005
HOLD = 0.1  # s each motor holds a uniform random PWM
START = np.array([0.0, 0.0, 0.3, 0.6, -0.2, 0.4] + [0.0] * 6)


def plant(callback: str, hip_height: float) -> BipedPhysics:
    params = load_biped_parameters(PAPER_BIPED).with_values(hip_height=hip_height)
    physics = BipedPhysics(params, callback=callback)
    physics.set_initial(START)
    return physics


def chunk_costs(plants: dict[str, BipedPhysics], repeats: int, block: int, seed: int,
                ) -> tuple[dict[str, list[float]], dict[str, list[float]], bool]:
    """CPU and wall us per chunk of each plant, per block; True if all signals matched."""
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
    return cpu, wall, all(np.array_equal(first, other) for other in others)


def exudyn_floor(hip_height: float, chunks: int) -> float:
    """CPU us per chunk of SolveSteps alone with a force function that returns a constant."""
    physics = plant("entry", hip_height)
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

    plants = {"dispatch": plant("dispatch", args.hip_height),
              "entry": plant("entry", args.hip_height)}
    chunk_costs(plants, 1, 20, args.seed + 1)  # warm-up
    cpu, wall, identical = chunk_costs(plants, args.repeats, args.block, args.seed)
    before, after = statistics.median(cpu["dispatch"]), statistics.median(cpu["entry"])

    physics = plants["entry"]
    q, qd = physics.coordinates().tolist(), physics.velocities().tolist()
    legacy = plants["dispatch"]._mbs
    legacy_force = next(legacy.GetObject(i)["forceUserFunction"]["function"]
                        for i in range(legacy.systemData.NumberOfObjects())
                        if legacy.GetObject(i)["objectType"] == "GenericODE2")
    entry_force = physics._force_function()
    physics._work[W_NEXT_STEP] = -1.0  # no anchor moves during the timing
    stage, work, ctx = stage_call(), physics._work, physics._ctx
    plants["dispatch"]._new_step[0] = 0.0
    breakdown = {
        "exudyn_floor_us_per_chunk": exudyn_floor(args.hip_height, args.block),
        "stage_call_dispatch_us": per_call(lambda: legacy_force(None, 0.0, 0, q, qd)),
        "stage_call_entry_us": per_call(lambda: entry_force(None, 0.0, 0, q, qd)),
        "stage_body_entry_point_us": per_call(lambda: stage(tuple(q), tuple(qd), work, ctx)),
        "read_state_us": per_call(physics._read_state),
        "refresh_aux_dispatch_us": per_call(plants["dispatch"]._refresh_aux, 5000),
        "refresh_aux_entry_us": per_call(physics._refresh_aux, 5000),
    }
    work[W_CALLS] = 0.0
    result = {
        "us_per_chunk_before": before,
        "us_per_chunk_after": after,
        "ratio": before / after,
        "wall_us_per_chunk_before": statistics.median(wall["dispatch"]),
        "wall_us_per_chunk_after": statistics.median(wall["entry"]),
        "rtf_cpu_before": STEP * 1e6 / before,
        "rtf_cpu_after": STEP * 1e6 / after,
        "bit_identical": identical,
        "chunks_timed": args.repeats * args.block,
        **breakdown,
    }
    print(f"5 ms chunk, CPU us (median of {args.repeats} blocks of {args.block}): "
          f"dispatch {before:.0f}, entry {after:.0f}, ratio {before / after:.2f}; "
          f"RTF {result['rtf_cpu_before']:.1f} -> {result['rtf_cpu_after']:.1f}; "
          f"bit-identical: {identical}")
    for key, value in breakdown.items():
        print(f"  {key:28s} {value:8.2f}")
    if args.json:
        print(json.dumps(result))


if __name__ == "__main__":
    main()
