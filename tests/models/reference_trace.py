"""The scenario of the stored reference trace ``tests/models/data/reference_trace.npz``.

Two runs of 0.5 s on the physics interface (no unit around it), hip at 0.40 m so that the
feet reach the ground: monolithic with fixed motor voltages, and split with fixed tendon
tensions; coordinates and velocities sampled every 10 ms (5 ms advance steps). The trace was
written by the Exudyn backend's numba-dispatcher force callback with a PreStep function
marking each RK44 step, a route the package no longer has; the backends it has must
reproduce it. Its parameters: the paper set with the gearhead loss-free (efficiency 1 in both
directions, no gearhead Coulomb friction), the driver braking at zero duty, no joint damping and
the structural terms at their zero defaults, where the actuator terms of the force law vanish or
reduce to the law the trace was written with.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

DATA = Path(__file__).parent / "data" / "reference_trace.npz"
HIP_HEIGHT = 0.40
ANGLES = np.array([0.3, 0.6, -0.2, 0.4])  # q_hip_l, q_knee_l, q_hip_r, q_knee_r (rad)
VOLTAGES = np.array([3.0, 1.0, 6.0, 2.0, 1.0, 5.0])  # V, motors l1 l2 l3 r1 r2 r3
TENSIONS = np.array([2.0, 1.0, 3.0, 0.5, 2.5, 1.0])  # N, split mode
STEP = 0.005
SAMPLE_EVERY = 2
STEPS = 100


def start_coordinates(routing: np.ndarray, spool_radius: float, slack: float,
                      split: bool) -> np.ndarray:
    """(12,) the start pose with each tendon just taut (monolithic) or motors at zero (split)."""
    q = np.zeros(12)
    q[2:6] = ANGLES
    if not split:
        for leg in range(2):
            exc = routing @ ANGLES[2 * leg:2 * leg + 2]
            q[6 + 3 * leg:9 + 3 * leg] = (exc + slack) / spool_radius
    return q


def play(physics, split: bool) -> tuple[np.ndarray, np.ndarray]:
    """(samples, 12) coordinates and velocities of one run of ``physics`` (set up, not started)."""
    p = physics.params
    physics.set_initial(start_coordinates(p.routing, p.spool_radius, p.tendon_slack, split))
    physics.set_inputs(TENSIONS if split else VOLTAGES)
    q, qd = [physics.coordinates().copy()], [physics.velocities().copy()]
    for k in range(1, STEPS + 1):
        physics.advance(STEP)
        if k % SAMPLE_EVERY == 0:
            q.append(physics.coordinates().copy())
            qd.append(physics.velocities().copy())
    return np.array(q), np.array(qd)
