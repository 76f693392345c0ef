"""A scenario: a System read from a file and the default experiment the file gives.

The one container of TOML system files (:mod:`cosim.system_file`), SSP files (:mod:`cosim.ssp`)
and single FMUs (:mod:`cosim.scenario_loader`): the unbuilt System, so a caller can still pick
the base step, and the run settings the file states (each None where the file is silent).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from cosim.errors import SystemDefinitionError, SystemFileError
from cosim.system import BuiltSystem, System


@dataclass(frozen=True)
class DefaultExperiment:
    """Run settings of a scenario: start and stop time (s), base step (s), master algorithm."""

    start_time: float = 0.0
    stop_time: float | None = None
    base_step: float | None = None
    algorithm: str | None = None


@dataclass(frozen=True)
class Scenario:
    """A System read from ``path`` and the file's default experiment."""

    path: Path
    system: System
    experiment: DefaultExperiment

    def build(self, base_step: float | None = None) -> BuiltSystem:
        """The built system at ``base_step`` (s), else at the file's; errors name the file."""
        step = self.experiment.base_step if base_step is None else base_step
        if step is None:
            raise SystemFileError(f"{self.path}: the file gives no base step; give one")
        try:
            return self.system.build(step)
        except SystemFileError:
            raise
        except SystemDefinitionError as exc:
            raise SystemFileError(f"{self.path}: {exc}") from None
