"""An FMU's modelDescription.xml as unit-contract records: a thin layer over fmpy's reader.

FMI 2.0 and 3.0 variables become :class:`cosim.variables.Variable` records; FMI 3 numeric types
map onto the contract's four (Float32/64 -> Real, Int*/UInt*/Enumeration -> Integer). An FMI 3
array (``<Dimension>``) becomes one scalar variable per element, named with 1-based indices in
row-major order (``x[1]``, ``A[2,1]``), sized from its ``start`` or its structural parameter's
start value. Variables the contract cannot carry (Binary, Clock, the independent time variable)
are listed in ``skipped`` instead. Output direct feedthrough comes from ModelStructure: the
output's declared dependencies restricted to inputs (every element of an array input); an
undeclared list becomes ``None`` ("every input").

FMI value references are unique only per type in FMI 2.0 and aliases share one, and the elements
of an array share one, so then the unit numbers its variables by position and keeps the FMI
reference in ``fmi_vr`` and the element's place in the array in ``fmi_index``.

An FMI 3 model-level ``<Annotation type="tendon-cosim">`` (FMI 2: ``<VendorAnnotations><Tool
name="tendon-cosim"><InputRates>``) may pair Real inputs with their rate inputs,
``<InputRate input="e" rate="e_rate"/>`` (``e_rate`` is de/dt); they become ``input_rates``:
the FMU carries such an input on with its rate (CS), or the ME integration does
(:class:`cosim.fmi.me_integration.RateInputs`), and the master gives it its value at each
step's start.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cosim.errors import FMUError
from cosim.variables import Variable

# FMI type name -> contract type.
CONTRACT_TYPE: dict[str, str] = {
    "Real": "Real", "Float64": "Real", "Float32": "Real",
    "Integer": "Integer", "Enumeration": "Integer",
    "Int8": "Integer", "UInt8": "Integer", "Int16": "Integer", "UInt16": "Integer",
    "Int32": "Integer", "UInt32": "Integer", "Int64": "Integer", "UInt64": "Integer",
    "Boolean": "Boolean", "String": "String",
}
_CAUSALITY = {"structuralParameter": "parameter"}
INPUT_RATES_ANNOTATION = "tendon-cosim"
"""The ``type`` of the FMI 3 ``<Annotation>`` (the ``name`` of the FMI 2 ``<VendorAnnotations>
<Tool>``) whose ``<InputRate input= rate=/>`` entries pair an input with the input that is its
time derivative."""


@dataclass(frozen=True)
class Capabilities:
    """Flags of one FMI interface (CoSimulation or ModelExchange)."""

    kind: str
    model_identifier: str
    can_get_set_state: bool
    can_handle_variable_step: bool
    provides_directional_derivatives: bool
    can_be_instantiated_only_once_per_process: bool
    needs_execution_tool: bool


@dataclass(frozen=True)
class FMUDescription:
    """What a unit needs to know about an FMU, read once from its modelDescription.xml."""

    fmi_version: str
    model_name: str
    instantiation_token: str
    variables: tuple[Variable, ...]
    fmi_vr: dict[int, int]  # unit value reference -> FMI value reference
    fmi_type: dict[int, str]  # unit value reference -> FMI type name ("Float64", "Real", ...)
    fmi_index: dict[int, int]  # unit value reference -> element offset in its FMI array (0)
    fmi_size: dict[int, int]  # FMI value reference -> element count (1 for a scalar)
    co_simulation: Capabilities | None
    model_exchange: Capabilities | None
    number_of_states: int
    number_of_event_indicators: int
    naming_convention: str
    default_experiment: dict[str, float | None]
    skipped: tuple[str, ...] = ()
    model_description: Any = field(default=None, repr=False, compare=False)
    input_rates: tuple[tuple[str, str], ...] = ()  # (input, the input that is its rate)

    @property
    def kinds(self) -> tuple[str, ...]:
        return tuple(k for k, c in (("CS", self.co_simulation), ("ME", self.model_exchange)) if c)

    def capabilities(self, kind: str) -> Capabilities:
        """The flags of interface ``kind`` ("CS" or "ME")."""
        caps = self.co_simulation if kind == "CS" else self.model_exchange
        if caps is None:
            raise FMUError(f"model '{self.model_name}' has no {kind} interface")
        return caps

    def variable(self, name: str) -> Variable:
        for var in self.variables:
            if var.name == name:
                return var
        raise FMUError(f"model '{self.model_name}' has no variable '{name}'")


def read_description(path: str | Path) -> FMUDescription:
    """Read an FMU (or an extracted folder, or a modelDescription.xml) through fmpy."""
    from fmpy import read_model_description

    try:
        problems = reference_problems(_xml_root(Path(path)))
        if problems:
            raise FMUError("; ".join(problems))
        md = read_model_description(str(path), validate=True)
    except Exception as exc:  # fmpy raises plain Exception, ValidationError, lxml errors
        raise FMUError(f"{path}: cannot read modelDescription.xml: {exc}") from None
    path = Path(path)
    if path.is_dir():
        return describe(md, path / "modelDescription.xml")
    if path.suffix == ".xml":
        return describe(md, path)
    import zipfile

    with zipfile.ZipFile(path) as zf, zf.open("modelDescription.xml") as fh:
        return describe(md, fh)


def _xml_root(path: Path) -> Any:
    """The root element of the modelDescription.xml of an FMU, an extracted folder or the file."""
    import xml.etree.ElementTree as ET

    if path.is_dir():
        return ET.parse(path / "modelDescription.xml").getroot()
    if path.suffix == ".xml":
        return ET.parse(path).getroot()
    import zipfile

    with zipfile.ZipFile(path) as zf, zf.open("modelDescription.xml") as fh:
        return ET.parse(fh).getroot()


# -- references between elements ------------------------------------------------------------------

_FMI3_STRUCTURE = ("Output", "ContinuousStateDerivative", "ClockedState", "InitialUnknown",
                   "EventIndicator")
_FMI2_STRUCTURE = ("Outputs", "Derivatives", "InitialUnknowns")


def reference_problems(root: Any) -> list[str]:
    """Every reference in a modelDescription.xml (ElementTree root) that points at no variable,
    and (FMI 3) every value reference declared twice, each naming the variable or the
    ModelStructure entry and the reference; empty when all resolve.

    fmpy's reader looks references up without a check and fails with a bare ``KeyError`` or
    ``IndexError`` (or, for an FMI 2 index 0, silently takes the last variable), so this runs
    before it.
    """
    if (root.get("fmiVersion") or "").startswith("3"):
        return _fmi3_reference_problems(root)
    return _fmi2_reference_problems(root)


def _fmi3_reference_problems(root: Any) -> list[str]:
    problems: list[str] = []
    owner: dict[int, str] = {}
    declared = root.find("ModelVariables")
    variables = list(declared) if declared is not None else []
    for var in variables:
        vr = _int(var.get("valueReference"))
        name = var.get("name")
        if vr in owner:
            problems.append(f"variable '{name}' has value reference {vr}, which variable "
                            f"'{owner[vr]}' already has (FMI 3 value references are unique)")
        elif vr is not None:
            owner[vr] = name
    for var in variables:
        name = var.get("name")
        refs = [("derivative", var.get("derivative")), ("previous", var.get("previous"))]
        refs += [("clocks", text) for text in (var.get("clocks") or "").split()]
        refs += [("Dimension valueReference", d.get("valueReference"))
                 for d in var.findall("Dimension") if d.get("valueReference") is not None]
        problems += [f"variable '{name}': {attr} {text!r} is no variable's value reference"
                     for attr, text in refs if text is not None and _int(text) not in owner]
    structure = root.find("ModelStructure")
    for tag in _FMI3_STRUCTURE:
        for n, entry in enumerate(structure.findall(tag) if structure is not None else [], 1):
            text = entry.get("valueReference")
            where = f"ModelStructure <{tag}> number {n}"
            if _int(text) not in owner:
                problems.append(f"{where}: valueReference {text!r} is no variable's value "
                                "reference")
                continue
            where = f"ModelStructure <{tag}> of variable '{owner[_int(text)]}'"
            problems += [f"{where}: dependency {dep!r} is no variable's value reference"
                         for dep in (entry.get("dependencies") or "").split()
                         if _int(dep) not in owner]
    return problems


def _fmi2_reference_problems(root: Any) -> list[str]:
    variables = root.find("ModelVariables")
    names = [v.get("name") for v in (variables.findall("ScalarVariable")
                                     if variables is not None else [])]
    problems: list[str] = []

    def missing(text: str | None) -> bool:
        index = _int(text)
        return index is None or not 1 <= index <= len(names)

    structure = root.find("ModelStructure")
    for tag in _FMI2_STRUCTURE:
        group = structure.find(tag) if structure is not None else None
        for n, entry in enumerate(group.findall("Unknown") if group is not None else [], 1):
            text = entry.get("index")
            if missing(text):
                problems.append(f"ModelStructure/{tag} <Unknown> number {n}: index {text!r} is "
                                f"no variable (ModelVariables has {len(names)}, numbered from 1)")
                continue
            where = f"ModelStructure/{tag} <Unknown> of variable '{names[int(text) - 1]}'"
            problems += [f"{where}: dependency {dep!r} is no variable (ModelVariables has "
                         f"{len(names)}, numbered from 1)"
                         for dep in (entry.get("dependencies") or "").split() if missing(dep)]
    return problems


def _int(text: str | None) -> int | None:
    try:
        return int(text) if text is not None else None
    except ValueError:
        return None


def describe(md: Any, xml: Any = None) -> FMUDescription:
    """Convert fmpy's ModelDescription into an :class:`FMUDescription`.

    ``xml`` (the modelDescription.xml path or an open file) supplies the FMI 3 flag
    ``providesDirectionalDerivatives``, which fmpy 0.3 does not read.
    """
    if md.fmiVersion not in ("2.0", "3.0"):
        raise FMUError(f"model '{md.modelName}': FMI version {md.fmiVersion!r} is not supported")
    kept, skipped = [], []
    for mv in md.modelVariables:
        reason = _unsupported(mv)
        (skipped if reason else kept).append((mv, reason) if reason else mv)
    elements = [(mv, i) for mv in kept for i in range(_size(mv))]
    fmi_refs = [mv.valueReference for mv, _ in elements]
    unique = len(set(fmi_refs)) == len(fmi_refs)  # unit references are unique across types
    unit_vr = [mv.valueReference if unique else n for n, (mv, _) in enumerate(elements)]
    names = {id(mv): _element_names(mv) for mv in kept}
    depends = _output_dependencies(md, names)
    root = _parsed(xml)
    raw = _raw_interfaces(root)
    variables = tuple(_variable(mv, i, vr, names[id(mv)][i], depends)
                      for (mv, i), vr in zip(elements, unit_vr, strict=True))
    return FMUDescription(
        fmi_version=md.fmiVersion,
        model_name=md.modelName,
        instantiation_token=md.guid,
        variables=variables,
        fmi_vr={vr: mv.valueReference for (mv, _), vr in zip(elements, unit_vr, strict=True)},
        fmi_type={vr: mv.type for (mv, _), vr in zip(elements, unit_vr, strict=True)},
        fmi_index={vr: i for (_, i), vr in zip(elements, unit_vr, strict=True)},
        fmi_size={mv.valueReference: _size(mv) for mv in kept},
        co_simulation=_capabilities("CS", md.coSimulation, raw.get("CoSimulation", {})),
        model_exchange=_capabilities("ME", md.modelExchange, raw.get("ModelExchange", {})),
        number_of_states=sum(_size(d.variable) for d in md.derivatives),
        number_of_event_indicators=md.numberOfEventIndicators,
        naming_convention=md.variableNamingConvention,
        default_experiment=_default_experiment(md),
        skipped=tuple(f"{mv.name} ({reason})" for mv, reason in skipped),
        model_description=md,
        input_rates=_input_rates(root, variables, md.modelName),
    )


def _size(mv: Any) -> int:
    """Number of elements of ``mv``: 1 for a scalar, the product of its shape for an array."""
    return math.prod(getattr(mv, "shape", ()) or ())


def _element_names(mv: Any) -> list[str]:
    """``[name]`` for a scalar; ``name[i,j,...]`` (1-based, row-major) for each array element."""
    shape = getattr(mv, "shape", ()) or ()
    if not shape:
        return [mv.name]
    return [f"{mv.name}[{','.join(str(i + 1) for i in index)}]"
            for index in itertools.product(*(range(n) for n in shape))]


def _unsupported(mv: Any) -> str:
    """Why the contract cannot carry ``mv``, or '' when it can."""
    if mv.causality == "independent":
        return "independent variable"
    if mv.type not in CONTRACT_TYPE:
        return f"type {mv.type}"
    if (mv.dimensions or mv.dimensionValueReferences) and not _size(mv):
        return "array of size 0"
    return ""


def _variable(mv: Any, index: int, vr: int, name: str,
              depends: dict[int, tuple[str, ...] | None]) -> Variable:
    vtype = CONTRACT_TYPE[mv.type]
    causality = _CAUSALITY.get(mv.causality, mv.causality) or "local"
    variability = mv.variability or ("continuous" if vtype == "Real" else "discrete")
    unit = mv.unit or getattr(mv.declaredType, "unit", None) or ""
    start = mv.start
    if isinstance(start, str) and _size(mv) > 1:
        items = start.split()
        if len(items) != _size(mv):
            raise FMUError(f"array '{mv.name}' has {_size(mv)} elements but {len(items)} start "
                           "values")
        start = items[index]
    return Variable(
        name=name,
        value_reference=vr,
        causality=causality,
        variability=variability,
        type=vtype,
        start=_start(start, vtype),
        unit=unit,
        description=mv.description or "",
        depends_on=depends.get(id(mv.alias or mv)) if causality == "output" else (),
        initial=mv.initial if mv.initial in ("exact", "approx", "calculated") else None,
    )


def _start(text: Any, vtype: str) -> Any:
    if text is None:
        return None
    if not isinstance(text, str):
        return text
    if vtype == "Real":
        return float(text)
    if vtype == "Integer":
        return int(text)
    if vtype == "Boolean":
        return text.strip() in ("true", "1")
    return text


def _output_dependencies(md: Any, names: dict[int, list[str]]) -> dict[int, tuple[str, ...] | None]:
    """id(output variable) -> the inputs (their elements) it depends on directly; ``None`` when
    undeclared."""
    out: dict[int, tuple[str, ...] | None] = {}
    for unknown in md.outputs:
        if unknown.dependencies is None:
            out[id(unknown.variable)] = None
        else:
            out[id(unknown.variable)] = tuple(
                name for d in unknown.dependencies if d.causality == "input"
                for name in names.get(id(d), [d.name]))
    return out


def _parsed(xml: Any) -> Any:
    """The root element of ``xml`` (a path or an open file), or None without one."""
    if xml is None:
        return None
    import xml.etree.ElementTree as ET

    return ET.parse(xml).getroot()


def _raw_interfaces(root: Any) -> dict[str, dict[str, str]]:
    """Attributes of the CoSimulation/ModelExchange elements read straight from the XML."""
    if root is None:
        return {}
    return {el: dict(node.attrib) for el in ("CoSimulation", "ModelExchange")
            if (node := root.find(el)) is not None}


def _input_rates(root: Any, variables: tuple[Variable, ...],
                 model: str) -> tuple[tuple[str, str], ...]:
    """The (input, rate input) pairs of the FMI 3 input-rate annotation; FMUError names an entry
    that does not pair two Real inputs."""
    if root is None:
        return ()
    inputs = {v.name for v in variables if v.causality == "input" and v.type == "Real"}
    pairs = []
    notes = [*root.findall(f"Annotations/Annotation[@type='{INPUT_RATES_ANNOTATION}']"),
             *root.findall(f"VendorAnnotations/Tool[@name='{INPUT_RATES_ANNOTATION}']/InputRates")]
    for note in notes:
        for entry in note.findall("InputRate"):
            pair = (entry.get("input"), entry.get("rate"))
            bad = [n for n in pair if n not in inputs]
            if bad or pair[0] == pair[1]:
                raise FMUError(f"model '{model}': <Annotation type="
                               f"'{INPUT_RATES_ANNOTATION}'> <InputRate input={pair[0]!r} "
                               f"rate={pair[1]!r}/> must pair two different Real inputs"
                               + (f" ({', '.join(map(repr, bad))}: no Real input)" if bad else ""))
            pairs.append(pair)
    values = [v for v, _ in pairs]
    if len(set(values)) != len(values):
        raise FMUError(f"model '{model}': <Annotation type='{INPUT_RATES_ANNOTATION}'> gives an "
                       "input more than one rate")
    return tuple(pairs)


def _capabilities(kind: str, iface: Any, raw: dict[str, str]) -> Capabilities | None:
    if iface is None:
        return None
    fmi3_dd = raw.get("providesDirectionalDerivatives", "false") in ("true", "1")
    return Capabilities(
        kind=kind,
        model_identifier=iface.modelIdentifier,
        can_get_set_state=bool(iface.canGetAndSetFMUstate),
        # an ME FMU is integrated inside the unit, which takes any step size
        can_handle_variable_step=(bool(iface.canHandleVariableCommunicationStepSize)
                                  if kind == "CS" else True),
        provides_directional_derivatives=bool(iface.providesDirectionalDerivative or fmi3_dd),
        can_be_instantiated_only_once_per_process=bool(iface.canBeInstantiatedOnlyOncePerProcess),
        needs_execution_tool=bool(iface.needsExecutionTool),
    )


def _default_experiment(md: Any) -> dict[str, float | None]:
    de = md.defaultExperiment
    keys = ("startTime", "stopTime", "tolerance", "stepSize")
    return {k: (float(getattr(de, k)) if de is not None and getattr(de, k) is not None else None)
            for k in keys}
