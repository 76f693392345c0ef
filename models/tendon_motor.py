"""One tendon-motor unit (DC motor on a PWM driver + gearhead + spool + slack-able tendon).

The law is written once, in :mod:`models.tendon_motor_law` (compiled, shared with the plant's
force law); the unit :class:`TendonMotorUnit` integrates six of them (M1..M3 of both legs) with
fixed-step RK4 through :mod:`models.tendon_motor_kernel`. For native FMUs the same law exists as
CasADi SX expressions (:func:`tendon_motor_dae`, :func:`fill_dae_builder`), held to the compiled
law on random states by tests/models/test_tendon_motor.py.

The unit's supply ``V = V_max * clip(pwm, 0, pwm_max) / pwm_max`` (duty ``pwm / pwm_max``) feeds
the law with ``V_full = V_max``; its mechanics at the gearhead output are
``N^2 J_r domega/dt = torque``, ``dtheta/dt = omega`` with the law's output torque, which includes
the gearhead's elasto-plastic stick: a bristle of stiffness ``k_b`` and damping ``d_b`` from an
anchor angle, clipped to the breakaway torque ``tau_c``. The anchor is a state of its own,
constant within an RK4 sub-step and moved at the start of each
(:func:`models.tendon_motor_law.moved_anchor`), as the plant moves it at the start of each of its
RK44 steps; it starts at the spool angle (an unstressed stick). Within one step the excursion
input is extrapolated with its rate, ``e(t0 + tau) = e + de/dt tau``, so the stretch rate seen by
the damper equals the rate the plant reports.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from cosim.errors import InputError, StepError
from cosim.parameters import ParameterSet, load_parameters
from models import PAPER_BIPED
from models import tendon_motor_kernel as kernel
from models.input_following import InputFollowingUnit
from models.motor_parameters import DriveParameters

LEGS: tuple[str, ...] = ("l", "r")
MOTORS: tuple[str, ...] = ("1", "2", "3")
CHANNELS: tuple[str, ...] = tuple(f"{leg}{m}" for leg in LEGS for m in MOTORS)

@dataclass(frozen=True)
class MotorParameters:
    """Parameters of one tendon-motor unit, SI. Field order is the order of the ``p`` vector."""

    pwm_max: float = 255.0  # 1
    supply_voltage: float = 24.0  # V
    terminal_resistance: float = 10.0  # Ohm
    terminal_inductance: float = 0.0  # H; 0 -> algebraic current
    torque_constant: float = 0.0245  # N*m/A
    rotor_inertia: float = 8.0e-8  # kg*m^2, at the motor shaft
    no_load_current: float = 0.02  # A
    viscous_friction: float = 1.0e-7  # N*m*s/rad, at the motor shaft
    friction_velocity: float = 10.0  # rad/s, at the motor shaft
    gear_ratio: float = 21.0  # 1
    gear_efficiency: float = 0.75  # 1
    spool_radius: float = 0.008  # m
    tendon_stiffness: float = 20000.0  # N/m
    tendon_damping: float = 20.0  # N*s/m
    tendon_slack: float = 0.0  # m
    gear_efficiency_back: float = 0.667  # 1, back-driven
    efficiency_switch_power: float = 1.0  # W
    brake: float = 1.0  # 1: the driver shorts the winding at PWM off, 0: it leaves it open
    gear_coulomb_torque: float = 0.005  # N*m, breakaway torque of the gearhead's stick; 0: none
    gear_stick_stiffness: float = 50.0  # N*m/rad, the stick's bristle
    gear_stick_damping: float = 0.025  # N*m*s/rad, the stick's bristle

    @classmethod
    def from_parameter_set(cls, params: ParameterSet | str | Path = PAPER_BIPED,
                           inductive: bool = False) -> MotorParameters:
        """Read the drive (:class:`models.motor_parameters.DriveParameters`, checked there) and
        the tendon keys of a parameter file.

        ``inductive=False`` (the plant's choice) drops the inductance: the current is quasi-static.
        """
        ps = params if isinstance(params, ParameterSet) else load_parameters(params)
        d = DriveParameters.from_parameter_set(ps)
        return cls(
            pwm_max=d.pwm_max_count, supply_voltage=d.pwm_max_voltage,
            terminal_resistance=d.terminal_resistance,
            terminal_inductance=d.terminal_inductance if inductive else 0.0,
            torque_constant=d.torque_constant, rotor_inertia=d.rotor_inertia,
            no_load_current=d.no_load_current, viscous_friction=d.viscous_friction,
            friction_velocity=d.friction_velocity, gear_ratio=d.gear_ratio,
            gear_efficiency=d.gear_efficiency, spool_radius=d.spool_radius,
            tendon_stiffness=float(ps.require("tendon.stiffness", "N/m", minimum=0.0)),
            tendon_damping=float(ps.require("tendon.damping", "N*s/m", minimum=0.0)),
            tendon_slack=float(ps.require("tendon.slack", "m")),
            gear_efficiency_back=d.gear_efficiency_back,
            efficiency_switch_power=d.efficiency_switch_power, brake=d.brake,
            gear_coulomb_torque=float(ps.require("gearhead.coulomb_torque", "N*m", minimum=0.0)),
            gear_stick_stiffness=float(ps.require("gearhead.stick_stiffness", "N*m/rad",
                                                  minimum=0.0)),
            gear_stick_damping=float(ps.require("gearhead.stick_damping", "N*m*s/rad",
                                                minimum=0.0)),
        )

    def vector(self) -> np.ndarray:
        """The ``p`` vector in field order."""
        return np.array([getattr(self, n) for n in PARAMETER_NAMES], dtype=float)

    @property
    def has_inductance(self) -> bool:
        return self.terminal_inductance > 0.0

    @property
    def reflected_inertia(self) -> float:
        """Rotor inertia seen at the gearhead output, kg*m^2."""
        return self.gear_ratio**2 * self.rotor_inertia

    def max_stable_substep(self) -> float:
        """Half the fastest time constant of the unit's ODE (s): a safe RK4 sub-step."""
        n, r, kt = self.gear_ratio, self.spool_radius, self.torque_constant
        j = self.reflected_inertia
        gain = 1.0 / self.gear_efficiency_back  # the largest gearhead gain
        damping = gain * n**2 * (
            self.viscous_friction + kt * self.no_load_current / self.friction_velocity
        )
        if not self.has_inductance:
            damping += gain * n**2 * kt**2 / self.terminal_resistance
            stall = kt * self.supply_voltage / self.terminal_resistance  # motor torque, N m
            damping += (n * stall) ** 2 * 0.5 * (gain - self.gear_efficiency) / (
                self.efficiency_switch_power)
        damping += self.tendon_damping * r**2
        if self.gear_coulomb_torque > 0.0:
            damping += self.gear_stick_damping
        spring = self.tendon_stiffness * r**2
        if self.gear_coulomb_torque > 0.0:
            spring += self.gear_stick_stiffness
        taus = [j / damping, math.sqrt(j / max(spring, 1e-300))]
        if self.has_inductance:
            taus.append(self.terminal_inductance / self.terminal_resistance)
        return 0.5 * min(taus)


def _motor_parameters(params: MotorParameters | ParameterSet | str | Path,
                      inductive: bool) -> MotorParameters:
    if isinstance(params, MotorParameters):
        return params
    return MotorParameters.from_parameter_set(params, inductive)


PARAMETER_NAMES: tuple[str, ...] = tuple(f.name for f in fields(MotorParameters))
PARAMETER_UNITS: dict[str, str] = {
    "pwm_max": "1", "supply_voltage": "V", "terminal_resistance": "Ohm",
    "terminal_inductance": "H", "torque_constant": "N*m/A", "rotor_inertia": "kg*m^2",
    "no_load_current": "A", "viscous_friction": "N*m*s/rad", "friction_velocity": "rad/s",
    "gear_ratio": "1", "gear_efficiency": "1", "spool_radius": "m", "tendon_stiffness": "N/m",
    "tendon_damping": "N*s/m", "tendon_slack": "m", "gear_efficiency_back": "1",
    "efficiency_switch_power": "W", "brake": "1", "gear_coulomb_torque": "N*m",
    "gear_stick_stiffness": "N*m/rad", "gear_stick_damping": "N*m*s/rad",
}
INPUT_NAMES: tuple[str, ...] = ("pwm", "excursion", "excursion_rate")
INPUT_UNITS: tuple[str, ...] = ("1", "m", "m/s")
OUTPUT_NAMES: tuple[str, ...] = ("tension", "current", "motor_speed")
OUTPUT_UNITS: tuple[str, ...] = ("N", "A", "rad/s")


STATE_UNITS: dict[str, str] = {"theta": "rad", "omega": "rad/s", "anchor": "rad",
                               "current_state": "A"}


def _state_names(has_inductance: bool) -> tuple[str, ...]:
    """The unit's state rows (``models.tendon_motor_kernel.X_*``)."""
    base = ("theta", "omega", "anchor")
    return (*base, "current_state") if has_inductance else base


# -- the law as CasADi expressions (checked against models.tendon_motor_law) -----------------
class _Backend:
    """The few functions the expressions call, for CasADi symbols."""

    def __init__(self, fmin, fmax, tanh, where) -> None:
        self.fmin, self.fmax, self.tanh, self.where = fmin, fmax, tanh, where


def _casadi_smooth_sign(x: Any) -> Any:
    """:func:`models.tendon_motor_law.smooth_sign` in CasADi, operation for operation (tanh from
    one exp), so that the generated C gives the compiled law's numbers bit for bit."""
    t = ca.exp(-2.0 * ca.fabs(x))
    return ca.sign(x) * ((1.0 - t) / (1.0 + t))


_CASADI = _Backend(ca.fmin, ca.fmax, _casadi_smooth_sign, lambda c, a, b: ca.if_else(c, a, b))


def _equations(b: _Backend, x: Sequence[Any], u: Sequence[Any], p: Sequence[Any],
               has_inductance: bool) -> tuple[list[Any], list[Any]]:
    """(state derivatives, outputs [tension, current, motor_speed]) of one unit: the law of
    :func:`models.tendon_motor_law.tendon_motor` with the stick of
    :func:`models.tendon_motor_law.stick_friction`, in CasADi symbols (states as
    :func:`_state_names`; the anchor's derivative is 0)."""
    (pwm_max, v_max, res, ind, kt, jr, i0, bv, wf, n, eta, rs, k, c, slack, eta_b, p_s,
     brake, tc, kb, db) = p
    theta, omega, anchor = x[0], x[1], x[2]
    pwm, exc, exc_rate = u
    voltage = v_max * b.fmin(b.fmax(pwm, 0.0), pwm_max) / pwm_max
    motor_omega = n * omega
    emf = kt * motor_omega
    drive = brake * (voltage - emf) + (1.0 - brake) * (voltage / v_max) * (v_max - emf)
    current = x[3] if has_inductance else drive / res
    stretch = rs * theta - exc - slack
    stretch_rate = rs * omega - exc_rate
    tension = b.where(stretch > 0.0, b.fmax(k * stretch + c * stretch_rate, 0.0), 0.0)
    tau_m = kt * current - kt * i0 * b.tanh(motor_omega / wf) - bv * motor_omega
    back = 1.0 / eta_b
    gain = 0.5 * (eta + back) - 0.5 * (back - eta) * b.tanh(tau_m * motor_omega / p_s)
    stick = b.fmin(b.fmax(-kb * (theta - anchor) - db * omega, -tc), tc)
    domega = (gain * n * tau_m + stick - rs * tension) / (n * n * jr)
    dx = [omega, domega, 0.0]
    if has_inductance:
        dx.append((drive - res * current) / ind)
    return dx, [tension, current, omega]


def moved_anchor_expression(theta: Any, anchor: Any, limit: Any, stiffness: Any) -> Any:
    """:func:`models.tendon_motor_law.moved_anchor` (no reset) as a CasADi expression, branch
    for branch: the anchor at the start of a sub-step."""
    reach = limit / stiffness
    stretch = theta - anchor
    moved = ca.if_else(stretch > reach, theta - reach,
                       ca.if_else(stretch < -reach, theta + reach, anchor))
    return ca.if_else(stiffness <= 0.0, theta, moved)


def moved_state(x: Any, p: Any) -> Any:
    """One unit's state column ``x`` (CasADi) with its anchor moved
    (:func:`moved_anchor_expression`)."""
    tc, kb = p[PARAMETER_NAMES.index("gear_coulomb_torque")], \
        p[PARAMETER_NAMES.index("gear_stick_stiffness")]
    rows = ca.vertsplit(x)
    rows[2] = moved_anchor_expression(rows[0], rows[2], tc, kb)
    return ca.vertcat(*rows)


# -- CasADi ----------------------------------------------------------------------------------
def tendon_motor_dae(params: MotorParameters | ParameterSet | str | Path = PAPER_BIPED,
                     inductive: bool = False) -> dict[str, Any]:
    """The unit as CasADi SX expressions, for simulation and native FMU export.

    Keys: ``x, u, p`` (SX column vectors), ``ode`` (dx/dt), ``y`` = ``outputs``, ``x_names``,
    ``u_names``, ``p_names``, ``y_names``, ``x_units``, ``u_units``, ``p_units``, ``y_units``,
    ``x_start``, ``u_start``, ``p_values``, ``y_depends_on`` (direct feedthrough of each output),
    and the functions ``ode_fun(x,u,p)`` and ``output_fun(x,u,p)``. The state dimension depends on
    whether the inductance is positive (a structural choice fixed here: a parameter file is read
    with ``inductive``, a :class:`MotorParameters` is taken as it is).
    """
    mp = _motor_parameters(params, inductive)
    x_names = _state_names(mp.has_inductance)
    x = ca.SX.sym("x", len(x_names))
    u = ca.SX.sym("u", len(INPUT_NAMES))
    p = ca.SX.sym("p", len(PARAMETER_NAMES))
    dx, y = _equations(_CASADI, ca.vertsplit(x), ca.vertsplit(u), ca.vertsplit(p),
                       mp.has_inductance)
    ode, out = ca.vertcat(*dx), ca.vertcat(*y)
    x_units = tuple(STATE_UNITS[n] for n in x_names)
    return {
        "x": x, "u": u, "p": p, "ode": ode, "y": out, "outputs": out,
        "x_names": x_names, "u_names": INPUT_NAMES, "p_names": PARAMETER_NAMES,
        "y_names": OUTPUT_NAMES,
        "x_units": x_units, "u_units": INPUT_UNITS,
        "p_units": tuple(PARAMETER_UNITS[n] for n in PARAMETER_NAMES), "y_units": OUTPUT_UNITS,
        "x_start": np.zeros(len(x_names)), "u_start": np.zeros(len(INPUT_NAMES)),
        "p_values": mp.vector(),
        "y_depends_on": {
            "tension": ("excursion", "excursion_rate"),
            "current": () if mp.has_inductance else ("pwm",),
            "motor_speed": (),
        },
        "ode_fun": ca.Function("tendon_motor_ode", [x, u, p], [ode], ["x", "u", "p"], ["ode"]),
        "output_fun": ca.Function("tendon_motor_y", [x, u, p], [out], ["x", "u", "p"], ["y"]),
        "has_inductance": mp.has_inductance,
    }


def fill_dae_builder(builder: ca.DaeBuilder,
                     params: MotorParameters | ParameterSet | str | Path = PAPER_BIPED,
                     inductive: bool = False, with_units: bool = False) -> ca.DaeBuilder:
    """Declare the unit in a CasADi ``DaeBuilder`` (tunable parameters, inputs, states, outputs).

    Variables keep the names of :func:`tendon_motor_dae` (states ``theta``, ``omega``,
    ``anchor`` and, with inductance, ``current_state``), so an FMU exported from ``builder`` has
    the unit's interface. The anchor's moves between integration steps are no equation: an FMU
    exported from ``builder`` as it is keeps each anchor where it starts (``fmus.casadi_me``
    adds the moves as step events to the native tendon-motor FMU).
    ``with_units`` writes unit strings; CasADi 3.8's ``export_fmu`` then emits no
    ``<UnitDefinitions>``, which FMI checkers refuse, so it is off unless the exporter adds them.
    """
    dae = tendon_motor_dae(_motor_parameters(params, inductive))

    def opts(unit: str, **kw: Any) -> dict[str, Any]:
        return {**kw, "unit": unit} if with_units else kw

    p = [builder.add(n, "parameter", "tunable", opts(un, start=float(v)))
         for n, v, un in zip(dae["p_names"], dae["p_values"], dae["p_units"], strict=True)]
    u = [builder.add(n, "input", "continuous", opts(un, start=0.0))
         for n, un in zip(dae["u_names"], dae["u_units"], strict=True)]
    x = [builder.add(n, "local", "continuous", opts(un, start=0.0))
         for n, un in zip(dae["x_names"], dae["x_units"], strict=True)]
    y = [builder.add(n, "output", "continuous", opts(un))
         for n, un in zip(dae["y_names"], dae["y_units"], strict=True)]
    args = (ca.vertcat(*x), ca.vertcat(*u), ca.vertcat(*p))
    ode = dae["ode_fun"](*args)
    out = dae["output_fun"](*args)
    for i, xi in enumerate(x):
        builder.eq(builder.der(xi), ode[i])
    for i, yi in enumerate(y):
        builder.eq(yi, out[i])
    return builder


def _rk4_substep_function(has_inductance: bool) -> ca.Function:
    """One RK4 sub-step of one unit: (x, [pwm, e, de/dt], p, h) -> (x_next, e_next); the
    anchor is moved first and held through the sub-step, as in the compiled kernel."""
    nx = len(_state_names(has_inductance))
    x = ca.SX.sym("x", nx)
    u = ca.SX.sym("u", 3)
    p = ca.SX.sym("p", len(PARAMETER_NAMES))
    h = ca.SX.sym("h")
    pv = ca.vertsplit(p)

    def f(xs, exc):
        dx, _ = _equations(_CASADI, ca.vertsplit(xs), [u[0], exc, u[2]], pv, has_inductance)
        return ca.vertcat(*dx)

    e0, rate = u[1], u[2]
    x0 = moved_state(x, p)
    k1 = f(x0, e0)
    k2 = f(x0 + h / 2 * k1, e0 + rate * h / 2)
    k3 = f(x0 + h / 2 * k2, e0 + rate * h / 2)
    k4 = f(x0 + h * k3, e0 + rate * h)
    x_next = x0 + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("rk4_sub", [ca.vertcat(x, e0), u[0], rate, p, h],
                       [ca.vertcat(x_next, e0 + rate * h)])


def rk4_step_function(has_inductance: bool, substeps: int, count: int = 6) -> ca.Function:
    """``count`` units advanced by ``substeps`` RK4 sub-steps of ``h/substeps`` in one call.

    Signature ``(x (nx, count), pwm (1, count), e (1, count), de (1, count), p (np, 1), h)
    -> x_next (nx, count)``; the excursion follows ``e + de * t`` during the step.
    """
    nx = len(_state_names(has_inductance))
    sub = _rk4_substep_function(has_inductance).map(count)
    xe = ca.MX.sym("xe", nx + 1, count)
    pwm, e, de = (ca.MX.sym(n, 1, count) for n in ("pwm", "e", "de"))
    p = ca.MX.sym("p", len(PARAMETER_NAMES))
    h = ca.MX.sym("h")
    one = ca.Function("one", [xe, pwm, de, p, h],
                      [sub(xe, pwm, de, ca.repmat(p, 1, count), h / substeps)])
    X = ca.MX.sym("x", nx, count)
    traj = one.mapaccum("acc", substeps)(ca.vertcat(X, e), pwm, de, p, h)
    x_next = traj[:nx, (substeps - 1) * count:]
    return ca.Function("tendon_motor_rk4", [X, pwm, e, de, p, h], [x_next],
                       ["x", "pwm", "e", "de", "p", "h"], ["x_next"])


@functools.lru_cache(maxsize=32)
def _packed_step_function(has_inductance: bool, substeps: int, count: int) -> ca.Function:
    """:func:`rk4_step_function` with all arguments packed in one vector (one conversion/call)."""
    return _packed(rk4_step_function(has_inductance, substeps, count))


def _packed(fun: ca.Function) -> ca.Function:
    """``fun`` taking the column-major concatenation of its inputs as one vector."""
    sizes = [fun.numel_in(i) for i in range(fun.n_in())]
    v = ca.MX.sym("v", sum(sizes))
    parts = ca.vertsplit(v, list(np.cumsum([0, *sizes])))
    args = [ca.reshape(part, fun.size_in(i)) for i, part in enumerate(parts)]
    return ca.Function(f"{fun.name()}_packed", [v], [ca.vec(fun(*args))])


# -- reference: the compiled law, one unit per column ----------------------------------------
def rhs_reference(x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """dx/dt of one unit (x (nx,), u (3,)) or of many (x (nx, m), u (3, m)); p (np,)."""
    return _columns(kernel.derivatives, x, u, p)


def outputs_reference(x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """[tension, current, motor_speed] of one unit or of many (same shapes as rhs_reference)."""
    xs = np.atleast_2d(np.asarray(x, float).T).T
    us = np.atleast_2d(np.asarray(u, float).T).T
    y = kernel.outputs(np.ascontiguousarray(xs), *(np.ascontiguousarray(r) for r in us),
                       np.asarray(p, float))
    return y if np.ndim(x) == 2 else y[:, 0]


def _columns(fun, x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    xs = np.ascontiguousarray(np.atleast_2d(np.asarray(x, float).T).T)
    us = np.ascontiguousarray(np.atleast_2d(np.asarray(u, float).T).T)
    out = fun(xs, us, np.asarray(p, float))
    return out if np.ndim(x) == 2 else out[:, 0]


def _columns_of(fun, x: np.ndarray, p: np.ndarray, *args: Any) -> np.ndarray:
    xs = np.ascontiguousarray(np.atleast_2d(np.asarray(x, float).T).T)
    out = fun(xs, np.asarray(p, float), *args)
    return out if np.ndim(x) == 2 else out[:, 0]


def rk4_reference(x: np.ndarray, u: np.ndarray, p: np.ndarray, h: float,
                  substeps: int) -> np.ndarray:
    """Reference RK4 over one step ``h`` with ``substeps`` sub-steps (excursion extrapolated,
    anchors moved at the start of each), written in Python over :func:`rhs_reference`."""
    hs = h / substeps
    x = np.array(x, dtype=float)
    pwm, e, de = (np.asarray(v, dtype=float) for v in u)
    for _ in range(substeps):
        x = _columns_of(kernel.move_anchors, x, p, False)
        k1 = rhs_reference(x, np.array([pwm, e, de]), p)
        k2 = rhs_reference(x + hs / 2 * k1, np.array([pwm, e + de * hs / 2, de]), p)
        k3 = rhs_reference(x + hs / 2 * k2, np.array([pwm, e + de * hs / 2, de]), p)
        k4 = rhs_reference(x + hs * k3, np.array([pwm, e + de * hs, de]), p)
        x = x + hs / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        e = e + de * hs
    return x


# -- the unit ---------------------------------------------------------------------------------
_EXPOSED = ("tendon_stiffness", "tendon_damping", "tendon_slack", "spool_radius",
            "gear_ratio", "gear_efficiency", "terminal_resistance", "terminal_inductance",
            "torque_constant", "rotor_inertia", "no_load_current", "viscous_friction",
            "friction_velocity", "supply_voltage", "gear_efficiency_back",
            "efficiency_switch_power", "brake", "gear_coulomb_torque", "gear_stick_stiffness",
            "gear_stick_damping")


class TendonMotorUnit(InputFollowingUnit):
    """Six tendon-motor units (``l1..l3``, ``r1..r3``) for split-mode coupling with the plant.

    Inputs ``pwm_<ch>`` (0..255, clipped), ``excursion_<ch>`` (m), ``excursion_rate_<ch>`` (m/s);
    outputs ``tension_<ch>`` (N), ``current_<ch>`` (A), ``motor_speed_<ch>`` (rad/s, gearhead
    output). Parameters: the motor/tendon parameters (shared by the six motors), ``substeps``
    (RK4 sub-steps per communication step; 0 picks the smallest count whose sub-step is below
    :meth:`MotorParameters.max_stable_substep`). Outputs follow the latest inputs (direct
    feedthrough of tension on excursion, of current on pwm without inductance). ``inductive``
    keeps the winding inductance (current becomes a state, sub-steps ~25 us); the default drops
    it like the plant does. An excursion held over several steps is extrapolated with its rate.
    ``backend="numba"`` integrates with the compiled kernel (:mod:`models.tendon_motor_kernel`),
    ``"casadi"`` with one CasADi function call per step (same equations, slower per call).
    """

    state_attributes = ("_x", "_input_age")

    def __init__(self, name: str = "tendons",
                 params: ParameterSet | str | Path = PAPER_BIPED, inductive: bool = False,
                 backend: str = "numba", **overrides: Any) -> None:
        if backend not in ("numba", "casadi"):
            raise InputError(f"backend must be 'numba' or 'casadi', got {backend!r}", unit=name)
        self.backend = backend
        self._motor = MotorParameters.from_parameter_set(params, inductive)
        self._x = np.zeros((len(_state_names(self._motor.has_inductance)), len(CHANNELS)))
        self._input_age = 0.0
        self._dirty = True
        super().__init__(name, **overrides)

    def declare(self) -> None:
        m = self._motor
        for key in _EXPOSED:
            self.parameter(key, getattr(m, key), unit=PARAMETER_UNITS[key],
                           description=f"{key} of every motor")
        self.parameter("substeps", 0, description="RK4 sub-steps per step (0: automatic)")
        self.parameter("start_taut", True,
                       description="motors start where each tendon is just taut at the initial "
                       "excursion (theta = (e + slack) / r_s), as in the plant")
        for ch in CHANNELS:
            self.input(f"pwm_{ch}", 0.0, unit="1", description=f"PWM of motor {ch}, 0..255")
            self.input(f"excursion_{ch}", 0.0, unit="m", description="tendon path excursion")
            self.input(f"excursion_rate_{ch}", 0.0, unit="m/s", description="excursion rate")
        l_free = m.has_inductance
        for ch in CHANNELS:
            self.output(f"tension_{ch}", 0.0, unit="N", description="tendon tension",
                        depends_on=(f"excursion_{ch}", f"excursion_rate_{ch}"))
            self.output(f"current_{ch}", 0.0, unit="A", description="motor current",
                        depends_on=() if l_free else (f"pwm_{ch}",))
            self.output(f"motor_speed_{ch}", 0.0, unit="rad/s",
                        description="speed at the gearhead output", depends_on=())
        self._vr_pwm = [self.vr(f"pwm_{ch}") for ch in CHANNELS]
        self._vr_exc = [self.vr(f"excursion_{ch}") for ch in CHANNELS]
        self._vr_rate = [self.vr(f"excursion_rate_{ch}") for ch in CHANNELS]
        self._aged_vrs = set(self._vr_exc) | set(self._vr_rate)
        self._vr_out = [[self.vr(f"{o}_{ch}") for ch in CHANNELS] for o in OUTPUT_NAMES]

    def input_rates(self) -> tuple[tuple[str, str], ...]:
        return tuple((f"excursion_{ch}", f"excursion_rate_{ch}") for ch in CHANNELS)

    # -- parameters and state ------------------------------------------------------------------
    def motor_parameters(self) -> MotorParameters:
        """The motor parameters with the unit's current parameter values."""
        values = {f.name: getattr(self._motor, f.name) for f in fields(MotorParameters)}
        values.update({k: float(self[k]) for k in _EXPOSED})
        return MotorParameters(**values)

    def initialize(self, start_time: float) -> None:
        mp = self.motor_parameters()
        if self["substeps"] < 0:
            raise InputError("must be >= 0", unit=self.name, variable="substeps", time=start_time)
        if mp.has_inductance != self._motor.has_inductance:
            raise InputError("cannot change between zero and positive after construction (it "
                             "changes the state vector); use TendonMotorUnit(inductive=...)",
                             unit=self.name, variable="terminal_inductance", time=start_time)
        self._p = mp.vector()
        self._mp = mp
        self._max_substep = mp.max_stable_substep()
        if self["start_taut"]:
            _, exc, _ = self._inputs()
            self._x[kernel.X_THETA] = (exc + mp.tendon_slack) / mp.spool_radius
        self._x = kernel.move_anchors(self._x, self._p, True)
        self._dirty = True
        self._refresh_outputs()

    def motor_states(self) -> np.ndarray:
        """States (theta rad, omega rad/s, anchor rad[, current A]) x 6 motors, a copy."""
        return self._x.copy()

    def substeps_for(self, step_size: float) -> int:
        """RK4 sub-steps used for a communication step of ``step_size`` seconds."""
        if self["substeps"] > 0:
            return int(self["substeps"])
        return max(1, math.ceil(step_size / self._max_substep - 1e-9))

    def _step_function(self, substeps: int) -> ca.Function:
        return _packed_step_function(self._mp.has_inductance, substeps, len(CHANNELS))

    # -- stepping ------------------------------------------------------------------------------
    def _inputs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        v = self.values
        return (np.array([v[i] for i in self._vr_pwm]), np.array([v[i] for i in self._vr_exc]),
                np.array([v[i] for i in self._vr_rate]))

    def step(self, current_time: float, step_size: float) -> None:
        pwm, exc, rate = self._inputs()
        exc = exc + rate * self._input_age
        n = self.substeps_for(step_size)
        if self.backend == "numba":
            x = kernel.rk4(self._x, pwm, exc, rate, self._p, float(step_size), n)
        else:
            packed = np.concatenate([self._x.ravel(order="F"), pwm, exc, rate, self._p,
                                     [step_size]])
            x = np.array(self._step_function(n)(packed), dtype=float)
            x = x.reshape(self._x.shape, order="F")
        if not np.all(np.isfinite(x)):
            bad = CHANNELS[int(np.nonzero(~np.all(np.isfinite(x), axis=0))[0][0])]
            raise StepError(f"non-finite motor state of motor {bad}", unit=self.name,
                            variable=f"tension_{bad}", time=current_time)
        self._x = x
        self._input_age += step_size
        self._dirty = True

    def _refresh_outputs(self) -> None:
        if not self._dirty:
            return
        pwm, exc, rate = self._inputs()
        exc = exc + rate * self._input_age
        if self.backend == "numba":
            y = kernel.outputs(self._x, pwm, exc, rate, self._p)
        else:
            y = outputs_reference(self._x, np.array([pwm, exc, rate]), self._p)
        for row, vrs in zip(y, self._vr_out, strict=True):
            for vr, value in zip(vrs, row, strict=True):
                self.values[vr] = float(value)
        self._dirty = False

    def _reset(self) -> None:
        super()._reset()
        self._x = np.zeros((len(_state_names(self._motor.has_inductance)), len(CHANNELS)))
        self._input_age = 0.0
        self._dirty = True
