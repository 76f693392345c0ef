"""The leg's kinematics and motor parameters, pinned to hand numbers through every place that uses
them: controllers (trajectory design, its figure), experiments (the desired foot path), the plant's
start pose, the pictures, and the three motor-parameter readers.

Hand numbers: L1 = L2 = 0.20 m (the paper file), poses at multiples of 30 degrees, so every entry
is a rational multiple of 0.1 and sqrt(3)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from controllers.kinematics import (  # noqa: E402
    knee_position,
    leg_forward_kinematics,
    leg_inverse_kinematics,
    leg_jacobian,
    leg_reach_m,
)
from controllers.leg_parameters import LegParameters  # noqa: E402
from controllers.trajectory import _numpy_foot, _numpy_jacobian  # noqa: E402
from cosim.parameters import load_parameters  # noqa: E402
from experiments.protocol import desired_for_leg  # noqa: E402
from models import PAPER_BIPED, load_biped_parameters  # noqa: E402
from models.render import BipedGeometry, BipedPose, leg_points  # noqa: E402
from models.tendon_motor import MotorParameters  # noqa: E402

S3 = math.sqrt(3.0)
# (hip, knee) rad -> knee (x, z), foot (x, z) in the hip frame, m
HAND_POSES = [
    ((0.0, 0.0), (0.0, -0.2), (0.0, -0.4)),
    ((math.pi / 2, 0.0), (0.2, 0.0), (0.4, 0.0)),
    ((math.pi / 2, math.pi / 2), (0.2, 0.0), (0.2, -0.2)),
    ((math.pi / 6, math.pi / 2), (0.1, -0.1 * S3), (0.1 - 0.1 * S3, -0.1 * S3 - 0.1)),
    ((-math.pi / 3, -math.pi / 6), (-0.1 * S3, -0.1), (-0.1 * S3 - 0.1, -0.1 - 0.1 * S3)),
]
Q_HAND = np.array([q for q, _, _ in HAND_POSES])
KNEE_HAND = np.array([k for _, k, _ in HAND_POSES])
FOOT_HAND = np.array([f for _, _, f in HAND_POSES])
# d(foot)/d(hip, knee) at (pi/6, pi/2): [[L1 c1 + L2 c12, -L2 c12], [L1 s1 + L2 s12, -L2 s12]]
JACOBIAN_HAND = np.array([[0.1 * S3 + 0.1, -0.1], [0.1 - 0.1 * S3, 0.1 * S3]])
# foot velocity at (pi/6, pi/2) with dq = (1, -2) rad/s: J @ dq
VELOCITY_HAND = np.array([0.3 + 0.1 * S3, 0.1 - 0.3 * S3])


@pytest.fixture(scope="module")
def params():
    return load_parameters(PAPER_BIPED)


@pytest.fixture(scope="module")
def leg(params):
    return LegParameters.from_parameter_set(params)


# -- controllers: trajectory design ---------------------------------------------------------------
def test_casadi_foot_and_knee_are_the_hand_positions(params):
    fk, knee = leg_forward_kinematics(params), knee_position(params)
    for q, k, f in HAND_POSES:
        np.testing.assert_allclose(np.array(fk(q)).ravel(), f, rtol=0, atol=1e-15)
        np.testing.assert_allclose(np.array(knee(q)).ravel(), k, rtol=0, atol=1e-15)


def test_casadi_jacobian_is_the_hand_jacobian(params):
    jac = np.array(leg_jacobian(params)(Q_HAND[3]))
    np.testing.assert_allclose(jac, JACOBIAN_HAND, rtol=0, atol=1e-15)


def test_numpy_foot_and_velocity_of_trajectory_design_are_the_hand_values(leg):
    np.testing.assert_allclose(_numpy_foot(leg, Q_HAND), FOOT_HAND, rtol=0, atol=1e-15)
    jac = _numpy_jacobian(leg, Q_HAND[3:4])[0]
    np.testing.assert_allclose(jac, JACOBIAN_HAND, rtol=0, atol=1e-15)
    np.testing.assert_allclose(jac @ [1.0, -2.0], VELOCITY_HAND, rtol=0, atol=1e-15)


def test_inverse_kinematics_recovers_the_hand_poses_with_flexed_knee(leg):
    flexed = Q_HAND[1:4]  # knee >= 0 (the straight pose at the edge of reach aside)
    q = leg_inverse_kinematics(leg, FOOT_HAND[1:4, 0], FOOT_HAND[1:4, 1])
    np.testing.assert_allclose(q, flexed, rtol=0, atol=1e-7)


def test_reach_at_a_right_knee_is_the_hypotenuse(leg):
    assert leg_reach_m(leg, math.pi / 2) == pytest.approx(0.2 * math.sqrt(2.0), abs=1e-15)
    assert leg_reach_m(leg, 0.0) == pytest.approx(0.4, abs=1e-15)


# -- experiments: the desired foot path -----------------------------------------------------------
def test_protocol_desired_foot_is_the_hand_position(leg):
    track = {"tracker.q_des_hip_l": Q_HAND[:, 0], "tracker.q_des_knee_l": Q_HAND[:, 1]}
    q, foot = desired_for_leg(track, SimpleNamespace(leg=leg), "l")
    np.testing.assert_array_equal(q, Q_HAND)
    np.testing.assert_allclose(foot, FOOT_HAND, rtol=0, atol=1e-15)


# -- models: pictures and the plant's start pose --------------------------------------------------
def test_render_leg_points_are_the_hand_positions_about_the_hip():
    geom = BipedGeometry.from_parameters(PAPER_BIPED)
    for (qh, qk), k, f in HAND_POSES:
        pose = BipedPose(0.1, 0.5, qh, qk, 0.0, 0.0)
        pts = leg_points(geom, pose, "l")
        np.testing.assert_allclose(pts["knee"], np.add((0.1, 0.5), k), rtol=0, atol=1e-15)
        np.testing.assert_allclose(pts["foot"], np.add((0.1, 0.5), f), rtol=0, atol=1e-15)
        np.testing.assert_allclose(pts["thigh"], np.divide(k, 0.2), rtol=0, atol=1e-14)
        np.testing.assert_allclose(pts["shank"], np.subtract(f, k) / 0.2, rtol=0, atol=1e-14)


def test_plant_starts_lifted_so_the_lower_foot_touches_the_ground():
    from tests.models.plant_runs import started

    # right leg straight down reaches 0.40 m + 0.015 m foot radius below the hip; the hip at
    # 0.30 m puts its ball 0.115 m into the ground, so the carriage starts 0.115 m higher.
    # The left leg at 60 degrees reaches 0.20 m down and stays clear.
    plant = started(hip_height=0.30, start_q_hip_l=math.pi / 3, start_q_knee_l=0.0,
                    start_q_hip_r=0.0, start_q_knee_r=0.0)
    assert plant.get("hip_z") == pytest.approx(0.415, abs=1e-12)
    assert plant.get("foot_z_r") == pytest.approx(0.015, abs=1e-12)


# -- motor parameters: three readers, the same numbers --------------------------------------------
MOTOR_HAND = {  # the paper file's [motor], [pwm], [gearhead] and routing.spool_radius
    "pwm_max": 255.0, "supply_voltage": 24.0, "terminal_resistance": 10.0,
    "torque_constant": 0.0245, "rotor_inertia": 8.0e-8, "no_load_current": 0.02,
    "viscous_friction": 1.0e-7, "friction_velocity": 10.0, "gear_ratio": 21.0,
    "gear_efficiency": 0.75, "spool_radius": 0.008,
}


def test_tendon_motor_reads_the_paper_motor_numbers():
    mp = MotorParameters.from_parameter_set(PAPER_BIPED, inductive=True)
    for name, value in MOTOR_HAND.items():
        assert getattr(mp, name) == value, name
    assert mp.terminal_inductance == 0.0005
    assert MotorParameters.from_parameter_set(PAPER_BIPED).terminal_inductance == 0.0


def test_plant_reads_the_paper_motor_numbers():
    p = load_biped_parameters(PAPER_BIPED)
    assert (p.pwm_max_count, p.pwm_max_voltage, p.nominal_voltage) == (255.0, 24.0, 24.0)
    assert (p.terminal_resistance, p.terminal_inductance, p.torque_constant) == (10.0, 5e-4,
                                                                                 0.0245)
    assert (p.rotor_inertia, p.no_load_current, p.no_load_speed) == (8e-8, 0.02, 970.0)
    assert (p.motor_viscous_friction, p.motor_friction_velocity) == (1e-7, 10.0)
    assert (p.gear_ratio, p.gear_efficiency, p.spool_radius) == (21.0, 0.75, 0.008)


def test_controllers_read_the_paper_motor_speed(leg):
    assert (leg.no_load_speed_rad_s, leg.gear_ratio, leg.spool_radius_m) == (970.0, 21.0, 0.008)
    assert leg.max_tendon_speed_m_s == pytest.approx(970.0 / 21.0 * 0.008, rel=1e-15)


def test_trajectory_figure_draws_the_leg_through_the_hand_knee(leg):
    from matplotlib.figure import Figure

    from controllers.trajectory import Trajectory, TrajectorySpec
    from controllers.trajectory_figure import _draw_leg

    n = len(HAND_POSES)
    zeros = np.zeros_like(Q_HAND)
    trajectory = Trajectory(t=np.arange(n) * 0.1, q=Q_HAND, dq=zeros, ddq=zeros, foot=FOOT_HAND,
                            stance=np.ones(n, bool), period_s=0.1 * n, spec=TrajectorySpec(),
                            leg=leg, stance_depth_m=0.4, coefficients=np.zeros((3, 2)))
    ax = Figure().add_subplot()
    _draw_leg(ax, trajectory)
    drawn = [np.column_stack(line.get_data()) for line in ax.lines[:2]]
    for points, index in zip(drawn, (n // 3, 0), strict=True):
        np.testing.assert_allclose(points, [(0.0, 0.0), KNEE_HAND[index], FOOT_HAND[index]],
                                   rtol=0, atol=1e-15)
