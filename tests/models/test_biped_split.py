"""Split mode through the master: plant (tensions in, excursions out) + TendonMotorUnit reproduces
the packaged monolithic plant, the gearhead's stick included (the unit carries the plant's law
with its anchor state).

Tolerance, justified: the Jacobi master holds each tendon tension constant over one coupling
step h while the tendon-motor unit extrapolates the excursion with its rate, so the coupled
system is the monolithic one with a zero-order-hold delay of about h on the tension: a
first-order coupling error. Over 2 s of naive babbling (every joint sweeps more than 0.3 rad;
in the first 1.5 s the left hip only 0.27 rad) it measures 1.16 mrad at h = 1 ms and 0.53 mrad
at 0.5 ms with stick, 1.11 and 0.51 mrad without (benchmarks/split_coupling.py, which also runs
2.5 and 5 ms). The test checks that the error at
1 ms is below 2 mrad and that halving h shrinks it at least by a factor 0.6: the split mode
converges to the monolithic model, so the residual is coupling error, not a modelling mismatch.
"""

from __future__ import annotations

import numpy as np
import pytest

from controllers.babbling import BabblingUnit
from cosim.master import Master
from cosim.system import System
from models.biped import MOTORS, BipedPlant
from models.tendon_motor import TendonMotorUnit

DURATION = 2.0
PWM_STEP = 0.005
ANGLES = [f"plant.q_{j}_{leg}" for leg in ("l", "r") for j in ("hip", "knee")]
START = {"hip_height": 0.6, "start_q_knee_l": 0.3, "start_q_knee_r": 0.3}


def _monolithic() -> np.ndarray:
    """The packaged monolithic plant, its motors (stick included) integrated inside."""
    s = System("monolithic")
    s.add_unit(BabblingUnit("babbler", kind="naive", seed=3))
    s.add_unit(BipedPlant("plant", **START))
    for m in MOTORS:
        s.connect(f"babbler.pwm_{m}", f"plant.pwm_{m}")
    return _run(s, PWM_STEP)


def _split(h: float, extrapolation: str = "zoh") -> np.ndarray:
    s = System("split")
    rate = int(round(PWM_STEP / h))
    s.add_unit(BabblingUnit("babbler", kind="naive", seed=3), rate=rate)
    s.add_unit(BipedPlant("plant", mode="split", **START))
    s.add_unit(TendonMotorUnit("tendons"))
    for m in MOTORS:
        s.connect(f"babbler.pwm_{m}", f"tendons.pwm_{m}")  # sampled: held
        s.connect(f"tendons.tension_{m}", f"plant.tension_{m}", extrapolation=extrapolation)
        s.connect(f"plant.excursion_{m}", f"tendons.excursion_{m}", extrapolation=extrapolation)
        s.connect(f"plant.excursion_rate_{m}", f"tendons.excursion_rate_{m}",
                  extrapolation=extrapolation)
    return _run(s, h)


def _run(system: System, h: float) -> np.ndarray:
    """Joint angles (n, 4) sampled every 5 ms, first column the time (s)."""
    master = Master(system.build(base_step=h), algorithm="jacobi")
    rec = master.record(ANGLES, every=int(round(PWM_STEP / h)))
    master.initialize(0.0)
    master.run(DURATION)
    return np.column_stack([rec.time] + [rec[a] for a in ANGLES])


@pytest.mark.slow
def test_split_mode_converges_to_the_monolithic_plant_with_gearhead_stick():
    mono = _monolithic()
    split_1ms, split_05ms = _split(0.001), _split(0.0005)
    assert np.array_equal(mono[:, 0], split_1ms[:, 0])  # same sample times
    assert np.ptp(mono[:, 1:], axis=0).min() > 0.3  # the babbling really moved every joint
    error_1ms = np.abs(mono[:, 1:] - split_1ms[:, 1:]).max()
    error_05ms = np.abs(mono[:, 1:] - split_05ms[:, 1:]).max()
    print(f"split vs monolithic: {error_1ms:.2e} rad at 1 ms, {error_05ms:.2e} rad at 0.5 ms")
    assert error_1ms < 0.002
    assert error_05ms < 0.6 * error_1ms


@pytest.mark.slow
def test_linear_extrapolation_cuts_the_split_coupling_error_severalfold():
    """The unit carries its excursions on with their rates, so the master gives them their
    value at the step's start (their mean would offset them by rate * h / 2, an error as large
    as the zero-order hold's) and the tension the mean of its linear extrapolation. Measured on
    this babbling: 1.52e-4 / 8.23e-5 rad at 1 / 0.5 ms against the hold's 1.16e-3 / 5.33e-4."""
    mono = _monolithic()
    for h in (0.001, 0.0005):
        linear = np.abs(mono[:, 1:] - _split(h, "linear")[:, 1:]).max()
        held = np.abs(mono[:, 1:] - _split(h)[:, 1:]).max()
        print(f"h = {h * 1e3:g} ms: linear {linear:.2e} rad, zoh {held:.2e} rad")
        assert linear < 0.3 * held
