"""The generic pythonfmu (FMI 2.0 Co-Simulation) slave: one project unit behind the FMI 2 calls.

The generated slave script of an FMU only subclasses :class:`UnitSlave2` (naming ``Fmi2Slave``
among its bases, which is how pythonfmu finds the class) and sets the model's description.

``runtime`` (set by the script) names the binary that drives the slave. With the project's
runtime (:mod:`fmus.python_runtime`) an exception raised by the unit in any call is logged with
its type and message and the call returns ``fmi2Error`` (the importer may reset or free the
instance). With pythonfmu 0.7's own binary (``runtime = "pythonfmu"``) it becomes ``fmi2Fatal``,
and that loader also releases, at each instantiation, one reference to the slave module's
globals that it never took (``Py_DECREF`` of the borrowed ``PyModule_GetDict``):
:func:`_balance_loader_release` takes it back for that runtime only.
"""

from __future__ import annotations

import ctypes
import sys
from collections.abc import Callable
from typing import Any

from pythonfmu import Boolean, Fmi2Slave, Integer, Real, String
from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Variability

from cosim.variables import Variable
from fmus.unit_host import RUNTIME_NOTE, UnitHost

_TYPES: dict[str, type] = {"Real": Real, "Integer": Integer, "Boolean": Boolean, "String": String}


class UnitSlave2(Fmi2Slave):
    """A project unit (kind and files from ``resources/tendon_cosim_unit``) as an FMI 2 slave."""

    description = RUNTIME_NOTE
    runtime = "tendon-cosim"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        if self.runtime == "pythonfmu":
            _balance_loader_release(type(self).__module__)
        self.host = UnitHost(self.resources, self.instance_name)
        unit = self.host.unit
        for var in self.host.variables:
            self.register_variable(_scalar(var, unit.get, unit.set), nested=False)

    # -- lifecycle ---------------------------------------------------------------------------
    def setup_experiment(self, start_time: float, stop_time: float | None = None,
                         tolerance: float | None = None) -> None:
        self.host.setup_experiment(start_time, stop_time, tolerance)

    def enter_initialization_mode(self) -> None:
        self.host.enter_initialization_mode()

    def exit_initialization_mode(self) -> None:
        self.host.exit_initialization_mode()

    def do_step(self, current_time: float, step_size: float) -> bool:
        self.host.do_step(current_time, step_size)  # an exception: see the module docstring
        return True

    def terminate(self) -> None:
        self.host.terminate()

    # -- values: the FMU's value references are the unit's -----------------------------------
    def get_real(self, vrs: list[int]) -> list[float]:
        return self.host.unit.get_real(vrs)

    def set_real(self, vrs: list[int], values: list[float]) -> None:
        self.host.unit.set_real(vrs, values)

    def get_integer(self, vrs: list[int]) -> list[int]:
        return self.host.unit.get_integer(vrs)

    def set_integer(self, vrs: list[int], values: list[int]) -> None:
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


def _balance_loader_release(module_name: str) -> None:
    """Take the reference to the slave module's globals that pythonfmu's loader releases."""
    module = sys.modules.get(module_name)
    if module is not None:  # the builder's own instance comes from an unregistered module
        ctypes.pythonapi.Py_IncRef(ctypes.py_object(vars(module)))


def _scalar(var: Variable, get: Callable[[str], Any], set_: Callable[[str, Any], None]) -> Any:
    """The pythonfmu variable of one unit variable (start values come from the unit itself)."""
    causality = Fmi2Causality[var.causality]
    initial = None
    if var.causality in ("output", "local", "calculatedParameter"):
        initial = Fmi2Initial.calculated
    settable = var.causality in ("input", "parameter")
    return _TYPES[var.type](
        var.name,
        causality=causality,
        variability=Fmi2Variability[var.variability],
        initial=initial,
        description=var.description or None,
        getter=lambda name=var.name: get(name),
        setter=(lambda value, name=var.name: set_(name, value)) if settable else None,
    )
