"""The Exudyn backend of the plant physics (:class:`ExudynPhysics`); nothing else touches Exudyn.

Coordinates (12, SI): a kinematic tree ``[x, z, q_hip_l, q_knee_l, q_hip_r, q_knee_r]`` (carriage
x and z slides, hip and knee revolute joints; z is the hip height above its gantry support) and
a generic ODE2 node with the six gearhead-output angles ``theta_l1 .. theta_r3``. One
``ObjectGenericODE2`` over both nodes carries the reflected rotor inertias (mass matrix) and every
applied force through the compiled force law (``models/biped_forces.py``). Integration: explicit
RK44 with a fixed internal step, stepped in communication-sized chunks with ``SolveSteps``.

Exudyn calls the force function from C++ four times per RK44 step; that callback is a thin
trampoline into one compiled stage function (``models/exudyn_callback.py``), which also moves
the friction anchors at each step's first stage, and the bookkeeping of each communication step
is kept to a few calls. tests/models/test_plant_physics.py holds it to a stored reference trace.

Internal frame: Exudyn X = world x (forward), Exudyn Y = world z (up), joints rotate about Exudyn
Z so that a positive hip angle swings the foot forward; the knee frame is turned by pi about Y so
that a positive knee coordinate is flexion (shank absolute angle = q_hip - q_knee).
"""

from __future__ import annotations

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from cosim.errors import StepError
from models.biped_forces import N_COORDINATES, N_MOTORS, Q_MOTORS
from models.biped_params import BipedParameters
from models.exudyn_callback import (
    STAGES_PER_STEP,
    W_CALLS,
    W_NEXT_STEP,
    W_SIZE,
    stage_call,
    store_state_call,
)
from models.plant_physics import PlantPhysics

_FLIP_Y = np.diag([-1.0, 1.0, -1.0])

class ExudynPhysics(PlantPhysics):
    """The biped as an Exudyn multibody system, integrated by Exudyn's explicit RK44."""

    def __init__(self, params: BipedParameters, split: bool = False) -> None:
        super().__init__(params, split)
        self._work = np.zeros(W_SIZE)  # stage state and stage counter of the force callback
        self._work[W_NEXT_STEP] = -1.0
        self._q = np.zeros(N_COORDINATES)
        self._qd = np.zeros(N_COORDINATES)
        self._acc = np.zeros(N_COORDINATES)
        self._chunk_steps = 0  # the step count last written into the settings
        self._build()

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
        mbs.Assemble()
        self._mbs = mbs
        self._settings = self._solver_settings(p.internal_step)
        self._solver = exu.MainSolverExplicit()
        self._solver.InitializeSolver(mbs, self._settings)
        # references into the solver and the system (pybind attribute reads cost ~0.2 us each)
        self._it = self._solver.it
        self._system_data = mbs.systemData
        self._store_state = store_state_call()

    def _motor_mass(self, p: BipedParameters) -> exu.MatrixContainer:
        """The generic object's mass matrix over both nodes: the reflected rotor inertias (unit
        inertias in split mode, where the motors live outside the plant) on the motor diagonal,
        as sparse triplets: Exudyn adds 6 entries into the system mass matrix per stage instead
        of a dense 12 x 12 block that is mostly zeros (~0.2 us per stage)."""
        inertia = 1.0 if self.split else p.reflected_inertia
        sparse = exu.MatrixContainer()
        sparse.SetWithSparseMatrix(
            [[Q_MOTORS + m, Q_MOTORS + m, inertia] for m in range(N_MOTORS)],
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
        """Exudyn's force callback; it returns the context's force slice (a view, not a copy).

        Exudyn passes q and q_t as lists: tuples of 12 floats unbox fastest of the argument
        types tried (arrays from lists or struct.pack_into cost as much or more), and the entry
        point skips typing them (benchmarks/exudyn_stage_cost.py)."""
        ctx, f = self._ctx, self._f
        stage, work = stage_call(), self._work

        def force(mbs, t, item, q, q_t):  # noqa: ARG001 - Exudyn's signature
            stage(tuple(q), tuple(q_t), work, ctx)
            return f

        return force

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
    def advance(self, step: float) -> None:
        """Integrate ``step`` seconds in n equal steps of ``step / n`` <= the internal step.

        Exudyn's fixed-step solver takes ``it.maxStepSize`` (set once by InitializeSolver) as its
        step, whatever ``numberOfSteps`` says: a communication step shorter than the internal
        step, or not a whole multiple of it, would overshoot ``endTime``. So the step is set
        here, and the reached time is checked.
        """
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
        self._refresh()

    def _read_state(self) -> bool:
        """Copy Exudyn's coordinates and velocities into the arrays the accessors return; False
        if a velocity is not finite."""
        data = self._system_data
        return self._store_state(tuple(data.GetODE2Coordinates()),
                                 tuple(data.GetODE2Coordinates_t()), self._q, self._qd)

    def _refresh(self) -> None:
        """Forces, diagnostics and accelerations at the current state, from Exudyn's own mass
        matrix and right-hand side (its force call fills the diagnostics; anchors stay put)."""
        solver, mbs = self._solver, self._mbs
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
    def _write_state(self, q: np.ndarray, qd: np.ndarray) -> None:
        sd = self._system_data
        cur = exu.ConfigurationType.Current
        sd.SetODE2Coordinates(list(q), configuration=cur)
        sd.SetODE2Coordinates_t(list(qd), configuration=cur)
        self._read_state()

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

    def tree_foot_position(self, leg: int) -> np.ndarray:
        """Foot centre (x, z) of leg 0 (left) or 1 (right) from Exudyn's own tree kinematics (m),
        independent of the force law's closed-form kinematics, so tests can compare the two."""
        pos = self._mbs.GetMarkerOutput(self._foot_markers[leg], exu.OutputVariableType.Position)
        return np.array([pos[0], pos[1]])
