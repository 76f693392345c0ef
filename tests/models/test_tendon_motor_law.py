"""The one tendon-motor law (models/tendon_motor_law.py) against hand calculations: gearhead
efficiency by power direction, the driver's decay mode at PWM off, the elasto-plastic stick."""

from __future__ import annotations

import numpy as np
import pytest

from models import PAPER_BIPED_PRIOR, load_biped_parameters
from models.tendon_motor_law import (
    gear_gain,
    moved_anchor,
    smooth_sign,
    stick_friction,
    tendon_motor,
    winding_drive,
)

P = load_biped_parameters(PAPER_BIPED_PRIOR)
ETA_F, ETA_B = P.gear_efficiency, P.gear_efficiency_back


def law(voltage: float, omega: float, brake: float = 1.0, switch_power: float = 1.0,
        stick: float = 0.0) -> tuple:
    """The law of one motor of the paper set with a slack tendon (torque, di/dt, T, i)."""
    return tendon_motor(voltage, 0.0, omega, 1.0, 0.0, 0.0, False, stick, P.pwm_max_voltage,
                        brake, P.terminal_resistance, 1.0, P.torque_constant, 0.0, 0.0,
                        P.motor_friction_velocity, P.gear_ratio, ETA_F, ETA_B, switch_power,
                        P.spool_radius, P.tendon_stiffness, P.tendon_damping, P.tendon_slack)


def test_gear_gain_is_eta_f_driving_and_one_over_eta_b_back_driven():
    assert gear_gain(0.02, 300.0, ETA_F, ETA_B, 1e-6) == pytest.approx(ETA_F, rel=1e-12)
    assert gear_gain(-0.02, 300.0, ETA_F, ETA_B, 1e-6) == pytest.approx(1 / ETA_B, rel=1e-12)
    assert gear_gain(0.02, 0.0, ETA_F, ETA_B, 1.0) == pytest.approx(0.5 * (ETA_F + 1 / ETA_B))
    # smooth: at a tenth of the switch power the gain has moved tanh(0.1) of the way
    half = 0.5 * (1 / ETA_B - ETA_F)
    assert gear_gain(0.001, 100.0, ETA_F, ETA_B, 1.0) == pytest.approx(
        0.5 * (ETA_F + 1 / ETA_B) - half * 0.0996679946, rel=1e-9)


def test_back_drive_torque_over_drive_torque_is_one_over_eta_f_eta_b():
    """The same motor torque, once driving (the output turns with it), once back-driven (the
    load turns the output against it): the output torques differ by 1 / (eta_f eta_b) = 2.0."""
    kt, r, n = P.torque_constant, P.terminal_resistance, P.gear_ratio
    omega = 2.0  # rad/s at the output; the motor shaft turns at 42 rad/s
    emf = kt * n * omega
    tau_m = kt * 1.0 / r  # 1 V above the back-EMF drives the motor forward
    drive, *_ = law(emf + 1.0, omega, switch_power=1e-9)
    back, *_ = law(emf + 1.0, -omega, switch_power=1e-9)  # the load drives it backward
    assert drive == pytest.approx(ETA_F * n * tau_m, rel=1e-12)
    assert back == pytest.approx(n * (kt * (emf + 1.0 + emf) / r) / ETA_B, rel=1e-12)
    ratio = (back / (kt * (2 * emf + 1.0) / r)) / (drive / tau_m)
    assert ratio == pytest.approx(1.0 / (ETA_F * ETA_B), rel=1e-12)
    assert ratio == pytest.approx(2.0, rel=1e-3)  # eta_b = 2 - 1/eta_f, eta_f = 0.75


@pytest.mark.parametrize(("brake", "expected"), [(1.0, "emf"), (0.0, "none")])
def test_unpowered_motor_brakes_with_back_emf_current_or_coasts_without(brake, expected):
    omega = 5.0  # rad/s at the output, turned by the tendon
    _, _, _, current = law(0.0, omega, brake=brake)
    emf = P.torque_constant * P.gear_ratio * omega  # 2.57 V
    want = -emf / P.terminal_resistance if expected == "emf" else 0.0
    assert current == pytest.approx(want, abs=1e-15)
    assert want == 0.0 or want == pytest.approx(-0.257, rel=1e-3)


def test_coasting_driver_drives_the_duty_times_supply_above_back_emf():
    v_full, emf = P.pwm_max_voltage, 2.0
    assert winding_drive(0.25 * v_full, v_full, 0.0, emf) == pytest.approx(0.25 * (v_full - emf))
    assert winding_drive(0.25 * v_full, v_full, 1.0, emf) == pytest.approx(0.25 * v_full - emf)
    assert winding_drive(v_full, v_full, 0.0, emf) == winding_drive(v_full, v_full, 1.0, emf)


def test_stick_holds_below_the_breakaway_and_slides_at_it():
    limit, k, d = P.gear_coulomb_torque, P.gear_stick_stiffness, P.gear_stick_damping
    assert stick_friction(1e-5, 0.0, 0.0, limit, k, d) == pytest.approx(-k * 1e-5)
    assert stick_friction(1.0, 0.0, 0.0, limit, k, d) == -limit
    # a step start drags the anchor to where the spring sits at the limit, no further
    assert moved_anchor(1.0, 0.0, limit, k, False) == pytest.approx(1.0 - limit / k)
    assert moved_anchor(1e-5, 0.0, limit, k, False) == 0.0
    assert moved_anchor(0.3, 0.0, limit, k, True) == 0.3


def test_smooth_sign_is_tanh_within_3e_16_and_saturates_without_overflow():
    x = np.concatenate([np.linspace(-40.0, 40.0, 200_001), [-1e300, -1e-300, 0.0, 1e-300, 1e300]])
    got = np.array([smooth_sign(v) for v in x])
    assert np.max(np.abs(got - np.tanh(x))) <= 3e-16
    assert smooth_sign(1e300) == 1.0 and smooth_sign(-1e300) == -1.0
