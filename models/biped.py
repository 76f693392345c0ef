"""The biped plant as a unit: the Exudyn biped on its gantry with six tendon-motor units.

Model (sagittal plane, SI units; parameter keys of ``models/params/paper_biped.toml`` in brackets):

- Coordinates: carriage ``x`` (x slide) and ``z`` (z slide, hip height above the gantry support),
  hip and knee angle per leg (conventions at the top of the parameter file), and the gearhead-output
  angle ``theta_j`` of each motor j = l1 l2 l3 r1 r2 r3 (positive winds the tendon in).
- Carriage: x slide with bearing friction ``F = -F_c tanh(dx / v_x) - b_x dx`` [carriage.*]; the z
  slide rests on the gantry support from below, ``F = max(0, -k_g z (1 - a_g dz))`` while ``z < 0``
  (Hunt-Crossley, as the feet) [gantry.*], and above it feels nothing (``vertical_support =
  "from_below"``: the legs can lift the carriage) or the same law mirrored, ``-max(0, k_g z (1 +
  a_g dz))`` while ``z > 0`` (``"fixed"``: the hip is held at its height); a constant upward
  ``gantry.unloading_force`` (a counterweight) acts on it in both.
- Legs: thigh and shank as rigid links (mass, centre of mass, inertia [mass.*]) in an Exudyn
  kinematic tree; compliant joint stops beyond [joint_limits.*_min/_max]:
  ``tau = -max(0, k_l p (1 + a_l dp))`` with the penetration ``p = q - q_max > 0`` (mirrored at
  q_min), Hunt-Crossley as the feet: the damping grows from zero with p, so the torque does not
  jump when a joint enters its stop (a jump costs the fixed-step RK44 its order).
- Ball foot of radius r_f [geometry.foot_radius]: penetration ``d = z_ground + r_f - z_foot``;
  normal force ``F_n = max(0, k_c d (1 - a_c dz_foot))`` while ``d > 0`` (Hunt-Crossley: the
  damping grows from zero with d, so the force does not jump at touch-down); Coulomb friction
  regularised by a stick spring (elastic-plastic): ``F_t = clip(-k_s (u - a) - d_s v_t,
  -mu F_n, mu F_n)`` with u the slip coordinate of the contact point (foot centre x plus rolling,
  ``r_f (q_hip - q_knee)``), v_t its rate, and the anchor a moved between integration steps so
  that ``|k_s (u - a)| <= mu F_n`` (sliding drags it; out of contact a = u) [ground.*]. Unlike
  ``tanh(v/v_reg)`` its stiffness does not grow with F_n, so explicit RK44 stays stable.
- Motor j (Maxon DCX16S + 21:1 gearhead), the law of ``models/tendon_motor_law.py``:
  ``V = clip(pwm, 0, 255) / pwm.max_count * pwm.max_voltage``; the driver brakes or coasts at
  PWM off [pwm.decay_mode]; current quasi-static (inductance neglected: L/R = 50 us is far below
  the internal step); rotor torque ``tau_m = k_t i - k_t i0 tanh(N dtheta / w_f) - b_v N dtheta``;
  output ``J_r N^2 ddtheta = g N tau_m + tau_stick - r_s T`` with the gearhead gain g switching
  smoothly between eta_f (driving) and 1/eta_b (back-driven) and the gearhead's elasto-plastic
  Coulomb friction tau_stick (anchor moved between integration steps, like the feet's)
  [motor.*, gearhead.*, routing.spool_radius].
- Joints: viscous damping ``-b dq`` at hips and knees [joints.*].
- Tendon j on leg side: excursion ``e_j = R[m, :] . (q_hip, q_knee)`` (R = routing.moment_arms,
  m = motor index), stretch ``s = r_s theta - e - slack``,
  ``T = max(0, k s + c ds)`` while ``s > 0``, else 0 (never pushes) [tendon.*]; joint torques
  ``tau = R^T T``. Unpowered motors (pwm = 0, terminals driven at 0 V) are back-driven by T.
- Split mode: the motors and tendons live outside (``models/tendon_motor.py``); inputs are the
  tensions T_j (N, clipped at >= 0), outputs also ``excursion_j = e_j`` and its rate; the
  tension, current and motor-speed outputs are then the tendon-motor unit's.

Integration: Exudyn explicit RK44 at ``simulation.internal_step`` (chosen by the convergence check
of ``benchmarks/plant_rtf.py --convergence``), advanced one communication step per ``do_step``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from cosim.errors import InputError, ParameterFileError, StepError
from cosim.parameters import ParameterSet, load_parameters
from cosim.unit import Phase, PythonUnit
from cosim.variables import real
from models.biped_forces import (
    A_CURRENT,
    A_EXCURSION,
    A_EXCURSION_RATE,
    A_FOOT,
    A_NORMAL,
    A_TENSION,
    Q_JOINTS,
    Q_MOTORS,
    S_ACC,
    S_AUX,
    S_FEET_HIP,
    S_HIP,
    S_Q,
    S_QD,
)
from models.biped_params import BipedParameters, load_biped_parameters
from models.compiled_physics import CompiledPhysics
from models.exudyn_physics import ExudynPhysics
from models.leg import foot_position, inverse_kinematics
from models.plant_physics import PhysicsState, PlantPhysics, pose_coordinates

BACKENDS: dict[str, type[PlantPhysics]] = {"exudyn": ExudynPhysics, "compiled": CompiledPhysics}

MOTORS = ("l1", "l2", "l3", "r1", "r2", "r3")
LEGS = ("l", "r")
PWM_MAX = 255.0

# unit parameter -> BipedParameters field, unit
UNIT_PARAMETERS: dict[str, tuple[str, str]] = {
    "hip_height": ("hip_height", "m"),
    "ground_height": ("ground_height", "m"),
    "tendon_stiffness": ("tendon_stiffness", "N/m"),
    "tendon_damping": ("tendon_damping", "N*s/m"),
    "tendon_slack": ("tendon_slack", "m"),
    "contact_stiffness": ("contact_stiffness", "N/m"),
    "contact_dissipation": ("contact_dissipation", "s/m"),
    "friction_coefficient": ("friction_coefficient", "1"),
    "carriage_friction_force": ("carriage_friction_force", "N"),
    "pwm_max_voltage": ("pwm_max_voltage", "V"),
    "internal_step": ("internal_step", "s"),
}
FIXED_START_DEPTH_M = 1e-3
"""Deepest start of a foot in the ground under a fixed support (the carriage cannot be lifted
onto it): 1 mm is about twice the biped's weight on one foot at the default contact stiffness;
deeper, the penalty contact's force at the start launches the leg."""
START_ANGLES = ("start_q_hip_l", "start_q_knee_l", "start_q_hip_r", "start_q_knee_r")
START_POSES = ("angles", "feet_on_ground")
"""``start_pose``: the ``start_q_*`` angles, or knees flexed so that both feet rest on the
ground under the hip at the hip height (straight legs where the ground is out of reach)."""


