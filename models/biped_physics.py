"""The Exudyn system of the biped behind named physical accessors; nothing else touches Exudyn.

Coordinates (12, SI): a kinematic tree ``[x, z, q_hip_l, q_knee_l, q_hip_r, q_knee_r]`` (carriage
x and z slides, hip and knee revolute joints; z is the hip height above its gantry support) and
a generic ODE2 node with the six gearhead-output angles ``theta_l1 .. theta_r3``. One
``ObjectGenericODE2`` over both nodes carries the reflected rotor inertias (mass matrix) and every
applied force through the compiled force law (``models/biped_forces.py``). Integration: explicit
RK44 with a fixed internal step, stepped in communication-sized chunks with ``SolveSteps``.

Exudyn calls the force function from C++ four times per RK44 step; that callback is a thin
trampoline into one compiled stage function (``models/exudyn_callback.py``), and the bookkeeping
of each communication step is kept to a few calls (``callback="entry"``, the default). The
previous route (``callback="dispatch"``: numba's dispatcher, a PreStep function marking each
step) stays as the peer that tests and ``benchmarks/exudyn_stage_cost.py`` compare against; both
give bit-identical results.

Internal frame: Exudyn X = world x (forward), Exudyn Y = world z (up), joints rotate about Exudyn
Z so that a positive hip angle swings the foot forward; the knee frame is turned by pi about Y so
that a positive knee coordinate is flexion (shank absolute angle = q_hip - q_knee).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from cosim.errors import InputError, StepError
from models.biped_forces import (
    C_ANCHOR,
    C_AUX,
    C_FORCES,
    C_INPUTS,
    C_PARAMS,
    C_SIZE,
    N_COORDINATES,
    N_MOTORS,
    S_SIZE,
    condition_inputs,
    evaluate_stage,
    fill_signals,
    make_context,
    update_anchors,
)
from models.biped_params import BipedParameters
from models.exudyn_callback import (
    STAGES_PER_STEP,
    W_CALLS,
    W_NEXT_STEP,
    W_SIZE,
    stage_call,
    store_state_call,
)

_FLIP_Y = np.diag([-1.0, 1.0, -1.0])

Callback = Literal["entry", "dispatch"]
"""How Exudyn's force callback reaches the compiled force law: ``"entry"`` calls the compiled stage
function's entry point and counts stages (default); ``"dispatch"`` is the previous route through
numba's dispatcher with a PreStep function, kept as the reference peer (bit-identical)."""


@dataclass
class PhysicsState:
    """Snapshot of everything that changes: coordinates, velocities (12 each), inputs, friction
    anchors (2, m), time (s)."""

    time: float
    q: np.ndarray
    qd: np.ndarray
    inputs: np.ndarray
    anchors: np.ndarray | None = None


