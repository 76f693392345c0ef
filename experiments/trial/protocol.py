"""One seeded trial of the paper's protocol: babble -> train a map per leg -> track per condition.

1. Babbling: ``BabblingUnit`` -> ``BipedPlant`` (hip at ``babbling.hip_height_m``, in the air)
   through a Gauss-Seidel ``Master`` for ``babbling.duration_s`` at the control step; the
   joint kinematics, PWM and hip-frame foot positions are recorded at every control step.
   Gauss-Seidel runs the babbler first, so the PWM recorded at a sample is the PWM the plant
   received over the step that ended there: each sample is one (kinematics, PWM) training pair.
2. Training: one inverse map per leg (kinematics -> PWM), seeded from the trial seed.
3. Tracking: ``TrackingUnit`` -> a fresh ``BipedPlant`` per condition (same initial state,
   the condition's hip height), for the condition's time limit or until the hip has travelled
   the success distance.
4. Metrics from ``experiments.metrics``: spread per leg, success / time / speed, the gait (cycles
   that advanced the hip, stance shares; ``stepped``: a success made by stepping, not one push),
   DFA alpha of the foot-hip distance per leg, joint and foot tracking errors per leg.
5. G2P refinement, only with ``[refinement] rounds > 0`` (not the paper's protocol): each
   refined condition is retrained on its own attempts and tracked again,
   ``refinement.c<k>.round<r>.*`` (:mod:`experiments.trial.refinement`).
6. The perfect-map bound: the same conditions tracked through the plant's own inverse map
   (``models.perfect_map``) with the same metrics, ``perfect_map.c<k>.*``; it has no
   randomness, so it is tracked once per process and config (:func:`perfect_map_bound`).

In split mode (``[plant] mode = "split"``) every stage co-simulates the tendon-motor unit beside
the plant (:func:`driven_plant`, coupled as ``[coupling]`` says), its PWM from the babbler or
tracker, which then steps at the control step as a sampled unit of the finer macro step.

Seeds: ``SeedSequence(seed)`` spawns one child per stage (the babbler's seed, each leg's map),
so a trial depends only on its seed and config, never on which process runs it or when; tracking
draws no random numbers. Each stage's generators are made from its own seed when it starts, so
a stage run after a resume from checkpoints (``experiments.trial.checkpoints``) draws exactly the
numbers it would have drawn in an uninterrupted trial.
Sweep points share the seed on purpose (common random numbers across the swept parameter).
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from cosim.parameters import ParameterSet, load_parameters
from cosim.unit import Unit
from experiments.config import ExperimentConfig, build_dataclass
from experiments.errors import ConfigError, MetricInputError
from experiments.trial.checkpoints import TrialCheckpoints
from experiments.trial.refinement import SEED_STAGE, round_prefix
from experiments.trial.spec import TrialSpec
from models.leg import foot_position

LEGS = ("l", "r")
MOTORS = (1, 2, 3)
KINEMATICS = ("q_hip", "q_knee", "dq_hip", "dq_knee", "ddq_hip", "ddq_knee")
PWM = tuple(f"pwm_{leg}{m}" for leg in LEGS for m in MOTORS)
FOOT_HIP = tuple(f"foot_h{a}_{leg}" for leg in LEGS for a in "xz")
FOOT_WORLD = tuple(f"foot_{a}_{leg}" for leg in LEGS for a in "xz")
BABBLING_VARS = (*(f"{k}_{leg}" for leg in LEGS for k in KINEMATICS), *FOOT_HIP)
TRACKING_VARS = (*BABBLING_VARS, *FOOT_WORLD, "hip_x", "hip_z", "contact_fn_l", "contact_fn_r")
DESIRED = tuple(f"q_des_{j}_{leg}" for leg in LEGS for j in ("hip", "knee"))
PROGRESS_EVERY_S = 5.0  # simulated seconds between progress reports inside a phase

Progress = Callable[[str], None]


@dataclass
class TrialResult:
    """Metrics (flat JSON-able dict), time series (``"phase.variable"`` -> array), durations (s)."""

    trial_id: str
    metrics: dict[str, Any]
    series: dict[str, np.ndarray]
    durations: dict[str, float] = field(default_factory=dict)
    resumed: tuple[str, ...] = ()
    """Phases loaded from checkpoints instead of run (``babbling``, ``training``, ...)."""


@dataclass(frozen=True)
class TrialSeeds:
    """Integer seeds of one trial's random stages, spawned from ``SeedSequence(seed)``."""

    babbling: int
    maps: dict[str, int]


