"""The plant-physics interface: what every backend of the biped's equations offers, by name.

A backend integrates the 12 plant coordinates (layout ``biped_forces.Q_*``) under the one
compiled force law (``models/biped_forces.py``) and exposes them through the named accessors
below; nothing outside a backend reads a state or diagnostic offset. The base class owns what
all backends share: the force law's context vector (inputs, parameters, forces, diagnostics,
friction anchors), the step splitting, snapshots and the accessors. A backend supplies only
how it integrates and where its state lives:

1. :meth:`advance` integrates ``step`` seconds in ``steps_for(step)`` equal RK44 steps, moving
   the friction anchors at the start state of every step;
2. :meth:`_write_state` puts coordinates and velocities into the backend;
3. :meth:`_refresh` recomputes forces, diagnostics and accelerations at the current state;
4. :meth:`coordinates`, :meth:`velocities`, :meth:`accelerations` return its arrays.

Backends: ``models/exudyn_physics.py`` (Exudyn's kinematic tree and RK44, the reference) and
``models/compiled_physics.py`` (closed-form planar dynamics, compiled RK44).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from cosim.errors import CapabilityError
from models.biped_forces import (
    A_CURRENT,
    A_EXCURSION,
    A_EXCURSION_RATE,
    A_FOOT,
    A_FRICTION,
    A_NORMAL,
    A_TENSION,
    C_ANCHOR,
    C_AUX,
    C_FORCES,
    C_INPUTS,
    C_PARAMS,
    C_SIZE,
    N_AUX,
    N_COORDINATES,
    N_MOTORS,
    Q_JOINTS,
    Q_MOTORS,
    Q_X,
    Q_Z,
    S_SIZE,
    condition_inputs,
    fill_signals,
    knee_path,
    make_context,
    update_anchors,
)
from models.biped_params import BipedParameters

N_JOINTS = 4
"""hip and knee of both legs"""


@dataclass
class PhysicsState:
    """Snapshot of everything that changes: coordinates, velocities (12 each), inputs, friction
    anchors (m and rad; None: placed at rest where they exert nothing), time (s)."""

    time: float
    q: np.ndarray
    qd: np.ndarray
    inputs: np.ndarray
    anchors: np.ndarray | None = None


def pose_coordinates(params: BipedParameters, joint_angles: np.ndarray, carriage_z: float = 0.0,
                     taut_tendons: bool = True) -> np.ndarray:
    """(12,) coordinates of a pose: joint angles (2, 2) rad (rows left, right; columns hip,
    knee), the carriage lifted ``carriage_z`` m off its support, and each motor where its
    tendon is just taut (``taut_tendons``) or at zero."""
    q = np.zeros(N_COORDINATES)
    angles = np.asarray(joint_angles, dtype=float).reshape(2, 2)
    q[Q_Z] = carriage_z
    q[Q_JOINTS:Q_JOINTS + N_JOINTS] = angles.ravel()
    if taut_tendons:
        for leg in range(2):
            arc, _ = knee_path(angles[leg, 1], params.knee_min, params.knee_max,
                               params.knee_arm_taper)
            exc = params.routing @ np.array([angles[leg, 0], arc])
            q[Q_MOTORS + 3 * leg:Q_MOTORS + 3 * leg + 3] = (
                (exc + params.tendon_slack) / params.spool_radius)
    return q


class PlantPhysics(ABC):
    """One backend of the biped's equations; advance with :meth:`advance`, read by name."""

    def __init__(self, params: BipedParameters, split: bool = False) -> None:
        self.params = params
        self.split = split
        self._ctx = make_context(params, split)
        self._u = self._ctx[C_INPUTS:C_PARAMS]
        self._f = self._ctx[C_FORCES:C_AUX]
        self._aux = self._ctx[C_AUX:C_AUX + N_AUX]
        self._anchors = self._ctx[C_ANCHOR:C_SIZE]
        self._signals = np.zeros(S_SIZE)
        self._steps: dict[float, int] = {}
        self.time = 0.0

    # -- what a backend supplies -------------------------------------------------------------
    @abstractmethod
    def advance(self, step: float) -> None:
        """Integrate ``step`` seconds (see the module docstring); raises StepError."""

    @abstractmethod
    def _write_state(self, q: np.ndarray, qd: np.ndarray) -> None:
        """Put coordinates and velocities (12 each) into the backend."""

    @abstractmethod
    def _refresh(self) -> None:
        """Forces, diagnostics and accelerations at the current state (anchors stay put)."""

    @abstractmethod
    def coordinates(self) -> np.ndarray:
        """All 12 coordinates (m, rad); read-only view, updated by advance and set_state."""

    @abstractmethod
    def velocities(self) -> np.ndarray:
        """All 12 velocities (m/s, rad/s); read-only view."""

    @abstractmethod
    def accelerations(self) -> np.ndarray:
        """All 12 accelerations at the end of the last step (m/s^2, rad/s^2); read-only view."""

    def tree_foot_position(self, leg: int) -> np.ndarray:
        """Foot centre (x, z) of leg 0 or 1 from an independent kinematics (m), if the backend
        has one (Exudyn's kinematic tree); tests compare it with the force law's."""
        raise CapabilityError(f"tree kinematics exist only in the Exudyn backend, not in "
                              f"{type(self).__name__}", unit="physics", time=self.time)

    # -- inputs and steps --------------------------------------------------------------------
    def set_inputs(self, values: np.ndarray) -> None:
        """Motor voltages (V, monolithic) or tendon tensions (N, split), six values."""
        self._u[:] = values

    def set_raw_inputs(self, values: list[float], high: float, scale: float) -> None:
        """Six raw inputs clipped to [0, high] and scaled (PWM counts -> V; tensions: inf, 1)."""
        self._u[:] = values
        condition_inputs(self._u, high, scale)

    def advance_through(self, raw: np.ndarray, step: float, high: float, scale: float,
                        picks: np.ndarray) -> np.ndarray:
        """One communication step of ``step`` (s) per row of ``raw`` (steps, 6), each row taken
        as :meth:`set_raw_inputs` takes it; the signals at ``picks`` after every step
        (steps, len(picks)). The same numbers as those calls made one by one."""
        out = np.empty((raw.shape[0], picks.shape[0]))
        for k in range(raw.shape[0]):
            self.set_raw_inputs(raw[k], high, scale)
            self.advance(step)
            out[k] = self.signals()[picks]
        return out

    def steps_for(self, step: float) -> int:
        """Number n of equal integration steps for a communication step: step / n <= the
        internal step (a step a hair above a whole multiple, 1e-9 relative, is not split)."""
        n = self._steps.get(step)
        if n is None:
            n = self._steps[step] = max(1, math.ceil(step / self.params.internal_step - 1e-9))
        return n

    # -- state -------------------------------------------------------------------------------
    def get_state(self) -> PhysicsState:
        return PhysicsState(self.time, self.coordinates().copy(), self.velocities().copy(),
                            self._u.copy(), self._anchors.copy())

    def set_state(self, state: PhysicsState) -> None:
        self._write_state(np.asarray(state.q, float), np.asarray(state.qd, float))
        self.time = state.time
        self._u[:] = state.inputs
        if state.anchors is not None:
            self._anchors[:] = state.anchors
        else:  # a fresh start: anchors at rest, no pre-stressed friction
            update_anchors(np.concatenate([state.q, state.qd]), self._ctx, True)
        self._refresh()

    def set_initial(self, q: np.ndarray, qd: np.ndarray | None = None) -> None:
        """Place the model at coordinates ``q`` (12) with velocities ``qd`` (default zero)."""
        qd = np.zeros(N_COORDINATES) if qd is None else qd
        self.set_state(PhysicsState(self.time, np.asarray(q, float), np.asarray(qd, float),
                                    self._u.copy()))

    # -- named accessors ---------------------------------------------------------------------
    def signals(self) -> np.ndarray:
        """Everything the unit's outputs read, in one vector (layout ``biped_forces.S_*``);
        read-only view, valid until the next advance or set_state."""
        fill_signals(self.coordinates(), self.velocities(), self.accelerations(), self._ctx,
                     self._signals)
        return self._signals

    def joint_angles(self) -> np.ndarray:
        """(2, 2) rad: rows left, right; columns hip, knee."""
        return self.coordinates()[Q_JOINTS:Q_JOINTS + N_JOINTS].reshape(2, 2).copy()

    def joint_velocities(self) -> np.ndarray:
        """(2, 2) rad/s: rows left, right; columns hip, knee."""
        return self.velocities()[Q_JOINTS:Q_JOINTS + N_JOINTS].reshape(2, 2).copy()

    def joint_accelerations(self) -> np.ndarray:
        """(2, 2) rad/s^2: rows left, right; columns hip, knee."""
        return self.accelerations()[Q_JOINTS:Q_JOINTS + N_JOINTS].reshape(2, 2).copy()

    def hip_position(self) -> tuple[float, float]:
        """Hip joint (x, z) in the world (m); z is above the ground plane's reference z = 0."""
        q = self.coordinates()
        return float(q[Q_X]), float(q[Q_Z] + self.params.hip_height)

    def foot_positions(self) -> np.ndarray:
        """(2, 2) m: foot centres in the world, rows left, right; columns x, z."""
        return self._aux[A_FOOT:A_FOOT + 4].reshape(2, 2).copy()

    def foot_positions_hip_frame(self) -> np.ndarray:
        """(2, 2) m: foot centres relative to the hip joint (x forward, z up)."""
        hx, hz = self.hip_position()
        return self.foot_positions() - np.array([hx, hz])

    def tendon_tensions(self) -> np.ndarray:
        """(6,) N: l1 l2 l3 r1 r2 r3."""
        return self._aux[A_TENSION:A_TENSION + N_MOTORS].copy()

    def motor_currents(self) -> np.ndarray:
        """(6,) A (zero in split mode: the motors live outside the plant)."""
        return self._aux[A_CURRENT:A_CURRENT + N_MOTORS].copy()

    def motor_angles(self) -> np.ndarray:
        """(6,) rad at the gearhead output."""
        return self.coordinates()[Q_MOTORS:Q_MOTORS + N_MOTORS].copy()

    def motor_speeds(self) -> np.ndarray:
        """(6,) rad/s at the gearhead output."""
        return self.velocities()[Q_MOTORS:Q_MOTORS + N_MOTORS].copy()

    def contact_normal_forces(self) -> np.ndarray:
        """(2,) N: ground normal force on the left and right foot."""
        return self._aux[A_NORMAL:A_NORMAL + 2].copy()

    def contact_friction_forces(self) -> np.ndarray:
        """(2,) N: ground friction force (along x) on the left and right foot."""
        return self._aux[A_FRICTION:A_FRICTION + 2].copy()

    def excursions(self) -> np.ndarray:
        """(6,) m: tendon path excursion R[i, :] . q per motor."""
        return self._aux[A_EXCURSION:A_EXCURSION + N_MOTORS].copy()

    def excursion_rates(self) -> np.ndarray:
        """(6,) m/s."""
        return self._aux[A_EXCURSION_RATE:A_EXCURSION_RATE + N_MOTORS].copy()
