"""The unit contract: an FMI Co-Simulation-style step interface shared by Python units and FMUs.

Lifecycle of a unit (every call out of this order raises :class:`LifecycleError`):

1. instantiate: the constructor; variables are declared and hold their start values.
2. ``enter_initialization_mode(start_time)``: parameters, inputs and start values may be set.
3. ``exit_initialization_mode()``: the unit computes its initial outputs; stepping may begin.
4. repeat: ``set_*`` inputs, ``do_step(current_time, step_size)``, ``get_*`` outputs.
5. ``terminate()``: no more steps; outputs may still be read.
6. ``reset()`` (from any state after 1): back to 1 with start values, so instances can be reused.

Values are moved by value reference, vectorised: ``set_real([vr, ...], [value, ...])``.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from enum import Enum
from typing import Any, Self

from cosim.errors import CapabilityError, InputError, LifecycleError, StepError, UnitError
from cosim.variables import PYTHON_TYPES, Variable, coerce, settable


class Phase(Enum):
    """Where a unit is in its lifecycle."""

    INSTANTIATED = 1
    INITIALIZATION = 2
    STEP = 3
    TERMINATED = 4


_BEFORE_STEP = (Phase.INSTANTIATED, Phase.INITIALIZATION)


class Unit:
    """Abstract co-simulation unit. Subclasses: :class:`PythonUnit`, ``cosim.fmi.unit.FMUUnit``.

    Capability flags mirror FMI's ``canGetAndSetFMUstate``,
    ``canHandleVariableCommunicationStepSize`` and ``canInterpolateInputs`` (the unit takes the
    time derivatives of its Real inputs at the start of a step, FMI 2's
    ``fmi2SetRealInputDerivatives``, and follows ``u + u' tau + u'' tau^2 / 2`` within it).
    """

    can_get_set_state: bool = False
    can_handle_variable_step: bool = True
    can_interpolate_inputs: bool = False
    provides_directional_derivatives: bool = False

    def input_rates(self) -> tuple[tuple[str, str], ...]:
        """(input, the input that is its rate) pairs of Real inputs the unit carries on itself
        within a step, ``e(t0 + tau) = e + de/dt tau`` (override; default: none)."""
        return ()

    def carried_inputs(self) -> frozenset[int]:
        """Value references of the inputs of :meth:`input_rates`. An extrapolating master gives
        such an input its value at the step's start, not its mean over the step, which the
        unit's own extrapolation would shift by half a step."""
        return frozenset(self.vr(value) for value, _ in self.input_rates())

    def __init__(self, name: str) -> None:
        self.name = name
        self.phase = Phase.INSTANTIATED
        self.time = 0.0
        self._variables: list[Variable] = []
        self._by_name: dict[str, Variable] = {}
        self._by_vr: dict[int, Variable] = {}

    # -- variables ---------------------------------------------------------------------------
    @property
    def variables(self) -> list[Variable]:
        """All declared variables, in declaration order."""
        return list(self._variables)

    def variable(self, name: str) -> Variable:
        """The variable called ``name``; raises a UnitError naming the unit if there is none."""
        try:
            return self._by_name[name]
        except KeyError:
            raise UnitError("no such variable", unit=self.name, variable=name) from None

    def has_variable(self, name: str) -> bool:
        return name in self._by_name

    def vr(self, name: str) -> int:
        """Value reference of the variable called ``name``."""
        return self.variable(name).value_reference

    def inputs(self) -> list[Variable]:
        return [v for v in self._variables if v.causality == "input"]

    def outputs(self) -> list[Variable]:
        return [v for v in self._variables if v.causality == "output"]

    def parameters(self) -> list[Variable]:
        return [v for v in self._variables if v.causality == "parameter"]

    def _register(self, var: Variable) -> Variable:
        if var.name in self._by_name:
            raise UnitError("declared twice", unit=self.name, variable=var.name)
        if var.value_reference in self._by_vr:
            raise UnitError(
                f"value reference {var.value_reference} already used by "
                f"'{self._by_vr[var.value_reference].name}'",
                unit=self.name,
                variable=var.name,
            )
        self._variables.append(var)
        self._by_name[var.name] = var
        self._by_vr[var.value_reference] = var
        return var

    # -- lifecycle ---------------------------------------------------------------------------
    def _require(self, call: str, *phases: Phase) -> None:
        if self.phase not in phases:
            allowed = " or ".join(p.name.lower() for p in phases)
            raise LifecycleError(
                f"{call}() called in phase '{self.phase.name.lower()}', allowed only in {allowed}",
                unit=self.name,
                time=self.time,
            )

    def enter_initialization_mode(
        self,
        start_time: float = 0.0,
        stop_time: float | None = None,
        tolerance: float | None = None,
    ) -> None:
        self._require("enter_initialization_mode", Phase.INSTANTIATED)
        self.time = float(start_time)
        self._enter_initialization(start_time, stop_time, tolerance)
        self.phase = Phase.INITIALIZATION

    def exit_initialization_mode(self) -> None:
        self._require("exit_initialization_mode", Phase.INITIALIZATION)
        self._exit_initialization()
        self.phase = Phase.STEP

    def do_step(self, current_time: float, step_size: float) -> None:
        """Advance from ``current_time`` (s) by ``step_size`` (s)."""
        self._require("do_step", Phase.STEP)
        if not step_size > 0.0:
            raise StepError(
                f"step size must be > 0, got {step_size}", unit=self.name, time=current_time
            )
        self._do_step(current_time, step_size)
        self.time = current_time + step_size

    def terminate(self) -> None:
        self._require("terminate", Phase.STEP, Phase.INITIALIZATION)
        self._terminate()
        self.phase = Phase.TERMINATED

    def reset(self) -> None:
        """Return to the instantiated phase with start values (FMI ``reset``)."""
        self._reset()
        self.time = 0.0
        self.phase = Phase.INSTANTIATED

    def close(self) -> None:
        """Release resources (FMI ``freeInstance``); the unit cannot be used afterwards."""

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        """Leaving a ``with`` block closes the unit, also on an error."""
        self.close()

    def _lookup(self, vr: int, vtype: str) -> Variable:
        """The variable of value reference ``vr``, which must be of type ``vtype``."""
        var = self._by_vr.get(vr)
        if var is None:
            raise UnitError(f"unknown value reference {vr}", unit=self.name, time=self.time)
        if var.type != vtype:
            raise InputError(f"is {var.type}, accessed as {vtype}", unit=self.name,
                             variable=var.name, time=self.time)
        return var

    # -- state -------------------------------------------------------------------------------
    def get_state(self) -> Any:
        """An opaque snapshot of everything that changes during a run (FMI ``getFMUstate``)."""
        self._require_state_capability("get_state")
        return self._get_state()

    def set_state(self, state: Any) -> None:
        """Restore a snapshot taken by :meth:`get_state` on this unit (FMI ``setFMUstate``)."""
        self._require_state_capability("set_state")
        self._set_state(state)

    def _require_state_capability(self, call: str) -> None:
        if not self.can_get_set_state:
            raise CapabilityError(
                f"{call}() needs canGetAndSetFMUstate, which this unit does not declare",
                unit=self.name,
                time=self.time,
            )

    # -- input derivatives (only when the unit declares canInterpolateInputs) ------------------
    def set_real_input_derivatives(self, vrs: Sequence[int], order: int,
                                   values: Sequence[float]) -> None:
        """The ``order``-th (1 or 2) time derivative of Real inputs ``vrs`` at the start of the
        next step (units of the input per s^order); they stay until set again."""
        if not self.can_interpolate_inputs:
            raise CapabilityError(
                "set_real_input_derivatives() needs canInterpolateInputs, which this unit does "
                "not declare", unit=self.name, time=self.time)
        if order not in (1, 2):
            raise InputError(f"input derivative order must be 1 or 2, got {order!r}",
                             unit=self.name, time=self.time)
        if len(vrs) != len(values):
            raise InputError(f"{len(vrs)} value references but {len(values)} values",
                             unit=self.name, time=self.time)
        self._set_real_input_derivatives(vrs, order, values)

    def _set_real_input_derivatives(self, vrs: Sequence[int], order: int,
                                    values: Sequence[float]) -> None:
        raise NotImplementedError

    # -- hooks for subclasses ----------------------------------------------------------------
    def _enter_initialization(
        self, start_time: float, stop_time: float | None, tolerance: float | None
    ) -> None:
        """Hook: called on entering initialization."""

    def _exit_initialization(self) -> None:
        """Hook: compute initial outputs."""

    def _do_step(self, current_time: float, step_size: float) -> None:
        raise NotImplementedError

    def _terminate(self) -> None:
        """Hook: called by terminate()."""

    def _reset(self) -> None:
        raise NotImplementedError

    def _get_state(self) -> Any:
        raise NotImplementedError

    def _set_state(self, state: Any) -> None:
        raise NotImplementedError

    # -- values (FMI get/set by value reference, vectorised) ---------------------------------
    def get_real(self, vrs: Sequence[int]) -> list[float]:
        raise NotImplementedError

    def set_real(self, vrs: Sequence[int], values: Sequence[float]) -> None:
        raise NotImplementedError

    def get_integer(self, vrs: Sequence[int]) -> list[int]:
        raise NotImplementedError

    def set_integer(self, vrs: Sequence[int], values: Sequence[int]) -> None:
        raise NotImplementedError

    def get_boolean(self, vrs: Sequence[int]) -> list[bool]:
        raise NotImplementedError

    def set_boolean(self, vrs: Sequence[int], values: Sequence[bool]) -> None:
        raise NotImplementedError

    def get_string(self, vrs: Sequence[int]) -> list[str]:
        raise NotImplementedError

    def set_string(self, vrs: Sequence[int], values: Sequence[str]) -> None:
        raise NotImplementedError

    # -- by name, for people and tests (the master uses value references) -------------------
    def get(self, name: str) -> Any:
        """Value of one variable by name."""
        var = self.variable(name)
        return getattr(self, _ACCESSOR[var.type][0])([var.value_reference])[0]

    def set(self, name: str, value: Any) -> None:
        """Set one variable by name."""
        var = self.variable(name)
        getattr(self, _ACCESSOR[var.type][1])([var.value_reference], [value])


_ACCESSOR: dict[str, tuple[str, str]] = {
    t: (f"get_{t.lower()}", f"set_{t.lower()}") for t in ("Real", "Integer", "Boolean", "String")
}


class PythonUnit(Unit):
    """Base class that makes a Python unit short to write.

    Subclasses declare variables in :meth:`declare` with :meth:`input`, :meth:`output`,
    :meth:`parameter` and :meth:`local`, then implement :meth:`step`. Values live in
    ``self.values`` (a list indexed by value reference); ``self[name]`` reads and writes by name.
    Attributes named in ``state_attributes`` are deep-copied by get/set state together with the
    values, so a unit keeps all its changing data where rollback can reach it. A subclass that
    sets ``can_interpolate_inputs = True`` reads its inputs within a step with
    :meth:`input_at`, which follows the derivatives the master gave.
    """

    can_get_set_state = True
    state_attributes: tuple[str, ...] = ()

    def __init__(self, name: str, **parameters: Any) -> None:
        super().__init__(name)
        self.values: list[Any] = []
        self.declare()
        self._start_values = list(self.values)
        for key, value in parameters.items():
            var = self.variable(key)
            if var.causality not in ("parameter", "input"):
                raise InputError(
                    "only parameters and inputs take a value at construction",
                    unit=name,
                    variable=key,
                )
            self._check_and_store(var, value)
        self._start_values = list(self.values)
        self._initial_attrs = self._copy_attrs()
        self._input_derivatives: dict[int, list[float]] = {}

    # -- declaration helpers -----------------------------------------------------------------
    def declare(self) -> None:
        """Declare the unit's variables (override)."""

    def _declare(self, name: str, causality: str, start: Any, **kw: Any) -> Variable:
        vtype = kw.pop("type", _infer_type(start))
        variability = kw.pop(
            "variability",
            {"parameter": "fixed", "calculatedParameter": "fixed"}.get(
                causality, "continuous" if vtype == "Real" else "discrete"
            ),
        )
        var = Variable(
            name=name,
            value_reference=len(self.values),
            causality=causality,
            variability=variability,
            type=vtype,
            start=start,
            **kw,
        )
        self._register(var)
        self.values.append(PYTHON_TYPES[vtype](start))
        return var

    def input(self, name: str, start: Any = 0.0, **kw: Any) -> Variable:
        return self._declare(name, "input", start, **kw)

    def output(self, name: str, start: Any = 0.0, **kw: Any) -> Variable:
        """An output the unit computes (initial "calculated": it cannot be set)."""
        kw.setdefault("initial", "calculated")
        return self._declare(name, "output", start, **kw)

    def parameter(self, name: str, start: Any, **kw: Any) -> Variable:
        return self._declare(name, "parameter", start, **kw)

    def local(self, name: str, start: Any = 0.0, **kw: Any) -> Variable:
        return self._declare(name, "local", start, **kw)

    def __getitem__(self, name: str) -> Any:
        return self.values[self._by_name[name].value_reference]

    def __setitem__(self, name: str, value: Any) -> None:
        self.values[self._by_name[name].value_reference] = value

    # -- hooks for subclasses ----------------------------------------------------------------
    def initialize(self, start_time: float) -> None:
        """Compute initial outputs and internal state from parameters (override)."""

    def step(self, current_time: float, step_size: float) -> None:
        """Advance the unit by ``step_size`` seconds (override)."""
        raise NotImplementedError

    # -- contract implementation -------------------------------------------------------------
    def _exit_initialization(self) -> None:
        self.initialize(self.time)

    def _do_step(self, current_time: float, step_size: float) -> None:
        try:
            self.step(current_time, step_size)
        except UnitError:
            raise
        except Exception as exc:
            raise StepError(
                f"{type(exc).__name__}: {exc}", unit=self.name, time=current_time
            ) from exc

    def _reset(self) -> None:
        self.values = list(self._start_values)
        self._input_derivatives = {}
        self._restore_attrs(copy.deepcopy(self._initial_attrs))

    def _copy_attrs(self) -> dict[str, Any]:
        return {a: copy.deepcopy(getattr(self, a, None)) for a in self.state_attributes}

    def _restore_attrs(self, attrs: dict[str, Any]) -> None:
        for key, value in attrs.items():
            setattr(self, key, value)

    def _get_state(self) -> Any:
        return (self.time, list(self.values), self._copy_attrs())

    def _set_state(self, state: Any) -> None:
        time, values, attrs = state
        self.time = time
        self.values = list(values)
        self._restore_attrs(copy.deepcopy(attrs))

    def input_at(self, name: str, tau: float) -> float:
        """Real input ``name`` at ``tau`` s after the start of the current step: its value, plus
        the first and second derivatives the master gave (none: the value, held)."""
        vr = self._by_name[name].value_reference
        value = self.values[vr]
        slopes = self._input_derivatives.get(vr)
        if slopes is None:
            return value
        return value + tau * (slopes[0] + 0.5 * tau * slopes[1])

    def _set_real_input_derivatives(self, vrs: Sequence[int], order: int,
                                    values: Sequence[float]) -> None:
        for vr, value in zip(vrs, values, strict=True):
            var = self._lookup(vr, "Real")
            if var.causality != "input":
                raise InputError(f"is a {var.causality}; only inputs take derivatives",
                                 unit=self.name, variable=var.name, time=self.time)
            self._input_derivatives.setdefault(vr, [0.0, 0.0])[order - 1] = float(value)

    def _check_and_store(self, var: Variable, value: Any) -> None:
        self.values[var.value_reference] = _coerce(self, var, value)

    def _settable(self, var: Variable) -> None:
        reason = settable(var, self.phase in _BEFORE_STEP)
        if reason:
            raise InputError(reason, unit=self.name, variable=var.name, time=self.time)

    def _set(self, vrs: Sequence[int], values: Sequence[Any], vtype: str) -> None:
        if len(vrs) != len(values):
            raise InputError(
                f"{len(vrs)} value references but {len(values)} values",
                unit=self.name,
                time=self.time,
            )
        store = self.values
        for vr, value in zip(vrs, values, strict=True):
            var = self._lookup(vr, vtype)
            self._settable(var)
            store[vr] = _coerce(self, var, value)

    def _get(self, vrs: Sequence[int], vtype: str) -> list[Any]:
        for vr in vrs:
            self._lookup(vr, vtype)
        store = self.values
        return [store[vr] for vr in vrs]

    def get_real(self, vrs: Sequence[int]) -> list[float]:
        return self._get(vrs, "Real")

    def set_real(self, vrs: Sequence[int], values: Sequence[float]) -> None:
        self._set(vrs, values, "Real")

    def get_integer(self, vrs: Sequence[int]) -> list[int]:
        return self._get(vrs, "Integer")

    def set_integer(self, vrs: Sequence[int], values: Sequence[int]) -> None:
        self._set(vrs, values, "Integer")

    def get_boolean(self, vrs: Sequence[int]) -> list[bool]:
        return self._get(vrs, "Boolean")

    def set_boolean(self, vrs: Sequence[int], values: Sequence[bool]) -> None:
        self._set(vrs, values, "Boolean")

    def get_string(self, vrs: Sequence[int]) -> list[str]:
        return self._get(vrs, "String")

    def set_string(self, vrs: Sequence[int], values: Sequence[str]) -> None:
        self._set(vrs, values, "String")


def _infer_type(start: Any) -> str:
    if isinstance(start, bool):
        return "Boolean"
    if isinstance(start, int):
        return "Integer"
    if isinstance(start, str):
        return "String"
    return "Real"


def _coerce(unit: Unit, var: Variable, value: Any) -> Any:
    """``value`` converted to the variable's type (:func:`cosim.variables.coerce`)."""
    try:
        return coerce(var.type, value)
    except ValueError as exc:
        raise InputError(str(exc), unit=unit.name, variable=var.name, time=unit.time) from None
