"""Interop: the paper's biped systems (babbling and tracking) as all-FMU SSPs run in the project's
master, in FMPy and in libcosim, and reproduce the run of the Python units; native C FMUs run in
libcosim."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from cosim.fmi import load_fmu
from cosim.master import Master
from cosim.ssp import read_ssp, write_ssp
from cosim.system import System
from fmus.biped_system import (
    CONNECTIONS,
    STEP,
    export_biped_fmus,
    export_biped_ssp,
    fmu_biped_system,
    native_biped_system,
    unit_from_fmu,
)
from fmus.native import export_native

pytestmark = pytest.mark.slow  # every test here exports Python FMUs and runs the biped with them

SEED, HIP = 3, 0.40
STOP = 0.25  # s: 50 steps of 5 ms, enough for the legs to swing and tendons to load
STEPS = int(round(STOP / STEP))
OUTPUTS = ("q_hip_l", "q_knee_l", "dq_hip_r", "hip_x", "hip_z", "tension_l1", "foot_z_r")


@pytest.fixture(scope="module")
def biped_fmus(tmp_path_factory) -> dict[str, Path]:
    return export_biped_fmus(tmp_path_factory.mktemp("biped_fmus"), "naive", 2)


@pytest.fixture(scope="module")
def biped_ssp(biped_fmus, tmp_path_factory) -> Path:
    return export_biped_ssp(tmp_path_factory.mktemp("biped_ssp") / "biped.ssp", biped_fmus,
                            seed=SEED, hip_height=HIP, stop_time=STOP)


def run_master(built, algorithm: str = "jacobi") -> np.ndarray:
    """Plant outputs (STEPS + 1, len(OUTPUTS)) at t = 0, 5 ms, ..., STOP."""
    master = Master(built, algorithm)
    rec = master.record([f"plant.{o}" for o in OUTPUTS])
    master.initialize(0.0)
    master.run(STOP)
    master.close()
    return np.array([rec[f"plant.{o}"] for o in OUTPUTS]).T


@pytest.fixture(scope="module")
def native_run() -> np.ndarray:
    return run_master(native_biped_system("naive", SEED, HIP).build(STEP))


def fmpy_jacobi(fmus: dict[str, Path], initial_exchange: bool = True) -> np.ndarray:
    """The system driven by FMPy's FMU2Slave: parameters, init in order (babbler, then plant with
    the babbler's outputs), Jacobi steps. ``initial_exchange=False`` feeds the plant 0 until the
    first exchange, as FMPy's own ``simulate_ssp`` does."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    slaves, refs, dirs = {}, {}, []
    for name in ("babbler", "plant"):
        md = read_model_description(str(fmus[name]))
        dirs.append(extract(str(fmus[name])))
        slave = FMU2Slave(guid=md.guid, unzipDirectory=dirs[-1], instanceName=name,
                          modelIdentifier=md.coSimulation.modelIdentifier)
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slaves[name], refs[name] = slave, {v.name: v.valueReference for v in md.modelVariables}
    slaves["babbler"].setInteger([refs["babbler"]["seed"]], [SEED])
    slaves["plant"].setReal([refs["plant"]["hip_height"]], [HIP])

    def exchange() -> None:
        for source, target in CONNECTIONS:
            (su, sv), (tu, tv) = source.split("."), target.split(".")
            slaves[tu].setReal([refs[tu][tv]], slaves[su].getReal([refs[su][sv]]))

    for slave in slaves.values():
        slave.enterInitializationMode()
    slaves["babbler"].exitInitializationMode()
    if initial_exchange:
        exchange()
    slaves["plant"].exitInitializationMode()
    out_refs = [refs["plant"][o] for o in OUTPUTS]
    rows = [slaves["plant"].getReal(out_refs)]
    for k in range(STEPS):
        for slave in slaves.values():
            slave.doStep(currentCommunicationPoint=k * STEP, communicationStepSize=STEP)
        exchange()
        rows.append(slaves["plant"].getReal(out_refs))
    for slave in slaves.values():
        slave.terminate()
        slave.freeInstance()
    return np.array(rows)


def test_fmu_system_in_the_master_reproduces_the_native_run(biped_fmus, native_run):
    got = run_master(fmu_biped_system(biped_fmus, SEED, HIP).build(STEP))
    assert np.ptp(native_run[:, 0]) > 0.05  # the hip really swings
    np.testing.assert_array_equal(got, native_run)


def test_ssp_in_the_master_reproduces_the_native_run(biped_ssp, native_run):
    spec = read_ssp(biped_ssp)
    experiment = spec.experiment
    assert (experiment.base_step, experiment.stop_time, experiment.algorithm) == \
        (STEP, STOP, "jacobi")
    np.testing.assert_array_equal(run_master(spec.build(), experiment.algorithm), native_run)


def test_fmpy_driven_jacobi_loop_reproduces_the_native_run(biped_fmus, native_run):
    np.testing.assert_array_equal(fmpy_jacobi(biped_fmus), native_run)


_FMPY_SSP = textwrap.dedent("""
    import json, sys
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import ParameterSet, read_ssd, read_ssv
    path, stop, step, outputs = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4:]
    read_ssd(path)  # schema-validated by FMPy
    params = ParameterSet(name="all")
    for comp in ("babbler", "plant"):
        for p in read_ssv(path, f"resources/{comp}.ssv").parameters:
            p.name = f"{comp}.{p.name}"
            params.parameters.append(p)
    res = simulate_ssp(path, stop_time=stop, step_size=step, parameter_set=params)
    print(json.dumps({o: res[o].tolist() for o in outputs}), flush=True)
""")