def feet_on_ground_angles(params: BipedParameters) -> np.ndarray:
    """Start angles (hip, knee) of both legs, l then r (rad), that put each ball foot under the
    hip with its bottom on the ground at the hip height: the pose a fixed support can start
    from in ground contact. Straight legs (zeros) where the ground is beyond a straight leg."""
    foot_z = params.ground_height + params.foot_radius - params.hip_height  # hip frame, m
    if -foot_z >= params.leg.max_reach_m:
        return np.zeros(4)
    return np.tile(inverse_kinematics(params.leg, 0.0, foot_z)[0], 2)


def _start_lift(params: BipedParameters, angles: np.ndarray) -> float:
    """Carriage lift (m) that puts the lower foot of the start pose on the ground: where the
    legs reach below the ground the carriage starts resting on its feet, not on its support
    with the feet inside the ground (the penalty contact would launch it)."""
    foot_z = foot_position(params.leg, angles.reshape(2, 2))[:, 1]
    depth = params.ground_height + params.foot_radius - (params.hip_height + foot_z)
    return max(0.0, float(np.max(depth)))


class BipedPlant(PythonUnit):
    """The tendon-driven biped; ``mode="monolithic"`` (PWM in) or ``"split"`` (tensions in)."""

    def __init__(self, name: str = "plant", params: str | Path | ParameterSet | None = None,
                 mode: str = "monolithic", **parameter_overrides: Any) -> None:
        if mode not in ("monolithic", "split"):
            raise InputError(f"mode must be 'monolithic' or 'split', got {mode!r}", unit=name)
        from models.parameter_files import PAPER_BIPED

        source = PAPER_BIPED if params is None else params
        self._base = load_biped_parameters(
            source if isinstance(source, ParameterSet) else load_parameters(source))
        self.mode = mode
        self._physics: PlantPhysics | None = None
        self._layout: tuple[int, np.ndarray] | None = None
        super().__init__(name, **parameter_overrides)

    # -- declaration ------------------------------------------------------------------------
    def declare(self) -> None:
        for key, (field, unit) in UNIT_PARAMETERS.items():
            self.parameter(key, getattr(self._base, field), unit=unit,
                           description=f"overrides {field} of the parameter file")
        for key in START_ANGLES:
            self.parameter(key, 0.0, unit="rad", description="initial joint angle")
        self.parameter("start_pose", "angles", description="'angles' (the start_q_* angles) or "
                       "'feet_on_ground' (knees flexed, feet on the ground under the hip)")
        self.parameter("backend", "exudyn", description="'exudyn' (Exudyn RK44, the reference) "
                       "or 'compiled' (same model, compiled RK44; see models/compiled_physics.py)")
        if self.mode == "monolithic":
            for m in MOTORS:
                self.input(f"pwm_{m}", 0.0, unit="1", description="PWM 0..255 (clipped)")
        else:
            for m in MOTORS:
                self.input(f"tension_{m}", 0.0, unit="N", description="tendon tension (>= 0)")
        for leg in LEGS:
            for name, unit in (("q", "rad"), ("dq", "rad/s"), ("ddq", "rad/s^2")):
                for joint in ("hip", "knee"):
                    self.output(f"{name}_{joint}_{leg}", 0.0, unit=unit)
        for leg in LEGS:
            for name in ("foot_x", "foot_z", "foot_hx", "foot_hz"):
                self.output(f"{name}_{leg}", 0.0, unit="m")
        self.output("hip_x", 0.0, unit="m")
        self.output("hip_z", 0.0, unit="m")
        if self.mode == "monolithic":
            for m in MOTORS:
                self.output(f"tension_{m}", 0.0, unit="N")
            for m in MOTORS:
                self.output(f"current_{m}", 0.0, unit="A")
                self.output(f"motor_speed_{m}", 0.0, unit="rad/s", description="gearhead output")
        for leg in LEGS:
            self.output(f"contact_fn_{leg}", 0.0, unit="N")
        if self.mode == "split":
            for m in MOTORS:
                self.output(f"excursion_{m}", 0.0, unit="m")
                self.output(f"excursion_rate_{m}", 0.0, unit="m/s")
        self._input_vrs = [v.value_reference for v in self.inputs()]
        self._input_vr_set = frozenset(self._input_vrs)
        self._input_span = (self._input_vrs[0], self._input_vrs[-1] + 1)
        if self._input_vrs != list(range(*self._input_span)):
            raise InputError("the plant's inputs must have contiguous value references",
                             unit=self.name)

    # -- lifecycle --------------------------------------------------------------------------
    def _exit_initialization(self) -> None:
        changes = {field: self[key] for key, (field, _) in UNIT_PARAMETERS.items()}
        try:
            params = self._base.with_values(**changes)
        except ParameterFileError as exc:
            raise InputError(f"invalid parameter: {exc}", unit=self.name, time=self.time) from exc
        backend = BACKENDS.get(self["backend"])
        if backend is None:
            raise InputError(f"backend must be one of {sorted(BACKENDS)}, got {self['backend']!r}",
                             unit=self.name, variable="backend", time=self.time)
        self._physics = backend(params, split=self.mode == "split")
        self._physics.time = self.time
        self._physics.set_initial(self._start_coordinates(params))
        self._publish()

    def _start_coordinates(self, params: BipedParameters) -> np.ndarray:
        angles = self._start_angles(params)
        lift = _start_lift(params, angles)
        if params.vertical_support == "fixed":
            if lift > FIXED_START_DEPTH_M:
                raise InputError(
                    f"gantry.vertical_support = 'fixed' holds the hip at hip_height = "
                    f"{params.hip_height:g} m, where the start pose puts a foot {lift:.4g} m into "
                    "the ground; start with the feet on the ground (start_pose = "
                    "'feet_on_ground'; [tracking] start_pose in a config) or use "
                    "'from_below'", unit=self.name, variable="hip_height", time=self.time)
            lift = 0.0
        return pose_coordinates(params, angles.reshape(2, 2), lift,
                                taut_tendons=self.mode == "monolithic")

    def _start_angles(self, params: BipedParameters) -> np.ndarray:
        """The start pose's joint angles (rad): hip and knee of the left, then the right leg."""
        pose = self["start_pose"]
        if pose not in START_POSES:
            raise InputError(f"start_pose must be one of {list(START_POSES)}, got {pose!r}",
                             unit=self.name, variable="start_pose", time=self.time)
        angles = np.array([self[k] for k in START_ANGLES])
        if pose == "angles":
            return angles
        given = [k for k, a in zip(START_ANGLES, angles, strict=True) if a != 0.0]
        if given:
            raise InputError(f"start_pose = 'feet_on_ground' chooses the start angles itself; "
                             f"{', '.join(given)} cannot be set with it", unit=self.name,
                             variable=given[0], time=self.time)
        return feet_on_ground_angles(params)

    def _do_step(self, current_time: float, step_size: float) -> None:
        physics = self._require_physics()
        first, last = self._input_span  # inputs are declared contiguously
        physics.set_raw_inputs(self.values[first:last], *self._input_scaling(physics))
        try:
            physics.advance(step_size)
        except StepError as exc:
            raise StepError(exc.reason, unit=self.name, time=current_time) from exc
        self._publish()

    def run_open_loop(self, inputs: np.ndarray, step_size: float,
                      outputs: Sequence[str]) -> np.ndarray:
        """Advance one communication step of ``step_size`` (s) per row of ``inputs`` (steps x the
        plant's inputs in declaration order, PWM counts or N) and return the named outputs after
        every step (steps x outputs): the numbers ``set_real`` + ``do_step`` + ``get_real`` give
        step by step, at a fraction of their cost on the compiled backend, for an input schedule
        known in advance (a babble)."""
        self._require("run_open_loop", Phase.STEP)
        if not step_size > 0.0:
            raise StepError(f"step size must be > 0, got {step_size}", unit=self.name,
                            time=self.time)
        physics = self._require_physics()
        rows = np.asarray(inputs, dtype=float)
        first, last = self._input_span
        if rows.ndim != 2 or rows.shape[1] != last - first:
            raise InputError(f"inputs must be (steps, {last - first}), got {rows.shape}",
                             unit=self.name, time=self.time)
        if not np.isfinite(rows).all():
            k = int(np.argwhere(~np.isfinite(rows))[0, 0])
            raise InputError(f"inputs row {k} is not finite", unit=self.name, time=self.time)
        picks = self._signal_picks(outputs)
        high, scale = self._input_scaling(physics)
        try:
            out = physics.advance_through(rows, step_size, high, scale, picks)
        except StepError as exc:
            raise StepError(exc.reason, unit=self.name, time=physics.time) from exc
        finally:
            self.time = physics.time
        if len(rows):
            self.values[first:last] = rows[-1].tolist()
        self._publish()
        return out

    def _signal_picks(self, outputs: Sequence[str]) -> np.ndarray:
        """Index into the physics' signal vector of each named output."""
        if self._layout is None:
            self._layout = self._output_layout()
        first, picks = self._layout
        names = {v.name: v.value_reference - first for v in self.outputs()}
        unknown = [n for n in outputs if n not in names]
        if unknown:
            raise InputError(f"no output named {unknown[0]!r}", unit=self.name,
                             variable=unknown[0], time=self.time)
        return np.array([picks[names[n]] for n in outputs], dtype=np.int64)

    def _input_scaling(self, physics: PlantPhysics) -> tuple[float, float]:
        """(upper clip, scale) of the raw inputs: PWM counts -> V, or tensions in N as given."""
        if self.mode == "monolithic":
            return PWM_MAX, physics.params.pwm_max_voltage / physics.params.pwm_max_count
        return math.inf, 1.0

    def _reset(self) -> None:
        super()._reset()
        self._physics = None

    def set_real(self, vrs: Sequence[int], values: Sequence[float]) -> None:
        """Fast path for values on inputs (the master's every-step call), by the contract's rule
        (:func:`cosim.variables.real`); anything else, including the error naming input and
        time, goes through the base class."""
        store, inputs = self.values, self._input_vr_set
        try:
            if len(vrs) == len(values) and inputs.issuperset(vrs):
                for vr, value in zip(vrs, values, strict=True):
                    store[vr] = real(value)
                return
        except ValueError:
            pass
        super().set_real(vrs, values)

    def _get_state(self) -> Any:
        physics = self._require_physics()
        return super()._get_state(), physics.get_state()

    def _set_state(self, state: Any) -> None:
        unit_state, physics_state = state
        super()._set_state(unit_state)
        physics = self._require_physics()
        anchors = physics_state.anchors
        physics.set_state(PhysicsState(physics_state.time, physics_state.q.copy(),
                                       physics_state.qd.copy(), physics_state.inputs.copy(),
                                       None if anchors is None else anchors.copy()))

    def _require_physics(self) -> PlantPhysics:
        if self._physics is None:
            raise StepError("the plant is not initialised", unit=self.name, time=self.time)
        return self._physics

    # -- outputs ----------------------------------------------------------------------------
    def _publish(self) -> None:
        """Copy the model's signals into the output variables (one gather, one slice store)."""
        ph = self._require_physics()
        if self._layout is None:
            self._layout = self._output_layout()
        first, picks = self._layout
        values = ph.signals()[picks].tolist()
        self.values[first:first + len(values)] = values

    def _output_layout(self) -> tuple[int, np.ndarray]:
        """First value reference of the outputs (declared contiguously) and each output's index
        into the physics' signal vector (layout ``biped_forces.S_*``)."""
        index: dict[str, int] = {"hip_x": S_HIP, "hip_z": S_HIP + 1}
        for i, leg in enumerate(LEGS):
            for j, joint in enumerate(("hip", "knee")):
                k = Q_JOINTS + 2 * i + j
                index[f"q_{joint}_{leg}"] = S_Q + k
                index[f"dq_{joint}_{leg}"] = S_QD + k
                index[f"ddq_{joint}_{leg}"] = S_ACC + k
            index[f"foot_x_{leg}"] = S_AUX + A_FOOT + 2 * i
            index[f"foot_z_{leg}"] = S_AUX + A_FOOT + 1 + 2 * i
            index[f"foot_hx_{leg}"] = S_FEET_HIP + 2 * i
            index[f"foot_hz_{leg}"] = S_FEET_HIP + 1 + 2 * i
            index[f"contact_fn_{leg}"] = S_AUX + A_NORMAL + i
        for j, m in enumerate(MOTORS):
            index[f"tension_{m}"] = S_AUX + A_TENSION + j
            index[f"current_{m}"] = S_AUX + A_CURRENT + j
            index[f"motor_speed_{m}"] = S_QD + Q_MOTORS + j
            index[f"excursion_{m}"] = S_AUX + A_EXCURSION + j
            index[f"excursion_rate_{m}"] = S_AUX + A_EXCURSION_RATE + j
        outputs = self.outputs()
        vrs = [v.value_reference for v in outputs]
        if vrs != list(range(vrs[0], vrs[0] + len(vrs))):
            raise StepError("the plant's outputs must have contiguous value references",
                            unit=self.name, time=self.time)
        return vrs[0], np.array([index[v.name] for v in outputs])

    # -- named physical accessors (read-only views of the running model) --------------------
    @property
    def physical_parameters(self) -> BipedParameters:
        """The parameters the running model was built with (file values plus unit parameters)."""
        return self._require_physics().params

    def joint_angles(self) -> np.ndarray:
        """(2, 2) rad: rows left, right; columns hip, knee."""
        return self._require_physics().joint_angles()

    def joint_velocities(self) -> np.ndarray:
        """(2, 2) rad/s."""
        return self._require_physics().joint_velocities()

    def joint_accelerations(self) -> np.ndarray:
        """(2, 2) rad/s^2."""
        return self._require_physics().joint_accelerations()

    def tendon_tensions(self) -> np.ndarray:
        """(6,) N, motors l1 l2 l3 r1 r2 r3."""
        return self._require_physics().tendon_tensions()

    def motor_currents(self) -> np.ndarray:
        """(6,) A."""
        return self._require_physics().motor_currents()

    def motor_angles(self) -> np.ndarray:
        """(6,) rad at the gearhead output."""
        return self._require_physics().motor_angles()

    def motor_speeds(self) -> np.ndarray:
        """(6,) rad/s at the gearhead output."""
        return self._require_physics().motor_speeds()

    def hip_position(self) -> tuple[float, float]:
        """Hip joint (x, z) in the world, m."""
        return self._require_physics().hip_position()

    def foot_positions(self) -> np.ndarray:
        """(2, 2) m, foot centres in the world (rows l, r; columns x, z)."""
        return self._require_physics().foot_positions()

    def tree_foot_position(self, leg: int) -> np.ndarray:
        """Foot centre (x, z) from Exudyn's own tree kinematics, m (independent check)."""
        return self._require_physics().tree_foot_position(leg)

    def contact_normal_forces(self) -> np.ndarray:
        """(2,) N."""
        return self._require_physics().contact_normal_forces()

    def coordinates(self) -> np.ndarray:
        """(12,) all generalised coordinates [x, z, hip/knee l, hip/knee r, theta l1..r3]."""
        return self._require_physics().coordinates().copy()

    def velocities(self) -> np.ndarray:
        """(12,) all generalised velocities."""
        return self._require_physics().velocities().copy()

    def place(self, q: np.ndarray, qd: np.ndarray | None = None) -> None:
        """Put the running model at coordinates ``q`` (12) and velocities ``qd`` (tests, tools)."""
        ph = self._require_physics()
        ph.set_initial(np.asarray(q, dtype=float), None if qd is None else np.asarray(qd, float))
        self._publish()
