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
    UnitKindError,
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
from cosim.registry import UnitKind, UnitRegistry
from cosim.scenario import DefaultExperiment, Scenario
from cosim.scenario_loader import load_scenario, read_scenario
from cosim.ssp import read_ssp, write_ssp
from cosim.system import BuiltSystem, System
from cosim.system_file import load_system_file
from cosim.unit import Phase, PythonUnit, Unit
from cosim.variables import Variable

__all__ = [
    "AlgebraicLoopError",
    "BuiltSystem",
    "CapabilityError",
    "ConfigError",
    "CosimError",
    "DefaultExperiment",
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
    "Scenario",
    "SSPError",
    "StepError",
    "StoreError",
    "System",
    "SystemDefinitionError",
    "SystemFileError",
    "TerminationRequested",
    "TrainingDataError",
    "TrajectoryInfeasibleError",
    "Unit",
    "UnitError",
    "UnitKind",
    "UnitKindError",
    "UnitRegistry",
    "UnsafeArchiveError",
    "Variable",
    "load_fmu",
    "load_parameters",
    "load_scenario",
    "load_system_file",
    "read_description",
    "read_scenario",
    "read_ssp",
    "validate_fmu",
    "write_ssp",
]
