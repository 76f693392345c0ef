"""The tendon-motor law, written once: DC motor on a PWM driver, gearhead, spool, slack-able tendon.

Compiled scalar functions (numba, inlined into their callers) that the plant's force law
(``models/biped_forces.py``, both plant backends) and the tendon-motor unit's kernel
(``models/tendon_motor_kernel.py``) call; the CasADi expressions of the unit
(``models/tendon_motor.py``, for native FMUs) are held to them by a test on random states.

Equations (SI; motor quantities at the motor shaft, mechanical ones at the gearhead output,
``w_m = N omega``):

- driver: the duty ``d = V / V_full``; at PWM off the bridge either brakes (terminals shorted:
  the back-EMF drives a current) or coasts (terminals open: no current), so the winding sees
  the drive ``u = V - k_t w_m`` (brake) or ``u = d (V_full - k_t w_m)`` (coast);
  ``i = u / R`` (quasi-static) or ``L di/dt = u - R i``;
- motor torque after the motor's own friction:
  ``tau_m = k_t i - k_t i_0 tanh(w_m / w_f) - b_v w_m``;
- gearhead: driving (power ``P = tau_m w_m > 0``) it delivers ``eta_f N tau_m``; back-driven
  (``P < 0``) the load must overcome ``N tau_m / eta_b``; the gain switches smoothly,
  ``g = (eta_f + 1/eta_b)/2 - (1/eta_b - eta_f)/2 tanh(P / P_s)``, so the right-hand side stays
  smooth for the fixed-step RK4/RK44 (a sign switch would cost them their order at every
  reversal). At standstill a loaded gear can hold anything in ``[eta_f, 1/eta_b] N tau_m``; the
  switch takes the middle. Its Coulomb friction with stick is the elasto-plastic torque of
  :func:`stick_friction`, an input here (its anchor is a state of the caller);
- output: ``torque = g N tau_m + tau_stick - r_s T`` acts on the gearhead-output coordinate,
  whose inertia is ``J_r N^2``;
- tendon: stretch ``s = r_s theta - e - slack``, ``T = max(0, k s + c ds/dt)`` while ``s > 0``,
  else 0 (slack, never pushes).
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, error_model="numpy", inline="always")
def smooth_sign(x: float) -> float:
    """tanh(x), the smooth sign of the regularised friction and gear switches, from one exp:
    libm's tanh costs about 2.3x as much and these run ~17 times per force evaluation; the two
    agree within 3e-16 absolute (tests/models/test_tendon_motor_law.py)."""
    t = math.exp(-2.0 * abs(x))
    return math.copysign((1.0 - t) / (1.0 + t), x)


@njit(cache=True, error_model="numpy", inline="always")
def tendon_tension(stretch: float, rate: float, k: float, c: float) -> float:
    """Slack-able tendon: k s + c ds while stretched, clipped at zero; never pushes (N)."""
    if stretch <= 0.0:
        return 0.0
    t = k * stretch + c * rate
    return t if t > 0.0 else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def winding_drive(voltage: float, v_full: float, brake: float, emf: float) -> float:
    """Voltage (V) that drives the winding's current: V - emf when the driver brakes at PWM off
    (``brake`` 1), duty (V_full - emf) when it coasts (``brake`` 0)."""
    return brake * (voltage - emf) + (1.0 - brake) * (voltage / v_full) * (v_full - emf)


@njit(cache=True, error_model="numpy", inline="always")
def gear_gain(tau_m: float, motor_omega: float, eta_f: float, eta_b: float,
              switch_power: float) -> float:
    """Output torque per N tau_m: eta_f driving, 1/eta_b back-driven, switched smoothly on the
    sign of the motor's power over ``switch_power`` (W)."""
    back = 1.0 / eta_b
    return 0.5 * (eta_f + back) - 0.5 * (back - eta_f) * smooth_sign(
        tau_m * motor_omega / switch_power)


@njit(cache=True, error_model="numpy", inline="always")
def stick_friction(angle: float, rate: float, anchor: float, limit: float, stiffness: float,
                   damping: float) -> float:
    """Elasto-plastic Coulomb friction: a bristle spring from ``anchor`` with damping, clipped to
    +-``limit``; with the anchor moved between integration steps (:func:`moved_anchor`) it holds
    a load below the limit and slides at the limit above it."""
    f = -stiffness * (angle - anchor) - damping * rate
    if f > limit:
        return limit
    if f < -limit:
        return -limit
    return f


@njit(cache=True, error_model="numpy", inline="always")
def moved_anchor(angle: float, anchor: float, limit: float, stiffness: float,
                 reset: bool) -> float:
    """The anchor at the start of an integration step: it stays while the spring holds and is
    dragged so that the spring force is the limit while sliding; at ``angle`` on a reset or
    without a spring."""
    if reset or stiffness <= 0.0:
        return angle
    reach = limit / stiffness
    if angle - anchor > reach:
        return angle - reach
    if angle - anchor < -reach:
        return angle + reach
    return anchor


@njit(cache=True, error_model="numpy", inline="always")
def tendon_motor(voltage: float, theta: float, omega: float, excursion: float, rate: float,
                 current_state: float, has_inductance: bool, stick: float, v_full: float,
                 brake: float, res: float, ind: float, kt: float, i0: float, bv: float,
                 wf: float, n: float, eta_f: float, eta_b: float, switch_power: float,
                 rs: float, k: float, c: float, slack: float) -> tuple:
    """(output torque N m, dcurrent/dt A/s, tension N, current A) of one tendon motor at
    spool angle ``theta`` (rad) and speed ``omega`` (rad/s) at the gearhead output, supply
    ``voltage`` (V), tendon path ``excursion`` (m) shortening at ``rate`` (m/s) and gearhead
    stick torque ``stick`` (N m); the current is the state ``current_state`` with inductance,
    algebraic without (then dcurrent is 0). Parameters as in the module docstring."""
    motor_omega = n * omega
    drive = winding_drive(voltage, v_full, brake, kt * motor_omega)
    current = current_state if has_inductance else drive / res
    dcurrent = (drive - res * current) / ind if has_inductance else 0.0
    tension = tendon_tension(rs * theta - excursion - slack, rs * omega - rate, k, c)
    tau_m = kt * current - kt * i0 * smooth_sign(motor_omega / wf) - bv * motor_omega
    gain = gear_gain(tau_m, motor_omega, eta_f, eta_b, switch_power)
    return gain * n * tau_m + stick - rs * tension, dcurrent, tension, current