def trial_seeds(seed: int) -> TrialSeeds:
    """Stage seeds of a trial: child 0 for the babbler, children 1, 2 for the left/right maps."""
    children = np.random.SeedSequence(seed).spawn(1 + len(LEGS))
    ints = [int(c.generate_state(1, dtype=np.uint32)[0]) for c in children]
    return TrialSeeds(babbling=ints[0], maps=dict(zip(LEGS, ints[1:], strict=True)))


def trajectory_spec(cfg: ExperimentConfig) -> Any:
    """The ``TrajectorySpec`` of a config; its sample step defaults to the control step."""
    table = {"dt_s": cfg.control_step_s, **cfg.trajectory}
    return build_dataclass("trajectory", table, cfg.source)


def design(cfg: ExperimentConfig, params: ParameterSet | None = None) -> Any:
    """The designed trajectory of a config (shared by every trial with the same geometry)."""
    from controllers.trajectory import design_trajectory

    return design_trajectory(params or load_parameters(cfg.parameter_path()), trajectory_spec(cfg))


def run_trial(
    spec: TrialSpec,
    progress: Progress | None = None,
    trajectory: Any | None = None,
    checkpoints: TrialCheckpoints | None = None,
) -> TrialResult:
    """Run one trial end to end; ``trajectory`` may be passed in when designed once per batch.

    With ``checkpoints``, each finished phase (babbling, the maps, each condition) is saved there
    and a phase already saved is loaded instead of run: its duration is recorded as
    ``<phase>_resumed`` (seconds to load) and its name listed in ``TrialResult.resumed``.
    """
    report = progress or (lambda text: None)
    _limit_threads()
    cfg = spec.config
    known = _parameters_as_hashed(spec)
    params = known.with_values(cfg.plant.leaf_values())  # [plant.leaves]: the plant's physics
    seeds = trial_seeds(spec.seed)
    phases = _Phases(checkpoints)
    cpu0 = time.process_time()
    report("babbling")
    babble = phases.record(
        "babbling", run_babbling, cfg, params, spec.babbling, seeds.babbling, report
    )
    report("training")
    maps, training = phases.training(cfg, babble, seeds.maps)
    if trajectory is None:
        report("trajectory")
        trajectory = phases.clock.time("trajectory", design, cfg, known)
    tracks = {}
    for cond in cfg.conditions:

        def report_cond(text: str, c: int = cond.id) -> None:
            report(f"c{c} {text}")

        report_cond("")
        tracks[cond.id] = phases.record(
            f"condition_{cond.id}", run_tracking, cfg, params, cond, trajectory, maps, report_cond
        )
    refined: dict[str, Any] = {}
    if cfg.refined_conditions():
        refined = refine_conditions(cfg, params, trajectory, babble, training, tracks,
                                    spec.seed, phases, report)
    clock = phases.clock
    report("metrics")
    metrics = clock.time("metrics", trial_metrics, cfg, babble, training, trajectory, tracks)
    if refined:
        notes = [*metrics.pop("notes"), *refined.pop("notes")]
        metrics = {**metrics, **refined, "notes": notes}
    report("perfect map")
    metrics, bound_series = clock.time("perfect_map", with_perfect_map_bound, metrics, cfg,
                                       params, trajectory, report)
    series = clock.time("series", collect_series, babble, trajectory, tracks)
    series.update(bound_series)
    clock.durations["total"] = sum(clock.durations.values())
    clock.durations["cpu_total"] = time.process_time() - cpu0
    return TrialResult(spec.trial_id, metrics, series, clock.durations, tuple(phases.resumed))


