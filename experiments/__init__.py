"""tendon-cosim experiments package: protocol, metrics, batch runner, results store, reports."""

from __future__ import annotations

import importlib
from typing import Any

# Public name -> defining module, imported on first use so ``import experiments`` stays light
# (the report pulls in matplotlib, the runner torch).
_LAZY: dict[str, str] = {
    "ConfigError": "experiments.errors",
    "MetricInputError": "experiments.errors",
    "ReportError": "experiments.errors",
    "StoreError": "experiments.errors",
    "write_report": "experiments.report",
    "summarise_run": "experiments.summary",
    "RunSummary": "experiments.summary",
    "ExperimentConfig": "experiments.config",
    "load_config": "experiments.config",
    "TrialSpec": "experiments.grid",
    "expand": "experiments.grid",
    "TrialResult": "experiments.protocol",
    "run_trial": "experiments.protocol",
    "ResultStore": "experiments.store",
    "TrialRow": "experiments.store",
    "BatchSummary": "experiments.runner",
    "run_batch": "experiments.runner",
    "SensitivityConfig": "experiments.sensitivity_config",
    "SensitivityError": "experiments.sensitivity",
    "load_study": "experiments.sensitivity",
    "analyse_all": "experiments.sensitivity",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'experiments' has no attribute '{name}'")
    return getattr(importlib.import_module(module), name)
