"""Errors of the experiment layer: configs, metrics, results stores, reports."""

from cosim.errors import CosimError, ParameterFileError


class MetricInputError(CosimError):
    """Data handed to a metric cannot give a meaningful value (empty, NaN, open path, bad shape)."""


class ReportError(CosimError):
    """A report cannot be made from a run directory (missing, empty, no finished trials)."""


class ConfigError(ParameterFileError):
    """An experiment configuration is invalid; the message names the file and the dotted key."""


class StoreError(CosimError):
    """A results store (run directory, SQLite database, time-series file) cannot be used."""
