"""Desired leg trajectory: a periodic hip/knee profile (a short Fourier series, so q, dq and ddq
are periodic by construction) whose coefficients CasADi/ipopt choose so that the foot path in the
hip frame has a flat stance at a requested depth, back and front swings of different requested
heights, a margin inside the joint limits and tendon speeds the motors can give.

The path is fixed relative to the hip: the experiment conditions move the hip, never the path.

One cycle, phase s = t / period in [0, 1):
- stance, s in [0, stance_fraction]: the foot centre moves backward (x decreasing) from
  ``stride_center_x + stride/2`` to ``stride_center_x - stride/2``, ``stance_depth`` below the hip;
- swing, the rest: the foot moves forward (x increasing) above the stance line. Its first half in
  time is the back swing, its second half the front swing; each one's height is the highest point
  of that half above the stance line, and it is reached (within tolerance) behind the stride
  centre for the back swing, ahead of it for the front swing.

Constraints hold on the samples at ``dt_s`` (the control rate), which are also the optimiser's
grid; directions of motion are constraints on the foot velocity at the samples.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from controllers.errors import TrajectoryInfeasibleError
from controllers.leg_parameters import LegParameters, as_leg_parameters
from controllers.nlp import solve
from cosim.interrupts import kept_interrupts
from cosim.parameters import ParameterSet
from models.leg import (
    JOINTS,
    TENDONS,
    LegGeometry,
    casadi_foot_position,
    casadi_jacobian,
    foot_position,
    foot_velocity,
    inverse_kinematics,
)

_CHECK_SLACK = 1e-7  # absolute slack (m, rad, m/s) when checking the solved samples


@dataclass(frozen=True)
class TrajectorySpec:
    """What the desired trajectory must do; lengths in m, angles in rad, times in s."""

    period_s: float = 1.3
    dt_s: float = 0.005
    stance_depth_m: float | None = None
    """Foot-centre depth below the hip along the stance; None: ``contact_hip_height_m`` minus the
    foot radius, i.e. the foot bottom just touches the ground when the hip is that high."""
    contact_hip_height_m: float = 0.40
    stride_length_m: float = 0.12
    stride_center_x_m: float = 0.0
    stance_fraction: float = 0.6
    back_swing_height_m: float = 0.005
    front_swing_height_m: float = 0.008
    """Swing heights above the stance line; both below 1 cm (with tolerance) so that with the hip
    1 cm lower than at first contact (Condition 3) the whole path is under the ground, as the paper
    describes, while at first contact (Condition 2) only the stance touches it."""
    joint_margin_rad: float = 0.1
    tendon_speed_fraction: float = 0.5
    """Share of the no-load tendon speed the profile may use (loaded motors run slower)."""
    harmonics: int = 8
    stance_tol_m: float = 5e-4
    stride_tol_m: float = 1e-3
    swing_height_tol_m: float = 1e-3
    max_iterations: int = 200

    def __post_init__(self) -> None:
        positive = (
            "period_s", "dt_s", "contact_hip_height_m", "stride_length_m", "back_swing_height_m",
            "front_swing_height_m", "tendon_speed_fraction", "stance_tol_m", "stride_tol_m",
            "swing_height_tol_m",
        )
        for name in positive:
            _require(getattr(self, name) > 0, name, f"must be > 0, got {getattr(self, name)}")
        if self.stance_depth_m is not None:
            _require(self.stance_depth_m > 0, "stance_depth_m",
                     f"must be > 0 (below the hip), got {self.stance_depth_m}")
        _require(0 < self.stance_fraction < 1, "stance_fraction",
                 f"must be in (0, 1), got {self.stance_fraction}")
        _require(self.joint_margin_rad >= 0, "joint_margin_rad",
                 f"must be >= 0, got {self.joint_margin_rad}")
        _require(self.tendon_speed_fraction <= 1, "tendon_speed_fraction",
                 f"must be <= 1, got {self.tendon_speed_fraction}")
        _require(isinstance(self.harmonics, int) and self.harmonics >= 1, "harmonics",
                 f"must be an integer >= 1, got {self.harmonics!r}")
        _require(isinstance(self.max_iterations, int) and self.max_iterations >= 1,
                 "max_iterations", f"must be an integer >= 1, got {self.max_iterations!r}")
        ratio = self.period_s / self.dt_s
        _require(abs(ratio - round(ratio)) < 1e-6, "period_s",
                 f"{self.period_s} s is not a whole number of dt_s = {self.dt_s} s steps")
        n = round(ratio)
        _require(n >= 4 * self.harmonics + 2, "harmonics",
                 f"{self.harmonics} harmonics need at least {4 * self.harmonics + 2} samples "
                 f"per period, the period has {n}")
        stance_end = round(self.stance_fraction * n)
        _require(stance_end >= 2 and n - stance_end >= 5, "stance_fraction",
                 f"{self.stance_fraction} leaves {stance_end + 1} stance and "
                 f"{n - stance_end - 1} swing samples; need >= 3 and >= 4")

    @property
    def samples_per_period(self) -> int:
        return round(self.period_s / self.dt_s)

    def resolved_stance_depth_m(self, leg: LegGeometry) -> float:
        """The stance depth (m), filling in the default from the foot radius."""
        if self.stance_depth_m is not None:
            return self.stance_depth_m
        depth = self.contact_hip_height_m - leg.foot_radius_m
        _require(depth > 0, "contact_hip_height_m", f"{self.contact_hip_height_m} m is not above "
                 f"the foot radius {leg.foot_radius_m} m")
        return depth


@dataclass(frozen=True, eq=False)
class Trajectory:
    """One designed cycle sampled at ``spec.dt_s``: ``t`` (n,) s, ``q``/``dq``/``ddq`` (n, 2) in
    rad, rad/s, rad/s^2 (hip, knee), ``foot`` (n, 2) hip-frame (x, z) in m, ``stance`` (n,) mask.
    The sample after the last is the first one again (``t = period_s``)."""

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    foot: np.ndarray
    stance: np.ndarray
    period_s: float
    spec: TrajectorySpec
    leg: LegParameters
    stance_depth_m: float
    coefficients: np.ndarray = field(repr=False)
    """Fourier coefficients (2K+1, 2), rows [a0, a1, b1, ..., aK, bK]:
    q(t) = a0 + sum_k a_k cos(k w t) + b_k sin(k w t), w = 2 pi / period."""

    def evaluate(self, time_s: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, dq, ddq (m, 2) at any times (s), from the Fourier series (periodic in the period)."""
        time = np.atleast_1d(np.asarray(time_s, dtype=float))
        basis, d_basis, dd_basis = fourier_basis(time, self.period_s, self.spec.harmonics)
        c = self.coefficients
        return basis @ c, d_basis @ c, dd_basis @ c

    def foot_polygon(self) -> np.ndarray:
        """Closed desired foot path (n + 1, 2) in the hip frame (x, z), m; last vertex = first."""
        return np.vstack([self.foot, self.foot[:1]])

    def foot_area_m2(self) -> float:
        """Area (m^2) enclosed by the closed foot path (shoelace formula)."""
        x, z = self.foot[:, 0], self.foot[:, 1]
        return float(0.5 * abs(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1))))

    def tendon_speeds(self) -> np.ndarray:
        """Tendon path speeds (n, 3) in m/s, moment arms times joint speeds (M1, M2, M3)."""
        return self.dq @ self.leg.geometry.moment_arm_matrix.T


