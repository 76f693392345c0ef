"""A compiled flat Modelica model as a unit: fixed-step RK4 over the model's explicit ODE.

Variables: the model's Real parameters (tunable; their Modelica units and descriptions), inputs
and outputs, plus ``substeps`` (RK4 sub-steps per communication step; 0 picks the smallest
count whose sub-step is at most the model's ``max_substep``, one where it declares none).
Outputs follow the latest inputs (each output's direct feedthrough is what its expression holds).
An input with a declared rate is extrapolated with it from the moment it was set, within a step
and over steps it is held for (:mod:`models.modelica.integrator`).

``parameter_file`` takes parameter values from a tendon-cosim parameter file: a Modelica
parameter ``table_key`` (for example ``motor_terminal_resistance``) takes the file's
``table.key`` (``motor.terminal_resistance``) where the file has a number there.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from cosim.errors import InputError, StepError
from cosim.parameters import ParameterSet, load_parameters
from models.input_following import InputFollowingUnit
from models.modelica.compiler import CompiledModel, compile_modelica
from models.modelica.integrator import output_at_function, rate_pairs, step_function
from models.modelica.native_step import NativeStep

BACKENDS = ("native", "casadi")
"""How the unit steps: compiled C of the CasADi functions (gcc, cached), or CasADi's own
evaluation (no compiler; about 4x slower)."""


def file_key(parameter: str) -> str:
    """The parameter-file key of a Modelica parameter name: the first ``_`` becomes a ``.``."""
    return parameter.replace("_", ".", 1)


class ModelicaUnit(InputFollowingUnit):
    """The model ``model`` of the Modelica file(s) ``file`` (and ``uses``: files with functions
    it calls) as a unit; ``backend`` as in :data:`BACKENDS`; ``overrides`` set parameters."""

    state_attributes = ("_x", "_input_age")

    def __init__(self, name: str, file: str | Path | CompiledModel, model: str | None = None,
                 uses: Sequence[str | Path] = (), parameter_file: str | Path | ParameterSet |
                 None = None, backend: str = "native", **overrides: Any) -> None:
        if backend not in BACKENDS:
            raise InputError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}",
                             unit=name)
        self.backend = backend
        if isinstance(file, CompiledModel):
            self.model = file
        else:
            if not model:
                raise InputError("a Modelica unit needs model = the name of the model in the "
                                 "file", unit=name)
            self.model = compile_modelica([file, *uses], model)
        self._file_values = _file_values(self.model, parameter_file)
        self._native = NativeStep(self.model) if backend == "native" else None
        self._x = np.array([v.start for v in self.model.states], dtype=float)
        self._input_age = 0.0
        self._dirty = True
        super().__init__(name, **overrides)

    def input_rates(self) -> tuple[tuple[str, str], ...]:
        return tuple(self.model.input_rates.items())

    def declare(self) -> None:
        m = self.model
        for v in m.parameters:
            self.parameter(v.name, self._file_values.get(v.name, v.start), unit=v.unit,
                           description=v.description)
        self.parameter("substeps", 0, description="RK4 sub-steps per step (0: automatic, from "
                       "the model's max_substep)")
        for v in m.inputs:
            self.input(v.name, v.start, unit=v.unit, description=v.description)
        for v in m.outputs:
            self.output(v.name, 0.0, unit=v.unit, description=v.description,
                        depends_on=m.depends_on[v.name])
        self._vr_p = [self.vr(v.name) for v in m.parameters]
        self._vr_u = [self.vr(v.name) for v in m.inputs]
        self._vr_y = [self.vr(v.name) for v in m.outputs]
        self._aged_vrs = {self._vr_u[i] for pair in rate_pairs(m) for i in pair}
        self._output_at = output_at_function(m)

    # -- lifecycle -----------------------------------------------------------------------------
    def initialize(self, start_time: float) -> None:
        if self["substeps"] < 0:
            raise InputError("must be >= 0", unit=self.name, variable="substeps",
                             time=start_time)
        self._p = np.array([self.values[vr] for vr in self._vr_p], dtype=float)
        self._max_substep = float(self.model.max_substep(self._p))
        x_start = np.array([v.start for v in self.model.states], dtype=float)
        x0 = self.model.initial(x_start, self._u(), self._p)
        self._x = np.array(x0, dtype=float).ravel()
        self._dirty = True
        self._refresh_outputs()

    def states(self) -> np.ndarray:
        """The model's states in declaration order (a copy)."""
        return self._x.copy()

    def state_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.model.states)

    def substeps_for(self, step_size: float) -> int:
        """RK4 sub-steps used for a communication step of ``step_size`` seconds."""
        if self["substeps"] > 0:
            return int(self["substeps"])
        if not math.isfinite(self._max_substep):
            return 1
        return max(1, math.ceil(step_size / self._max_substep - 1e-9))

    def step(self, current_time: float, step_size: float) -> None:
        n = self.substeps_for(step_size)
        if self._native is not None:
            x = self._native(self._x, self._u(), self._p, step_size, self._input_age, n)
        else:
            packed = np.concatenate([self._x, self._u(), self._p, [step_size, self._input_age]])
            x = np.array(step_function(self.model, n)(packed), dtype=float).ravel()
        if not np.all(np.isfinite(x)):
            bad = self.model.states[int(np.nonzero(~np.isfinite(x))[0][0])].name
            raise StepError(f"non-finite state {bad}", unit=self.name, variable=bad,
                            time=current_time)
        self._x = x
        self._input_age += step_size
        self._dirty = True

    def _u(self) -> np.ndarray:
        values = self.values
        return np.array([values[vr] for vr in self._vr_u], dtype=float)

    def _refresh_outputs(self) -> None:
        if not self._dirty:
            return
        if self._native is not None:
            y = self._native.output(self._x, self._u(), self._p, self._input_age)
        else:
            y = np.array(self._output_at(self._x, self._u(), self._p, self._input_age),
                         dtype=float).ravel()
        for vr, value in zip(self._vr_y, y.tolist(), strict=True):
            self.values[vr] = value
        self._dirty = False

    def _reset(self) -> None:
        super()._reset()
        self._x = np.array([v.start for v in self.model.states], dtype=float)
        self._input_age = 0.0
        self._dirty = True


def _file_values(model: CompiledModel,
                 source: str | Path | ParameterSet | None) -> dict[str, float]:
    """Values of the model's parameters found in a parameter file (see the module docstring)."""
    if source is None:
        return {}
    params = source if isinstance(source, ParameterSet) else load_parameters(source)
    out = {}
    for v in model.parameters:
        key = file_key(v.name)
        if key in params:
            value = params.value(key)
            if isinstance(value, int | float) and not isinstance(value, bool):
                out[v.name] = float(value)
    return out
