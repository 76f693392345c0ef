"""Experiment configs: one TOML file per batch, validated with pydantic, loaded by one factory.

A config names the run, the babbling types and seeds, the conditions (hip height, time limit,
success distance), durations and the control step, the trajectory spec, the parameter file,
the map-training options, plant parameter overrides, sweeps over any config key, the number of
workers and the output directory. Every error names the file and the dotted key.

Layout of a config (every key but ``name`` has a default; see ``experiments/configs/paper.toml``)::

    name = "paper"                  # run name: results go to <output_dir>/<name>/
    seeds = [0, 1, 2, 3]            # one trial per babbling type x seed x sweep point
    control_step_s = 0.005          # control / communication step (s)
    parameter_file = "..."          # relative to this file; default: packaged paper_biped.toml
    [babbling]    types, duration_s, hip_height_m (in the air), naive = {..}, natural = {..}
    [training]    fields of controllers.inverse_map_training.TrainingOptions
    [trajectory]  fields of controllers.trajectory.TrajectorySpec
    [tracking]    phase_offset, start_pose
    [plant]       mode = "monolithic" | "split", any other key: a BipedPlant parameter override
    [[conditions]] id, name, hip_height_m, time_limit_s (60), success_distance_m (0.40)
    [plant.leaves] parameter-file leaf overrides of the plant, e.g. [plant.leaves.carriage]
                  viscous_friction = 1.0 (see :class:`PlantConfig`)
    [plant]       posterior = "FILE.npz", draws = N: every trial over the first N samples of a
                  posterior file (``experiments.config.posterior``), one grid point each
    [sweep]       "dotted.config.key" = [values, ...]   (e.g. "plant.tendon_stiffness")
    [sensitivity] a Morris or Sobol sample of config points instead of a sweep (see
                  ``experiments.config.sensitivity``)
    [reference]   backend, trials, rtol, atol: re-run some trials on the other plant backend
                  and check that every metric agrees (see :class:`ReferenceConfig`)
    [refinement]  rounds (0: the paper's protocol), conditions: G2P refinement, a second arm
                  beside the paper's (see :class:`RefinementConfig`)
    [coupling]    with [plant] mode = "split": algorithm, extrapolation, step_s, or rtol, atol,
                  min_step_s, max_step_s for the adaptive macro step (see :class:`CouplingConfig`)

Overrides (``load_config(path, overrides={"babbling.duration_s": 4})``) use the same dotted keys;
``*`` stands for every element of a list (``"conditions.*.time_limit_s"``), ``[id=N]`` for the
condition with that id (``"conditions[id=2].time_limit_s"``), the name errors give a condition.
Every key is checked when the config is loaded, before any trial starts: an unknown key of any
section (a ``[plant]`` key must be a BipedPlant parameter) is refused naming it and the known ones.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import importlib
import json
import math
import re
import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from cosim.config_keys import check_keys, did_you_mean
from cosim.errors import ParameterFileError
from cosim.toml_file import read_toml
from experiments.config.section import Section, describe
from experiments.config.sensitivity import SensitivityConfig, resolve
from experiments.errors import ConfigError

BabblingKind = Literal["naive", "natural"]

# Bumped when the protocol changes what a trial computes, so old results are not reused.
# 2: the plant starts resting on its feet where the start pose reaches below the ground, and the
#    right leg lags the left by the phase offset (both changed Condition 2/3 results).
# 3: gait metrics per condition (cycles that advance the hip, stance shares, "stepped").
PROTOCOL_VERSION = 3

# Keys set by the protocol itself, never by a plant override or a sweep.
RESERVED_PLANT_KEYS = ("hip_height",)

# Config sections whose tables are the keyword arguments of a controllers dataclass.
_DATACLASS_SECTIONS: dict[str, str] = {
    "training.options": "controllers.inverse_map_training:TrainingOptions",
    "trajectory": "controllers.trajectory:TrajectorySpec",
    "babbling.naive": "controllers.babbling:NaiveConfig",
    "babbling.natural": "controllers.babbling:NaturalConfig",
}


class ConditionConfig(Section):
    """One ground condition: the gantry's hip height and the tracking budget."""

    id: int = Field(ge=1, le=99)
    name: str = ""
    hip_height_m: float = Field(gt=0.0, le=5.0)
    time_limit_s: float = Field(60.0, gt=0.0, le=3600.0)
    success_distance_m: float = Field(0.40, gt=0.0, le=100.0)


