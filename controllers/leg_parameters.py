"""The leg data a controller needs: the leg's geometry (:mod:`models.leg`) and its tendons' drive
(:mod:`models.motor_parameters`), read and checked by those modules, never by the plant."""

from __future__ import annotations

from dataclasses import dataclass

from cosim.parameters import ParameterSet
from models.leg import LegGeometry
from models.motor_parameters import DriveParameters


@dataclass(frozen=True)
class LegParameters:
    """One leg of the biped for trajectory design: geometry, joint limits, routing and drive."""

    geometry: LegGeometry
    drive: DriveParameters

    @classmethod
    def from_parameter_set(cls, params: ParameterSet) -> LegParameters:
        """Read every key the controllers use, checking units, shapes and ranges."""
        return cls(LegGeometry.from_parameter_set(params),
                   DriveParameters.from_parameter_set(params))

    @property
    def max_tendon_speed_m_s(self) -> float:
        """No-load tendon speed (m/s): motor no-load speed through the gearhead, times the spool."""
        return self.drive.max_tendon_speed


def as_leg_parameters(params: ParameterSet | LegParameters) -> LegParameters:
    """Accept either the shared parameter set or an already checked :class:`LegParameters`."""
    if isinstance(params, LegParameters):
        return params
    return LegParameters.from_parameter_set(params)
