"""The perfect-map bound: an inverse map (kinematics -> PWM) from the plant's own equations.

:class:`PlantInverseMap` has the learned map's interface, ``evaluate(x6) -> pwm3``, but instead
of a network fitted to babbling it inverts the plant, open loop and in the air with the hip held
still: inverse dynamics of the leg (the closed-form blocks the compiled backend integrates,
:func:`models.compiled_physics.leg_joint_torques`), minus the joint-side terms of the force law
(stops, joint damping, knee spring, via the force law itself, ``models/biped_forces.py``), gives
the torque the tendons must supply; tensions ``T >= T_min`` with ``tau = A(q, dq) T`` (A = the
force law's tendon arms, knee taper and wrap friction included); then each motor's voltage from
the tendon-motor law (``models/tendon_motor_law.py``). Tracked through ``TrackingUnit`` in each
ground condition it shows what a map without fitting error would achieve: the bound on walking
set by the plant and the open-loop protocol, not by learning.
"""

from __future__ import annotations

import math
from pathlib import Path

import numba
import numpy as np
from numba import njit

from cosim.errors import InputError
from cosim.parameters import ParameterSet
from models.biped_forces import (
    A_EXCURSION,
    A_EXCURSION_RATE,
    C_AUX,
    C_FORCES,
    C_INPUTS,
    C_PARAMS,
    N_COORDINATES,
    P_BRAKE,
    P_BV,
    P_ETA,
    P_ETAB,
    P_I0,
    P_K,
    P_KT,
    P_N,
    P_PSW,
    P_R,
    P_RS,
    P_SIZE,
    P_SLACK,
    P_TC,
    P_VF,
    P_WF,
    Q_JOINTS,
    Q_Z,
    evaluate,
    kernel_cache_dir,
    make_context,
)
from models.biped_params import BipedParameters, load_biped_parameters
from models.compiled_physics import leg_joint_torques, pack_inertia
from models.tendon_motor_law import tendon_motor

LEGS: tuple[str, ...] = ("l", "r")
PRETENSION_N = 1.0
"""Least tendon tension (N) the map asks for: a taut tendon, ~1 % of the tensions of a swing."""
_FD_STEP_S = 1e-6  # time step (s) of the finite difference for the excursion's acceleration
_AIR_Z_M = 10.0  # carriage z (m) that keeps the feet clear of any ground

_CACHE_DIR_OUTSIDE = numba.config.CACHE_DIR
numba.config.CACHE_DIR = kernel_cache_dir(__file__)


@njit(cache=True, error_model="numpy")
def output_torque(voltage: float, tension: float, excursion: float, rate: float,
                  p: np.ndarray) -> float:
    """The tendon-motor law's output torque (N m) at supply ``voltage`` (V) while the motor
    holds ``tension`` (N) on a tendon whose path is at ``excursion`` (m) and shortens at
    ``rate`` (m/s), the spool following the path (steady stretch T/k, ``r_s omega = rate``; the
    gearhead slides at its breakaway torque against the motion, holds at rest with none).
    ``p`` from ``pack_parameters``."""
    rs, k = p[P_RS], p[P_K]
    omega = rate / rs
    theta = (excursion + p[P_SLACK] + tension / k) / rs
    stick = 0.0 if omega == 0.0 else -math.copysign(p[P_TC], omega)
    return tendon_motor(voltage, theta, omega, excursion, rate, 0.0, False, stick, p[P_VF],
                        p[P_BRAKE], p[P_R], 1.0, p[P_KT], p[P_I0], p[P_BV], p[P_WF], p[P_N],
                        p[P_ETA], p[P_ETAB], p[P_PSW], rs, k, 0.0, p[P_SLACK])[0]


