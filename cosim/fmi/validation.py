"""Validation of an FMU file: every finding about an archive, gathered in one list.

``validate_fmu`` gathers safe extraction, fmpy's own validation, and this project's checks
(output dependencies and InitialUnknowns in ModelStructure, variables the unit contract cannot
carry, a smoke instantiation through initialization).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cosim.errors import CosimError, FMUError
from cosim.fmi.archive import FMUArchive, Kind
from cosim.fmi.model_description import describe
from cosim.fmi.unit import FMUUnit


@dataclass(frozen=True)
class Finding:
    """One problem found in an FMU: which check found it and what it is."""

    check: str  # "archive", "fmpy", "model structure", "contract", "instantiation"
    message: str

    def __str__(self) -> str:
        return f"[{self.check}] {self.message}"


def validate_fmu(path: str | Path, kind: Kind | None = None) -> list[Finding]:
    """Every finding about the FMU at ``path``; an empty list means it passed every check."""
    try:
        archive = FMUArchive(path, kind)
    except FMUError as exc:
        return [Finding("archive", str(exc))]
    with archive:
        findings = _fmpy_findings(archive)
        findings += model_structure_findings(archive.model_description)
        findings += contract_findings(archive.model_description)
        findings += _instantiation_findings(archive)
    return findings


def _fmpy_findings(archive: FMUArchive) -> list[Finding]:
    from fmpy.validation import validate_fmu as fmpy_validate

    try:
        problems = fmpy_validate(str(archive.path))
    except Exception as exc:  # fmpy's validator raises plain exceptions on odd input
        return [Finding("fmpy", f"validation failed to run: {exc}")]
    return [Finding("fmpy", str(p).strip().splitlines()[0]) for p in problems if str(p).strip()]


def model_structure_findings(md: Any) -> list[Finding]:
    """Outputs missing from ModelStructure, without declared dependencies, or (FMI 3) without
    the InitialUnknown that their ``initial`` requires (fmpy checks the FMI 2 case itself)."""
    out: list[Finding] = []
    listed = {id(u.variable): u for u in md.outputs}
    initial_unknowns = {id(u.variable) for u in md.initialUnknowns}
    for mv in md.modelVariables:
        if mv.causality != "output":
            continue
        unknown = listed.get(id(mv))
        if unknown is None:
            out.append(Finding("model structure",
                               f"output '{mv.name}' is not listed in ModelStructure/Outputs"))
        elif unknown.dependencies is None:
            out.append(Finding(
                "model structure",
                f"output '{mv.name}' declares no dependencies: its direct feedthrough is unknown, "
                "so it must be assumed to depend on every input"))
        initial = mv.initial or ("exact" if mv.start is not None else "calculated")
        if md.fmiVersion.startswith("3") and initial in ("approx", "calculated") \
                and id(mv) not in initial_unknowns:
            out.append(Finding(
                "model structure",
                f"output '{mv.name}' (initial='{initial}') is missing from InitialUnknown"))
    return out


def contract_findings(md: Any) -> list[Finding]:
    """Variables the unit contract cannot carry, and start values it would refuse."""
    out: list[Finding] = []
    try:
        desc = describe(md)
    except (CosimError, ValueError) as exc:
        return [Finding("contract", str(exc))]
    for text in desc.skipped:
        if "independent variable" not in text:
            out.append(Finding("contract", f"variable {text} cannot be used by a unit"))
    for var in desc.variables:
        if var.type == "Real" and isinstance(var.start, float) and not math.isfinite(var.start):
            out.append(Finding("contract", f"variable '{var.name}' has start value {var.start}"))
    return out


def _instantiation_findings(archive: FMUArchive) -> list[Finding]:
    """Instantiate, initialize, read every output, terminate: catches binaries that fail."""
    try:
        with FMUUnit(archive, "validate") as unit:
            unit.enter_initialization_mode(0.0)
            unit.exit_initialization_mode()
            bad = []
            for var in unit.outputs():
                value = unit.get(var.name)
                if var.type == "Real" and not math.isfinite(value):
                    bad.append(f"{var.name}={value}")
            unit.terminate()
    except CosimError as exc:
        return [Finding("instantiation", str(exc))]
    if bad:
        return [Finding("instantiation", "non-finite initial outputs: " + ", ".join(bad))]
    return []
