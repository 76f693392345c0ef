"""FMI 3.0 Model Exchange FMUs from a :class:`NativeModel` through CasADi's own FMU export.

``DaeBuilder.export_fmu`` / ``compile_fmu`` / ``pack_fmu`` write and compile the C; the model
description is then repaired: CasADi 3.8 declares its helper variables ``__assign__der(x)__``
(illegal under the structured naming convention it declares; they are internal and are
removed), leaves the states without start values (``initial="calculated"``) and out of
InitialUnknowns, and writes unit strings without ``<UnitDefinitions>``. The states are declared
``initial="exact"`` with their start values, which is what the C code starts them from; a start
value set before initialization is written into the same memory, so it takes effect.

CasADi's C wrapper is corrected before it is compiled: for a model without zero crossings its
``fmi3GetEventIndicators`` returns fmi3Fatal, yet FMI 3 allows the call with zero indicators
(importers make it after every event), so it returns fmi3OK there.

A model's ``step_transition`` (the tendon motors' stick anchors, moved at the start of every
integration step) becomes a step event: the states are reinitialised by the transition in a
``when`` clause of the DaeBuilder, whose condition ``time < -1`` never holds (CasADi generates an
event transition only for a model with a zero crossing), and the wrapper's
``fmi3CompletedIntegratorStep``, which CasADi leaves empty, evaluates that transition after every
completed step and asks for event mode when it moves a state; the model description then
declares ``needsCompletedIntegratorStep``.
"""

from __future__ import annotations

import os
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import casadi as ca
import fmpy

from fmus.errors import FMUExportError
from fmus.model_description_repair import declare_input_rates, write_unit_definitions
from fmus.native_model import NativeModel

MODEL_DESCRIPTION = "modelDescription.xml"
_HELPER_PREFIXES = ("__assign__", "__reinit__")
_WHEN_INDICATOR = "__when__0"
STEP_EVENT_INDICATOR = "step_event_indicator"
"""The name given to the never-crossing indicator of the step transition's ``when`` clause."""


def export_me_fmu(model: NativeModel, out: str | Path) -> Path:
    """Write the FMI 3.0 ME FMU of ``model`` to ``out`` (appears only once complete)."""
    out = Path(out)
    dae = dae_builder(model)
    headers = os.path.join(os.path.dirname(fmpy.__file__), "c-code")
    cwd = os.getcwd()
    with tempfile.TemporaryDirectory(prefix="native_me_") as work:
        os.chdir(work)
        try:
            files = dae.export_fmu({"no_warning": True})
            _allow_zero_event_indicators(Path(work) / f"{model.identifier}_wrap.c")
            if model.step_transition is not None:
                _step_events(Path(work) / f"{model.identifier}_wrap.c")
            # -w: CasADi's own wrapper trips gcc's zero-length-array warnings for models
            # without states; the warnings concern unreachable copies, not the model. -lm: the
            # model calls libm (exp, tanh, fmin, ...), and a C host need not have it loaded.
            files = dae.compile_fmu(files, {"include_dirs": [headers], "compiler_options": {
                "flags": ["-w"], "linker_flags": ["-lm"]}})
            packed = Path(work) / dae.pack_fmu(files, {"path": f"{model.identifier}.fmu"})
        except RuntimeError as exc:
            raise FMUExportError(f"CasADi could not export '{model.identifier}': {exc}") from None
        finally:
            os.chdir(cwd)
        _rewrite(packed, out, lambda xml: repair(xml, model))
    return out


# CasADi's fmi3GetEventIndicators body for a model without zero crossings (N_ZERO == 0).
_NO_INDICATORS = "#else\n  // No zero crossings\n  return fmi3Fatal;\n#endif\n}"


def _allow_zero_event_indicators(wrapper: Path) -> None:
    """Make fmi3GetEventIndicators return fmi3OK when the model has no event indicators."""
    text = wrapper.read_text()
    head, sep, body = text.partition("fmi3Status fmi3GetEventIndicators(")
    end = body.find(_NO_INDICATORS)
    if not sep or end < 0 or body.find("FMI3_Export", 0, end) >= 0:
        raise FMUExportError(f"{wrapper.name}: CasADi's fmi3GetEventIndicators is not the "
                             "expected code; cannot correct its zero-indicator case")
    fixed = _NO_INDICATORS.replace("fmi3Fatal", "nEventIndicators == 0 ? fmi3OK : fmi3Error")
    wrapper.write_text(head + sep + body[:end] + fixed + body[end + len(_NO_INDICATORS):])