@njit(cache=True, error_model="numpy")
def held_tension(voltage: float, excursion: float, rate: float, torque: float,
                 p: np.ndarray) -> float:
    """Tension (N, >= 0) a motor at ``voltage`` holds while its output delivers ``torque``
    (N m) on the path of :func:`output_torque`: the law's torque is linear in the tension."""
    rs = p[P_RS]
    unloaded = output_torque(voltage, 0.0, excursion, rate, p)
    return max(0.0, (unloaded - torque) / rs)


@njit(cache=True, error_model="numpy")
def motor_voltage(tension: float, excursion: float, rate: float, torque: float,
                  p: np.ndarray) -> float:
    """Supply voltage (V, within [0, V_full]) at which the motor holds ``tension`` (N) while
    its output delivers ``torque`` (N m: the rotor's inertia torque) on the path of
    :func:`output_torque`. Bisection on the law's output torque, which rises with the voltage;
    a tension out of reach gives the end of the range."""
    lo, hi = 0.0, p[P_VF]
    for _ in range(60):
        v = 0.5 * (lo + hi)
        if output_torque(v, tension, excursion, rate, p) < torque:
            lo = v
        else:
            hi = v
    return 0.5 * (lo + hi)


numba.config.CACHE_DIR = _CACHE_DIR_OUTSIDE


