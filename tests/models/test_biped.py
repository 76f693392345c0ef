"""The plant as a unit: contract, input checks, clipping, determinism, state round trip, FK."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.errors import InputError, LifecycleError
from cosim.parameters import load_parameters
from models import PAPER_BIPED, PAPER_BIPED_PRIOR, BipedPlant
from models.biped import MOTORS
from models.biped_params import load_biped_parameters
from tests.models.plant_runs import STEP, drive, random_pwm, started
from tests.unit_contract import check_unit_contract

ANGLES = ["q_hip_l", "q_knee_l", "q_hip_r", "q_knee_r"]
SOME_OUTPUTS = ANGLES + ["hip_x", "hip_z", "tension_l2", "current_r1", "contact_fn_l"]


def test_plant_passes_the_unit_contract():
    inputs = {f"pwm_{m}": 40.0 * (k + 1) for k, m in enumerate(MOTORS)}
    check_unit_contract(lambda: BipedPlant("plant", hip_height=0.39), inputs, steps=10)


def test_declares_the_briefed_inputs_outputs_and_parameters():
    plant = BipedPlant()
    names = {v.name for v in plant.variables}
    for m in MOTORS:
        assert {f"pwm_{m}", f"tension_{m}", f"current_{m}", f"motor_speed_{m}"} <= names
    for leg in ("l", "r"):
        for stem in ("q_hip", "q_knee", "dq_hip", "dq_knee", "ddq_hip", "ddq_knee", "foot_x",
                     "foot_z", "foot_hx", "foot_hz", "contact_fn"):
            assert f"{stem}_{leg}" in names
    assert {"hip_x", "hip_z", "hip_height", "ground_height", "tendon_stiffness",
            "tendon_damping"} <= names
    split = BipedPlant(mode="split")
    assert {v.name for v in split.inputs()} == {f"tension_{m}" for m in MOTORS}
    assert {f"excursion_{m}" for m in MOTORS} <= {v.name for v in split.outputs()}


def test_nan_pwm_is_refused_naming_input_and_time():
    plant = started()
    drive(plant, np.zeros((2, 6)), ["q_hip_l"])
    with pytest.raises(InputError, match=r"pwm_r2.*t=0.01 s.*non-finite"):
        plant.set("pwm_r2", math.nan)
    with pytest.raises(InputError, match="pwm_l1"):
        plant.set("pwm_l1", math.inf)


def test_unknown_mode_is_refused():
    with pytest.raises(InputError, match="mode"):
        BipedPlant(mode="hybrid")


def test_pwm_outside_0_255_is_clipped():
    pwm = random_pwm(np.random.default_rng(3), 0.3)
    over = np.where(pwm > 128, 400.0, -50.0)
    at_limits = np.where(pwm > 128, 255.0, 0.0)
    a = drive(started(), over, SOME_OUTPUTS)
    b = drive(started(), at_limits, SOME_OUTPUTS)
    for name in SOME_OUTPUTS:
        assert np.array_equal(a[name], b[name]), name


def test_identical_inputs_give_bit_identical_outputs():
    pwm = random_pwm(np.random.default_rng(11), 1.0, hold=0.1)
    outputs = [v.name for v in BipedPlant().outputs()]
    a = drive(started(hip_height=0.39), pwm, outputs)
    b = drive(started(hip_height=0.39), pwm, outputs)
    for name in outputs:
        assert np.array_equal(a[name], b[name]), name


def test_state_restored_reproduces_the_continuation_bit_for_bit():
    pwm = random_pwm(np.random.default_rng(5), 0.6, hold=0.1)
    plant = started(hip_height=0.39)
    drive(plant, pwm[:60], SOME_OUTPUTS)
    snapshot = plant.get_state()
    first = drive(plant, pwm[60:], SOME_OUTPUTS)
    plant.set_state(snapshot)
    assert plant.time == pytest.approx(0.3)
    again = drive(plant, pwm[60:], SOME_OUTPUTS)
    for name in SOME_OUTPUTS:
        assert np.array_equal(first[name], again[name]), name


def test_state_restored_in_ground_contact_keeps_the_friction_anchor():
    pwm = np.zeros((220, 6))
    pwm[:, :3] = (0.0, 20.0, 45.0)  # left leg sweeps back with a straight knee, foot on ground
    pwm[:, 4] = 60.0
    plant = started(hip_height=0.39, start_q_hip_l=0.3, start_q_knee_l=0.1, start_q_hip_r=-0.8,
                    start_q_knee_r=1.8)
    drive(plant, pwm[:160], SOME_OUTPUTS)
    assert plant.get("contact_fn_l") > 0.1
    snapshot = plant.get_state()
    first = drive(plant, pwm[160:], SOME_OUTPUTS)
    plant.set_state(snapshot)
    again = drive(plant, pwm[160:], SOME_OUTPUTS)
    for name in SOME_OUTPUTS:
        assert np.array_equal(first[name], again[name]), name


def test_foot_outputs_match_closed_form_and_exudyn_tree_kinematics():
    plant = started(hip_height=0.55, start_q_hip_l=0.4, start_q_knee_l=0.9,
                    start_q_hip_r=-0.3, start_q_knee_r=0.2)
    drive(plant, random_pwm(np.random.default_rng(2), 0.2), ["hip_x"])
    p = plant.physical_parameters
    hx, hz = plant.hip_position()
    for k, leg in enumerate(("l", "r")):
        qh, qk = plant.get(f"q_hip_{leg}"), plant.get(f"q_knee_{leg}")
        fx = p.thigh_length * math.sin(qh) + p.shank_length * math.sin(qh - qk)
        fz = -p.thigh_length * math.cos(qh) - p.shank_length * math.cos(qh - qk)
        assert plant.get(f"foot_hx_{leg}") == pytest.approx(fx, abs=1e-12)
        assert plant.get(f"foot_hz_{leg}") == pytest.approx(fz, abs=1e-12)
        assert plant.get(f"foot_x_{leg}") == pytest.approx(hx + fx, abs=1e-12)
        tree = plant.tree_foot_position(k)
        assert tree == pytest.approx([hx + fx, hz + fz], abs=1e-9)


def test_hip_height_parameter_sets_the_support_height():
    low = started(hip_height=0.45)  # the straight legs (0.415 m) clear the ground
    assert low.get("hip_z") == pytest.approx(0.45)
    assert started(hip_height=0.6).get("foot_z_l") == pytest.approx(0.2)


@pytest.mark.parametrize("supply", [8.5, 24.0])
def test_pwm_max_voltage_parameter_sets_the_motor_terminal_voltage(supply):
    # the motor equation, by hand: V = i R + k_t N w_out, with V = pwm / 255 * supply
    p = load_biped_parameters(load_parameters(PAPER_BIPED))
    plant = started(pwm_max_voltage=supply)
    out = drive(plant, np.full((20, 6), 200.0), ["current_l1", "motor_speed_l1"])
    volts = out["current_l1"] * p.terminal_resistance + (
        p.torque_constant * p.gear_ratio * out["motor_speed_l1"])
    assert np.allclose(volts, 200.0 / 255.0 * supply, rtol=1e-9)
    assert abs(out["motor_speed_l1"]).max() > 1.0  # the motor moved: back-EMF took part


def test_start_pose_has_just_taut_tendons():
    plant = started(start_q_hip_l=0.5, start_q_knee_l=0.7)
    drive(plant, np.zeros((1, 6)), ["q_hip_l"], step=1e-4)
    assert np.all(plant.tendon_tensions() < 0.5)
    assert plant.get("q_hip_l") == pytest.approx(0.5, abs=1e-3)


def test_fixed_parameter_cannot_change_after_initialisation():
    plant = started()
    with pytest.raises(InputError, match="hip_height"):
        plant.set("hip_height", 0.3)


def test_reset_returns_to_the_start_values():
    plant = started(start_q_hip_l=0.2)
    drive(plant, random_pwm(np.random.default_rng(1), 0.1), ["q_hip_l"])
    plant.reset()
    plant.enter_initialization_mode(0.0)
    plant.exit_initialization_mode()
    assert plant.get("q_hip_l") == pytest.approx(0.2)
    assert plant.time == 0.0


@pytest.mark.parametrize("backend", ["exudyn", "compiled"])
def test_feet_below_the_ground_at_the_start_pose_carry_the_carriage_instead_of_launching_it(
        backend):
    plant = started(hip_height=0.39, backend=backend)  # straight legs reach 0.415 m: 2.5 cm deep
    assert plant.get("contact_fn_l") < 1.0 and plant.get("contact_fn_r") < 1.0
    z0 = plant.get("hip_z")
    assert z0 == pytest.approx(0.40 + 0.015, abs=1e-9)  # resting on the feet, not on the support
    out = drive(plant, np.zeros((200, 6)), ["hip_z", "contact_fn_l"])
    assert np.max(out["hip_z"]) < z0 + 1e-3
    assert out["contact_fn_l"][-1] == pytest.approx(plant.get("contact_fn_r"), rel=0.05)


OPEN_LOOP_OUTPUTS = ("q_hip_l", "q_knee_r", "foot_hz_l", "tension_r3", "contact_fn_l", "hip_z")


@pytest.mark.parametrize("backend", ["compiled", "exudyn"])
def test_run_open_loop_gives_the_step_by_step_outputs_bit_for_bit(backend):
    pwm = random_pwm(np.random.default_rng(4), 0.6, hold=0.05)
    stepped = drive(started(backend=backend, hip_height=0.40), pwm, OPEN_LOOP_OUTPUTS)
    plant = started(backend=backend, hip_height=0.40)
    got = plant.run_open_loop(pwm, STEP, OPEN_LOOP_OUTPUTS)
    for i, name in enumerate(OPEN_LOOP_OUTPUTS):
        assert np.array_equal(got[:, i], stepped[name]), name
    assert plant.time == pytest.approx(len(pwm) * STEP, rel=1e-12)
    assert plant.get_real([plant.vr("pwm_r3")]) == [pwm[-1, 5]]


def test_run_open_loop_then_do_step_continues_like_the_step_by_step_run():
    pwm = random_pwm(np.random.default_rng(5), 0.4, hold=0.05)
    stepped = drive(started(), pwm, ["q_knee_l"])
    plant = started()
    plant.run_open_loop(pwm[:40], STEP, ["q_knee_l"])
    rest = drive(plant, pwm[40:], ["q_knee_l"])
    assert np.array_equal(rest["q_knee_l"], stepped["q_knee_l"][40:])


def test_run_open_loop_refuses_a_schedule_of_the_wrong_width():
    with pytest.raises(InputError, match=r"inputs must be \(steps, 6\), got \(10, 5\)"):
        started().run_open_loop(np.zeros((10, 5)), STEP, ["q_hip_l"])


def test_run_open_loop_refuses_a_non_finite_row_naming_it():
    pwm = np.zeros((10, 6))
    pwm[7, 2] = np.nan
    with pytest.raises(InputError, match="row 7 is not finite"):
        started().run_open_loop(pwm, STEP, ["q_hip_l"])


def test_run_open_loop_refuses_an_unknown_output_naming_it():
    with pytest.raises(InputError, match="no output named 'q_ankle_l'"):
        started().run_open_loop(np.zeros((3, 6)), STEP, ["q_ankle_l"])


def test_run_open_loop_before_initialisation_is_a_lifecycle_error():
    plant = BipedPlant("plant", params=PAPER_BIPED_PRIOR)
    with pytest.raises(LifecycleError, match="run_open_loop"):
        plant.run_open_loop(np.zeros((3, 6)), STEP, ["q_hip_l"])
