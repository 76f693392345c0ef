"""tendon-cosim engine: the unit contract, systems, masters, recorder, FMU and SSP exchange.

The engine knows nothing about robots.
"""

from cosim.errors import (
    AlgebraicLoopError,
    CapabilityError,
    ConfigError,
    CosimError,
    FMUError,
    FMUExportError,
    InputError,
    LifecycleError,
    LoopNotConvergedError,
    MasterError,
    MetricInputError,
    ParameterFileError,
    RenderError,
    ReportError,
    SSPError,
    StepError,
    StoreError,
    SystemDefinitionError,
    SystemFileError,
    TerminationRequested,
    TrainingDataError,
    TrajectoryInfeasibleError,
    UnitError,
    UnsafeArchiveError,
)
from cosim.fmi import (
    ExtractionLimits,
    Finding,
    FMUArchive,
    FMUDescription,
    FMUUnit,
    IntegratorOptions,
    load_fmu,
    read_description,
    validate_fmu,
)
from cosim.master import Master
from cosim.parameters import ParameterSet, Quantity, load_parameters
from cosim.recorder import Recorder
from cosim.ssp import SSPSystem, read_ssp, write_ssp
from cosim.system import BuiltSystem, System
from cosim.system_file import SystemFile, load_system_file
from cosim.unit import Phase, PythonUnit, Unit
from cosim.variables import Variable

__all__ = [
    "AlgebraicLoopError",
    "BuiltSystem",
    "CapabilityError",
    "ConfigError",
    "CosimError",
    "ExtractionLimits",
    "FMUArchive",
    "FMUDescription",
    "FMUError",
    "FMUExportError",
    "FMUUnit",
    "Finding",
    "InputError",
    "IntegratorOptions",
    "LifecycleError",
    "LoopNotConvergedError",
    "Master",
    "MasterError",
    "MetricInputError",
    "ParameterFileError",
    "ParameterSet",
    "Phase",
    "PythonUnit",
    "Quantity",
    "Recorder",
    "RenderError",
    "ReportError",
    "SSPError",
    "SSPSystem",
    "StepError",
    "StoreError",
    "System",
    "SystemDefinitionError",
    "SystemFile",
    "SystemFileError",
    "TerminationRequested",
    "TrainingDataError",
    "TrajectoryInfeasibleError",
    "Unit",
    "UnitError",
    "UnsafeArchiveError",
    "Variable",
    "load_fmu",
    "load_parameters",
    "load_system_file",
    "read_description",
    "read_ssp",
    "validate_fmu",
    "write_ssp",
]
