"""Compiled (numba) RK4 of several tendon-motor units: the integrator of ``TendonMotorUnit``.

Each unit evaluates the one tendon-motor law (:func:`models.tendon_motor_law.tendon_motor`,
which the plant's force law calls too), without gearhead stick: the unit carries no stick
anchor. A CasADi call costs ~50-300 us here for a few hundred flops; this kernel costs a few us.
Parameter vector order: ``models.tendon_motor.PARAMETER_NAMES``.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit

from models.biped_forces import kernel_cache_dir
from models.tendon_motor_law import tendon_motor

# inlines the law: cached by the hash of the law's file and this one (see kernel_cache_dir)
_CACHE_DIR_OUTSIDE = numba.config.CACHE_DIR
numba.config.CACHE_DIR = kernel_cache_dir(__file__)


@njit(cache=True, error_model="numpy")
def motor(theta: float, omega: float, current_state: float, pwm: float, exc: float, rate: float,
          p: np.ndarray, has_l: bool) -> tuple[float, float, float, float, float]:
    """(dtheta, domega, dcurrent, tension, current) of one unit; ``dcurrent`` is 0 without L."""
    pwm_max, v_max, res, ind, kt, jr = p[0], p[1], p[2], p[3], p[4], p[5]
    i0, bv, wf, n, eta, rs, k, c, slack = p[6], p[7], p[8], p[9], p[10], p[11], p[12], p[13], p[14]
    eta_b, switch_power, brake = p[15], p[16], p[17]
    voltage = v_max * min(max(pwm, 0.0), pwm_max) / pwm_max
    torque, dcurrent, tension, current = tendon_motor(
        voltage, theta, omega, exc, rate, current_state, has_l, 0.0, v_max, brake, res, ind, kt,
        i0, bv, wf, n, eta, eta_b, switch_power, rs, k, c, slack)
    return omega, torque / (n * n * jr), dcurrent, tension, current


@njit(cache=True, error_model="numpy")
def rk4(x: np.ndarray, pwm: np.ndarray, exc: np.ndarray, rate: np.ndarray, p: np.ndarray,
        h: float, substeps: int) -> np.ndarray:
    """States (nx, m) after ``h`` s of ``substeps`` RK4 sub-steps; excursion ``exc + rate t``."""
    has_l = x.shape[0] == 3
    out = x.copy()
    hs = h / substeps
    for j in range(x.shape[1]):
        th, om = x[0, j], x[1, j]
        cu = x[2, j] if has_l else 0.0
        e, de, u = exc[j], rate[j], pwm[j]
        for _ in range(substeps):
            em = e + de * hs / 2
            a1, b1, c1, _t, _i = motor(th, om, cu, u, e, de, p, has_l)
            a2, b2, c2, _t, _i = motor(th + hs / 2 * a1, om + hs / 2 * b1, cu + hs / 2 * c1,
                                       u, em, de, p, has_l)
            a3, b3, c3, _t, _i = motor(th + hs / 2 * a2, om + hs / 2 * b2, cu + hs / 2 * c2,
                                       u, em, de, p, has_l)
            a4, b4, c4, _t, _i = motor(th + hs * a3, om + hs * b3, cu + hs * c3,
                                       u, e + de * hs, de, p, has_l)
            th = th + hs / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
            om = om + hs / 6 * (b1 + 2 * b2 + 2 * b3 + b4)
            if has_l:
                cu = cu + hs / 6 * (c1 + 2 * c2 + 2 * c3 + c4)
            e = e + de * hs
        out[0, j], out[1, j] = th, om
        if has_l:
            out[2, j] = cu
    return out


@njit(cache=True, error_model="numpy")
def derivatives(x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """(nx, m) state derivatives of units x (nx, m) under inputs u (3, m): pwm, e, de/dt."""
    has_l = x.shape[0] == 3
    dx = np.empty_like(x)
    for j in range(x.shape[1]):
        cu = x[2, j] if has_l else 0.0
        a, b, c, _t, _i = motor(x[0, j], x[1, j], cu, u[0, j], u[1, j], u[2, j], p, has_l)
        dx[0, j], dx[1, j] = a, b
        if has_l:
            dx[2, j] = c
    return dx


@njit(cache=True, error_model="numpy")
def outputs(x: np.ndarray, pwm: np.ndarray, exc: np.ndarray, rate: np.ndarray,
            p: np.ndarray) -> np.ndarray:
    """(3, m): tension (N), current (A), speed at the gearhead output (rad/s)."""
    has_l = x.shape[0] == 3
    y = np.empty((3, x.shape[1]))
    for j in range(x.shape[1]):
        cu = x[2, j] if has_l else 0.0
        _a, _b, _c, tension, current = motor(x[0, j], x[1, j], cu, pwm[j], exc[j], rate[j], p,
                                             has_l)
        y[0, j], y[1, j], y[2, j] = tension, current, x[1, j]
    return y


numba.config.CACHE_DIR = _CACHE_DIR_OUTSIDE
