"""The ``[sensitivity]`` config section: a global sensitivity study as a SALib sample of points.

Layout (see ``experiments/configs/walking_sensitivity.toml``)::

    [sensitivity]
    method = "morris"              # "morris" (mu*, sigma) or "sobol" (S1, ST; no second order)
    parameters = ["tendon.stiffness", "carriage.friction_force", "conditions[id=2].hip_height_m"]
    bounds = { "ground.height" = [-0.01, 0.01] }   # optional; default: the leaf's range
    trajectories = 6               # Morris: r trajectories of k + 1 points each
    levels = 4                     # Morris: grid levels of each parameter
    base_samples = 16              # Sobol: N, a power of 2; N (k + 2) points
    sample_seed = 0                # the sample's random seed

A parameter is either a leaf of the parameter file (``tendon.stiffness``), sampled as the plant's
leaf override ``plant.leaves.tendon.stiffness`` (the plant's physics, not the designed path), or
a config key addressed as in ``[sweep]`` (its first part a config section:
``conditions[id=2].hip_height_m``, ``plant.tendon_stiffness``). Bounds default to the leaf's
``range = [lo, hi]`` (a ``plant.leaves.<leaf>`` key: that leaf's); any other key needs explicit
bounds. Each distinct sample point is one sweep-like point of the grid (``experiments.batch.grid``):
Morris trajectories may share points, which then run once.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

from cosim.errors import ParameterFileError
from cosim.parameters import ParameterSet, load_parameters
from experiments.config.section import Section
from experiments.errors import ConfigError

LEAF_PREFIX = "plant.leaves."
"""Config key prefix of a parameter-file leaf override (``[plant.leaves]``)."""


class SensitivityConfig(Section):
    """A validated ``[sensitivity]`` section (see the module docstring)."""

    method: Literal["morris", "sobol"] = "morris"
    parameters: tuple[str, ...]
    bounds: dict[str, tuple[float, float]] = Field(default_factory=dict)
    trajectories: int = Field(6, ge=2, le=10000)
    levels: int = Field(4, ge=2, le=100)
    base_samples: int = Field(16, ge=2, le=2**20)
    sample_seed: int = Field(0, ge=0, le=2**32 - 1)

    @field_validator("parameters")
    @classmethod
    def _distinct(cls, v: tuple[str, ...]) -> tuple[str, ...]:
        if not v:
            raise ValueError("names no parameter to sample")
        if len(set(v)) != len(v):
            raise ValueError(f"parameters repeat: {list(v)}")
        return v

    @field_validator("base_samples")
    @classmethod
    def _power_of_two(cls, v: int) -> int:
        if v & (v - 1):
            raise ValueError(f"must be a power of 2 (Sobol' sequence balance), got {v}")
        return v

    @model_validator(mode="after")
    def _bounds_of_parameters(self) -> SensitivityConfig:
        for key, (lo, hi) in self.bounds.items():
            if key not in self.parameters:
                raise ValueError(f"bounds of '{key}', which is not in sensitivity.parameters")
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError(f"bounds of '{key}' must be finite with lo < hi, got [{lo}, {hi}]")
        return self

    def config_keys(self) -> tuple[str, ...]:
        """The dotted config key each parameter is applied at, in ``parameters`` order."""
        return tuple(config_key(p) for p in self.parameters)

    def problem(self) -> dict:
        """The SALib problem: names (the parameters as written), bounds (resolved)."""
        missing = [p for p in self.parameters if p not in self.bounds]
        if missing:
            raise ConfigError(f"sensitivity: parameter '{missing[0]}' has no resolved bounds "
                              "(the section was not resolved against its parameter file)")
        return {"num_vars": len(self.parameters), "names": list(self.parameters),
                "bounds": [list(self.bounds[p]) for p in self.parameters]}


CONFIG_SECTIONS = ("control_step_s", "babbling", "training", "trajectory", "tracking", "plant",
                   "conditions", "refinement", "coupling")
"""The config fields a sampled config key may start with (every field of ExperimentConfig that
decides what a trial computes); a parameter starting with anything else is a leaf."""


def config_key(parameter: str) -> str:
    """The config key of a sensitivity parameter: a config key as it is, a parameter-file leaf
    as the plant's leaf override ``plant.leaves.<leaf>``."""
    head = parameter.split(".", 1)[0].split("[", 1)[0]
    return parameter if head in CONFIG_SECTIONS else LEAF_PREFIX + parameter


