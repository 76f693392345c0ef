"""The generic pythonfmu3 (FMI 3.0 Co-Simulation) slave: one project unit behind the FMI 3 calls.

The generated slave script only subclasses :class:`UnitSlave3` (naming ``Fmi3Slave`` among its
bases, which is how the runtimes find the class). An exception raised by the unit inside
``do_step`` is logged with status Error and the step returns ``fmi3Error`` (the instance may then
be reset or freed, as FMI 3 allows); exceptions in other calls become ``fmi3Error`` with the
project's runtime (:mod:`fmus.python_runtime`), ``fmi3Fatal`` with pythonfmu3's own binary.
Integers are ``Int64`` so that 32-bit unsigned trial seeds fit. The independent variable ``time``
comes after the unit's variables, so the FMU's value references are the unit's.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from pythonfmu3 import Boolean, Float64, Fmi3Slave, Int64, String
from pythonfmu3.enums import Fmi3Causality, Fmi3Initial, Fmi3Status, Fmi3Variability
from pythonfmu3.fmi3slave import Fmi3StepResult

from cosim.variables import Variable
from fmus.unit_host import RUNTIME_NOTE, UnitHost

_TYPES: dict[str, type] = {"Real": Float64, "Integer": Int64, "Boolean": Boolean,
                           "String": String}


class UnitSlave3(Fmi3Slave):
    """A project unit (kind and files from ``resources/tendon_cosim_unit``) as an FMI 3 slave."""

    description = RUNTIME_NOTE
    runtime = "tendon-cosim"  # set by the script; both runtimes drive this class alike

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.description = type(self).description
        self.host = UnitHost(self.resources, self.instance_name)
        unit = self.host.unit
        for var in self.host.variables:
            self.register_variable(_model_variable(var, unit.get, unit.set), nested=False)
        self._time_vr = len(self.host.variables)
        self.register_variable(
            Float64("time", causality=Fmi3Causality.independent,
                    variability=Fmi3Variability.continuous, getter=lambda: unit.time),
            nested=False)

    # -- lifecycle ---------------------------------------------------------------------------
    def setup_experiment(self, start_time: float) -> None:
        self.host.setup_experiment(start_time)

    def enter_initialization_mode(self) -> None:
        self.host.enter_initialization_mode()

    def exit_initialization_mode(self) -> None:
        self.host.exit_initialization_mode()

    def do_step(self, current_time: float, step_size: float) -> Fmi3StepResult:
        try:
            self.host.do_step(current_time, step_size)
        except Exception as exc:  # the FMI boundary: report it as fmi3Error, never let it pass
            self.log(f"{type(exc).__name__}: {exc}", Fmi3Status.error)
            return Fmi3StepResult(status=Fmi3Status.error)
        return Fmi3StepResult()

    def terminate(self) -> None:
        self.host.terminate()

    # -- values: the FMU's value references are the unit's (time is the last one) ------------
    def get_float64(self, vrs: list[int]) -> list[float]:
        unit = self.host.unit
        if self._time_vr in vrs:
            return [unit.time if vr == self._time_vr else unit.get_real([vr])[0] for vr in vrs]
        return unit.get_real(vrs)

    def set_float64(self, vrs: list[int], values: list[float]) -> None:
        self.host.unit.set_real(vrs, values)

    def get_int64(self, vrs: list[int]) -> list[int]:
        return self.host.unit.get_integer(vrs)

    def set_int64(self, vrs: list[int], values: list[int]) -> None:
        self.host.unit.set_integer(vrs, values)

    def get_boolean(self, vrs: list[int]) -> list[bool]:
        return self.host.unit.get_boolean(vrs)

    def set_boolean(self, vrs: list[int], values: list[bool]) -> None:
        self.host.unit.set_boolean(vrs, values)

    def get_string(self, vrs: list[int]) -> list[str]:
        return self.host.unit.get_string(vrs)

    def set_string(self, vrs: list[int], values: list[str]) -> None:
        self.host.unit.set_string(vrs, values)

    # -- state -------------------------------------------------------------------------------
    def _get_fmu_state(self) -> Any:
        return self.host.get_state()

    def _set_fmu_state(self, state: Any) -> None:
        self.host.set_state(state)


def _model_variable(var: Variable, get: Callable[[str], Any],
                    set_: Callable[[str, Any], None]) -> Any:
    """The pythonfmu3 variable of one unit variable (start values come from the unit itself)."""
    initial = None
    if var.causality in ("output", "local", "calculatedParameter"):
        initial = Fmi3Initial.calculated
    settable = var.causality in ("input", "parameter")
    return _TYPES[var.type](
        var.name,
        causality=Fmi3Causality[var.causality],
        variability=Fmi3Variability[var.variability],
        initial=initial,
        description=var.description or None,
        getter=lambda name=var.name: get(name),
        setter=(lambda value, name=var.name: set_(name, value)) if settable else None,
    )