def paper_conditions() -> tuple[ConditionConfig, ...]:
    """The paper's three conditions: in the air, slight contact (40 cm), 1 cm under (39 cm)."""
    return (
        ConditionConfig(id=1, name="in the air", hip_height_m=0.60),
        ConditionConfig(id=2, name="slight contact", hip_height_m=0.40),
        ConditionConfig(id=3, name="1 cm under ground", hip_height_m=0.39),
    )


class BabblingConfig(Section):
    """Motor babbling with the biped in the air; ``naive``/``natural`` are generator options."""

    types: tuple[BabblingKind, ...] = ("naive", "natural")
    duration_s: float = Field(120.0, gt=0.0, le=3600.0)
    hip_height_m: float = Field(0.60, gt=0.0, le=5.0)
    naive: dict[str, Any] = Field(default_factory=dict)
    natural: dict[str, Any] = Field(default_factory=dict)

    @field_validator("types")
    @classmethod
    def _distinct(cls, v: tuple[str, ...]) -> tuple[str, ...]:
        if not v:
            raise ValueError("at least one babbling type is needed")
        if len(set(v)) != len(v):
            raise ValueError(f"babbling types repeat: {list(v)}")
        return v


class TrainingConfig(Section):
    """Inverse-map training: ``options`` are fields of ``TrainingOptions``."""

    options: dict[str, Any] = Field(default_factory=dict)


class TrackingConfig(Section):
    """Open-loop tracking: the right leg runs ``phase_offset`` cycles after the left.

    ``start_pose``: each condition starts on straight legs (the protocol's pose; where they
    reach below the ground the carriage starts lifted onto its feet), or with the knees flexed
    so that the feet rest on the ground under the hip at the condition's height
    (``"feet_on_ground"``: the start a fixed vertical support needs in ground contact).
    """

    phase_offset: float = Field(0.5, ge=0.0, lt=1.0)
    start_pose: Literal["straight", "feet_on_ground"] = "straight"


class PlantConfig(BaseModel):
    """Plant mode, backend and parameter overrides: any other key is a BipedPlant parameter.

    ``backend = "compiled"`` integrates the same equations without Exudyn in the loop (checked
    equal to the Exudyn model to 1e-9 in the plant tests) and is about 20x faster.

    ``leaves`` sets leaves of the parameter file for the plant only (``[plant.leaves.carriage]
    viscous_friction = 1.0``, or the flat ``"carriage.viscous_friction" = 1.0``): physics the
    controller does not know, so the trajectory is still designed from the file. A leaf and a
    plant parameter override (``tendon_stiffness = ...``) of the same quantity are refused.
    """

    model_config = ConfigDict(extra="allow", frozen=True)

    mode: Literal["monolithic", "split"] = "monolithic"
    backend: Literal["exudyn", "compiled"] = "exudyn"
    leaves: dict[str, Any] = Field(default_factory=dict)
    posterior: str | None = None
    """A posterior file (relative to the config file); with ``draws``, the grid runs every trial
    at each of its first ``draws`` samples (``experiments.config.posterior``)."""
    draws: int = Field(0, ge=0, le=100000)

    @field_validator("leaves", mode="before")
    @classmethod
    def _nested(cls, v: Any) -> Any:
        """Flat dotted keys become nested tables, so that every leaf has one spelling."""
        if not isinstance(v, dict):
            return v
        out: dict[str, Any] = {}
        for key, value in v.items():
            node = out
            *tables, name = str(key).split(".")
            for t in tables:
                node = node.setdefault(t, {})
                if not isinstance(node, dict):
                    raise ValueError(f"'{key}' is inside the value of '{t}', not a table")
            node[name] = _merged(node.get(name), value, key)
        return out

    @field_validator("leaves")
    @classmethod
    def _scalar_leaves(cls, v: dict[str, Any]) -> dict[str, Any]:
        for key, value in _flat(v).items():
            if isinstance(value, str):
                continue  # a choice (gantry.vertical_support); the plant checks its values
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"leaf '{key}' must be a number or a choice, got {value!r}")
            if not math.isfinite(value):
                raise ValueError(f"leaf '{key}' must be finite, got {value!r}")
        return v

    def leaf_values(self) -> dict[str, float | str]:
        """The parameter-file leaf overrides, ``{"carriage.viscous_friction": 1.0}`` (SI) or
        ``{"gantry.vertical_support": "fixed"}``."""
        return {k: v if isinstance(v, str) else float(v)
                for k, v in sorted(_flat(self.leaves).items())}

    @model_validator(mode="after")
    def _numeric_overrides(self) -> PlantConfig:
        extra = self.model_extra or {}
        known = plant_parameter_names() if extra else ()
        for key, value in extra.items():
            if key in RESERVED_PLANT_KEYS:
                raise ValueError(f"'{key}' is set by each condition, not in [plant]")
            if key not in known:
                raise PydanticCustomError(
                    "unknown_plant_key", "unknown key{hint}",
                    {"key": key, "hint": did_you_mean(key, ("mode", "backend", "leaves",
                                                              "posterior", "draws", *known))})
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"plant parameter '{key}' must be a number, got {value!r}")
            if not math.isfinite(value):
                raise ValueError(f"plant parameter '{key}' must be finite, got {value!r}")
        return self

    def overrides(self) -> dict[str, float]:
        """The plant parameter overrides, as floats (SI units)."""
        return {k: float(v) for k, v in sorted((self.model_extra or {}).items())}


