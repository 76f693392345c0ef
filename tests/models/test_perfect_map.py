"""The perfect-map inverse map: hand statics, the motor law inverted, the plant in the air."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.errors import InputError
from models import PAPER_BIPED_PRIOR
from models.biped_forces import pack_parameters
from models.biped_params import load_biped_parameters
from models.perfect_map import PlantInverseMap, held_tension, motor_voltage, output_torque


@pytest.fixture(scope="module")
def params():
    return load_biped_parameters(PAPER_BIPED_PRIOR)


def _gravity_torques(p, q_hip: float, q_knee: float) -> np.ndarray:
    """Hand statics: the (hip, knee) torques that hold the leg still against gravity. The hip
    carries both segments' weight moments (thigh COM at c1 along the thigh, shank COM at l1
    along the thigh then c2 along the shank at q_hip - q_knee); the knee the shank's, opposite
    in sign as the knee angle is subtracted."""
    g, phi = p.gravity, q_hip - q_knee
    hip = g * (p.thigh_mass * p.thigh_com * math.sin(q_hip)
               + p.shank_mass * (p.thigh_length * math.sin(q_hip) + p.shank_com * math.sin(phi)))
    knee = -g * p.shank_mass * p.shank_com * math.sin(phi)
    return np.array([hip, knee])


@pytest.mark.parametrize("pose", [(0.3, 0.5), (-0.2, 0.1), (0.5, 0.9)])
def test_tensions_of_a_leg_at_rest_balance_gravity(params, pose) -> None:
    leg = PlantInverseMap(params, "l")
    x = np.array([*pose, 0.0, 0.0, 0.0, 0.0])
    tensions = leg.tensions(x)
    np.testing.assert_allclose(params.routing.T @ tensions, _gravity_torques(params, *pose),
                               rtol=1e-9, atol=1e-12)
    assert tensions.min() == pytest.approx(leg.pretension_n)  # minimum norm: one at the floor


def test_the_leg_hanging_straight_needs_only_the_pretension(params) -> None:
    tensions = PlantInverseMap(params, "r", pretension_n=2.0).tensions(np.zeros(6))
    np.testing.assert_allclose(tensions, [2.0, 2.0, 2.0], atol=1e-12)


def test_the_voltage_found_makes_the_law_deliver_the_tension(params) -> None:
    p = pack_parameters(params)
    for tension, exc, rate in [(5.0, 0.002, 0.03), (40.0, -0.004, -0.05), (8.0, 0.0, 0.0)]:
        volts = motor_voltage(tension, exc, rate, 0.0, p)
        assert 0.0 < volts < params.pwm_max_voltage
        assert output_torque(volts, tension, exc, rate, p) == pytest.approx(0.0, abs=1e-9)


def test_a_tension_below_what_pwm_zero_holds_gives_zero_volts(params) -> None:
    p = pack_parameters(params)
    rate = -0.2  # the tendon pays out fast: the braking motor pulls by its back-EMF
    floor = held_tension(0.0, 0.0, rate, 0.0, p)
    assert floor > 1.0
    assert motor_voltage(0.5 * floor, 0.0, rate, 0.0, p) == pytest.approx(0.0, abs=1e-9)


def test_evaluate_gives_three_pwm_in_range(params) -> None:
    leg = PlantInverseMap(params, "l")
    pwm = leg.evaluate(np.array([0.3, 0.5, 1.0, -1.0, 5.0, 3.0]))
    assert pwm.shape == (3,)
    assert np.all((pwm >= 0.0) & (pwm <= params.pwm_max_count))


def test_bad_leg_and_pretension_are_refused(params) -> None:
    with pytest.raises(InputError, match="leg must be one of"):
        PlantInverseMap(params, "x")
    with pytest.raises(InputError, match="pretension_n"):
        PlantInverseMap(params, "l", pretension_n=-1.0)


@pytest.mark.slow
def test_played_through_the_tracker_the_plant_follows_the_path_in_the_air(params) -> None:
    """Condition 1 (hip 0.60 m), compiled plant, from the path's start pose, 4 cycles with the
    first left out: measured RMS 0.006 / 0.009 rad (left hip / knee), 0.006 / 0.012 rad
    (right), foot 1.4 mm; asserted: below 0.02 rad and 3 mm."""
    from controllers.tracking import TrackingUnit
    from controllers.trajectory import TrajectorySpec, design_trajectory
    from cosim.master import Master
    from cosim.parameters import load_parameters
    from cosim.system import System
    from models.biped import BipedPlant
    from models.leg import foot_position

    trajectory = design_trajectory(load_parameters(PAPER_BIPED_PRIOR), TrajectorySpec())
    maps = {leg: PlantInverseMap(params, leg) for leg in ("l", "r")}
    tracker = TrackingUnit("tracker", trajectory, maps)
    system = System("air")
    system.add_unit(tracker)
    system.add_unit(BipedPlant("plant", params=PAPER_BIPED_PRIOR, backend="compiled"))
    for leg in ("l", "r"):
        for m in (1, 2, 3):
            system.connect(f"tracker.pwm_{leg}{m}", f"plant.pwm_{leg}{m}")
    system.set_parameter("plant.hip_height", 0.60)
    for leg in ("l", "r"):
        start = tracker.desired(leg, 0.0)
        system.set_parameter(f"plant.start_q_hip_{leg}", float(start[0]))
        system.set_parameter(f"plant.start_q_knee_{leg}", float(start[1]))
    names = [f"{u}.{v}_{j}_{leg}" for leg in ("l", "r") for j in ("hip", "knee")
             for u, v in (("plant", "q"), ("tracker", "q_des"))]
    master = Master(system.build(base_step=0.005), algorithm="gauss-seidel")
    rec = master.record(names, every=1)
    master.initialize(start_time=0.0)
    master.run(4 * trajectory.period_s)
    master.terminate()
    settled = np.asarray(rec.time) > trajectory.period_s
    for leg in ("l", "r"):
        q, q_des = (np.column_stack([np.asarray(rec[f"{u}.{v}_{j}_{leg}"])
                                     for j in ("hip", "knee")])[settled]
                    for u, v in (("plant", "q"), ("tracker", "q_des")))
        rms = np.sqrt(np.mean((q - q_des) ** 2, axis=0))
        foot = np.linalg.norm(foot_position(params.leg, q) - foot_position(params.leg, q_des),
                              axis=1)
        assert np.all(rms < 0.02), (leg, rms)
        assert np.sqrt(np.mean(foot**2)) < 0.003, leg
