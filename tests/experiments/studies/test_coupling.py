"""The coupling study on a tiny grid: a row per point with its metrics, instability named as a
flag (never a NaN), the study file checked with the key named, and the points on the batch
runner: stored in SQLite, resumed, the same numbers on local workers and on a Dask cluster."""

from __future__ import annotations

import json
import math

import pytest

from experiments.errors import ConfigError
from experiments.studies.coupling import CouplingStudy, load_study, points, run_study


def test_a_tiny_study_gives_a_row_per_point_with_finite_metrics(tmp_path):
    study = CouplingStudy(duration_s=0.05, stiffness_n_per_m=[20000.0],
                          steps_s=[0.0005, 0.005], algorithms=["jacobi"],
                          extrapolations=["zoh"], adaptive_rtol=[0.01], reference_step_s=5e-4)
    result = run_study(study, tmp_path, workers=0)
    rows = json.loads(result.read_text())["points"]
    assert len(rows) == len(points(study)) == 3
    fixed, coarse, adaptive = rows
    assert not fixed["unstable"] and fixed["unit_steps"] == 2 * 100 + 10
    for row in rows:
        assert math.isfinite(row["max_joint_error_rad"]) and row["energy_residual_j"] >= 0
    assert coarse["max_joint_error_rad"] > fixed["max_joint_error_rad"]
    assert adaptive["accepted"] == len(adaptive["step_sizes_s"]) > 0


def test_an_unknown_key_in_the_study_file_is_named(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text("stiffness_n_per_m = [1e4]\nsteps_s = [0.001]\nstep_s = 1\n")
    with pytest.raises(ConfigError, match="key 'step_s': unknown key, did you mean 'steps_s'"):
        load_study(path)


def test_the_tendon_unit_as_an_fmu_gives_the_native_unit_s_numbers(tmp_path):
    study = CouplingStudy(duration_s=0.05, stiffness_n_per_m=[5000.0], steps_s=[0.001],
                          algorithms=["jacobi"], extrapolations=["linear"],
                          tendon_units=["native", "fmu"], reference_step_s=5e-4)
    rows = json.loads(run_study(study, tmp_path, workers=0).read_text())["points"]
    native, fmu = rows
    assert (native["tendon_unit"], fmu["tendon_unit"]) == ("native", "fmu")
    assert fmu["max_joint_error_rad"] == native["max_joint_error_rad"]  # the same equations
    assert fmu["max_tension_error_n"] == native["max_tension_error_n"]


TINY = CouplingStudy(duration_s=0.05, stiffness_n_per_m=[5000.0, 20000.0], steps_s=[0.001],
                     algorithms=["jacobi"], extrapolations=["zoh"], adaptive_rtol=[0.05],
                     reference_step_s=5e-4)


def _numbers(path):
    return [{k: v for k, v in row.items() if k != "wall_s"}
            for row in json.loads(path.read_text())["points"]]


@pytest.mark.slow
def test_points_run_on_local_workers_give_the_numbers_of_one_process(tmp_path):
    serial = _numbers(run_study(TINY, tmp_path / "serial", workers=0))
    parallel = _numbers(run_study(TINY, tmp_path / "parallel", workers=2))
    assert parallel == serial
    assert len(serial) == 4


def test_a_second_run_resumes_from_the_store_without_running_a_point_again(tmp_path):
    from experiments.batch.store import ResultStore

    first = _numbers(run_study(TINY, tmp_path, workers=0))
    with ResultStore(tmp_path) as store:
        finished = {r.trial_id: r.finished_at for r in store.trials()}
        store.mark_pending(next(iter(finished)))  # as if the runner had been killed mid-point
    again = _numbers(run_study(TINY, tmp_path, workers=0))
    with ResultStore(tmp_path) as store:
        rerun = {r.trial_id for r in store.trials() if r.finished_at != finished[r.trial_id]}
    assert again == first
    assert rerun == {next(iter(finished))}


@pytest.mark.slow
def test_points_on_a_dask_cluster_on_loopback_give_the_same_numbers(tmp_path):
    from distributed import LocalCluster

    serial = _numbers(run_study(TINY, tmp_path / "serial", workers=0))
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=":0") as cluster:
        on_dask = _numbers(run_study(TINY, tmp_path / "dask",
                                     dask_address=cluster.scheduler_address))
    assert on_dask == serial