class BipedPhysics:
    """The Exudyn model; advance with :meth:`advance`, read through the named accessors."""

    def __init__(self, params: BipedParameters, split: bool = False,
                 callback: Callback = "entry") -> None:
        if callback not in ("entry", "dispatch"):
            raise InputError(f"callback must be 'entry' or 'dispatch', got {callback!r}",
                             unit="physics", variable="callback")
        self.params = params
        self.split = split
        self.callback = callback
        self._ctx = make_context(params, split)
        self._u = self._ctx[C_INPUTS:C_PARAMS]
        self._f = self._ctx[C_FORCES:C_AUX]
        self._aux = self._ctx[C_AUX:C_ANCHOR]
        self._anchors = self._ctx[C_ANCHOR:C_SIZE]
        self._state = np.zeros(2 * N_COORDINATES)
        self._new_step = np.zeros(1)  # "dispatch": set by the PreStep function, read by stage 1
        self._work = np.zeros(W_SIZE)  # "entry": stage state and stage counter
        self._work[W_NEXT_STEP] = -1.0
        self._q = np.zeros(N_COORDINATES)
        self._qd = np.zeros(N_COORDINATES)
        self._acc = np.zeros(N_COORDINATES)
        self._signals = np.zeros(S_SIZE)
        self._steps: dict[float, int] = {}
        self._chunk_steps = 0  # the step count last written into the settings ("entry")
        self._build()
        self.time = 0.0

    # -- construction -----------------------------------------------------------------------
    def _build(self) -> None:
        p = self.params
        self._sc = exu.SystemContainer()
        mbs = self._sc.AddSystem()
        self._tree_node = mbs.AddNode(eii.NodeGenericODE2(
            referenceCoordinates=[0.0] * 6, initialCoordinates=[0.0] * 6,
            initialCoordinates_t=[0.0] * 6, numberOfODE2Coordinates=6))
        self._motor_node = mbs.AddNode(eii.NodeGenericODE2(
            referenceCoordinates=[0.0] * 6, initialCoordinates=[0.0] * 6,
            initialCoordinates_t=[0.0] * 6, numberOfODE2Coordinates=6))
        tree = mbs.AddObject(self._tree(p))
        self._foot_markers = [
            mbs.AddMarker(eii.MarkerKinematicTreeRigid(
                objectNumber=tree, linkNumber=link, localPosition=[0.0, -p.shank_length, 0.0]))
            for link in (3, 5)]
        mbs.AddObject(eii.ObjectGenericODE2(
            nodeNumbers=[self._tree_node, self._motor_node], massMatrix=self._motor_mass(p),
            forceUserFunction=self._force_function()))
        if self.callback == "dispatch":
            mbs.SetPreStepUserFunction(self._pre_step_function())
        mbs.Assemble()
        self._mbs = mbs
        self._settings = self._solver_settings(p.internal_step)
        self._solver = exu.MainSolverExplicit()
        self._solver.InitializeSolver(mbs, self._settings)
        # references into the solver and the system (pybind attribute reads cost ~0.2 us each)
        self._it = self._solver.it
        self._system_data = mbs.systemData
        self._store_state = store_state_call()

    def _motor_mass(self, p: BipedParameters) -> np.ndarray | exu.MatrixContainer:
        """The generic object's mass matrix over both nodes: the reflected rotor inertias (unit
        inertias in split mode, where the motors live outside the plant) on the motor diagonal.

        ``"entry"`` stores the six entries as sparse triplets: Exudyn then adds 6 entries into
        the system mass matrix per stage instead of a dense 12 x 12 block that is mostly zeros
        (adding zeros changes no bit; ~0.2 us per stage)."""
        inertia = 1.0 if self.split else p.reflected_inertia
        if self.callback == "dispatch":
            mass = np.zeros((N_COORDINATES, N_COORDINATES))
            mass[6:, 6:] = np.eye(N_MOTORS) * inertia
            return mass
        sparse = exu.MatrixContainer()
        sparse.SetWithSparseMatrix([[6 + m, 6 + m, inertia] for m in range(N_MOTORS)],
                                   N_COORDINATES, N_COORDINATES, useDenseMatrix=False)
        return sparse

    def _tree(self, p: BipedParameters) -> eii.ObjectKinematicTree:
        jt = exu.JointType
        i0 = np.zeros((3, 3))
        thigh_i = np.diag([p.thigh_inertia, p.thigh_inertia, p.thigh_inertia])
        shank_i = np.diag([p.shank_inertia, p.shank_inertia, p.shank_inertia])
        eye = np.eye(3)
        return eii.ObjectKinematicTree(
            nodeNumber=self._tree_node, gravity=[0.0, -p.gravity, 0.0],
            jointTypes=[jt.PrismaticX, jt.PrismaticY] + [jt.RevoluteZ] * 4,
            linkParents=[-1, 0, 1, 2, 1, 4],
            jointTransformations=exu.Matrix3DList([eye, eye, eye, _FLIP_Y, eye, _FLIP_Y]),
            jointOffsets=exu.Vector3DList([
                [0.0, 0.0, 0.0], [0.0, p.hip_height, 0.0], [0.0, 0.0, 0.0],
                [0.0, -p.thigh_length, 0.0], [0.0, 0.0, 0.0], [0.0, -p.thigh_length, 0.0]]),
            linkInertiasCOM=exu.Matrix3DList([i0, i0, thigh_i, shank_i, thigh_i, shank_i]),
            linkCOMs=exu.Vector3DList([
                [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, -p.thigh_com, 0.0],
                [0.0, -p.shank_com, 0.0], [0.0, -p.thigh_com, 0.0], [0.0, -p.shank_com, 0.0]]),
            linkMasses=[max(p.sled_mass, 1e-6), p.hip_mass, p.thigh_mass, p.shank_mass,
                        p.thigh_mass, p.shank_mass],
            linkForces=exu.Vector3DList([[0.0, 0.0, 0.0]] * 6),
            linkTorques=exu.Vector3DList([[0.0, 0.0, 0.0]] * 6),
        )

    def _force_function(self):
        """Exudyn's force callback; it returns the context's force slice (a view, not a copy)."""
        ctx, f = self._ctx, self._f
        if self.callback == "dispatch":
            state, new_step = self._state, self._new_step

            def force(mbs, t, item, q, q_t):  # noqa: ARG001 - Exudyn's signature
                evaluate_stage(tuple(q), tuple(q_t), state, ctx, new_step)
                return f

            return force
        # Exudyn passes q and q_t as lists: tuples of 12 floats unbox fastest of the argument
        # types tried (arrays from lists or struct.pack_into cost as much or more), and the
        # entry point skips typing them (benchmarks/exudyn_stage_cost.py)
        stage, work = stage_call(), self._work

        def force(mbs, t, item, q, q_t):  # noqa: ARG001 - Exudyn's signature
            stage(tuple(q), tuple(q_t), work, ctx)
            return f

        return force

    def _pre_step_function(self):
        """Mark the next force evaluation as the first stage of a step: it moves the friction
        anchors at the step's start state (the state Exudyn hands to that stage)."""
        new_step = self._new_step

        def pre_step(mbs, t):  # noqa: ARG001 - Exudyn's signature
            new_step[0] = 1.0
            return True

        return pre_step

    @staticmethod
    def _solver_settings(step: float) -> exu.SimulationSettings:
        s = exu.SimulationSettings()
        ti = s.timeIntegration
        ti.numberOfSteps = 1
        ti.endTime = step
        ti.startTime = 0.0
        ti.verboseMode = 0
        ti.solverType = exu.DynamicSolverType.RK44
        # the end-of-step accelerations cost a force evaluation per internal step; only the
        # end of a communication step is read, so advance() computes them once there
        ti.explicit.computeEndOfStepAccelerations = False
        ti.adaptiveStep = False
        ti.automaticStepSize = False
        s.solution.file.write = False
        s.solution.sensors.active = False
        s.solution.restart.write = False
        s.show.computationTime = False
        s.show.statistics = False
        return s

    # -- stepping ---------------------------------------------------------------------------
    def set_inputs(self, values: np.ndarray) -> None:
        """Motor voltages (V, monolithic) or tendon tensions (N, split), six values."""
        self._u[:] = values

    def set_raw_inputs(self, values: list[float], high: float, scale: float) -> None:
        """Six raw inputs clipped to [0, high] and scaled (PWM counts -> V; tensions: inf, 1)."""
        self._u[:] = values
        condition_inputs(self._u, high, scale)

    def steps_for(self, step: float) -> int:
        """Number n of equal integration steps for a communication step: step / n <= the
        internal step (a step a hair above a whole multiple, 1e-9 relative, is not split)."""
        n = self._steps.get(step)
        if n is None:
            n = self._steps[step] = max(1, math.ceil(step / self.params.internal_step - 1e-9))
        return n

    def advance(self, step: float) -> None:
        """Integrate ``step`` seconds in n equal steps of ``step / n`` <= the internal step.

        Exudyn's fixed-step solver takes ``it.maxStepSize`` (set once by InitializeSolver) as its
        step, whatever ``numberOfSteps`` says: a communication step shorter than the internal
        step, or not a whole multiple of it, would overshoot ``endTime``. So the step is set
        here, and the reached time is checked.
        """
        if self.callback == "dispatch":
            self._advance_dispatch(step)
            return
        n = self.steps_for(step)
        h = step / n
        it, work = self._it, self._work
        end = self.time + step
        it.startTime = self.time
        it.endTime = end
        it.currentTime = self.time
        # a pybind write costs ~1 us, a read ~0.2 us: write only what differs
        if it.numberOfSteps != n:
            it.numberOfSteps = n
        if it.maxStepSize != h:
            it.maxStepSize = h
        if it.currentStepSize != h:
            it.currentStepSize = h
        if self._chunk_steps != n:
            self._settings.timeIntegration.numberOfSteps = n
            self._chunk_steps = n
        work[W_CALLS] = 0.0
        work[W_NEXT_STEP] = 0.0
        self._solver.SolveSteps(self._mbs, self._settings)
        if abs(it.currentTime - end) > 1e-9 * max(1.0, abs(end)):
            raise StepError(f"Exudyn stopped at t = {it.currentTime!r} s instead of {end!r} s",
                            unit="physics", time=self.time)
        calls = work[W_CALLS]
        if calls != STAGES_PER_STEP * n:
            raise StepError(f"Exudyn evaluated the forces {calls:g} times in {n} RK44 steps, not "
                            f"{STAGES_PER_STEP} per step: the friction anchors would move at the "
                            "wrong stages", unit="physics", time=self.time)
        self.time += step
        if not self._read_state():
            raise StepError("the multibody state became non-finite", unit="physics", time=self.time)
        self._refresh_aux()

    def _advance_dispatch(self, step: float) -> None:
        """:meth:`advance` as it was before the ``"entry"`` callback (the reference peer)."""
        n = self.steps_for(step)
        h = step / n
        it = self._solver.it
        end = self.time + step
        it.startTime = self.time
        it.endTime = end
        it.numberOfSteps = n
        it.currentTime = self.time
        it.maxStepSize = h
        it.currentStepSize = h
        self._settings.timeIntegration.numberOfSteps = n
        self._solver.SolveSteps(self._mbs, self._settings)
        if abs(it.currentTime - end) > 1e-9 * max(1.0, abs(end)):
            raise StepError(f"Exudyn stopped at t = {it.currentTime!r} s instead of {end!r} s",
                            unit="physics", time=self.time)
        self.time += step
        data = self._mbs.systemData
        self._q[:] = data.GetODE2Coordinates()
        self._qd[:] = data.GetODE2Coordinates_t()
        if not np.all(np.isfinite(self._qd)):
            raise StepError("the multibody state became non-finite", unit="physics", time=self.time)
        self._refresh_aux()

    def _read_state(self) -> bool:
        """Copy Exudyn's coordinates and velocities into the arrays the accessors return; False
        if a velocity is not finite."""
        data = self._system_data
        return self._store_state(tuple(data.GetODE2Coordinates()),
                                 tuple(data.GetODE2Coordinates_t()), self._q, self._qd)

    def _refresh_aux(self) -> None:
        """Forces, diagnostics and accelerations at the current state, from Exudyn's own mass
        matrix and right-hand side (its force call fills the diagnostics; anchors stay put)."""
        solver, mbs = self._solver, self._mbs
        self._new_step[0] = 0.0
        self._work[W_NEXT_STEP] = -1.0
        solver.ComputeMassMatrix(mbs)
        solver.ComputeODE2RHS(mbs)
        try:
            self._acc[:] = np.linalg.solve(solver.GetSystemMassMatrix(),
                                           solver.GetSystemResidual())
        except np.linalg.LinAlgError:
            raise StepError("the mass matrix is singular", unit="physics",
                            time=self.time) from None

    # -- state ------------------------------------------------------------------------------
    def get_state(self) -> PhysicsState:
        return PhysicsState(self.time, self.coordinates().copy(), self.velocities().copy(),
                            self._u.copy(), self._anchors.copy())

    def set_state(self, state: PhysicsState) -> None:
        sd = self._mbs.systemData
        cur = exu.ConfigurationType.Current
        sd.SetODE2Coordinates(list(state.q), configuration=cur)
        sd.SetODE2Coordinates_t(list(state.qd), configuration=cur)
        self._read_state()
        self.time = state.time
        self._u[:] = state.inputs
        self._restore_anchors(state)
        self._refresh_aux()

    def _restore_anchors(self, state: PhysicsState) -> None:
        """Anchors from the snapshot, or (a fresh start) at the feet: no pre-stressed friction."""
        if state.anchors is not None:
            self._anchors[:] = state.anchors
            return
        self._state[:N_COORDINATES] = state.q
        self._state[N_COORDINATES:] = state.qd
        update_anchors(self._state, self._ctx, True)

    def set_initial(self, q: np.ndarray, qd: np.ndarray | None = None) -> None:
        """Place the model at coordinates ``q`` (12) with velocities ``qd`` (default zero)."""
        qd = np.zeros(N_COORDINATES) if qd is None else qd
        self.set_state(PhysicsState(self.time, np.asarray(q, float), np.asarray(qd, float),
                                    self._u.copy()))

    # -- named accessors --------------------------------------------------------------------
    def coordinates(self) -> np.ndarray:
        """All 12 coordinates (m, rad); read-only view, updated by advance and set_state."""
        return self._q

    def velocities(self) -> np.ndarray:
        """All 12 velocities (m/s, rad/s); read-only view."""
        return self._qd

    def accelerations(self) -> np.ndarray:
        """All 12 accelerations at the end of the last step (m/s^2, rad/s^2); read-only view."""
        return self._acc

    def signals(self) -> np.ndarray:
        """Everything the unit's outputs read, in one vector (layout ``biped_forces.S_*``);
        read-only view, valid until the next advance or set_state."""
        fill_signals(self.coordinates(), self.velocities(), self.accelerations(), self._ctx,
                     self._signals)
        return self._signals

    def joint_angles(self) -> np.ndarray:
        """(2, 2) rad: rows left, right; columns hip, knee."""
        return self.coordinates()[2:6].reshape(2, 2).copy()

    def joint_velocities(self) -> np.ndarray:
        """(2, 2) rad/s: rows left, right; columns hip, knee."""
        return self.velocities()[2:6].reshape(2, 2).copy()

    def joint_accelerations(self) -> np.ndarray:
        """(2, 2) rad/s^2: rows left, right; columns hip, knee."""
        return self.accelerations()[2:6].reshape(2, 2).copy()

    def hip_position(self) -> tuple[float, float]:
        """Hip joint (x, z) in the world (m); z is above the ground plane's reference z = 0."""
        q = self.coordinates()
        return float(q[0]), float(q[1] + self.params.hip_height)

    def foot_positions(self) -> np.ndarray:
        """(2, 2) m: foot centres in the world, rows left, right; columns x, z."""
        return self._aux[14:18].reshape(2, 2).copy()

    def foot_positions_hip_frame(self) -> np.ndarray:
        """(2, 2) m: foot centres relative to the hip joint (x forward, z up)."""
        hx, hz = self.hip_position()
        return self.foot_positions() - np.array([hx, hz])

    def tendon_tensions(self) -> np.ndarray:
        """(6,) N: l1 l2 l3 r1 r2 r3."""
        return self._aux[0:6].copy()

    def motor_currents(self) -> np.ndarray:
        """(6,) A (zero in split mode: the motors live outside the plant)."""
        return self._aux[6:12].copy()

    def motor_angles(self) -> np.ndarray:
        """(6,) rad at the gearhead output."""
        return self.coordinates()[6:12].copy()

    def motor_speeds(self) -> np.ndarray:
        """(6,) rad/s at the gearhead output."""
        return self.velocities()[6:12].copy()

    def contact_normal_forces(self) -> np.ndarray:
        """(2,) N: ground normal force on the left and right foot."""
        return self._aux[12:14].copy()

    def contact_friction_forces(self) -> np.ndarray:
        """(2,) N: ground friction force (along x) on the left and right foot."""
        return self._aux[18:20].copy()

    def excursions(self) -> np.ndarray:
        """(6,) m: tendon path excursion R[i, :] . q per motor."""
        return self._aux[20:26].copy()

    def excursion_rates(self) -> np.ndarray:
        """(6,) m/s."""
        return self._aux[26:32].copy()

    def tree_foot_position(self, leg: int) -> np.ndarray:
        """Foot centre (x, z) of leg 0 (left) or 1 (right) from Exudyn's own tree kinematics (m).

        Independent of the force law's closed-form kinematics, so tests can compare the two.
        """
        pos = self._mbs.GetMarkerOutput(self._foot_markers[leg], exu.OutputVariableType.Position)
        return np.array([pos[0], pos[1]])
