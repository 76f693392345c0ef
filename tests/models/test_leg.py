"""The leg's geometry and kinematics (models.leg): numpy and CasADi forms against hand numbers and
an independent rotation chain, the reader's checks, and every place that uses the kinematics
(trajectory design and its figure, the desired foot path of a trial, the plant's start pose, the
pictures) giving the same hand numbers.

Hand numbers: L1 = L2 = 0.20 m (the paper file), poses at multiples of 30 degrees, so every entry
is a rational multiple of 0.1 and sqrt(3)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from controllers.leg_parameters import LegParameters
from cosim.errors import ParameterFileError
from cosim.parameters import load_parameters
from experiments.trial.protocol import desired_for_leg
from models import PAPER_BIPED
from models.leg import (
    LegGeometry,
    casadi_foot_position,
    casadi_jacobian,
    casadi_knee_position,
    foot_jacobian,
    foot_position,
    foot_velocity,
    inverse_kinematics,
    knee_position,
    reach_m,
)
from models.render import BipedGeometry, BipedPose, leg_points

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
    return LegGeometry.from_parameter_set(params)


# -- the kinematics: CasADi (trajectory design) and numpy, one formula ---------------------------
def test_casadi_foot_and_knee_are_the_hand_positions(leg):
    fk, knee = casadi_foot_position(leg), casadi_knee_position(leg)
    for q, k, f in HAND_POSES:
        np.testing.assert_allclose(np.array(fk(q)).ravel(), f, rtol=0, atol=1e-15)
        np.testing.assert_allclose(np.array(knee(q)).ravel(), k, rtol=0, atol=1e-15)


def test_casadi_jacobian_is_the_hand_jacobian(leg):
    jac = np.array(casadi_jacobian(leg)(Q_HAND[3]))
    np.testing.assert_allclose(jac, JACOBIAN_HAND, rtol=0, atol=1e-15)


def test_numpy_foot_and_velocity_of_trajectory_design_are_the_hand_values(leg):
    np.testing.assert_allclose(foot_position(leg, Q_HAND), FOOT_HAND, rtol=0, atol=1e-15)
    np.testing.assert_allclose(knee_position(leg, Q_HAND), KNEE_HAND, rtol=0, atol=1e-15)
    np.testing.assert_allclose(foot_jacobian(leg, Q_HAND[3]), JACOBIAN_HAND, rtol=0, atol=1e-15)
    np.testing.assert_allclose(foot_velocity(leg, Q_HAND[3], [1.0, -2.0]), VELOCITY_HAND,
                               rtol=0, atol=1e-15)


def test_inverse_kinematics_recovers_the_hand_poses_with_flexed_knee(leg):
    flexed = Q_HAND[1:4]  # knee >= 0 (the straight pose at the edge of reach aside)
    q = inverse_kinematics(leg, FOOT_HAND[1:4, 0], FOOT_HAND[1:4, 1])
    np.testing.assert_allclose(q, flexed, rtol=0, atol=1e-7)


def test_reach_at_a_right_knee_is_the_hypotenuse(leg):
    assert reach_m(leg, math.pi / 2) == pytest.approx(0.2 * math.sqrt(2.0), abs=1e-15)
    assert reach_m(leg, 0.0) == pytest.approx(0.4, abs=1e-15)
    assert leg.max_reach_m == pytest.approx(0.4, abs=1e-15)


def _rotation(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def _rotation_chain(q: np.ndarray, thigh: float, shank: float) -> tuple[np.ndarray, np.ndarray]:
    """Knee and foot by chaining rotations of downward-pointing links (x forward, z up)."""
    down = np.array([0.0, -1.0])
    hip_frame = _rotation(q[0])
    knee = hip_frame @ (thigh * down)
    return knee, knee + hip_frame @ _rotation(-q[1]) @ (shank * down)


def _random_angles(n: int) -> np.ndarray:
    return np.random.default_rng(20261214).uniform(-np.pi, np.pi, size=(n, 2))


def test_numpy_and_casadi_forms_match_a_rotation_chain_to_1e_12(leg):
    q = _random_angles(300)
    fk, knee_fn = casadi_foot_position(leg).map(len(q)), casadi_knee_position(leg).map(len(q))
    chain = [_rotation_chain(row, leg.thigh_length_m, leg.shank_length_m) for row in q]
    knee_ref, foot_ref = (np.array(v) for v in zip(*chain, strict=True))
    np.testing.assert_allclose(foot_position(leg, q), foot_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(knee_position(leg, q), knee_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.array(fk(q.T)).T, foot_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.array(knee_fn(q.T)).T, knee_ref, rtol=0, atol=1e-12)


def test_jacobian_is_casadis_derivative_of_the_foot_position(leg):
    import casadi as ca

    qs = ca.SX.sym("q", 2)
    derived = ca.Function("d", [qs], [ca.jacobian(casadi_foot_position(leg)(qs), qs)])
    for q in _random_angles(50):
        np.testing.assert_allclose(foot_jacobian(leg, q), np.array(derived(q)), rtol=0, atol=1e-14)
        np.testing.assert_allclose(np.array(casadi_jacobian(leg)(q)), np.array(derived(q)),
                                   rtol=0, atol=1e-14)


def test_jacobian_matches_central_differences(leg):
    h = 1e-6
    for q in _random_angles(50):
        numeric = np.column_stack([
            (foot_position(leg, q + h * e) - foot_position(leg, q - h * e)) / (2 * h)
            for e in np.eye(2)
        ])
        np.testing.assert_allclose(foot_jacobian(leg, q), numeric, rtol=0, atol=1e-9)


def test_foot_velocity_of_many_samples_is_each_jacobian_times_its_joint_speed(leg):
    rng = np.random.default_rng(3)
    q, dq = _random_angles(40), rng.normal(size=(40, 2))
    expected = np.array([foot_jacobian(leg, a) @ b for a, b in zip(q, dq, strict=True)])
    np.testing.assert_allclose(foot_velocity(leg, q, dq), expected, rtol=0, atol=1e-15)


def test_inverse_kinematics_round_trips_through_forward_kinematics(leg):
    rng = np.random.default_rng(7)
    q = np.column_stack([rng.uniform(-1.0, 1.2, 300), rng.uniform(0.05, 2.2, 300)])
    foot = foot_position(leg, q)
    np.testing.assert_allclose(inverse_kinematics(leg, foot[:, 0], foot[:, 1]), q, rtol=0,
                               atol=1e-9)


def test_inverse_kinematics_marks_unreachable_points_nan(leg):
    q = inverse_kinematics(leg, np.array([0.0, 0.0]), np.array([-0.30, -0.41]))
    assert np.all(np.isfinite(q[0])) and np.all(np.isnan(q[1]))


def test_kinematics_uses_the_parameter_file_lengths(params):
    longer = LegGeometry.from_parameter_set(params.with_values({"geometry.shank_length": 0.30}))
    np.testing.assert_allclose(foot_position(longer, [0.0, 0.0]), [0.0, -0.50], atol=1e-15)
    np.testing.assert_allclose(np.array(casadi_foot_position(longer)([0.0, 0.0])).ravel(),
                               [0.0, -0.50], atol=1e-15)


# -- the reader ----------------------------------------------------------------------------------
def test_reader_gives_the_paper_geometry(leg):
    assert (leg.thigh_length_m, leg.shank_length_m, leg.foot_radius_m) == (0.20, 0.20, 0.015)
    limits = ((-1.12903, 1.16348), (-0.0585587, 2.22727))  # stage 2's best point
    assert (leg.hip_limits_rad, leg.knee_limits_rad) == limits
    np.testing.assert_array_equal(leg.moment_arm_matrix,
                                  [[0.015, 0.0], [-0.015, 0.015], [0.0, -0.015]])
    np.testing.assert_array_equal(leg.joint_limits_rad, limits)


def test_reader_refuses_a_wrong_unit_naming_the_key(tmp_path):
    text = PAPER_BIPED.read_text(encoding="utf-8")
    wrong = text.replace('thigh_length = { value = 0.20, unit = "m"',
                         'thigh_length = { value = 200.0, unit = "mm"')
    assert wrong != text
    path = tmp_path / "wrong_unit.toml"
    path.write_text(wrong, encoding="utf-8")
    with pytest.raises(ParameterFileError, match="geometry.thigh_length.*'mm'"):
        LegGeometry.from_parameter_set(load_parameters(path))


def test_reader_refuses_inverted_joint_limits_naming_both_keys(params):
    bad = params.with_values({"joint_limits.knee_min": 3.0})
    with pytest.raises(ParameterFileError, match="joint_limits.knee_min = 3.0 rad must be < "
                                                 "joint_limits.knee_max"):
        LegGeometry.from_parameter_set(bad)


@pytest.mark.parametrize("key, value", [("geometry.shank_length", 0.0),
                                        ("geometry.foot_radius", -0.01),
                                        ("joint_limits.hip_max", 4.0),
                                        ("routing.moment_arms", [[0.3, 0.0], [0.0, 0.0],
                                                                 [0.0, 0.0]])])
def test_reader_refuses_out_of_range_values_naming_the_key(params, key, value):
    with pytest.raises(ParameterFileError, match=key):
        LegGeometry.from_parameter_set(params.with_values({key: value}))


@pytest.mark.slow
def test_importing_the_leg_module_loads_no_plant_code():
    import subprocess
    import sys

    code = ("import sys, models.leg, models.motor_parameters, controllers.trajectory; "
            "print(sorted(m for m in sys.modules if m.startswith('models') or m == 'exudyn'))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ("['models', 'models.leg', 'models.motor_parameters', "
                                  "'models.parameter_files']")


# -- experiments: the desired foot path -----------------------------------------------------------
def test_protocol_desired_foot_is_the_hand_position(params):
    track = {"tracker.q_des_hip_l": Q_HAND[:, 0], "tracker.q_des_knee_l": Q_HAND[:, 1]}
    designed_for = LegParameters.from_parameter_set(params)
    q, foot = desired_for_leg(track, SimpleNamespace(leg=designed_for), "l")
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


def test_trajectory_figure_draws_the_leg_through_the_hand_knee(params):
    from matplotlib.figure import Figure

    from controllers.trajectory import Trajectory, TrajectorySpec
    from controllers.trajectory_figure import _draw_leg

    n = len(HAND_POSES)
    zeros = np.zeros_like(Q_HAND)
    trajectory = Trajectory(t=np.arange(n) * 0.1, q=Q_HAND, dq=zeros, ddq=zeros, foot=FOOT_HAND,
                            stance=np.ones(n, bool), period_s=0.1 * n, spec=TrajectorySpec(),
                            leg=LegParameters.from_parameter_set(params), stance_depth_m=0.4,
                            coefficients=np.zeros((3, 2)))
    ax = Figure().add_subplot()
    _draw_leg(ax, trajectory)
    drawn = [np.column_stack(line.get_data()) for line in ax.lines[:2]]
    for points, index in zip(drawn, (n // 3, 0), strict=True):
        np.testing.assert_allclose(points, [(0.0, 0.0), KNEE_HAND[index], FOOT_HAND[index]],
                                   rtol=0, atol=1e-15)
