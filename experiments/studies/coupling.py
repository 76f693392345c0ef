"""The coupling study: the tendon co-simulated as its own unit, against the monolithic plant.

Every point couples the split biped (``backend="compiled"``) with the tendon-motor unit at one
tendon stiffness, tension one way and excursion and its rate the other, and tracks the designed
path for ``duration_s`` in the air with the plant's own inverse map (the perfect map) as PWM
sampled every ``control_step_s`` (at the macro step where that is longer). The reference of a
stiffness is the monolithic plant (tendons inside) at ``reference_step_s`` with the same PWM.

A point is fixed-step (scheme, extrapolation order, macro step) or adaptive (scheme,
extrapolation, rtol; base and minimum step ``reference_step_s``, maximum ``max_step_s``), with
the tendon-motor unit native or as an FMU (FMI 2.0 Co-Simulation, the project's Python FMU of
the same unit, exported once per study; its ``tendon_stiffness`` parameter set per point).
Metrics: the largest joint-angle error (rad) and tension error (N) against the reference at
the run's communication points; the energy residual of the six tendon power bonds (tension and
excursion rate; the largest |residual| of each, summed, J); whether the coupling went unstable
(a :class:`~cosim.errors.CouplingError` or a non-finite state: the run stops and its errors are
None, never NaN); the unit steps taken (rolled-back attempts included) and the wall time (s).
An adaptive point also keeps the sizes of its accepted steps.

Run by :func:`run_study` over the grid of a :class:`CouplingStudy` (the TOML file
``experiments/configs/coupling_study.toml``) on the batch runner: one trial per point in a
SQLite store (a second run resumes, skipping finished points), on local worker processes or a
Dask cluster; the presentation draws the figures
(:mod:`experiments.presentation.coupling_report`).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import Field, ValidationError

from cosim.temp_files import write_atomic
from experiments.config.section import Section, describe
from experiments.errors import ConfigError, StoreError

ANGLES = [f"plant.q_{j}_{leg}" for leg in ("l", "r") for j in ("hip", "knee")]
START = {"hip_height": 0.6, "backend": "compiled"}


class CouplingStudy(Section):
    """The grid of the coupling study (times in s, stiffness in N/m)."""

    name: str = "coupling_study"
    duration_s: float = Field(2.0, gt=0, le=60)
    control_step_s: float = Field(0.005, gt=0)
    reference_step_s: float = Field(1e-4, gt=0)
    stiffness_n_per_m: list[float] = Field(min_length=1)
    steps_s: list[float] = Field(min_length=1)
    algorithms: list[str] = ["jacobi", "gauss-seidel"]
    extrapolations: list[str] = ["zoh", "linear"]
    adaptive_rtol: list[float] = []
    max_step_s: float = Field(0.02, gt=0)
    tendon_units: list[str] = ["native"]
    workers: int = Field(2, ge=0, le=1024)
    output_dir: str = "results"


def load_study(path: str | Path) -> CouplingStudy:
    """The study file at ``path``, checked; errors name the file and the key."""
    from cosim.toml_file import read_toml

    path = Path(path)
    raw = read_toml(path, ConfigError, "coupling study file not found")
    try:
        study = CouplingStudy(**raw)
    except ValidationError as exc:
        raise ConfigError(f"{path}: {describe(exc, CouplingStudy, raw)}") from None
    bad = [a for a in study.algorithms if a not in ("jacobi", "gauss-seidel")]
    bad += [e for e in study.extrapolations if e not in ("zoh", "linear", "quadratic")]
    bad += [u for u in study.tendon_units if u not in ("native", "fmu")]
    if bad:
        raise ConfigError(f"{path}: unknown algorithm, extrapolation or tendon unit {bad} "
                          "(algorithms: jacobi, gauss-seidel; extrapolations: zoh, linear, "
                          "quadratic; tendon units: native, fmu)")
    return study


class Drive:
    """The designed path, and per stiffness the parameters and the reference run."""

    def __init__(self, study: CouplingStudy) -> None:
        from controllers.trajectory import TrajectorySpec, design_trajectory
        from cosim.parameters import load_parameters
        from models import PAPER_BIPED

        self.study = study
        self.base = load_parameters(PAPER_BIPED)
        self.trajectory = design_trajectory(self.base, TrajectorySpec())

    def parameters(self, stiffness: float) -> Any:
        return self.base.with_values({"tendon.stiffness": float(stiffness)})

    def tracker(self, params: Any) -> Any:
        from controllers.tracking import TrackingUnit
        from models.biped import BipedPlant
        from models.perfect_map import PlantInverseMap

        plant = BipedPlant("plant", params=params, **START)
        plant.enter_initialization_mode(0.0)
        plant.exit_initialization_mode()
        physical = plant.physical_parameters
        plant.terminate()
        maps = {leg: PlantInverseMap(physical, leg) for leg in ("l", "r")}
        return TrackingUnit("tracker", self.trajectory, maps)

    def reference(self, stiffness: float) -> dict[str, np.ndarray]:
        """Time, joint angles and tensions of the monolithic plant."""
        from cosim.master import Master
        from cosim.system import System
        from models.biped import MOTORS, BipedPlant

        params = self.parameters(stiffness)
        h = self.study.reference_step_s
        s = System("monolithic")
        s.add_unit(self.tracker(params), rate=round(self.study.control_step_s / h))
        s.add_unit(BipedPlant("plant", params=params, **START))
        for m in MOTORS:
            s.connect(f"tracker.pwm_{m}", f"plant.pwm_{m}")
        master = Master(s.build(h))
        rec = master.record(ANGLES + [f"plant.tension_{m}" for m in MOTORS])
        master.initialize(0.0)
        master.run(self.study.duration_s)
        master.terminate()
        return {"time": rec.time, **rec.columns()}


def split_system(drive: Drive, stiffness: float, step: float, extrapolation: str,
                 rtol: float | None, fmu: Path | None = None) -> Any:
    """The split system at one point (built at ``step``, the base step of an adaptive one);
    with ``fmu`` the tendon-motor unit is that FMU."""
    from cosim.coupling import StepControl
    from cosim.system import System
    from models.biped import MOTORS, BipedPlant
    from models.tendon_motor import TendonMotorUnit

    study = drive.study
    params = drive.parameters(stiffness)
    s = System("split")
    s.add_unit(drive.tracker(params), rate=max(1, round(study.control_step_s / step)))
    s.add_unit(BipedPlant("plant", params=params, mode="split", **START))
    if fmu is None:
        s.add_unit(TendonMotorUnit("tendons", params=params))
    else:
        from cosim.fmi import load_fmu

        s.add_unit(load_fmu(fmu, "tendons"))
        s.set_parameter("tendons.tendon_stiffness", float(stiffness))
    s.set_extrapolation(extrapolation)
    for m in MOTORS:
        s.connect(f"tracker.pwm_{m}", f"tendons.pwm_{m}", extrapolation="zoh")
        s.connect(f"tendons.tension_{m}", f"plant.tension_{m}")
        s.connect(f"plant.excursion_{m}", f"tendons.excursion_{m}")
        s.connect(f"plant.excursion_rate_{m}", f"tendons.excursion_rate_{m}")
        s.add_power_bond((f"tendons.tension_{m}", f"plant.tension_{m}"),
                         (f"plant.excursion_rate_{m}", f"tendons.excursion_rate_{m}"), name=m)
    if rtol is not None:
        s.set_step_control(StepControl(rtol=rtol, atol=1e-9, min_step=step,
                                       max_step=study.max_step_s))
    return s.build(step)


def run_point(drive: Drive, reference: dict[str, np.ndarray], point: dict[str, Any],
              fmu: Path | None = None) -> dict[str, Any]:
    """The metrics of one point (see the module docstring); ``fmu``: the tendon-motor FMU of
    a point whose ``tendon_unit`` is "fmu"."""
    from cosim.errors import CouplingError, StepError
    from cosim.master import Master
    from models.biped import MOTORS

    adaptive = point.get("rtol") is not None
    step = drive.study.reference_step_s if adaptive else point["step_s"]
    built = split_system(drive, point["stiffness_n_per_m"], step, point["extrapolation"],
                         point.get("rtol"), fmu if point["tendon_unit"] == "fmu" else None)
    master = Master(built, point["algorithm"])
    tensions = [f"tendons.tension_{m}" for m in MOTORS]
    rec = master.record(ANGLES + tensions)
    master.initialize(0.0)
    start = time.perf_counter()
    unstable = False
    try:
        master.run(drive.study.duration_s)
    except (CouplingError, StepError):
        unstable = True
    wall = time.perf_counter() - start
    out = dict(point, unstable=unstable, wall_s=wall, max_joint_error_rad=None,
               max_tension_error_n=None, energy_residual_j=None)
    if adaptive:
        a = master.adaptive
        out.update(unit_steps=a.unit_steps, accepted=a.accepted, rejected=a.rejected,
                   forced=a.forced, step_times_s=[t for t, _ in a.steps],
                   step_sizes_s=[h for _, h in a.steps])
    else:
        out["unit_steps"] = 2 * master.tick + sum(
            1 for _ in range(0, master.tick, built.rate("tracker")))
    if not unstable:
        t = rec.time
        joints = max(float(np.max(np.abs(rec[a] - np.interp(t, reference["time"],
                                                            reference[a])))) for a in ANGLES)
        tension = max(float(np.max(np.abs(rec[f"tendons.tension_{m}"] - np.interp(
            t, reference["time"], reference[f"plant.tension_{m}"])))) for m in MOTORS)
        if np.isfinite(joints) and joints < 1.0:
            out.update(max_joint_error_rad=joints, max_tension_error_n=tension,
                       energy_residual_j=sum(b.max_abs_residual for b in master.power_bonds))
        else:
            out["unstable"] = True
    master.close()
    return out


def points(study: CouplingStudy) -> list[dict[str, Any]]:
    """Every point of the grid, fixed-step first, then adaptive."""
    grid = [{"stiffness_n_per_m": k, "tendon_unit": u, "algorithm": a, "extrapolation": e,
             "step_s": h}
            for u in study.tendon_units for k in study.stiffness_n_per_m
            for a in study.algorithms for e in study.extrapolations for h in study.steps_s]
    grid += [{"stiffness_n_per_m": k, "tendon_unit": u, "algorithm": "jacobi",
              "extrapolation": "linear", "rtol": r}
             for u in study.tendon_units for k in study.stiffness_n_per_m
             for r in study.adaptive_rtol]
    return grid


STUDY_KEYS = ("duration_s", "control_step_s", "reference_step_s", "max_step_s")
"""The study's own settings, carried in every point so that a worker can run it alone."""


