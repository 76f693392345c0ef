"""Errors of the models package: pictures and animations that cannot be made."""

from cosim.errors import CosimError


class RenderError(CosimError):
    """A picture or animation cannot be made: unreadable run file, missing columns, no writer."""