def preload() -> None:
    """Import what a trial needs (torch, Exudyn, the compiled kernels: ~3-5 s) ahead of the first
    trial, so that a fresh worker process does it while the batch is still being prepared."""
    import controllers.babbling  # noqa: F401
    import controllers.inverse_map_training  # noqa: F401
    import controllers.tracking  # noqa: F401
    import experiments.metrics  # noqa: F401
    import models.biped  # noqa: F401

    _limit_threads()


# -- stages -------------------------------------------------------------------------------------
def make_plant(cfg: ExperimentConfig, params: ParameterSet) -> Unit:
    """The trial's plant, from the unit registry: the config's mode, backend and overrides."""
    from fmus.registry import UNITS

    args = {"parameter_file": params, "mode": cfg.plant.mode, "backend": cfg.plant.backend}
    return UNITS.build("plant", "plant", {**args, **cfg.plant.overrides()})


TENDON_SIGNALS = ("tension", "excursion", "excursion_rate")
"""What crosses between the plant and the tendon-motor unit in split mode, per motor."""


def driven_plant(system: Any, driver: Unit, cfg: ExperimentConfig, params: ParameterSet) -> Any:
    """``driver`` (its PWM outputs) driving the trial's plant in ``system``. In split mode the
    PWM drives the tendon-motor unit, coupled to the plant by tension one way and excursion and
    its rate the other (``[coupling]``); the driver is then a sampled unit at the control step."""
    from fmus.registry import UNITS

    plant = make_plant(cfg, params)
    if cfg.plant.mode != "split":
        system.add_unit(driver)
        system.add_unit(plant)
        for name in PWM:
            system.connect(f"{driver.name}.{name}", f"plant.{name}")
        return system
    coupling = coupling_of(cfg)
    system.add_unit(driver, rate=round(cfg.control_step_s / coupling.base_step_s))
    system.add_unit(plant)
    tendons = UNITS.build("tendon-motor", "tendons", {"parameter_file": params})
    system.add_unit(tendons)
    shared = {v.name for v in tendons.parameters()}
    for key, value in cfg.plant.overrides().items():
        if key in shared:  # a tendon or motor override of the plant is the unit's in split mode
            system.set_parameter(f"tendons.{key}", value)
    for name in PWM:
        ch = name.removeprefix("pwm_")
        system.connect(f"{driver.name}.{name}", f"tendons.{name}", extrapolation="zoh")
        system.connect(f"tendons.tension_{ch}", f"plant.tension_{ch}",
                       extrapolation=coupling.extrapolation)
        for signal in TENDON_SIGNALS[1:]:
            system.connect(f"plant.{signal}_{ch}", f"tendons.{signal}_{ch}",
                           extrapolation=coupling.extrapolation)
    if coupling.rtol is not None:
        from cosim.coupling import StepControl

        system.set_step_control(StepControl(
            rtol=coupling.rtol, atol=coupling.atol, min_step=coupling.min_step_s,
            max_step=coupling.max_step_s))
    return system


def coupling_of(cfg: ExperimentConfig) -> Any:
    """The config's ``[coupling]``, its defaults when it has none."""
    from experiments.config.experiment import CouplingConfig

    return cfg.coupling or CouplingConfig()


def run_babbling(
    cfg: ExperimentConfig, params: ParameterSet, kind: str, seed: int, report: Progress
) -> dict[str, np.ndarray]:
    """Babble in the air for the configured duration; recorded columns at every control step."""
    from cosim.system import System
    from fmus.registry import UNITS

    options = getattr(cfg.babbling, kind)
    babbler_cfg = build_dataclass(f"babbling.{kind}", options, cfg.source) if options else None
    babbler = UNITS.build(f"babbling-{kind}", "babbler",
                          {"seed": seed, "legs": LEGS, "config": babbler_cfg})
    system = driven_plant(System("babbling"), babbler, cfg, params)
    system.set_parameter("plant.hip_height", cfg.babbling.hip_height_m)
    names = [f"plant.{v}" for v in BABBLING_VARS] + [f"babbler.{p}" for p in PWM]
    rec = _simulate(system, cfg, cfg.babbling.duration_s, names, report=report)
    return rec