def resolve(sens: SensitivityConfig, parameter_path: Path, origin: str) -> SensitivityConfig:
    """The section with every parameter's bounds: the explicit ones, else the leaf's range.

    A leaf that is not in the parameter file, is not a scalar, or has neither a range nor
    explicit bounds is refused naming the key; explicit bounds of a leaf must lie in its range.
    """
    params = load_parameters(parameter_path)
    bounds = {}
    for name in sens.parameters:
        where = f"{origin}: key 'sensitivity.parameters': '{name}'"
        key = config_key(name)
        leaf = key.removeprefix(LEAF_PREFIX) if key.startswith(LEAF_PREFIX) else None
        explicit = sens.bounds.get(name)
        if leaf is None:
            if explicit is None:
                raise ConfigError(f"{where} is a config key, not a parameter-file leaf: give its "
                                  f"bounds, sensitivity.bounds = {{ \"{name}\" = [lo, hi] }}")
            bounds[name] = explicit
            continue
        bounds[name] = _leaf_bounds(params, leaf, explicit, where, parameter_path)
    return sens.model_copy(update={"bounds": bounds})


def _leaf_bounds(params: ParameterSet, leaf: str, explicit: tuple[float, float] | None, where: str,
                 parameter_path: Path) -> tuple[float, float]:
    try:
        q = params.quantity(leaf)
    except ParameterFileError:
        raise ConfigError(f"{where}: not a leaf of {parameter_path}") from None
    if isinstance(q.value, bool) or not isinstance(q.value, int | float):
        raise ConfigError(f"{where}: only a scalar leaf can be sampled, its value is {q.value!r}")
    if explicit is None:
        if q.range is None:
            raise ConfigError(f"{where}: the leaf has no range = [lo, hi] in {parameter_path} "
                              "and sensitivity.bounds gives it none")
        explicit = q.range
    lo, hi = float(explicit[0]), float(explicit[1])
    if not lo < hi:
        raise ConfigError(f"{where}: its range [{lo}, {hi}] is empty; give bounds with lo < hi")
    if q.range is not None and (lo < q.range[0] or hi > q.range[1]):
        raise ConfigError(f"{where}: bounds [{lo}, {hi}] lie outside the leaf's range "
                          f"[{q.range[0]}, {q.range[1]}] ({q.unit}) in {parameter_path}")
    return lo, hi


def sample(sens: SensitivityConfig) -> np.ndarray:
    """The SALib sample (rows: points, columns: ``parameters``), the same for the same section.

    Morris: ``trajectories * (k + 1)`` rows on a ``levels`` grid; Sobol: Saltelli's scheme with
    ``base_samples * (k + 2)`` rows (first and total order only).
    """
    from SALib.sample import morris, sobol

    problem = sens.problem()
    if sens.method == "morris":
        return morris.sample(problem, sens.trajectories, num_levels=sens.levels,
                             seed=sens.sample_seed)
    return sobol.sample(problem, sens.base_samples, calc_second_order=False,
                        seed=sens.sample_seed)


def sample_points(sens: SensitivityConfig) -> list[dict[str, float]]:
    """Each sample row as ``{config key: value}`` (floats, JSON round-trip exact)."""
    keys = sens.config_keys()
    return [dict(zip(keys, (float(x) for x in row), strict=True)) for row in sample(sens)]


def trial_points(sens: SensitivityConfig) -> list[dict[str, float]]:
    """The distinct sample points in order of first appearance: one grid point each."""
    seen: dict[tuple[float, ...], dict[str, float]] = {}
    for point in sample_points(sens):
        seen.setdefault(tuple(point.values()), point)
    return list(seen.values())
