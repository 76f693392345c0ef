"""Typed variable records of the FMI-style unit contract (FMI 2.0/3.0 wording), and the one rule
for which variables may be set when (:func:`settable`) and which values a variable takes
(:func:`coerce`); every unit kind and the master's value transfer apply these two.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from typing import Any, Literal

Causality = Literal["parameter", "calculatedParameter", "input", "output", "local"]
Variability = Literal["constant", "fixed", "tunable", "discrete", "continuous"]
VarType = Literal["Real", "Integer", "Boolean", "String"]
Initial = Literal["exact", "approx", "calculated"]

CAUSALITIES: tuple[str, ...] = ("parameter", "calculatedParameter", "input", "output", "local")
VARIABILITIES: tuple[str, ...] = ("constant", "fixed", "tunable", "discrete", "continuous")
TYPES: tuple[str, ...] = ("Real", "Integer", "Boolean", "String")
INITIALS: tuple[str, ...] = ("exact", "approx", "calculated")

PYTHON_TYPES: dict[str, type] = {"Real": float, "Integer": int, "Boolean": bool, "String": str}


@dataclass(frozen=True)
class Variable:
    """One unit variable.

    ``depends_on`` lists the inputs an output depends on directly (direct feedthrough);
    ``None`` means "not declared", which importers must treat as "depends on every input".
    ``initial`` is FMI's: "exact"/"approx" when the unit starts from ``start`` (so it may be set
    before initialization), "calculated" when the unit computes it; ``None`` takes FMI's
    default (see :func:`initial_of`).
    """

    name: str
    value_reference: int
    causality: Causality
    variability: Variability = "continuous"
    type: VarType = "Real"
    start: float | int | bool | str | None = None
    unit: str = ""
    description: str = ""
    depends_on: tuple[str, ...] | None = field(default=())
    initial: Initial | None = None

    def __post_init__(self) -> None:
        if self.causality not in CAUSALITIES:
            raise ValueError(f"variable '{self.name}': unknown causality '{self.causality}'")
        if self.variability not in VARIABILITIES:
            raise ValueError(f"variable '{self.name}': unknown variability '{self.variability}'")
        if self.type not in TYPES:
            raise ValueError(f"variable '{self.name}': unknown type '{self.type}'")
        if self.type != "Real" and self.variability == "continuous":
            raise ValueError(f"variable '{self.name}': a {self.type} variable cannot be continuous")
        if self.initial is not None and self.initial not in INITIALS:
            raise ValueError(f"variable '{self.name}': unknown initial '{self.initial}'")

    @property
    def is_input(self) -> bool:
        return self.causality == "input"

    @property
    def is_output(self) -> bool:
        return self.causality == "output"

    @property
    def is_parameter(self) -> bool:
        return self.causality == "parameter"


def initial_of(var: Variable) -> str:
    """``var.initial``, or FMI's default: inputs and parameters exact, calculated parameters
    calculated, outputs and locals exact with a start value and calculated without."""
    if var.initial is not None:
        return var.initial
    if var.causality in ("input", "parameter"):
        return "exact"
    if var.causality == "calculatedParameter":
        return "calculated"
    return "exact" if var.start is not None else "calculated"


def settable(var: Variable, before_step: bool) -> str:
    """'' when ``var`` may be set now, else why not.

    ``before_step``: the unit is instantiated or in initialization (not yet stepping). Inputs
    may always be set; parameters before stepping, and tunable ones while stepping too; other
    non-constant variables with a start the unit begins from (initial exact or approx) only
    before stepping (FMI 2.0 / 3.0).
    """
    if var.causality == "input":
        return ""
    if var.causality == "parameter":
        if before_step or var.variability == "tunable":
            return ""
        return f"{var.variability} parameter cannot be set after initialization"
    if before_step and var.variability != "constant" and initial_of(var) != "calculated":
        return ""
    return f"a variable of causality '{var.causality}' cannot be set"


def real(value: Any) -> float:
    """``value`` as a finite float; ValueError for non-numbers, booleans, NaN and infinities."""
    if type(value) is not float:
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise ValueError(f"expected a Real, got {value!r}")
        value = float(value)
    if value - value != 0.0:
        raise ValueError(f"non-finite value {value}")
    return value


def integer(value: Any) -> int:
    """``value`` as an int; ValueError unless it is a whole number (booleans are not)."""
    if type(value) is int:
        return value
    if not isinstance(value, bool):
        if isinstance(value, numbers.Integral):
            return int(value)
        if isinstance(value, numbers.Real) and math.isfinite(value) \
                and float(value).is_integer():
            return int(value)
    raise ValueError(f"expected an Integer, got {value!r}")


def boolean(value: Any) -> bool:
    """``value``'s truth value."""
    return bool(value)


def string(value: Any) -> str:
    """``value`` itself; ValueError unless it is a str."""
    if not isinstance(value, str):
        raise ValueError(f"expected a String, got {value!r}")
    return value


COERCE = {"Real": real, "Integer": integer, "Boolean": boolean, "String": string}


def coerce(vtype: str, value: Any) -> Any:
    """``value`` converted for a variable of type ``vtype``; ValueError saying why it cannot."""
    return COERCE[vtype](value)