class PlantInverseMap:
    """Model-based inverse map of one leg: ``evaluate(x)`` for x = (q_hip, q_knee, dq_hip,
    dq_knee, ddq_hip, ddq_knee) (rad, rad/s, rad/s^2) returns the three PWM (0..max_count)
    that drive the plant's leg along x in the air, hip still, by the plant's own equations.

    Tensions: of all T with ``A T = tau`` (3 tendons, 2 joints: a line ``T_p + s n``, T_p the
    minimum-norm solution, n the null direction of A) the minimum-norm one with every tension
    at or above its floor: ``pretension_n``, or the tension the motor holds at PWM 0 if that is
    more (a back-driven braking motor pulls by its back-EMF; no PWM pulls less), so the
    co-contraction takes up what PWM 0 cannot give back; if the routing cannot pull both ways
    (no such T) the nearest tensions on the line are clipped to the floors."""

    def __init__(self, params: BipedParameters | ParameterSet | str | Path, leg: str,
                 pretension_n: float = PRETENSION_N) -> None:
        if leg not in LEGS:
            raise InputError(f"perfect map: leg must be one of {LEGS}, got {leg!r}")
        if not math.isfinite(pretension_n) or pretension_n < 0.0:
            raise InputError(f"perfect map: pretension_n must be >= 0 N, got {pretension_n}")
        p = params if isinstance(params, BipedParameters) else load_biped_parameters(params)
        if p.tendon_stiffness <= 0.0:
            raise InputError("perfect map: tendon.stiffness must be > 0 N/m to hold a tension")
        self.params, self.leg, self.pretension_n = p, leg, float(pretension_n)
        self._index = LEGS.index(leg)
        self._inertia = pack_inertia(p, split=False)
        self._ctx = make_context(p, split=True)
        self._law = np.ascontiguousarray(self._ctx[C_PARAMS:C_PARAMS + P_SIZE])
        self._y = np.zeros(2 * N_COORDINATES)
        self._y[Q_Z] = _AIR_Z_M
        self._volts_per_count = p.pwm_max_voltage / p.pwm_max_count

    def evaluate(self, x: np.ndarray) -> np.ndarray:
        """PWM (3,) for one kinematics sample (6 floats), clipped to 0..max_count."""
        volts = self.voltages(x)
        return np.clip(volts / self._volts_per_count, 0.0, self.params.pwm_max_count)

    def voltages(self, x: np.ndarray) -> np.ndarray:
        """Motor voltages (3,) V for one kinematics sample."""
        tensions, exc, rate, inertia = self._solve(x)
        return np.array([motor_voltage(tensions[m], exc[m], rate[m], inertia[m], self._law)
                         for m in range(3)])

    def tensions(self, x: np.ndarray) -> np.ndarray:
        """Tendon tensions (3,) N that give the leg the kinematics x (hip still, in the air)."""
        return self._solve(x)[0]

    def _solve(self, x: np.ndarray) -> tuple[np.ndarray, ...]:
        """Tensions (3,) N, tendon path excursions (3,) m, their rates (3,) m/s and the motors'
        inertia torques (3,) N m for the kinematics x."""
        q, dq = (float(x[0]), float(x[1])), (float(x[2]), float(x[3]))
        ddq = (float(x[4]), float(x[5]))
        tau = np.array(leg_joint_torques(*q, *dq, *ddq, self._inertia))
        passive = self._joint_forces(q, dq, np.zeros(3))
        arms = np.column_stack([self._joint_forces(q, dq, e) - passive for e in np.eye(3)])
        exc, rate = self._path(q, dq)
        q_ahead = (q[0] + _FD_STEP_S * dq[0], q[1] + _FD_STEP_S * dq[1])
        dq_ahead = (dq[0] + _FD_STEP_S * ddq[0], dq[1] + _FD_STEP_S * ddq[1])
        rate_ahead = self._path(q_ahead, dq_ahead)[1]
        p = self.params
        inertia = p.reflected_inertia / p.spool_radius * (rate_ahead - rate) / _FD_STEP_S
        floor = np.array([max(self.pretension_n, held_tension(0.0, exc[m], rate[m], inertia[m],
                                                              self._law)) for m in range(3)])
        return _allocate(arms, tau - passive, floor), exc, rate, inertia

    def _joint_forces(self, q: tuple, dq: tuple, tensions: np.ndarray) -> np.ndarray:
        """The force law's (hip, knee) torques (N m) of this leg at (q, dq) under ``tensions``."""
        self._set_state(q, dq)
        a = C_INPUTS + 3 * self._index
        self._ctx[C_INPUTS:C_INPUTS + 6] = 0.0
        self._ctx[a:a + 3] = tensions
        evaluate(self._y, self._ctx)
        j = C_FORCES + Q_JOINTS + 2 * self._index
        return self._ctx[j:j + 2].copy()

    def _path(self, q: tuple, dq: tuple) -> tuple[np.ndarray, np.ndarray]:
        """Tendon path excursions (3,) m and their rates (3,) m/s from the force law."""
        self._set_state(q, dq)
        evaluate(self._y, self._ctx)
        m = 3 * self._index
        return (self._ctx[C_AUX + A_EXCURSION + m:C_AUX + A_EXCURSION + m + 3].copy(),
                self._ctx[C_AUX + A_EXCURSION_RATE + m:C_AUX + A_EXCURSION_RATE + m + 3].copy())

    def _set_state(self, q: tuple, dq: tuple) -> None:
        j = Q_JOINTS + 2 * self._index
        self._y[j], self._y[j + 1] = q
        self._y[N_COORDINATES + j], self._y[N_COORDINATES + j + 1] = dq


def _allocate(arms: np.ndarray, tau: np.ndarray, floor: np.ndarray) -> np.ndarray:
    """Minimum-norm tensions T >= floor (3,) N with ``arms @ T = tau`` (arms (2, 3), tau (2,)
    N m); without such T the nearest on the line, clipped to the floor."""
    base = np.linalg.pinv(arms) @ tau
    null = np.cross(arms[0], arms[1])
    null /= np.linalg.norm(null)
    lo, hi = -math.inf, math.inf
    for b, n, f in zip(base, null, floor, strict=True):
        if n > 1e-12:
            lo = max(lo, (f - b) / n)
        elif n < -1e-12:
            hi = min(hi, (f - b) / n)
        elif b < f:
            lo, hi = math.inf, -math.inf
    if lo <= hi:
        return base + min(max(0.0, lo), hi) * null
    return np.maximum(base + 0.5 * (lo + hi) * null if math.isfinite(lo + hi) else base, floor)