def specs(study: CouplingStudy, fmu: Path | None) -> list[Any]:
    """One batch-runner trial per point (its row's ``sweep`` holds the point, the study's
    settings and the tendon FMU's path), in grid order, each keyed by the hash of its point."""
    from experiments.config import ExperimentConfig
    from experiments.config.experiment import stable_hash
    from experiments.trial.spec import TrialSpec

    config = ExperimentConfig(name=study.name)  # the runner's designs: the default path
    settings = {k: getattr(study, k) for k in STUDY_KEYS}
    out = []
    for i, point in enumerate(points(study)):
        full = {**point, **settings, **({"fmu": str(fmu)} if point["tendon_unit"] == "fmu"
                                        else {})}
        h = stable_hash({k: v for k, v in full.items() if k != "fmu"})
        out.append(TrialSpec(f"point{i:04d}_{h[:10]}", i, "coupling", 0, full, config, h))
    return out


def batch_hash(study: CouplingStudy) -> str:
    """What decides the study's numbers: its grid and settings (not its name or output)."""
    from experiments.config.experiment import PROTOCOL_VERSION, stable_hash

    return stable_hash({"coupling_study": study.model_dump(mode="json", exclude={
        "name", "output_dir", "workers"}), "protocol_version": PROTOCOL_VERSION})


