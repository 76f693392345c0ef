"""The leg's geometry and kinematics, the one source for the plant, the controllers and the
experiments (it imports no plant code, so controllers may use it).

Conventions (those of ``models/params/paper_biped.toml``): planar leg in the hip frame, x forward,
z up; q = (hip, knee) in rad, hip from the downward vertical (positive swings the foot forward),
knee positive = flexion; foot centre x = L1 sin(q1) + L2 sin(q1 - q2),
z = -L1 cos(q1) - L2 cos(q1 - q2).

The kinematics is written once over an array namespace ``xp`` (``numpy``, or ``casadi`` for
trajectory design), so the numpy values and the CasADi expressions are the same formula.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType
from typing import Any

import casadi as ca
import numpy as np

from cosim.errors import ParameterFileError
from cosim.parameters import ParameterSet

JOINTS: tuple[str, ...] = ("hip", "knee")
TENDONS: tuple[str, ...] = ("M1", "M2", "M3")
_LENGTH_RANGE_M = (0.01, 2.0)
_JOINT_RANGE_RAD = (-3.2, 3.2)


@dataclass(frozen=True)
class LegGeometry:
    """One leg in SI units: segment lengths, ball foot, joint limits (hip, knee), tendon routing."""

    thigh_length_m: float
    shank_length_m: float
    foot_radius_m: float
    hip_limits_rad: tuple[float, float]
    knee_limits_rad: tuple[float, float]
    moment_arms_m: tuple[tuple[float, float], ...]

    @classmethod
    def from_parameter_set(cls, params: ParameterSet) -> LegGeometry:
        """Read ``[geometry]``, the joint ranges of ``[joint_limits]`` and
        ``routing.moment_arms``, checking units, ranges, shapes and min < max."""
        limits = {}
        for joint in JOINTS:
            lo, hi = (float(params.require(f"joint_limits.{joint}_{end}", "rad",
                                           minimum=_JOINT_RANGE_RAD[0],
                                           maximum=_JOINT_RANGE_RAD[1])) for end in ("min", "max"))
            if lo >= hi:
                raise ParameterFileError(
                    f"{params.origin}: joint_limits.{joint}_min = {lo} rad must be < "
                    f"joint_limits.{joint}_max = {hi} rad")
            limits[joint] = (lo, hi)
        arms = params.require("routing.moment_arms", "m", minimum=-0.2, maximum=0.2, shape=(3, 2))
        return cls(
            thigh_length_m=float(params.require("geometry.thigh_length", "m",
                                                minimum=_LENGTH_RANGE_M[0],
                                                maximum=_LENGTH_RANGE_M[1])),
            shank_length_m=float(params.require("geometry.shank_length", "m",
                                                minimum=_LENGTH_RANGE_M[0],
                                                maximum=_LENGTH_RANGE_M[1])),
            foot_radius_m=float(params.require("geometry.foot_radius", "m", minimum=0.0,
                                               maximum=0.2)),
            hip_limits_rad=limits["hip"],
            knee_limits_rad=limits["knee"],
            moment_arms_m=tuple((float(a), float(b)) for a, b in arms),
        )

    @property
    def joint_limits_rad(self) -> np.ndarray:
        """Joint limits (2, 2) in rad: rows (hip, knee), columns (min, max)."""
        return np.array([self.hip_limits_rad, self.knee_limits_rad])

    @property
    def moment_arm_matrix(self) -> np.ndarray:
        """Moment arms R (3, 2) in m: tendon speed (m/s) = R @ joint speed (rad/s), tau = R^T T."""
        return np.array(self.moment_arms_m)

    @property
    def max_reach_m(self) -> float:
        """Hip-to-foot-centre distance with the knee straight, m."""
        return self.thigh_length_m + self.shank_length_m


# -- written once over the namespace xp (numpy or casadi) ------------------------------------------
def segment_directions(hip: Any, knee: Any, xp: ModuleType = np) -> tuple[tuple[Any, Any], ...]:
    """Unit vectors (x, z) of the thigh (hip -> knee) and of the shank (knee -> foot centre)."""
    return (xp.sin(hip), -xp.cos(hip)), (xp.sin(hip - knee), -xp.cos(hip - knee))


def knee_and_foot(leg: LegGeometry, hip: Any, knee: Any,
                  xp: ModuleType = np) -> tuple[tuple[Any, Any], tuple[Any, Any]]:
    """Knee joint and foot centre (x, z) in the hip frame, m."""
    (tx, tz), (sx, sz) = segment_directions(hip, knee, xp)
    l1, l2 = leg.thigh_length_m, leg.shank_length_m
    return (l1 * tx, l1 * tz), (l1 * tx + l2 * sx, l1 * tz + l2 * sz)


def jacobian_entries(leg: LegGeometry, hip: Any, knee: Any,
                     xp: ModuleType = np) -> tuple[tuple[Any, Any], tuple[Any, Any]]:
    """d(foot x, z)/d(hip, knee) in m/rad, rows (x, z): each segment's direction turned by 90
    degrees, times its length; the knee moves the shank only, the other way round."""
    (tx, tz), (sx, sz) = segment_directions(hip, knee, xp)
    l1, l2 = leg.thigh_length_m, leg.shank_length_m
    return (-l1 * tz - l2 * sz, l2 * sz), (l1 * tx + l2 * sx, -l2 * sx)


# -- numpy: q (..., 2) ---------------------------------------------------------------------------
def knee_position(leg: LegGeometry, q: np.ndarray) -> np.ndarray:
    """Knee joint (..., 2) = (x, z) in the hip frame, m, of joint angles q (..., 2) in rad."""
    q = np.asarray(q, dtype=float)
    return np.stack(knee_and_foot(leg, q[..., 0], q[..., 1])[0], axis=-1)


def foot_position(leg: LegGeometry, q: np.ndarray) -> np.ndarray:
    """Foot centre (..., 2) = (x, z) in the hip frame, m, of joint angles q (..., 2) in rad."""
    q = np.asarray(q, dtype=float)
    return np.stack(knee_and_foot(leg, q[..., 0], q[..., 1])[1], axis=-1)


def foot_jacobian(leg: LegGeometry, q: np.ndarray) -> np.ndarray:
    """d(foot x, z)/d(hip, knee) (..., 2, 2) in m/rad of joint angles q (..., 2)."""
    q = np.asarray(q, dtype=float)
    rows = jacobian_entries(leg, q[..., 0], q[..., 1])
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def foot_velocity(leg: LegGeometry, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """Foot-centre velocity (..., 2) in m/s in the hip frame: J(q) @ dq, dq (..., 2) in rad/s."""
    return np.einsum("...ij,...j->...i", foot_jacobian(leg, q), np.asarray(dq, dtype=float))


def reach_m(leg: LegGeometry, knee: np.ndarray | float) -> np.ndarray:
    """Hip-to-foot-centre distance (m) at a knee angle (rad): the law of cosines."""
    l1, l2 = leg.thigh_length_m, leg.shank_length_m
    return np.sqrt(l1**2 + l2**2 + 2 * l1 * l2 * np.cos(knee))


def inverse_kinematics(leg: LegGeometry, foot_x: np.ndarray, foot_z: np.ndarray) -> np.ndarray:
    """Joint angles (n, 2) that put the foot centre at (x, z) m, knee-flexed branch (knee >= 0).

    Points out of reach give NaN rows, so callers can say which point failed.
    """
    x = np.atleast_1d(np.asarray(foot_x, dtype=float))
    z = np.atleast_1d(np.asarray(foot_z, dtype=float))
    l1, l2 = leg.thigh_length_m, leg.shank_length_m
    cos_knee = (x**2 + z**2 - l1**2 - l2**2) / (2 * l1 * l2)
    reachable = np.abs(cos_knee) <= 1.0
    knee = np.arccos(np.clip(cos_knee, -1.0, 1.0))
    hip = np.arctan2(x, -z) + np.arctan2(l2 * np.sin(knee), l1 + l2 * np.cos(knee))
    q = np.column_stack([hip, knee])
    q[~reachable] = np.nan
    return q


# -- CasADi: the same formulas as Functions of q[2] ---------------------------------------------
def casadi_foot_position(leg: LegGeometry) -> ca.Function:
    """``leg_fk(q[2]) -> foot[2]``: foot centre (x, z) in the hip frame, m."""
    q = ca.SX.sym("q", 2)
    foot = ca.vertcat(*knee_and_foot(leg, q[0], q[1], ca)[1])
    return ca.Function("leg_fk", [q], [foot], ["q"], ["foot"])


def casadi_knee_position(leg: LegGeometry) -> ca.Function:
    """``leg_knee(q[2]) -> knee[2]``: knee joint (x, z) in the hip frame, m."""
    q = ca.SX.sym("q", 2)
    knee = ca.vertcat(*knee_and_foot(leg, q[0], q[1], ca)[0])
    return ca.Function("leg_knee", [q], [knee], ["q"], ["knee"])


def casadi_jacobian(leg: LegGeometry) -> ca.Function:
    """``leg_jacobian(q[2]) -> J[2x2]``: d(foot x, z)/d(hip, knee), m/rad."""
    q = ca.SX.sym("q", 2)
    rows = jacobian_entries(leg, q[0], q[1], ca)
    jac = ca.vertcat(*(ca.horzcat(*row) for row in rows))
    return ca.Function("leg_jacobian", [q], [jac], ["q"], ["J"])
