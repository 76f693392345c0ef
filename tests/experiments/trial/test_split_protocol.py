"""The protocol with the tendon co-simulated as its own unit (``[plant] mode = "split"``): the
babbling record keeps the control-step grid and stays within the coupling error of the
monolithic plant's; the stiffness override reaches the tendon unit; the adaptive macro step
runs a whole trial."""

from __future__ import annotations

import numpy as np
import pytest

from experiments.batch.grid import expand
from experiments.trial.protocol import run_babbling, run_trial

from ..conftest import tiny_config

BABBLE = {"babbling.types": ["naive"], "babbling.duration_s": 2.0, "plant.backend": "compiled"}
ANGLES = [f"plant.q_{j}_{leg}" for leg in ("l", "r") for j in ("hip", "knee")]


def _babble(**overrides):
    cfg = tiny_config(seeds=[1], **{**BABBLE, **overrides})
    spec = expand(cfg)[0]
    from experiments.trial.protocol import _parameters_as_hashed, trial_seeds

    return run_babbling(cfg, _parameters_as_hashed(spec), "naive",
                        trial_seeds(1).babbling, lambda text: None)


@pytest.fixture(scope="module")
def monolithic():
    return _babble()


@pytest.mark.parametrize("coupling", [{"coupling.step_s": 5e-4}, {"coupling.rtol": 0.05}],
                         ids=["fixed", "adaptive"])
def test_split_babbling_follows_the_monolithic_plant_on_its_grid(monolithic, coupling):
    split = _babble(**{"plant.mode": "split", **coupling})
    np.testing.assert_allclose(split["time"], monolithic["time"], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(split["babbler.pwm_l1"], monolithic["babbler.pwm_l1"])
    assert max(np.ptp(monolithic[a]) for a in ANGLES) > 0.2  # the legs really moved
    error = max(np.abs(split[a] - monolithic[a]).max() for a in ANGLES)
    print(f"split babbling vs monolithic: {error:.2e} rad")
    assert error < 5e-3


def test_a_stiffness_override_of_the_plant_reaches_the_tendon_unit(monolithic):
    stiff = _babble(**{"plant.mode": "split", "plant.tendon_stiffness": 20000.0})
    soft = _babble(**{"plant.mode": "split", "plant.tendon_stiffness": 500.0})
    soft_mono = _babble(**{"plant.tendon_stiffness": 500.0})
    gap = max(np.abs(soft[a] - stiff[a]).max() for a in ANGLES)
    error = max(np.abs(soft[a] - soft_mono[a]).max() for a in ANGLES)
    assert gap > 10 * error, (gap, error)


@pytest.mark.slow
def test_a_split_trial_with_the_adaptive_step_runs_every_stage():
    cfg = tiny_config(seeds=[2], **{"babbling.types": ["natural"], "plant.backend": "compiled",
                                    "plant.mode": "split", "coupling.rtol": 0.1})
    result = run_trial(expand(cfg)[0])
    for cond in cfg.conditions:
        assert f"c{cond.id}.success" in result.metrics
        assert np.all(np.isfinite(result.series[f"c{cond.id}.q_hip_l"]))
    assert f"perfect_map.c{cfg.conditions[0].id}.success" in result.metrics


def test_a_split_track_stops_on_a_recorded_sample_past_the_success_distance():
    """The adaptive macro step ends between control steps; the stop is judged where the
    record samples (every control step), so its last sample is the one that reached it."""
    from controllers.tracking import TrackingUnit
    from cosim.system import System
    from experiments.trial.protocol import _parameters_as_hashed, _track, design, make_plant
    from models.perfect_map import PlantInverseMap

    cfg = tiny_config(seeds=[1], **{**BABBLE, "plant.mode": "split", "coupling.rtol": 0.1})
    params = _parameters_as_hashed(expand(cfg)[0])
    cond = cfg.conditions[-1].model_copy(update={"success_distance_m": 0.002,
                                                 "time_limit_s": 3.0})
    plant = make_plant(cfg, params)
    plant.enter_initialization_mode(0.0)
    plant.exit_initialization_mode()
    maps = {leg: PlantInverseMap(plant.physical_parameters, leg) for leg in ("l", "r")}
    plant.terminate()
    tracker = TrackingUnit("tracker", design(cfg, params), maps)
    track = _track(System("stop"), tracker, cfg, params, cond, lambda text: None)
    travel = track["plant.hip_x"] - track["plant.hip_x"][0]
    assert travel[-1] >= 0.002 > travel[-2]  # stopped at the first sample past the distance
    steps = track["time"] / cfg.control_step_s
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-9)