def train_maps(
    cfg: ExperimentConfig, babble: dict[str, np.ndarray], seeds: dict[str, int]
) -> tuple[dict[str, Any], dict[str, Any]]:
    """One inverse map per leg from its babbling samples; returns maps and training results."""
    from controllers.inverse_map_training import train_inverse_map

    options = build_dataclass("training.options", cfg.training.options, cfg.source)
    maps, results = {}, {}
    for leg in LEGS:
        x, y = training_data(babble, leg)
        result = train_inverse_map(x, y, options=options, seed=seeds[leg])
        maps[leg], results[leg] = result.map, result
    return maps, results


def training_data(rec: dict[str, np.ndarray], leg: str,
                  driver: str = "babbler") -> tuple[np.ndarray, np.ndarray]:
    """(X (n, 6) kinematics in the map's column order, Y (n, 3) PWM) of one leg's record: the
    babbling, or a tracking attempt with ``driver="tracker"`` (the unit that sent the PWM)."""
    x = np.column_stack([rec[f"plant.{k}_{leg}"] for k in KINEMATICS])
    y = np.column_stack([rec[f"{driver}.pwm_{leg}{m}"] for m in MOTORS])
    return x[1:], y[1:]  # sample 0 is the initial state, before any PWM was applied


def run_tracking(
    cfg: ExperimentConfig,
    params: ParameterSet,
    cond: Any,
    trajectory: Any,
    maps: dict[str, Any],
    report: Progress,
) -> dict[str, np.ndarray]:
    """Track the path with the hip at the condition's height; stop at the success distance."""
    from cosim.system import System
    from fmus.registry import UNITS

    tracker = UNITS.build("tracking", "tracker", {
        "weights": maps, "trajectory": trajectory, "phase_offset": cfg.tracking.phase_offset})
    return _track(System(f"condition_{cond.id}"), tracker, cfg, params, cond, report)


def _track(system: Any, tracker: Unit, cfg: ExperimentConfig, params: ParameterSet, cond: Any,
           report: Progress) -> dict[str, np.ndarray]:
    """``tracker`` driving a new plant in ``system``, placed for the condition, run until the
    success distance or the time limit; the tracking series."""
    driven_plant(system, tracker, cfg, params)
    system.set_parameter("plant.hip_height", cond.hip_height_m)
    if cfg.tracking.start_pose == "feet_on_ground":
        system.set_parameter("plant.start_pose", "feet_on_ground")
    names = [f"plant.{v}" for v in TRACKING_VARS]
    names += [f"tracker.{v}" for v in (*PWM, *DESIRED)]
    return _simulate(system, cfg, cond.time_limit_s, names, report=report,
                     stop_distance_m=cond.success_distance_m)


def _simulate(
    system: Any,
    cfg: ExperimentConfig,
    duration_s: float,
    names: list[str],
    report: Progress,
    stop_distance_m: float | None = None,
) -> dict[str, np.ndarray]:
    """Run a system for ``duration_s`` (or until the hip has moved ``stop_distance_m`` forward)
    and return its recorded columns, ``"time"`` included."""
    from cosim.master import Master

    if cfg.plant.mode == "split":
        coupling = coupling_of(cfg)
        base, algorithm = coupling.base_step_s, coupling.algorithm
    else:
        base, algorithm = cfg.control_step_s, "gauss-seidel"
    master = Master(system.build(base_step=base), algorithm=algorithm)
    every = round(cfg.control_step_s / base)
    rec = master.record(names, every=every)
    master.initialize(start_time=0.0)
    until = None
    if stop_distance_m is not None:
        x0 = master.value("plant.hip_x")

        def until(m: Any) -> bool:  # checked on the record's grid: the last sample is the stop
            return m.tick % every == 0 and m.value("plant.hip_x") - x0 >= stop_distance_m

    dt = cfg.control_step_s
    total, chunk = round(duration_s / dt), max(1, round(PROGRESS_EVERY_S / dt))
    try:
        for tick in range(chunk, total + chunk, chunk):
            t = master.run(min(tick, total) * dt, until=until)
            report(f"{t:.0f}/{duration_s:.0f} s")
            if until is not None and until(master):
                break
    finally:
        master.terminate()
    return {"time": np.asarray(rec.time), **{n: np.asarray(rec[n], dtype=float) for n in names}}


