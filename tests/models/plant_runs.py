"""Helpers for the plant tests: start a plant, drive it with a PWM schedule, record outputs."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from models import PAPER_BIPED_PRIOR
from models.biped import MOTORS, BipedPlant

STEP = 0.005


def started(mode: str = "monolithic", params=None, **unit_parameters) -> BipedPlant:
    """A plant past initialisation, ready to step; by default on the prior parameter file (every
    estimate at its prior value), the set the hand calculations of the plant tests use."""
    params = PAPER_BIPED_PRIOR if params is None else params
    plant = BipedPlant("plant", params=params, mode=mode, **unit_parameters)
    plant.enter_initialization_mode(0.0)
    plant.exit_initialization_mode()
    return plant


def random_pwm(rng: np.random.Generator, seconds: float, hold: float = 0.3,
               step: float = STEP, high: float = 255.0) -> np.ndarray:
    """(n, 6) PWM: each motor holds a uniform random value for ``hold`` seconds."""
    n = int(round(seconds / step))
    per_hold = max(1, int(round(hold / step)))
    levels = rng.uniform(0.0, high, size=(n // per_hold + 1, 6))
    return np.repeat(levels, per_hold, axis=0)[:n]


def drive(plant: BipedPlant, pwm: np.ndarray, outputs: Sequence[str], step: float = STEP,
          on_step: Callable[[BipedPlant], None] | None = None) -> dict[str, np.ndarray]:
    """Step ``plant`` with the PWM rows; return each named output sampled after every step."""
    in_vrs = [plant.vr(f"pwm_{m}") for m in MOTORS]
    out_vrs = [plant.vr(name) for name in outputs]
    rows = np.empty((len(pwm), len(outputs)))
    t = plant.time
    for k, row in enumerate(pwm):
        plant.set_real(in_vrs, list(row))
        plant.do_step(t, step)
        t += step
        rows[k] = plant.get_real(out_vrs)
        if on_step is not None:
            on_step(plant)
    return {name: rows[:, i] for i, name in enumerate(outputs)}