def fourier_basis(
    time_s: np.ndarray, period_s: float, harmonics: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fourier basis (m, 2K+1) at the given times and its first and second time derivatives."""
    omega = 2 * np.pi / period_s
    k = np.arange(1, harmonics + 1)
    phase = np.outer(time_s, k * omega)
    cos, sin = np.cos(phase), np.sin(phase)
    kw = k * omega
    ones, zeros = np.ones((len(time_s), 1)), np.zeros((len(time_s), 1))
    basis = np.hstack([ones, _interleave(cos, sin)])
    d_basis = np.hstack([zeros, _interleave(-kw * sin, kw * cos)])
    dd_basis = np.hstack([zeros, _interleave(-(kw**2) * cos, -(kw**2) * sin)])
    return basis, d_basis, dd_basis


def design_trajectory(params: ParameterSet | LegParameters, spec: TrajectorySpec) -> Trajectory:
    """Optimise a periodic hip/knee profile meeting ``spec``; raises TrajectoryInfeasibleError
    naming the constraint group that cannot be met. CasADi builds and solves the problem under
    :func:`cosim.interrupts.kept_interrupts`, so a Ctrl-C it swallows is raised after it."""
    with kept_interrupts():
        return _design(as_leg_parameters(params), spec)


def _design(leg: LegParameters, spec: TrajectorySpec) -> Trajectory:
    """The design of :func:`design_trajectory`, for a leg's parameters."""
    problem = _Problem(leg, spec)
    problem.check_request()
    guess = problem.initial_guess()
    coefficients, status = problem.solve(guess, with_limits=True)
    if not problem.violations(coefficients):
        return problem.trajectory(coefficients)
    # Diagnose: can the path be drawn at all, ignoring the joint margins and tendon speeds?
    path_only, path_status = problem.solve(guess, with_limits=False)
    violations = problem.violations(path_only)
    geometric = [(name, amount) for name, amount in violations if not _is_limit(name)]
    if geometric:
        raise TrajectoryInfeasibleError(
            "design_trajectory: the foot path itself cannot be drawn, even ignoring joint "
            f"margins and tendon speeds (ipopt: {path_status}); violated: {_describe(geometric)}",
            tuple(name for name, _ in geometric),
        )
    if not violations:
        return problem.trajectory(path_only)
    raise TrajectoryInfeasibleError(
        f"design_trajectory: no profile meets the request (ipopt: {status}); the path can be "
        f"drawn, but the best one ignoring the limits violates: {_describe(violations)}",
        tuple(name for name, _ in violations),
    )


def _is_limit(group: str) -> bool:
    return group.startswith(("joint margin", "tendon speed"))


def _describe(violations: list[tuple[str, float]]) -> str:
    return "; ".join(f"{name} by {amount:.3g} {_unit(name)}" for name, amount in violations)


def _unit(group: str) -> str:
    if group.startswith("joint margin"):
        return "rad"
    if group.startswith(("tendon speed", "stance direction", "swing direction")):
        return "m/s"
    return "m"


class _Problem:
    """The sampled constraint groups of one request, in numpy (checks) and CasADi (solve)."""

    def __init__(self, params: LegParameters, spec: TrajectorySpec) -> None:
        self.params, self.leg, self.spec = params, params.geometry, spec
        self.n = spec.samples_per_period
        self.t = np.arange(self.n) * spec.dt_s
        self.basis = fourier_basis(self.t, spec.period_s, spec.harmonics)
        self.depth = spec.resolved_stance_depth_m(self.leg)
        self.stance_end = round(spec.stance_fraction * self.n)
        self.stance = list(range(self.stance_end + 1))
        self.swing = list(range(self.stance_end + 1, self.n))
        half = len(self.swing) // 2
        self.back, self.front = self.swing[:half], self.swing[half:]
        self.back_apex = self.back[len(self.back) // 2]
        self.front_apex = self.front[len(self.front) // 2]
        self.x_front = spec.stride_center_x_m + spec.stride_length_m / 2
        self.x_back = spec.stride_center_x_m - spec.stride_length_m / 2
        self.v_max = spec.tendon_speed_fraction * params.max_tendon_speed_m_s
        m = spec.joint_margin_rad
        self.q_low = self.leg.joint_limits_rad[:, 0] + m
        self.q_high = self.leg.joint_limits_rad[:, 1] - m

    # --- checks before solving ------------------------------------------------------------------

    def check_request(self) -> None:
        """Necessary conditions that need no solve: margins, reach of the stance, tendon speed."""
        for j, joint in enumerate(JOINTS):
            if self.q_low[j] >= self.q_high[j]:
                lo, hi = self.leg.joint_limits_rad[j]
                _infeasible(
                    f"joint margin ({joint})",
                    f"joint_margin_rad = {self.spec.joint_margin_rad} rad leaves no room in the "
                    f"{joint} range [{lo}, {hi}] rad",
                )
        reach = self.leg.max_reach_m
        if self.depth >= reach:
            _infeasible("stance reach", f"stance depth {self.depth} m is not within the leg's "
                                        f"reach {reach} m")
        xs = np.linspace(self.x_back, self.x_front, 41)
        q = inverse_kinematics(self.leg, xs, np.full_like(xs, -self.depth))
        bad = ~self._within_margins(q)
        if np.any(bad):
            _infeasible(
                "stance reach",
                f"the stance point x = {xs[np.argmax(bad)]:.4f} m at depth {self.depth} m is out "
                f"of reach with the joints {self.spec.joint_margin_rad} rad inside their limits "
                f"(stride {self.spec.stride_length_m} m centred at "
                f"{self.spec.stride_center_x_m} m)",
            )
        self._check_swing_apexes()
        self._check_tendon_speed_bound(q[-1], q[0])

    def _within_margins(self, q: np.ndarray) -> np.ndarray:
        inside = np.all((q >= self.q_low) & (q <= self.q_high), axis=1)
        return ~np.isnan(q[:, 0]) & inside

    def _check_swing_apexes(self) -> None:
        """Each apex lies between the stride centre and its stride end (the swing moves forward
        monotonically), so some point there at the requested height must be reachable."""
        s = self.spec
        for name, height, (x0, x1) in (
            ("back swing height", s.back_swing_height_m, (self.x_back, s.stride_center_x_m)),
            ("front swing height", s.front_swing_height_m, (s.stride_center_x_m, self.x_front)),
        ):
            xs = np.linspace(x0 - s.stride_tol_m, x1 + s.stride_tol_m, 81)
            z = -self.depth + height - s.swing_height_tol_m
            if not np.any(self._within_margins(inverse_kinematics(self.leg, xs, z + 0 * xs))):
                _infeasible(
                    name,
                    f"{height} m above the stance line (z = {z:.4f} m) is out of reach with the "
                    f"joints {s.joint_margin_rad} rad inside their limits for every x in "
                    f"[{x0:.4f}, {x1:.4f}] m",
                )

    def _check_tendon_speed_bound(self, q_front: np.ndarray, q_back: np.ndarray) -> None:
        excursion = self.leg.moment_arm_matrix @ (q_back - q_front)
        s = self.spec
        shortest = min(s.stance_fraction, 1 - s.stance_fraction) * s.period_s
        for i, tendon in enumerate(TENDONS):
            need = abs(excursion[i]) / shortest
            if need > self.v_max:
                _infeasible(
                    f"tendon speed ({tendon})",
                    f"tendon {tendon} must travel {abs(excursion[i]):.4g} m in {shortest:.4g} s "
                    f"(>= {need:.4g} m/s) but the motor gives {self.v_max:.4g} m/s "
                    f"(tendon_speed_fraction = {self.spec.tendon_speed_fraction})",
                )

    # --- the sampled constraint groups ---------------------------------------------------------

    def _groups(self, q, dq, foot, foot_v) -> dict[str, list]:
        """Constraint groups as lists of expressions that must be <= 0 (numpy or CasADi)."""
        s, tol = self.spec, self.spec.stance_tol_m
        x, z = foot[:, 0], foot[:, 1]
        h = z + self.depth
        stance = self.stance
        tendon = dq @ self.leg.moment_arm_matrix.T
        groups = {
            "stance depth": [h[stance] - tol, -h[stance] - tol],
            "below stance depth": [-h[self.swing] - tol],
            "stride length": [
                _abs_pair(x[0] - self.x_front, s.stride_tol_m),
                _abs_pair(x[self.stance_end] - self.x_back, s.stride_tol_m),
            ],
            "stance direction": [foot_v[stance, 0]],
            "swing direction": [-foot_v[self.swing, 0]],
        }
        for name, window, apex, height, side in (
            ("back swing height", self.back, self.back_apex, s.back_swing_height_m, 1.0),
            ("front swing height", self.front, self.front_apex, s.front_swing_height_m, -1.0),
        ):
            groups[name] = [
                h[window] - height - s.swing_height_tol_m,
                height - s.swing_height_tol_m - h[apex],
                side * (x[apex] - s.stride_center_x_m),
            ]
        for j, joint in enumerate(JOINTS):
            groups[f"joint margin ({joint})"] = [
                q[:, j] - self.q_high[j], self.q_low[j] - q[:, j],
            ]
        for i, name in enumerate(TENDONS):
            groups[f"tendon speed ({name})"] = [
                tendon[:, i] - self.v_max, -tendon[:, i] - self.v_max,
            ]
        return groups

    def violations(self, coefficients: np.ndarray) -> list[tuple[str, float]]:
        """Violated groups with their largest violation (SI units), worst first."""
        q, dq, _ = (b @ coefficients for b in self.basis)
        foot = foot_position(self.leg, q)
        out = []
        for name, parts in self._groups(q, dq, foot, foot_velocity(self.leg, q, dq)).items():
            worst = max(float(np.max(np.atleast_1d(p))) for p in parts)
            if worst > _CHECK_SLACK:
                out.append((name, worst))
        return sorted(out, key=lambda item: -item[1])

    # --- the solve ------------------------------------------------------------------------------

    def initial_guess(self) -> np.ndarray:
        """Least-squares Fourier fit to the inverse kinematics of a hand-made reference path."""
        s = self.spec
        x = np.empty(self.n)
        h = np.zeros(self.n)
        stance, swing = np.array(self.stance), np.array(self.swing)
        x[stance] = self.x_front - s.stride_length_m * stance / self.stance_end
        u = (swing - self.stance_end) / (self.n - self.stance_end)
        x[swing] = self.x_back + s.stride_length_m * (1 - np.cos(np.pi * u)) / 2
        blend = 0.5 - 0.5 * np.cos(np.pi * u)
        heights = s.back_swing_height_m + (s.front_swing_height_m - s.back_swing_height_m) * blend
        h[swing] = heights * np.sin(np.pi * u) ** 0.5
        q = inverse_kinematics(self.leg, x, h - self.depth)
        q = np.where(np.isnan(q), np.nanmean(q, axis=0), q)
        basis = self.basis[0]
        return np.linalg.lstsq(basis, q, rcond=None)[0]

    def solve(self, guess: np.ndarray, with_limits: bool) -> tuple[np.ndarray, str]:
        """Run ipopt from ``guess`` (without the joint-margin and tendon-speed groups unless
        ``with_limits``); returns the coefficients reached and ipopt's status.

        The sampled joint angles and speeds are lifted into decision variables tied to the
        coefficients by linear equalities, so each nonlinear constraint touches one sample and the
        Hessian stays sparse; building derivatives of the dense form takes several seconds.
        """
        n, shape = self.n, guess.shape
        c = ca.MX.sym("c", *shape)
        q, dq = ca.MX.sym("q", n, 2), ca.MX.sym("dq", n, 2)
        basis, d_basis, _ = (ca.DM(b) for b in self.basis)
        qs, dqs = ca.SX.sym("qs", 2), ca.SX.sym("dqs", 2)
        per_sample = ca.Function(
            "foot_motion", [qs, dqs],
            [casadi_foot_position(self.leg)(qs), casadi_jacobian(self.leg)(qs) @ dqs],
        ).map(n)
        foot, foot_v = (v.T for v in per_sample(q.T, dq.T))
        ties = ca.vertcat(ca.vec(q - basis @ c), ca.vec(dq - d_basis @ c))
        groups = self._groups(q, dq, foot, foot_v)
        bounds = ca.vertcat(*(
            ca.vec(e) for name, parts in groups.items() if with_limits or not _is_limit(name)
            for e in parts
        ))
        nlp = {
            "x": ca.vertcat(ca.vec(c), ca.vec(q), ca.vec(dq)),
            "f": self._objective(ca.vec(c), foot_v),
            "g": ca.vertcat(ties, bounds),
        }
        solver = ca.nlpsol("trajectory", "ipopt", nlp, {
            "print_time": False,
            "ipopt": {"print_level": 0, "sb": "yes", "max_iter": self.spec.max_iterations,
                      "tol": 1e-8, "constr_viol_tol": 1e-9},
        })
        x0 = np.concatenate([guess.ravel(order="F"), (self.basis[0] @ guess).ravel(order="F"),
                             (self.basis[1] @ guess).ravel(order="F")])
        lbg = np.concatenate([np.zeros(ties.shape[0]), np.full(bounds.shape[0], -np.inf)])
        result, status = solve(solver, x0=x0, lbg=lbg, ubg=0)
        coefficients = np.array(result["x"])[: guess.size, 0]
        return coefficients.reshape(shape, order="F"), status

    def _objective(self, c: ca.MX, foot_v: ca.MX) -> ca.MX:
        """Smooth joints (mean squared acceleration, scaled) and an even stance speed."""
        s = self.spec
        omega = 2 * np.pi / s.period_s
        dd_basis = self.basis[2]
        per_joint = dd_basis.T @ dd_basis / (self.n * omega**4)
        smooth = ca.bilin(ca.DM(np.kron(np.eye(2), per_joint)), c, c)
        v_stance = -s.stride_length_m / (s.stance_fraction * s.period_s)
        stance_v = foot_v[: self.stance_end + 1, 0]
        even = ca.sumsqr(stance_v - v_stance) / ((self.stance_end + 1) * v_stance**2)
        return smooth + even

    def trajectory(self, coefficients: np.ndarray) -> Trajectory:
        q, dq, ddq = (b @ coefficients for b in self.basis)
        stance = np.zeros(self.n, dtype=bool)
        stance[: self.stance_end + 1] = True
        arrays = [self.t, q, dq, ddq, foot_position(self.leg, q), stance, coefficients]
        for a in arrays:
            a.setflags(write=False)
        t, q, dq, ddq, foot, stance, coefficients = arrays
        return Trajectory(t=t, q=q, dq=dq, ddq=ddq, foot=foot, stance=stance,
                          period_s=self.spec.period_s, spec=self.spec, leg=self.params,
                          stance_depth_m=self.depth, coefficients=coefficients)


def _abs_pair(value, tol):
    """``|value| <= tol`` as two expressions that must be <= 0, stacked."""
    if isinstance(value, ca.MX):
        return ca.vertcat(value - tol, -value - tol)
    return np.array([value - tol, -value - tol])


def _interleave(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.empty((a.shape[0], 2 * a.shape[1]))
    out[:, 0::2], out[:, 1::2] = a, b
    return out


def _require(ok: bool, name: str, message: str) -> None:
    if not ok:
        raise TrajectoryInfeasibleError(f"TrajectorySpec.{name} {message}", (f"spec.{name}",))


def _infeasible(constraint: str, message: str) -> None:
    raise TrajectoryInfeasibleError(f"design_trajectory: {constraint}: {message}", (constraint,))


