"""The project unit inside one Python FMU instance, shared by the FMI 2 and FMI 3 slaves.

Each FMU instance builds its own unit from its own ``resources/`` folder (no module-level state),
so two instances of one FMU, or two different Python FMUs, in one process share nothing but code.
The FMI calls are forwarded in the unit contract's order; value references of the FMU are the
unit's own (the slaves register the unit's variables in declaration order).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from cosim.unit import Unit
from cosim.variables import Variable
from fmus.errors import FMUExportError
from fmus.registry import UNIT_FOLDER, build_unit

RUNTIME_NOTE = ("Python FMU: needs, at run time, a Python 3.11 with tendon-cosim and its "
                "dependencies installed (the FMU's binary runs the unit in the host's Python "
                "or, in a host without one, in that Python's libpython).")


class UnitHost:
    """Owns one unit built from an FMU's resources and drives it through its lifecycle."""

    def __init__(self, resources: str | None, instance_name: str) -> None:
        if not resources:
            raise FMUExportError(f"FMU instance '{instance_name}': the importer gave no resources "
                                 "location; the unit folder lives there")
        self.unit: Unit = build_unit(Path(resources) / UNIT_FOLDER, name=instance_name)
        self.start_time = 0.0
        self.stop_time: float | None = None
        self.tolerance: float | None = None
        _check_value_references(self.unit)

    @property
    def variables(self) -> list[Variable]:
        return self.unit.variables

    def setup_experiment(self, start_time: float, stop_time: float | None = None,
                         tolerance: float | None = None) -> None:
        self.start_time = float(start_time)
        self.stop_time, self.tolerance = stop_time, tolerance

    def enter_initialization_mode(self) -> None:
        self.unit.enter_initialization_mode(self.start_time, self.stop_time, self.tolerance)

    def exit_initialization_mode(self) -> None:
        self.unit.exit_initialization_mode()

    def do_step(self, current_time: float, step_size: float) -> None:
        self.unit.do_step(current_time, step_size)

    def terminate(self) -> None:
        self.unit.terminate()

    def get_state(self) -> Any:
        """An opaque snapshot (the unit's own); pythonfmu keeps it as a Python object."""
        return (self.unit.get_state(), self.start_time)

    def set_state(self, state: Any) -> None:
        unit_state, self.start_time = state
        self.unit.set_state(unit_state)


def _check_value_references(unit: Unit) -> None:
    """pythonfmu numbers variables 0, 1, ... in registration order: the unit's must match."""
    vrs = [v.value_reference for v in unit.variables]
    if vrs != list(range(len(vrs))):
        raise FMUExportError(f"unit '{unit.name}': value references must be 0..n-1 in declaration "
                             f"order to become the FMU's, got {vrs[:8]}...")