def test_fmpy_simulate_ssp_runs_the_archive_with_its_documented_exchange(biped_fmus, biped_ssp):
    names = [f"plant.{o}" for o in OUTPUTS]
    done = subprocess.run([sys.executable, "-c", _FMPY_SSP, str(biped_ssp), str(STOP),
                           str(STEP), *names], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    result = json.loads(done.stdout.strip().splitlines()[-1])
    got = np.array([result[n] for n in names]).T
    # simulate_ssp starts every connector at 0 and records after each step: row k is t=(k+1)h
    expected = fmpy_jacobi(biped_fmus, initial_exchange=False)[1:]
    assert got.shape == expected.shape
    np.testing.assert_array_equal(got, expected)


def libcosim_run(ssp: Path, slave: str, outputs: tuple[str, ...], steps: int) -> np.ndarray:
    """Outputs of ``slave`` at t = 0 and after each of ``steps`` steps, run by libcosim."""
    pytest.importorskip("libcosimpy", reason="libcosimpy (libcosim) is not installed")
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(str(ssp))  # base step from the OSP annotation
    index = execution.slave_index_from_instance_name(slave)
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    vrs = [refs[o] for o in outputs]
    rows = []
    for _ in range(steps):
        assert execution.step()
        rows.append(observer.last_real_values(index, vrs))
    return np.array(rows)


def test_libcosim_runs_the_archive_like_the_native_run(biped_ssp, native_run):
    got = libcosim_run(biped_ssp, "plant", OUTPUTS, STEPS)
    # libcosim steps the FMUs from its own worker threads; its results agree to ~1e-13 and are
    # bit-identical in some processes but not in others, so they are compared to rounding.
    np.testing.assert_allclose(got, native_run[1:], rtol=1e-10, atol=1e-10)


def test_libcosim_runs_a_native_c_fmu_system_like_the_master(tmp_path, map_files):
    motors = export_native("tendon-motor", 2, tmp_path / "motors.fmu")
    inverse_map = export_native("inverse-map", 2, tmp_path / "map.fmu", map_files["l"])
    system = System("map_motors")
    system.add_unit(load_fmu(inverse_map, "map"))
    system.add_unit(load_fmu(motors, "motors"))
    for m in (1, 2, 3):
        system.connect(f"map.pwm_{m}", f"motors.pwm_l{m}")
    system.set_parameter("map.q_hip", 0.3)
    system.set_parameter("map.ddq_knee", -20.0)
    system.set_parameter("motors.excursion_l1", 0.002)
    system.set_parameter("motors.tendon_stiffness", 15000.0)
    ssp = write_ssp(system, tmp_path / "map_motors.ssp", base_step=STEP)
    outputs = ("tension_l1", "current_l2", "motor_speed_l3")
    master = Master(read_ssp(ssp).build(), "jacobi")
    rec = master.record([f"motors.{o}" for o in outputs])
    master.initialize(0.0)
    master.run(STEPS * STEP)
    master.close()
    ours = np.array([rec[f"motors.{o}"] for o in outputs]).T[1:]
    got = libcosim_run(ssp, "motors", outputs, STEPS)
    assert np.max(np.abs(ours[:, 0])) > 1.0
    # libcosim keeps time in integer nanoseconds; the results agree to rounding, not bit for bit
    np.testing.assert_allclose(got, ours, rtol=1e-12, atol=1e-12)


# -- the tracking controller (designed trajectory through per-leg inverse maps) -> plant --------
@pytest.fixture(scope="module")
def tracking_fmus(tmp_path_factory, map_files) -> dict[str, Path]:
    return export_biped_fmus(tmp_path_factory.mktemp("tracking_fmus"), "tracking", 2,
                             weights=map_files)


@pytest.fixture(scope="module")
def tracking_ssp(tracking_fmus, tmp_path_factory) -> Path:
    return export_biped_ssp(tmp_path_factory.mktemp("tracking_ssp") / "tracking.ssp",
                            tracking_fmus, hip_height=HIP, stop_time=STOP)


@pytest.fixture(scope="module")
def tracking_native_run(tracking_fmus) -> np.ndarray:
    tracker = unit_from_fmu(tracking_fmus["tracker"], "tracker")
    return run_master(native_biped_system("tracking", hip_height=HIP, tracker=tracker)
                      .build(STEP))


def test_tracking_ssp_in_the_master_reproduces_the_native_run(tracking_ssp, tracking_native_run):
    spec = read_ssp(tracking_ssp)
    assert [c.label for c in spec.build().connections][0] == "tracker.pwm_l1 -> plant.pwm_l1"
    assert np.ptp(tracking_native_run[:, 1]) > 0.01  # the knee moves under the tracker's PWM
    np.testing.assert_array_equal(run_master(spec.build(), "jacobi"), tracking_native_run)


def test_libcosim_runs_the_tracking_archive_like_the_native_run(tracking_ssp,
                                                                 tracking_native_run):
    got = libcosim_run(tracking_ssp, "plant", OUTPUTS, STEPS)
    np.testing.assert_allclose(got, tracking_native_run[1:], rtol=1e-10, atol=1e-10)


def test_tracking_system_needs_its_tracker_unit():
    from fmus.errors import FMUExportError

    with pytest.raises(FMUExportError, match="needs its tracker unit"):
        native_biped_system("tracking")
