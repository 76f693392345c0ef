"""The shared test FMUs are real: fmpy reads and runs each; pythonfmu FMUs share one process."""

from __future__ import annotations

import fmpy
import numpy as np
import pytest
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave


@pytest.mark.parametrize("fixture, version", [
    ("gain_fmu2", "2.0"), ("gain_fmu3", "3.0"), ("msd_fmu2", "2.0"), ("msd_fmu3", "3.0"),
    ("counter_fmu2", "2.0"), ("counter_fmu3", "3.0"), ("msd_me_fmu", "3.0"),
    ("ball_me_fmu", "3.0"), ("switch_me_fmu2", "2.0"), ("faulty_fmu2", "2.0"),
    ("greeter_fmu3", "3.0"), ("stop_fmu2", "2.0"), ("arrays_fmu3", "3.0"),
])
def test_each_builder_makes_an_fmu_fmpy_reads(fixture: str, version: str,
                                              request: pytest.FixtureRequest) -> None:
    md = fmpy.read_model_description(request.getfixturevalue(fixture), validate=True)
    assert md.fmiVersion == version


def test_pythonfmu_msd_matches_the_damped_oscillator(msd_fmu2) -> None:
    res = fmpy.simulate_fmu(msd_fmu2, stop_time=2.0, output_interval=0.01)
    wd = np.sqrt(4.0 - 0.25 ** 2)
    exact = np.exp(-0.25 * res["time"]) * (np.cos(wd * res["time"])
                                           + 0.25 / wd * np.sin(wd * res["time"]))
    assert np.max(np.abs(res["x"] - exact)) < 1e-6


def test_casadi_ball_bounces(ball_me_fmu) -> None:
    res = fmpy.simulate_fmu(ball_me_fmu, stop_time=1.0, output_interval=0.01)
    assert res["h"].min() > -1e-3
    assert res["v"][-1] < 0 < res["v"].max()


def _instantiate(path, name):
    md = fmpy.read_model_description(path)
    folder = fmpy.extract(path)
    cls = FMU2Slave if md.fmiVersion == "2.0" else FMU3Slave
    fmu = cls(guid=md.guid, unzipDirectory=folder,
              modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate()
    if md.fmiVersion == "2.0":
        fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    return md, fmu


def test_two_pythonfmu_fmus_and_two_instances_live_in_one_process(gain_fmu2, gain_fmu3,
                                                                   msd_fmu2) -> None:
    """pythonfmu slaves share the interpreter; distinct module names keep them apart."""
    units = [_instantiate(p, n) for p, n in
             [(gain_fmu2, "a"), (gain_fmu2, "b"), (gain_fmu3, "c"), (msd_fmu2, "d")]]
    vr = {n: {v.name: v.valueReference for v in md.modelVariables}
          for n, (md, _) in zip("abcd", units, strict=True)}
    (_, a), (_, b), (_, c), (_, d) = units
    a.setReal([vr["a"]["u"]], [1.0])
    b.setReal([vr["b"]["u"]], [5.0])
    c.setFloat64([vr["c"]["u"]], [7.0])
    for fmu in (a, b, c, d):
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.1)
    assert a.getReal([vr["a"]["y"]]) == [2.0]
    assert b.getReal([vr["b"]["y"]]) == [10.0]
    assert c.getFloat64([vr["c"]["y"]]) == [14.0]
    assert d.getReal([vr["d"]["x"]])[0] < 1.0
    for fmu in (a, b, c, d):
        fmu.terminate()
        fmu.freeInstance()