# CasADi's fmi3CompletedIntegratorStep body (no internal iterations: nothing to do).
_EMPTY_COMPLETED_STEP = """    fmi3Boolean* terminateSimulation) {
  // We should not need this as there are no internal iterations
  return fmi3OK;
}"""
_STEP_EVENT = """    fmi3Boolean* terminateSimulation) {
  /* A step event when the step transition (event 0) moves a state: evaluated here on a copy,
     applied in event mode by fmi3EnterEventMode. */
  casadi_fmi_memory* m = (casadi_fmi_memory*)instance;
  double before[N_X > 0 ? N_X : 1];
  size_t i;
  int moved = 0;
  (void)noSetFMUStatePriorToCurrentPoint;
  *enterEventMode = fmi3False;
  *terminateSimulation = fmi3False;
  for (i = 0; i < N_X; ++i) before[i] = m->v[x_vr[i]];
  m->zeroind = 0;
  if (evaluate_transition(m)) return fmi3Error;
  for (i = 0; i < N_X; ++i) {
    if (m->v[x_vr[i]] != before[i]) moved = 1;
    m->v[x_vr[i]] = before[i];
  }
  m->up_to_date = 0;
  m->zeroind = moved ? 0 : -1;
  *enterEventMode = moved ? fmi3True : fmi3False;
  return fmi3OK;
}"""


def _step_events(wrapper: Path) -> None:
    """Make fmi3CompletedIntegratorStep request the step event of the model's step transition."""
    text = wrapper.read_text()
    head, sep, body = text.partition("fmi3Status fmi3CompletedIntegratorStep(")
    if not sep or not body.startswith(_COMPLETED_STEP_ARGUMENTS) or _EMPTY_COMPLETED_STEP not in (
            body):
        raise FMUExportError(f"{wrapper.name}: CasADi's fmi3CompletedIntegratorStep is not the "
                             "expected code; cannot add the step event")
    wrapper.write_text(head + sep + body.replace(_EMPTY_COMPLETED_STEP, _STEP_EVENT, 1))


_COMPLETED_STEP_ARGUMENTS = "fmi3Instance instance,"


def dae_builder(model: NativeModel) -> ca.DaeBuilder:
    """A CasADi DaeBuilder holding the model's variables and equations (with units)."""
    dae = ca.DaeBuilder(model.identifier)
    p = [dae.add(v.name, "parameter", "tunable", {"start": v.start, "unit": v.unit,
                                                  "description": v.description})
         for v in model.parameters]
    u = [dae.add(v.name, "input", "continuous", {"start": v.start, "unit": v.unit,
                                                 "description": v.description})
         for v in model.inputs]
    x = [dae.add(v.name, "local", "continuous", {"start": v.start, "unit": v.unit,
                                                 "description": v.description})
         for v in model.states]
    y = [dae.add(v.name, "output", "continuous", {"unit": v.unit, "description": v.description})
         for v in model.outputs]
    args = [ca.vertcat(*group) if group else ca.MX(0, 1) for group in (x, u, p)]
    ode = model.ode(*args)
    out = model.output(*args)
    for i, xi in enumerate(x):
        dae.eq(dae.der(xi), ode[i])
    for i, yi in enumerate(y):
        dae.eq(yi, out[i])
    if model.step_transition is not None:
        time = dae.add("time", "independent")
        post = model.step_transition(*args)
        dae.when(time < -1.0, [dae.reinit(v.name, post[i]) for i, v in enumerate(model.states)])
    return dae


def repair(xml: bytes, model: NativeModel) -> bytes:
    """The repaired modelDescription.xml text of a CasADi-exported FMU of ``model``."""
    root = ET.fromstring(xml)
    root.set("description", model.description)
    if model.step_transition is not None:
        exchange = root.find("ModelExchange")
        if exchange is None:
            raise FMUExportError("CasADi wrote no ModelExchange element")
        exchange.set("needsCompletedIntegratorStep", "true")
    variables = root.find("ModelVariables")
    if variables is None:
        raise FMUExportError("CasADi wrote no ModelVariables")
    helpers = [e for e in variables if e.get("name", "").startswith(_HELPER_PREFIXES)]
    helper_vrs = {e.get("valueReference") for e in helpers}
    for element in helpers:
        variables.remove(element)
    states = {v.name: v for v in model.states}
    found = set()
    for element in variables:
        name = element.get("name")
        if name == _WHEN_INDICATOR:
            element.set("name", STEP_EVENT_INDICATOR)
            element.set("description", "time + 1 s, never negative: the indicator that makes "
                        "CasADi generate the step transition; step events come from "
                        "fmi3CompletedIntegratorStep")
        if name in states:
            element.set("initial", "exact")
            element.set("start", repr(states[name].start))
            found.add(name)
    if found != set(states):
        missing = sorted(set(states) - found)
        raise FMUExportError(f"CasADi's model description lacks states {missing}")
    structure = root.find("ModelStructure")
    if structure is not None:
        for unknown in list(structure):
            if unknown.get("valueReference") in helper_vrs:
                structure.remove(unknown)
    write_unit_definitions(root, [e.get("unit") for e in variables if e.get("unit")])
    if model.input_rates:
        declare_input_rates(root, model.input_rates, 3)
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def _rewrite(source: Path, target: Path, edit) -> None:
    """``target``: the FMU ``source`` with its model description through ``edit``."""
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(f".{target.name}.tmp")
    try:
        with zipfile.ZipFile(source) as zin, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            for info in zin.infolist():
                name = info.filename.removeprefix("./")
                data = zin.read(info)
                if name == MODEL_DESCRIPTION:
                    data = edit(data)
                z.writestr(name, data)
        tmp.replace(target)
    finally:
        tmp.unlink(missing_ok=True)