_DRIVES: dict[str, tuple[Drive, dict[float, dict[str, np.ndarray]]]] = {}


def coupling_trial(spec: Any, progress: Any = None, trajectory: Any = None,
                   checkpoints: Any = None) -> Any:
    """The batch runner's trial function of the study: one point's metrics (:func:`run_point`)
    as the row's metrics, an adaptive point's accepted steps as its series. The path and each
    stiffness's reference are made once per worker process."""
    from experiments.trial.protocol import TrialResult

    point = dict(spec.sweep)
    settings = {k: point.pop(k) for k in STUDY_KEYS}
    fmu = point.pop("fmu", None)
    key = json.dumps(settings, sort_keys=True)
    if key not in _DRIVES:
        _DRIVES[key] = (Drive(CouplingStudy(stiffness_n_per_m=[1.0], steps_s=[1.0],
                                            **settings)), {})
    drive, references = _DRIVES[key]
    k = point["stiffness_n_per_m"]
    if k not in references:
        references[k] = drive.reference(k)
    row = run_point(drive, references[k], point, Path(fmu) if fmu else None)
    series = {name: np.asarray(row.pop(name), dtype=float)
              for name in ("step_times_s", "step_sizes_s") if name in row}
    return TrialResult(spec.trial_id, row, series)


def run_study(study: CouplingStudy, out: Path, *, workers: int | None = None,
              dask_address: str | None = None, show_progress: bool = False) -> Path:
    """Run (or resume) every point on the batch runner (SQLite store in ``out``, local worker
    processes, in this process with ``workers=0``, or a Dask cluster); write
    ``out/coupling_study.json`` (the study and one row per point, in grid order)."""
    from experiments.batch.runner import run_specs
    from experiments.batch.store import ResultStore

    out.mkdir(parents=True, exist_ok=True)
    fmu = None
    if "fmu" in study.tendon_units:
        from fmus.python_export import export_python_fmu

        fmu = out / "tendon_motor.fmu"
        if not fmu.exists():
            export_python_fmu("tendon-motor", 2, fmu)
    todo = specs(study, fmu)
    run_specs(todo, out, batch_hash(study), {"coupling_study": study.model_dump(mode="json")},
              workers=study.workers if workers is None else workers, dask_address=dask_address,
              show_progress=show_progress, trial=coupling_trial)
    with ResultStore(out) as store:
        rows = {r.trial_id: r for r in store.trials()}
        failed = [r for r in rows.values() if r.status != "done"]
        if failed:
            raise StoreError(f"{out}: {len(failed)} point(s) of the coupling study did not "
                             f"finish; first: {failed[0].trial_id}: {failed[0].error}")
        result = []
        for spec in todo:
            row = dict(rows[spec.trial_id].metrics)
            if "accepted" in row:
                series = store.load_series(spec.trial_id)
                row.update(step_times_s=series["step_times_s"].tolist(),
                           step_sizes_s=series["step_sizes_s"].tolist())
            result.append(row)
    path = out / "coupling_study.json"
    text = json.dumps({"study": study.model_dump(), "points": result}).encode()
    write_atomic(path, lambda fh: fh.write(text))
    return path
