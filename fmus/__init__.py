"""tendon-cosim fmus package."""

from __future__ import annotations

import importlib
from typing import Any

# Native (C) FMUs and the biped interop system, loaded on first use: Python FMUs import this
# package at run time and need none of them.
_LAZY = {
    "FMUExportError": "fmus.errors",
    "export_native": "fmus.native",
    "native_model": "fmus.native",
    "NATIVE_UNITS": "fmus.native",
    "NativeModel": "fmus.native_model",
    "export_cosim_fmu": "fmus.c_cosim",
    "export_me_fmu": "fmus.casadi_me",
    "export_biped_ssp": "fmus.biped_system",
    "export_biped_fmus": "fmus.biped_system",
    "native_biped_system": "fmus.biped_system",
    "fmu_biped_system": "fmus.biped_system",
    "unit_from_fmu": "fmus.biped_system",
    "export_python_fmu": "fmus.python_export",
    "UNITS": "fmus.registry",
    "unit_kind": "fmus.registry",
    "build_unit": "fmus.registry",
    "write_unit_folder": "fmus.registry",
    "repair_model_description": "fmus.model_description_repair",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'fmus' has no attribute '{name}'")
