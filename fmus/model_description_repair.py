"""Repair what pythonfmu / pythonfmu3 get wrong in a generated modelDescription.xml.

The generators declare no output dependencies (importers must then assume every output depends
on every input: false algebraic loops), pythonfmu writes no InitialUnknowns, neither writes
units, and pythonfmu3 prints Float64 start values with 16 digits (not always the same double).
The unit's own variable records are the truth: :func:`repair_model_description` rewrites
``ModelStructure`` from their declared ``depends_on``, adds ``unit`` attributes with their
``UnitDefinitions`` and exact start values; :func:`rewrite_archive` writes the FMU anew.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
import zipfile
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

from cosim.fmi.model_description import INPUT_RATES_ANNOTATION
from cosim.variables import Variable
from fmus.errors import FMUExportError

MODEL_DESCRIPTION = "modelDescription.xml"

# SI base-unit exponents (FMI BaseUnit attributes) of the symbols the project's units use.
_SYMBOLS: dict[str, dict[str, int]] = {
    "kg": {"kg": 1}, "m": {"m": 1}, "s": {"s": 1}, "A": {"A": 1}, "K": {"K": 1},
    "mol": {"mol": 1}, "cd": {"cd": 1}, "rad": {"rad": 1},
    "N": {"kg": 1, "m": 1, "s": -2}, "J": {"kg": 1, "m": 2, "s": -2},
    "W": {"kg": 1, "m": 2, "s": -3}, "V": {"kg": 1, "m": 2, "s": -3, "A": -1},
    "Ohm": {"kg": 1, "m": 2, "s": -3, "A": -2}, "Hz": {"s": -1}, "H": {"kg": 1, "m": 2,
                                                                      "s": -2, "A": -2},
}
_FACTOR = re.compile(r"^([A-Za-z]+)(?:\^?(-?\d+))?$")
# Children of fmiModelDescription that UnitDefinitions must follow (FMI 2.0 and 3.0 schemas).
_BEFORE_UNITS = ("ModelExchange", "CoSimulation", "ScheduledExecution")


def base_unit(unit: str) -> dict[str, int] | None:
    """SI exponents of a unit string such as ``N*s/m`` or ``rad/s^2``; None if not parseable."""
    if unit == "1":
        return {}
    exponents: dict[str, int] = {}
    for sign, factor in _factors(unit):
        match = _FACTOR.match(factor)
        if match is None or match.group(1) not in _SYMBOLS:
            return None
        power = sign * int(match.group(2) or 1)
        for base, exp in _SYMBOLS[match.group(1)].items():
            exponents[base] = exponents.get(base, 0) + power * exp
    return {k: v for k, v in exponents.items() if v}


def _factors(unit: str) -> list[tuple[int, str]]:
    out, sign = [], 1
    for token in re.split(r"([*/])", unit):
        if token == "*":
            sign = 1
        elif token == "/":
            sign = -1
        elif token:
            out.append((sign, token.strip()))
    return out


def repair_model_description(xml: bytes, variables: Sequence[Variable], fmi: int,
                             description: str | None = None,
                             starts: Mapping[str, float] | None = None,
                             input_rates: Sequence[tuple[str, str]] = ()) -> bytes:
    """The repaired text of a pythonfmu (``fmi`` 2) or pythonfmu3 (3) model description.

    ``starts``: exact Real start values by name (default: the variables' declared starts).
    ``input_rates``: (input, rate input) pairs the unit carries on itself, declared as the
    tendon-cosim annotation (:func:`declare_input_rates`).
    """
    starts = starts or {}
    root = ET.fromstring(xml)
    if description is not None:
        root.set("description", description)
    by_name = {v.name: v for v in variables}
    elements = _variable_elements(root, fmi)
    missing = sorted(set(by_name) - set(elements))
    if missing:
        raise FMUExportError(f"generated modelDescription lacks unit variables {missing}")
    for name, (_, typed) in elements.items():
        var = by_name.get(name)
        if var is None:
            continue
        if var.type == "Real" and var.unit:
            typed.set("unit", var.unit)
        if var.type == "Real" and typed.get("start") is not None:
            typed.set("start", repr(float(starts.get(name, var.start))))
    write_unit_definitions(root, [v.unit for v in variables if v.type == "Real" and v.unit])
    refs = _references(root, fmi)
    _write_model_structure(root, variables, refs, fmi)
    if input_rates:
        declare_input_rates(root, input_rates, fmi)
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def declare_input_rates(root: ET.Element, pairs: Sequence[tuple[str, str]], fmi: int) -> None:
    """The (input, rate input) pairs as the model-level tendon-cosim annotation: FMI 3's
    ``<Annotations><Annotation type=...>`` (the schema's last element), FMI 2's
    ``<VendorAnnotations><Tool name=...><InputRates>`` (before ``ModelVariables``, as its
    schema orders)."""
    if fmi == 3:
        notes = root.find("Annotations")
        if notes is None:
            notes = ET.SubElement(root, "Annotations")
        note = ET.SubElement(notes, "Annotation", {"type": INPUT_RATES_ANNOTATION})
    else:
        notes = root.find("VendorAnnotations")
        if notes is None:
            notes = ET.Element("VendorAnnotations")
            root.insert(list(root).index(root.find("ModelVariables")), notes)
        tool = ET.SubElement(notes, "Tool", {"name": INPUT_RATES_ANNOTATION})
        note = ET.SubElement(tool, "InputRates")  # a Tool holds one element of its own
    for value, rate in pairs:
        ET.SubElement(note, "InputRate", {"input": value, "rate": rate})


def _variable_elements(root: ET.Element, fmi: int) -> dict[str, tuple[ET.Element, ET.Element]]:
    """name -> (variable element, element holding start/unit) in ModelVariables order."""
    mv = root.find("ModelVariables")
    if mv is None:
        raise FMUExportError("generated modelDescription has no ModelVariables")
    out = {}
    for element in mv:
        typed = element
        if fmi == 2:
            typed = next(iter(element))  # <ScalarVariable><Real .../></ScalarVariable>
        out[element.get("name")] = (element, typed)
    return out


def _references(root: ET.Element, fmi: int) -> dict[str, str]:
    """How ModelStructure refers to each variable: FMI 2 1-based index, FMI 3 value reference."""
    mv = root.find("ModelVariables")
    assert mv is not None
    if fmi == 2:
        return {e.get("name"): str(i) for i, e in enumerate(mv, start=1)}
    return {e.get("name"): e.get("valueReference") for e in mv}


def write_unit_definitions(root: ET.Element, units: list[str]) -> None:
    """Replace ``<UnitDefinitions>`` with one ``<Unit>`` (and its SI base units) per unit used."""
    for old in root.findall("UnitDefinitions"):
        root.remove(old)
    if not units:
        return
    definitions = ET.Element("UnitDefinitions")
    for unit in dict.fromkeys(units):
        element = ET.SubElement(definitions, "Unit", name=unit)
        exponents = base_unit(unit)
        if exponents is not None:
            ET.SubElement(element, "BaseUnit", {k: str(v) for k, v in exponents.items()})
    position = max((i + 1 for i, child in enumerate(root) if child.tag in _BEFORE_UNITS),
                   default=0)
    root.insert(position, definitions)


def _write_model_structure(root: ET.Element, variables: Sequence[Variable],
                           refs: dict[str, str], fmi: int) -> None:
    """Outputs with their direct feedthrough, InitialUnknowns with inputs and parameters."""
    structure = root.find("ModelStructure")
    if structure is None:
        structure = ET.SubElement(root, "ModelStructure")
    structure.clear()
    parameters = [refs[v.name] for v in variables if v.causality == "parameter"]
    outputs = [v for v in variables if v.causality == "output"]
    inputs = {v.name for v in variables if v.causality == "input"}

    def step_dependencies(var: Variable) -> list[str] | None:
        if var.depends_on is None:
            return None
        unknown = sorted(set(var.depends_on) - inputs)
        if unknown:
            raise FMUExportError(f"output '{var.name}' depends on {unknown}, which are not inputs")
        return [refs[n] for n in var.depends_on]

    def unknown(parent: ET.Element, tag: str, var: Variable, deps: list[str] | None) -> None:
        attrib = {"index" if fmi == 2 else "valueReference": refs[var.name]}
        if deps is not None:
            attrib["dependencies"] = " ".join(sorted(set(deps), key=int))
        ET.SubElement(parent, tag, attrib)

    if fmi == 2:
        if outputs:
            out_node = ET.SubElement(structure, "Outputs")
            init_node = ET.SubElement(structure, "InitialUnknowns")
            for var in outputs:
                deps = step_dependencies(var)
                unknown(out_node, "Unknown", var, deps)
                unknown(init_node, "Unknown", var,
                        None if deps is None else deps + parameters)
        return
    for var in outputs:
        unknown(structure, "Output", var, step_dependencies(var))
    for var in outputs:
        deps = step_dependencies(var)
        unknown(structure, "InitialUnknown", var, None if deps is None else deps + parameters)


def rewrite_archive(source: Path, target: Path, edit: Callable[[bytes], bytes]) -> Path:
    """Write ``target``: the FMU ``source``, its modelDescription.xml through ``edit``."""
    with zipfile.ZipFile(source) as zin:
        names = zin.namelist()
        if MODEL_DESCRIPTION not in names:
            raise FMUExportError(f"{source}: the generator wrote no {MODEL_DESCRIPTION}")
        with zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as zout:
            for info in zin.infolist():
                data = zin.read(info)
                if info.filename == MODEL_DESCRIPTION:
                    data = edit(data)
                zout.writestr(info.filename, data, compress_type=zipfile.ZIP_DEFLATED)
    with zipfile.ZipFile(target) as check:
        bad = check.testzip()
        if bad is not None:
            raise FMUExportError(f"{target}: entry {bad} is corrupt after rewriting")
    return target