def _merged(old: Any, new: Any, key: str) -> Any:
    """Two spellings of the same table merged; the same leaf given twice is refused."""
    if old is None:
        return new
    if isinstance(old, dict) and isinstance(new, dict):
        out = dict(old)
        for k, v in new.items():
            out[k] = _merged(out.get(k), v, f"{key}.{k}")
        return out
    raise ValueError(f"'{key}' is given twice")


def _flat(tables: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested tables as ``{"section.name": value}``."""
    out: dict[str, Any] = {}
    for k, v in tables.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def plant_parameter_names() -> tuple[str, ...]:
    """The BipedPlant parameters a ``[plant]`` key may override (those of its unit parameters
    that no condition sets), from the plant's own declaration."""
    from models.biped import START_ANGLES, UNIT_PARAMETERS

    return tuple(k for k in (*UNIT_PARAMETERS, *START_ANGLES) if k not in RESERVED_PLANT_KEYS)


class ReferenceConfig(Section):
    """The twin check: ``trials`` of the batch's trials, spread evenly over the grid, run again
    on the ``backend`` plant; every metric of the pair must agree within ``atol + rtol * |x|``.

    It is what lets a batch run on the compiled twin and still answer for the Exudyn model:
    the paper configs run 8 trials on the twin and one of them on Exudyn as well.
    """

    backend: Literal["exudyn", "compiled"] = "exudyn"
    trials: int = Field(0, ge=0, le=10000)
    rtol: float = Field(1e-6, gt=0.0, le=1.0)
    atol: float = Field(1e-9, ge=0.0, le=1.0)


class CouplingConfig(Section):
    """The tendon co-simulated as its own unit (``[plant] mode = "split"``): the tendon-motor
    unit (:class:`models.tendon_motor.TendonMotorUnit`, the plant's tendon and motor parameters
    and overrides) coupled to the plant by tension one way and excursion and its rate the other.
    Gauss-Seidel (the default) steps the babbler or tracker first, as the monolithic protocol
    does, so that the PWM recorded at a sample is the PWM applied over the step that ended there
    (Jacobi applies it one control step later, which shifts every training pair by a sample).

    ``extrapolation`` applies to those connections (the sampled PWM is held). Without ``rtol``
    the macro step is fixed at ``step_s``; with it the adaptive master keeps each step's coupling
    error within ``rtol``/``atol`` (:class:`cosim.coupling.StepControl`), its steps within
    [``min_step_s``, ``max_step_s``] (``min_step_s`` is the base step). Times in s; the control
    step must be a whole multiple of the base step.
    """

    algorithm: Literal["jacobi", "gauss-seidel"] = "gauss-seidel"
    extrapolation: Literal["zoh", "linear", "quadratic"] = "linear"
    step_s: float = Field(5e-4, gt=0.0, le=0.1)
    rtol: float | None = Field(None, gt=0.0, le=1.0)
    atol: float = Field(1e-9, gt=0.0)
    min_step_s: float = Field(1e-4, gt=0.0, le=0.1)
    max_step_s: float = Field(5e-3, gt=0.0, le=0.1)

    @property
    def base_step_s(self) -> float:
        """The system's base step: the fixed macro step, or the adaptive minimum step."""
        return self.step_s if self.rtol is None else self.min_step_s


class RefinementConfig(Section):
    """G2P refinement (not in the paper's protocol): ``rounds`` refinements per condition, each
    retraining the maps on the babbling samples plus the condition's earlier attempts and
    tracking again (:mod:`experiments.trial.refinement`); ``conditions`` lists the condition ids it
    applies to (empty: every condition). ``rounds = 0`` is the paper's protocol, and leaves
    trial ids, hashes and results as they are without the section."""

    rounds: int = Field(0, ge=0, le=100, strict=True)
    conditions: tuple[int, ...] = ()


class ExperimentConfig(Section):
    """A validated batch config (see the module docstring for the file layout)."""

    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$", max_length=100)
    description: str = ""
    seeds: tuple[int, ...] = (0,)
    control_step_s: float = Field(0.005, gt=0.0, le=0.1)
    parameter_file: str | None = None
    babbling: BabblingConfig = Field(default_factory=BabblingConfig)
    training: TrainingConfig = Field(default_factory=TrainingConfig)
    trajectory: dict[str, Any] = Field(default_factory=dict)
    tracking: TrackingConfig = Field(default_factory=TrackingConfig)
    plant: PlantConfig = Field(default_factory=PlantConfig)
    conditions: tuple[ConditionConfig, ...] = Field(default_factory=paper_conditions)
    sweep: dict[str, tuple[Any, ...]] = Field(default_factory=dict)
    sensitivity: SensitivityConfig | None = None
    reference: ReferenceConfig = Field(default_factory=ReferenceConfig)
    refinement: RefinementConfig = Field(default_factory=RefinementConfig)
    coupling: CouplingConfig | None = None
    workers: int = Field(2, ge=0, le=1024)
    output_dir: str = "results"
    _source: str = PrivateAttr("<config>")

    @field_validator("seeds")
    @classmethod
    def _seeds(cls, v: tuple[int, ...]) -> tuple[int, ...]:
        if not v:
            raise ValueError("at least one seed is needed")
        if len(set(v)) != len(v):
            raise ValueError(f"seeds repeat: {list(v)}")
        if any(s < 0 for s in v):
            raise ValueError("seeds must be >= 0")
        return v

    @model_validator(mode="after")
    def _coupling(self) -> ExperimentConfig:
        if self.coupling is not None and self.plant.mode != "split":
            raise ValueError("[coupling] sets how the tendon is co-simulated, which needs "
                             "[plant] mode = \"split\"")
        c = self.coupling or CouplingConfig()
        if self.plant.mode == "split":
            key = "coupling.step_s" if c.rtol is None else "coupling.min_step_s"
            ratio = self.control_step_s / c.base_step_s
            if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
                raise ValueError(f"control_step_s = {self.control_step_s} s must be a whole "
                                 f"multiple of {key} = {c.base_step_s} s")
            if c.rtol is not None and not c.min_step_s <= c.max_step_s:
                raise ValueError(f"coupling.max_step_s = {c.max_step_s} s is below "
                                 f"coupling.min_step_s = {c.min_step_s} s")
        return self

    @field_validator("conditions")
    @classmethod
    def _conditions(cls, v: tuple[ConditionConfig, ...]) -> tuple[ConditionConfig, ...]:
        ids = [c.id for c in v]
        if not v:
            raise ValueError("at least one condition is needed")
        if len(set(ids)) != len(ids):
            raise ValueError(f"condition ids repeat: {ids}")
        return v

    @field_validator("sweep")
    @classmethod
    def _sweep(cls, v: dict[str, tuple[Any, ...]]) -> dict[str, tuple[Any, ...]]:
        for key, values in v.items():
            if not values:
                raise ValueError(f"sweep '{key}' has no values")
            if key.split(".")[0] in ("name", "sweep", "workers", "output_dir", "seeds",
                                     "reference", "sensitivity"):
                raise ValueError(f"sweep '{key}': this key cannot be swept")
        return v

    # -- derived ------------------------------------------------------------------------------
    @property
    def source(self) -> str:
        """The file this config came from (set by :func:`load_config`)."""
        return self._source

    def parameter_path(self) -> Path:
        """The parameter file (absolute), the packaged ``paper_biped.toml`` by default."""
        if self.parameter_file is None:
            from models import PAPER_BIPED

            return Path(PAPER_BIPED).resolve()
        return Path(self.parameter_file)

    def run_dir(self) -> Path:
        """Where this batch's results go: ``<output_dir>/<name>``."""
        return Path(self.output_dir) / self.name

    def condition(self, cid: int) -> ConditionConfig:
        """The condition with id ``cid``."""
        for c in self.conditions:
            if c.id == cid:
                return c
        raise ConfigError(f"{self.source}: no condition with id {cid}")

    def refined_conditions(self) -> tuple[int, ...]:
        """Ids of the conditions refined after their attempt (none when ``rounds = 0``)."""
        if self.refinement.rounds == 0:
            return ()
        return self.refinement.conditions or tuple(c.id for c in self.conditions)

    def batch_hash(self) -> str:
        """Hash of everything that decides which trials exist and what they compute."""
        content = hashable(self.model_dump(
            mode="json", exclude={"workers", "output_dir", "description", "parameter_file"}
        ))
        content["parameter_file_sha256"] = file_sha256(self.parameter_path())
        content["protocol_version"] = PROTOCOL_VERSION
        return stable_hash(content)


def hashable(content: dict[str, Any]) -> dict[str, Any]:
    """A config dump without the optional sections and keys that compute nothing (no sensitivity
    study, no leaf override, no posterior, refinement with ``rounds = 0``, the straight start
    pose), so that a config with them hashes as the same config without them."""
    out = dict(content)
    refinement = out.get("refinement")
    if isinstance(refinement, dict) and refinement.get("rounds") == 0:
        out.pop("refinement")
    if out.get("sensitivity", 0) is None:
        out.pop("sensitivity")
    if out.get("coupling", 0) is None:
        out.pop("coupling")
    tracking = out.get("tracking")
    if isinstance(tracking, dict) and tracking.get("start_pose") == "straight":
        out["tracking"] = {k: v for k, v in tracking.items() if k != "start_pose"}
    plant = out.get("plant")
    if isinstance(plant, dict):
        quiet = {"leaves": {}, "posterior": None, "draws": 0}
        out["plant"] = {k: v for k, v in plant.items() if k not in quiet or v != quiet[k]}
    return out


def stable_hash(content: Any) -> str:
    """SHA-256 hex digest of a JSON-able value, independent of key order."""
    text = json.dumps(content, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def file_sha256(path: Path) -> str:
    """The SHA-256 of the parameter file ``path``; it keys trials and checkpoints to its content."""
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError as exc:
        raise ConfigError(f"parameter file {path}: {exc.strerror}") from None


# -- loading -----------------------------------------------------------------------------------
def load_config(path: str | Path, overrides: dict[str, Any] | None = None) -> ExperimentConfig:
    """Read, override and validate a config file; errors name the file and the dotted key."""
    path = Path(path)
    raw = read_toml(path, ConfigError, "no such config file")
    for key, value in (overrides or {}).items():
        apply_override(raw, key, value, origin=f"{path} (override)")
    return validate_config(raw, origin=str(path), base_dir=path.parent)


def validate_config(
    raw: dict[str, Any], origin: str, base_dir: Path | None = None
) -> ExperimentConfig:
    """Validate a raw config mapping (as read from TOML) into an :class:`ExperimentConfig`."""
    raw = copy.deepcopy(raw)
    if base_dir is not None and isinstance(raw.get("parameter_file"), str):
        raw["parameter_file"] = str((base_dir / raw["parameter_file"]).resolve())
    plant = raw.get("plant")
    if base_dir is not None and isinstance(plant, dict) and isinstance(plant.get("posterior"), str):
        plant["posterior"] = str((base_dir / plant["posterior"]).resolve())
    try:
        cfg = ExperimentConfig.model_validate(raw)
    except ValidationError as exc:
        raise ConfigError(f"{origin}: {describe(exc, ExperimentConfig, raw)}") from None
    cfg._source = origin
    if cfg.parameter_file is not None:
        _check_parameter_file(Path(cfg.parameter_file), origin)
    _check_dataclass_sections(cfg, origin)
    _check_plant_leaves(cfg, origin)
    _check_posterior(cfg, origin)
    _check_sweep_points(cfg, raw, origin)
    _check_reference(cfg, origin)
    _check_refinement(cfg, origin)
    if cfg.sensitivity is not None:
        cfg = _with_sensitivity(cfg, raw, origin)
    return cfg


def _check_posterior(cfg: ExperimentConfig, origin: str) -> None:
    """``[plant] posterior`` and ``draws`` come together; the file must hold ``draws`` samples,
    none of its keys may also be fixed by ``[plant.leaves]``, and it replaces a sensitivity
    sample, not joins one."""
    plant = cfg.plant
    if plant.posterior is None:
        if plant.draws:
            raise ConfigError(f"{origin}: key 'plant.draws': needs plant.posterior (a posterior "
                              "file to draw from)")
        return
    if plant.draws < 1:
        raise ConfigError(f"{origin}: key 'plant.draws': give the number of posterior draws "
                          "(>= 1) beside plant.posterior")
    if cfg.sensitivity is not None:
        raise ConfigError(f"{origin}: key 'plant.posterior': a study runs over posterior draws "
                          "or a sensitivity sample, not both")
    from experiments.config.posterior import draw_overrides, load_posterior

    try:
        draws = load_posterior(plant.posterior).draws(plant.draws)
    except ConfigError as exc:
        raise ConfigError(f"{origin}: key 'plant.posterior': {exc}") from None
    fixed = {f"plant.leaves.{k}" for k in plant.leaf_values()}
    clash = sorted(fixed & set(draw_overrides(draws[0])))
    if clash:
        raise ConfigError(f"{origin}: key '{clash[0]}': fixed by the config and drawn from the "
                          f"posterior {plant.posterior}; leave one of them out")


def _check_plant_leaves(cfg: ExperimentConfig, origin: str) -> None:
    """Each ``[plant.leaves]`` key must be a scalar leaf of the parameter file, and the plant's
    parameter checks (units, limits) must accept the file with the overrides."""
    values = cfg.plant.leaf_values()
    if not values:
        return
    from cosim.parameters import load_parameters
    from models.biped_params import load_biped_parameters

    path = cfg.parameter_path()
    params = load_parameters(path)
    for key in values:
        where = f"{origin}: key 'plant.leaves.{key}'"
        if key not in params:
            raise ConfigError(f"{where}: not a leaf of the parameter file {path}")
        value = params.value(key)
        if isinstance(value, str) != isinstance(values[key], str):
            kind = "a choice (a string)" if isinstance(value, str) else "a number"
            raise ConfigError(f"{where}: the leaf is {kind} in {path} ({value!r}), got "
                              f"{values[key]!r}")
        if isinstance(value, bool) or not isinstance(value, int | float | str):
            raise ConfigError(f"{where}: only a scalar leaf can be overridden, its value in "
                              f"{path} is {value!r}")
    try:
        load_biped_parameters(params.with_values(values))
    except ParameterFileError as exc:
        raise ConfigError(f"{origin}: key 'plant.leaves': the plant refuses the overrides "
                          f"({exc})") from None
    _check_leaves_beside_overrides(cfg, params, origin)


def _check_leaves_beside_overrides(cfg: ExperimentConfig, params: Any, origin: str) -> None:
    """A leaf that changes a quantity a ``[plant]`` parameter override also sets would be
    overridden in turn, silently: refused, naming both."""
    overrides = cfg.plant.overrides()
    if not overrides:
        return
    from models.biped import UNIT_PARAMETERS
    from models.biped_params import load_biped_parameters

    base = load_biped_parameters(params)
    for key, value in cfg.plant.leaf_values().items():
        changed = load_biped_parameters(params.with_values({key: value}))
        for name in overrides:
            field = UNIT_PARAMETERS[name][0] if name in UNIT_PARAMETERS else None
            if field is not None and getattr(changed, field) != getattr(base, field):
                raise ConfigError(f"{origin}: key 'plant.leaves.{key}': the plant parameter "
                                  f"override 'plant.{name}' sets the same quantity and would "
                                  "win; give it in one place")


def _with_sensitivity(cfg: ExperimentConfig, raw: dict[str, Any],
                      origin: str) -> ExperimentConfig:
    """The config with its ``[sensitivity]`` bounds resolved (the leaves' ranges filled in),
    each bound checked as a config point, as a sweep value is; a sweep beside it is refused."""
    assert cfg.sensitivity is not None
    if cfg.sweep:
        raise ConfigError(f"{origin}: keys 'sweep' and 'sensitivity': a sensitivity sample and "
                          "a sweep cannot be combined; sample the swept key instead (add it to "
                          "sensitivity.parameters with its bounds) or run one config per value")
    sens = resolve(cfg.sensitivity, cfg.parameter_path(), origin)
    for name, key in zip(sens.parameters, sens.config_keys(), strict=True):
        for bound in sens.bounds[name]:
            point = copy.deepcopy(raw)
            point.pop("sensitivity", None)
            apply_override(point, key, bound, origin=f"{origin}: sensitivity '{name}'")
            try:
                validate_config(point, origin)
            except ConfigError as exc:
                raise ConfigError(f"{origin}: key 'sensitivity.parameters': '{name}' at its "
                                  f"bound {bound!r} is invalid: "
                                  f"{str(exc).removeprefix(origin + ': ')}") from None
    out = cfg.model_copy(update={"sensitivity": sens})
    out._source = origin
    return out


def _check_parameter_file(path: Path, origin: str) -> None:
    """The plant's parameters must load from ``path`` (else every trial would fail on it)."""
    if not path.is_file():
        raise ConfigError(f"{origin}: key 'parameter_file': no such file {path}")
    from models.biped_params import load_biped_parameters

    try:
        load_biped_parameters(path)
    except ParameterFileError as exc:
        raise ConfigError(f"{origin}: key 'parameter_file': {exc}") from None


def parse_overrides(items: Sequence[str], option: str = "--set") -> dict[str, Any]:
    """``KEY=VALUE`` pairs (command-line ``option``, ``--set`` by default) with VALUE a TOML
    value, as a dict of dotted keys for :func:`load_config`; a pair that does not parse is named
    in the error."""
    out: dict[str, Any] = {}
    for item in items:
        key, eq, value = _split_override(item)
        if not eq or not key.strip():
            raise ConfigError(f"{option} {item!r}: expected KEY=VALUE, e.g. babbling.duration_s=4")
        try:
            out[key.strip()] = tomllib.loads(f"v = {value}")["v"]
        except tomllib.TOMLDecodeError:
            raise ConfigError(f"{option} {item!r}: the value is not a TOML value (quote strings: "
                              f'{key.strip()}="{value}")') from None
    return out


def _split_override(item: str) -> tuple[str, str, str]:
    """``item`` split at its first ``=`` outside brackets (a key may hold ``[id=2]``)."""
    depth = 0
    for i, ch in enumerate(item):
        depth += {"[": 1, "]": -1}.get(ch, 0)
        if ch == "=" and depth == 0:
            return item[:i], "=", item[i + 1:]
    return item, "", ""


def apply_override(raw: dict[str, Any], key: str, value: Any, origin: str) -> None:
    """Set dotted ``key`` in the raw mapping; ``*`` applies to every element of a list and
    ``conditions[id=N]`` to the condition with id N."""
    parts = key.split(".")
    _set_path(raw, parts, value, key, origin)


_BY_ID = re.compile(r"^(?P<table>[A-Za-z_]\w*)\[id=(?P<id>\d+)\]$")


def _set_path(node: Any, parts: list[str], value: Any, key: str, origin: str) -> None:
    head, rest = parts[0], parts[1:]
    if isinstance(node, list):
        if head == "*":
            targets = list(range(len(node)))
        elif head.isdigit() and int(head) < len(node):
            targets = [int(head)]
        else:
            raise ConfigError(
                f"{origin}: key '{key}': '{head}' is not an index of a list of {len(node)}"
            )
        for i in targets:
            if rest:
                _set_path(node[i], rest, value, key, origin)
            else:
                node[i] = value
        return
    if not isinstance(node, dict):
        raise ConfigError(f"{origin}: key '{key}': '{head}' is inside a value, not a table")
    by_id = _BY_ID.match(head)
    if by_id is not None:
        _set_by_id(node, by_id["table"], int(by_id["id"]), rest, value, key, origin)
        return
    if not rest:
        node[head] = value
        return
    if head not in node:
        node[head] = _default_table(head)
    _set_path(node[head], rest, value, key, origin)


def _set_by_id(node: dict[str, Any], table: str, cid: int, rest: list[str], value: Any,
               key: str, origin: str) -> None:
    """``conditions[id=2].time_limit_s``: the entry of a list of tables with that ``id``."""
    entries = node.setdefault(table, _default_table(table))
    if not isinstance(entries, list):
        raise ConfigError(f"{origin}: key '{key}': '{table}' is not a list of tables")
    ids = [e.get("id") for e in entries if isinstance(e, dict)]
    if cid not in ids:
        raise ConfigError(f"{origin}: key '{key}': no entry with id = {cid} in '{table}' "
                          f"(ids: {', '.join(map(str, ids)) or 'none'})")
    if not rest:
        raise ConfigError(f"{origin}: key '{key}': name a key of the entry, e.g. "
                          f"{table}[id={cid}].time_limit_s")
    _set_path(entries[ids.index(cid)], rest, value, key, origin)


def _default_table(head: str) -> Any:
    """What a key missing from the file stands for: the paper's conditions, or an empty table."""
    return [c.model_dump() for c in paper_conditions()] if head == "conditions" else {}


def _check_dataclass_sections(cfg: ExperimentConfig, origin: str) -> None:
    tables = {
        "training.options": cfg.training.options,
        "trajectory": cfg.trajectory,
        "babbling.naive": cfg.babbling.naive,
        "babbling.natural": cfg.babbling.natural,
    }
    for section, table in tables.items():
        if table:
            build_dataclass(section, table, origin)


def build_dataclass(section: str, table: dict[str, Any], origin: str = "<config>") -> Any:
    """Construct the controllers dataclass behind a config section, naming a bad key."""
    module_name, attr = _DATACLASS_SECTIONS[section].split(":")
    try:
        cls = getattr(importlib.import_module(module_name), attr)
    except (ModuleNotFoundError, AttributeError):
        raise ConfigError(
            f"{origin}: key '{section}': {module_name}.{attr} is not available"
        ) from None
    names = {f.name for f in dataclasses.fields(cls)} if dataclasses.is_dataclass(cls) else None
    if names is not None:
        check_keys(table, names, origin, ConfigError, prefix=f"{section}.")
    try:
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in table.items()})
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{origin}: key '{section}': {exc}") from None


