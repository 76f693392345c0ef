"""Errors of FMU export."""

from cosim.errors import CosimError


class FMUExportError(CosimError):
    """A unit cannot be exported as an FMU: unknown unit kind, missing or unusable weights,
    parameter or trajectory files, or a generator that failed; the message names which."""