# -- the perfect-map bound ----------------------------------------------------------------------
PERFECT_MAP = "perfect_map"
"""Prefix of the bound's metrics: ``perfect_map.c<k>.<metric>`` beside the learned ``c<k>.*``."""
BOUND_SERIES = ("time", *(f"plant.{v}" for v in FOOT_HIP))
"""The bound's recorded columns kept as series ``perfect_map.c<k>.<var>`` (the foot paths)."""
_BOUNDS: dict[str, tuple[dict[str, Any], dict[str, np.ndarray]]] = {}


def with_perfect_map_bound(metrics: dict[str, Any], cfg: ExperimentConfig,
                           params: ParameterSet, trajectory: Any,
                           report: Progress) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The trial's metrics with the bound's added (its notes join the trial's, prefixed) and
    the bound's series."""
    bound, series = perfect_map_bound(cfg, params, trajectory, report)
    notes = [*metrics.get("notes", []), *bound.pop(f"{PERFECT_MAP}.notes")]
    return {**metrics, **bound, "notes": notes}, series


def perfect_map_bound(cfg: ExperimentConfig, params: ParameterSet, trajectory: Any,
                      report: Progress) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The conditions tracked through the plant's own inverse map (``models.perfect_map``): the
    learned maps' metrics as ``perfect_map.c<k>.*`` (notes under ``perfect_map.notes``) and the
    foot paths as series ``perfect_map.c<k>.foot_hx_l`` ... (see :data:`BOUND_SERIES`).

    It has no randomness and depends on the plant, the path and the conditions only, not on
    the seed, so it is run once per process and config and the same numbers are stored with
    every trial (each trial row then carries its bound; the reference check compares it
    between the backends like any other metric)."""
    key = _bound_key(cfg, params)
    if key not in _BOUNDS:
        _BOUNDS[key] = track_perfect_map(cfg, params, trajectory, report)
    bound, series = _BOUNDS[key]
    notes = list(bound[f"{PERFECT_MAP}.notes"])
    return {**bound, f"{PERFECT_MAP}.notes": notes}, {k: v.copy() for k, v in series.items()}


def track_perfect_map(cfg: ExperimentConfig, params: ParameterSet, trajectory: Any,
                      report: Progress) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """:func:`perfect_map_bound` tracked now, without looking for the numbers of this process."""
    from controllers.tracking import TrackingUnit
    from cosim.system import System
    from models.perfect_map import PlantInverseMap

    plant = make_plant(cfg, params)
    plant.enter_initialization_mode(0.0)
    plant.exit_initialization_mode()
    physical = plant.physical_parameters  # the file's values with the config's overrides
    plant.terminate()
    tracks = {}
    for cond in cfg.conditions:
        maps = {leg: PlantInverseMap(physical, leg) for leg in LEGS}
        tracker = TrackingUnit("tracker", trajectory, maps, phase_offset=cfg.tracking.phase_offset)
        tracks[cond.id] = _track(System(f"perfect_map_c{cond.id}"), tracker, cfg, params, cond,
                                 lambda text, c=cond.id: report(f"perfect map c{c} {text}"))
    out = condition_metrics(cfg, trajectory, tracks)
    bound = {f"{PERFECT_MAP}.{k}": v for k, v in out.items() if k != "notes"}
    bound[f"{PERFECT_MAP}.notes"] = [f"{PERFECT_MAP}.{n}" for n in out["notes"]]
    series = {f"{PERFECT_MAP}.c{cid}.{name.split('.', 1)[-1]}":
              track[name] if name == "time" else track[name].astype(np.float32)
              for cid, track in tracks.items() for name in BOUND_SERIES}
    return bound, series


def _bound_key(cfg: ExperimentConfig, params: ParameterSet) -> str:
    """What the bound depends on: plant, path, conditions, steps, and the parameter file."""
    digest = hashlib.sha256(cfg.parameter_path().read_bytes())
    for part in (cfg.plant, cfg.conditions, cfg.trajectory, cfg.tracking, cfg.control_step_s):
        digest.update(repr(part).encode())
    return digest.hexdigest()


# -- metrics ------------------------------------------------------------------------------------
def trial_metrics(
    cfg: ExperimentConfig,
    babble: dict[str, np.ndarray],
    training: dict[str, Any],
    trajectory: Any,
    tracks: dict[int, dict[str, np.ndarray]],
) -> dict[str, Any]:
    """The trial's flat metrics dict (None where a metric is undefined, with a note why)."""
    from experiments import metrics as m

    out: dict[str, Any] = {}
    path = trajectory.foot_polygon()
    for leg in LEGS:
        foot = _foot(babble, leg)
        out[f"spread_{leg}"] = m.spread(foot, path).fraction
        res = training[leg]
        out[f"map_test_mse_{leg}"] = float(res.test_mse)
        out[f"map_val_loss_{leg}"] = float(np.min(res.val_loss))
        out[f"map_epochs_{leg}"] = int(res.epochs)
    conditions = condition_metrics(cfg, trajectory, tracks)
    notes = conditions.pop("notes")
    out.update(conditions)
    out["notes"] = notes
    return out


def condition_metrics(cfg: ExperimentConfig, trajectory: Any,
                      tracks: dict[int, dict[str, np.ndarray]]) -> dict[str, Any]:
    """Walking and tracking metrics ``c<k>.*`` of each condition's track, and their ``notes``."""
    from experiments import metrics as m

    out: dict[str, Any] = {}
    notes: list[str] = []
    path = trajectory.foot_polygon()
    for cid, track in tracks.items():
        cond = cfg.condition(cid)
        walk = m.walking_outcome(
            track["time"],
            track["plant.hip_x"],
            distance_m=cond.success_distance_m,
            time_limit_s=cond.time_limit_s,
        )
        out[f"c{cid}.success"] = bool(walk.success)
        out[f"c{cid}.time_to_goal_s"] = walk.time_to_target_s
        out[f"c{cid}.speed_m_s"] = walk.speed_m_s
        out[f"c{cid}.max_displacement_m"] = walk.max_displacement_m
        out[f"c{cid}.duration_s"] = float(track["time"][-1] - track["time"][0])
        gait = m.gait_summary(track["time"], track["plant.hip_x"], track["plant.contact_fn_l"],
                              track["plant.contact_fn_r"], trajectory.period_s)
        out.update({f"c{cid}.gait_{k}": v for k, v in asdict(gait).items()})
        out[f"c{cid}.stepped"] = bool(walk.success and gait.stepping)
        for leg in LEGS:
            foot = _foot(track, leg)
            q_des, foot_des = desired_for_leg(track, trajectory, leg)
            q = np.column_stack([track[f"plant.q_hip_{leg}"], track[f"plant.q_knee_{leg}"]])
            err = m.joint_angle_rms_error(q_des, q)
            out[f"c{cid}.rmse_q_hip_{leg}"] = err.hip_rad
            out[f"c{cid}.rmse_q_knee_{leg}"] = err.knee_rad
            out[f"c{cid}.foot_rmse_{leg}"] = m.foot_rms_error(foot_des, foot)
            out[f"c{cid}.path_deviation_{leg}"] = m.path_deviation_rms(foot, path)
            try:
                out[f"c{cid}.dfa_alpha_{leg}"] = m.dfa_alpha(m.foot_hip_distance(foot))
            except MetricInputError as exc:
                out[f"c{cid}.dfa_alpha_{leg}"] = None
                notes.append(f"c{cid}.dfa_alpha_{leg}: {exc}")
    out["notes"] = notes
    return out


def desired_for_leg(track: dict[str, np.ndarray], trajectory: Any,
                    leg: str) -> tuple[np.ndarray, np.ndarray]:
    """Desired (hip, knee) angles (n, 2), as the tracker played them at the recorded samples,
    and the hip-frame foot position (n, 2) they put the foot at."""
    q = np.column_stack([track[f"tracker.q_des_hip_{leg}"], track[f"tracker.q_des_knee_{leg}"]])
    return q, foot_position(trajectory.leg.geometry, q)


def _foot(rec: dict[str, np.ndarray], leg: str) -> np.ndarray:
    return np.column_stack([rec[f"plant.foot_hx_{leg}"], rec[f"plant.foot_hz_{leg}"]])


def collect_series(
    babble: dict[str, np.ndarray], trajectory: Any, tracks: dict[int, dict[str, np.ndarray]]
) -> dict[str, np.ndarray]:
    """Series for the store: ``babbling.<var>``, ``desired.<t|q|dq|ddq|foot>``, ``c<k>.<var>``."""
    out: dict[str, np.ndarray] = {}
    for prefix, rec in [("babbling", babble), *((f"c{k}", r) for k, r in tracks.items())]:
        for name, values in rec.items():
            short = name.split(".", 1)[-1]
            out[f"{prefix}.{short}"] = values if short == "time" else values.astype(np.float32)
    for name in ("t", "q", "dq", "ddq", "foot"):
        out[f"desired.{name}"] = np.asarray(getattr(trajectory, name))
    return out


def _parameters_as_hashed(spec: TrialSpec) -> ParameterSet:
    """The trial's parameter file, refused if it changed since the trial's hash was computed."""
    path = spec.config.parameter_path()
    if spec.parameter_sha256:
        now = hashlib.sha256(path.read_bytes()).hexdigest()
        if now != spec.parameter_sha256:
            raise ConfigError(f"{path}: the parameter file changed after the batch started "
                              "(its hash differs from the one this trial was registered with)")
    return load_parameters(path)


# -- plumbing -----------------------------------------------------------------------------------
class _Clock:
    def __init__(self) -> None:
        self.durations: dict[str, float] = {}

    def time(self, name: str, fn: Callable[..., Any], *args: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return fn(*args)
        finally:
            self.durations[name] = time.perf_counter() - t0


class _Phases:
    """Runs the trial's phases on a clock, through its checkpoints when it has them."""

    def __init__(self, checkpoints: TrialCheckpoints | None) -> None:
        self.clock = _Clock()
        self.checkpoints = checkpoints
        self.resumed: list[str] = []
        if checkpoints is not None:
            checkpoints.open()

    def record(self, name: str, fn: Callable[..., dict[str, np.ndarray]], *args: Any
               ) -> dict[str, np.ndarray]:
        """A recording phase (babbling, a condition): loaded if saved, else run and saved."""
        cp = self.checkpoints
        if cp is None:
            return self.clock.time(name, fn, *args)
        t0 = time.perf_counter()
        saved = cp.load_record(name)
        if saved is not None:
            self.clock.durations[f"{name}_resumed"] = time.perf_counter() - t0
            self.resumed.append(name)
            return saved
        rec = self.clock.time(name, fn, *args)
        cp.save_record(name, rec)
        return rec

    def training(self, cfg: ExperimentConfig, babble: dict[str, np.ndarray],
                 seeds: dict[str, int]) -> tuple[dict[str, Any], dict[str, Any]]:
        """The maps of both legs: loaded if both are saved, else trained and saved."""
        return self.maps("training", "", train_maps, cfg, babble, seeds)

    def maps(self, name: str, prefix: str, fn: Callable[..., tuple[dict[str, Any], dict[str, Any]]],
             *args: Any) -> tuple[dict[str, Any], dict[str, Any]]:
        """A training phase ``fn(*args) -> (maps, results)`` of both legs, checkpointed as
        ``<prefix>maps_<leg>``: loaded if both are saved, else trained and saved."""
        cp = self.checkpoints
        if cp is None:
            return self.clock.time(name, fn, *args)
        t0 = time.perf_counter()
        saved = {leg: cp.load_training(leg, prefix) for leg in LEGS}
        if all(r is not None for r in saved.values()):
            self.clock.durations[f"{name}_resumed"] = time.perf_counter() - t0
            self.resumed.append(name)
            return {leg: r.map for leg, r in saved.items()}, saved
        maps, results = self.clock.time(name, fn, *args)
        for leg in LEGS:
            cp.save_training(leg, results[leg], prefix)
        return maps, results


def _limit_threads() -> None:
    """One thread per trial: workers share the cores, and results must not depend on threads."""
    import torch

    torch.set_num_threads(1)


# -- G2P refinement (experiments.trial.refinement: what it is, its keys) -----------------------
def round_seed(seed: int, cid: int, rnd: int, leg: str) -> int:
    """The training seed of one leg's map in round ``rnd`` of condition ``cid``."""
    seq = np.random.SeedSequence(seed, spawn_key=(SEED_STAGE, cid, rnd, LEGS.index(leg)))
    return int(seq.generate_state(1, dtype=np.uint32)[0])


def training_set(babble: dict[str, np.ndarray], attempts: list[dict[str, np.ndarray]],
                 leg: str) -> tuple[np.ndarray, np.ndarray]:
    """One leg's (X (n, 6), Y (n, 3)): the babbling samples, then each attempt's, in order."""
    parts = [training_data(babble, leg), *(training_data(a, leg, "tracker") for a in attempts)]
    return np.concatenate([x for x, _ in parts]), np.concatenate([y for _, y in parts])


def retrain(cfg: ExperimentConfig, babble: dict[str, np.ndarray],
            attempts: list[dict[str, np.ndarray]], previous: dict[str, Any], seed: int, cid: int,
            rnd: int) -> tuple[dict[str, Any], dict[str, Any]]:
    """Round ``rnd``'s maps: each leg's ``previous`` map retrained (warm start) on the babbling
    plus ``attempts``; returns maps and training results like ``protocol.train_maps``."""
    from controllers.inverse_map_training import train_inverse_map

    options = build_dataclass("training.options", cfg.training.options, cfg.source)
    maps, results = {}, {}
    for leg in LEGS:
        x, y = training_set(babble, attempts, leg)
        result = train_inverse_map(x, y, options=options, seed=round_seed(seed, cid, rnd, leg),
                                   initial=previous[leg].map)
        maps[leg], results[leg] = result.map, result
    return maps, results


def refine_conditions(cfg: ExperimentConfig, params: ParameterSet, trajectory: Any,
                      babble: dict[str, np.ndarray], training: dict[str, Any],
                      tracks: dict[int, dict[str, np.ndarray]], seed: int, phases: Any,
                      report: Progress) -> dict[str, Any]:
    """Every refined condition's rounds, run through the trial's ``phases`` (checkpointed);
    returns the ``refinement.round<r>.c<k>.*`` metrics and their ``notes``."""
    out: dict[str, Any] = {"notes": []}
    for cid in cfg.refined_conditions():
        cond = cfg.condition(cid)
        attempts, results = [tracks[cid]], training
        _add(out, round_metrics(cfg, trajectory, cid, 0, tracks[cid], results))
        for rnd in range(1, cfg.refinement.rounds + 1):
            name = f"refinement_c{cid}_round{rnd}"

            def report_round(text: str, c: int = cid, r: int = rnd) -> None:
                report(f"c{c} refinement round {r} {text}")

            report_round("training")
            maps, results = phases.maps(f"{name}_training", f"{name}_", retrain, cfg, babble,
                                        list(attempts), results, seed, cid, rnd)
            track = phases.record(name, run_tracking, cfg, params, cond, trajectory, maps,
                                  report_round)
            attempts.append(track)
            _add(out, round_metrics(cfg, trajectory, cid, rnd, track, results))
    return out


def round_metrics(cfg: ExperimentConfig, trajectory: Any, cid: int, rnd: int,
                  track: dict[str, np.ndarray], results: dict[str, Any]) -> dict[str, Any]:
    """One round's metrics (``refinement.round<r>.c<k>.*``) and notes, from its attempt and the
    maps that made it."""
    prefix = round_prefix(rnd)
    walked = condition_metrics(cfg, trajectory, {cid: track})
    out: dict[str, Any] = {prefix + k: v for k, v in walked.items() if k != "notes"}
    for leg in LEGS:
        res = results[leg]
        out[f"{prefix}c{cid}.map_test_mse_{leg}"] = float(res.test_mse)
        out[f"{prefix}c{cid}.map_epochs_{leg}"] = int(res.epochs)
        out[f"{prefix}c{cid}.train_samples_{leg}"] = int(res.map.metadata["n_samples"])
    out["notes"] = [prefix + note for note in walked["notes"]]
    return out


def _add(out: dict[str, Any], metrics: dict[str, Any]) -> None:
    notes = metrics.pop("notes")
    out.update(metrics)
    out["notes"].extend(notes)
