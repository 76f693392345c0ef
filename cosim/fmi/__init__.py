"""FMU import: safe extraction, the FMI calls, modelDescription records, the FMU-backed unit,
Model Exchange integration, and validation of an FMU file (FMI 2.0 and 3.0, through fmpy)."""

from cosim.fmi.archive import ExtractionLimits, FMUArchive
from cosim.fmi.me_integration import IntegratorOptions
from cosim.fmi.model_description import FMUDescription, read_description
from cosim.fmi.unit import FMUUnit, UnsupportedVariableWarning, load_fmu
from cosim.fmi.validation import Finding, validate_fmu

__all__ = [
    "ExtractionLimits",
    "FMUArchive",
    "FMUDescription",
    "FMUUnit",
    "Finding",
    "IntegratorOptions",
    "UnsupportedVariableWarning",
    "load_fmu",
    "read_description",
    "validate_fmu",
]