def _check_reference(cfg: ExperimentConfig, origin: str) -> None:
    """A twin check needs the other backend than the plant's, at every sweep point."""
    if not cfg.reference.trials:
        return
    backends = set(cfg.sweep.get("plant.backend", ())) or {cfg.plant.backend}
    if cfg.reference.backend in backends:
        raise ConfigError(
            f"{origin}: key 'reference.backend': {cfg.reference.backend!r} is the plant's own "
            "backend (plant.backend); the check needs the other one, or reference.trials = 0")


def _check_refinement(cfg: ExperimentConfig, origin: str) -> None:
    """Refinement applies to conditions the config has."""
    known = [c.id for c in cfg.conditions]
    unknown = [cid for cid in cfg.refinement.conditions if cid not in known]
    if unknown:
        raise ConfigError(
            f"{origin}: key 'refinement.conditions': no condition with id(s) {unknown} "
            f"(ids: {', '.join(map(str, known))})")
    if len(set(cfg.refinement.conditions)) != len(cfg.refinement.conditions):
        raise ConfigError(f"{origin}: key 'refinement.conditions': ids repeat: "
                          f"{list(cfg.refinement.conditions)}")


def _check_sweep_points(cfg: ExperimentConfig, raw: dict[str, Any], origin: str) -> None:
    for key, values in cfg.sweep.items():
        for i, value in enumerate(values):
            point = copy.deepcopy(raw)
            point.pop("sweep", None)
            apply_override(point, key, value, origin=f"{origin}: sweep '{key}'[{i}]")
            try:
                ExperimentConfig.model_validate(point)
            except ValidationError as exc:
                raise ConfigError(
                    f"{origin}: key 'sweep.{key}'[{i}] = {value!r} is invalid: "
                    + describe(exc, ExperimentConfig, point)
                ) from None
