"""A co-simulation unit backed by an FMU (FMI 2.0 / 3.0, Co-Simulation or Model Exchange).

Co-Simulation FMUs step themselves; Model Exchange FMUs are integrated inside the unit over each
communication step (``cosim.fmi.me_integration``: error-controlled Dormand-Prince 5(4) by
default, fixed-step RK4 or scipy's ``solve_ivp`` on request, state and time events handled);
inputs the model description pairs with a rate input are carried on with it (``RateInputs``).
The unit follows the lifecycle of :mod:`cosim.unit`; its capability flags are the FMU's own, so
get/set state is only ever called on an FMU that declares ``canGetAndSetFMUstate``. The archive
is extracted once (:class:`FMUArchive`) and may be shared by many instances; ``reset()`` reuses
the instance without extracting again.
"""

from __future__ import annotations

import warnings
import weakref
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from cosim.errors import (
    CapabilityError,
    FMUError,
    InputError,
    StepError,
    TerminationRequested,
    UnitError,
)
from cosim.fmi.archive import ExtractionLimits, FMUArchive, Kind
from cosim.fmi.binding import FMIBinding, FMICallFailed, FMUTerminated, make_binding
from cosim.fmi.me_integration import (
    IntegratorOptions,
    MEState,
    RateInputs,
    advance,
    crossed,
    handle_event,
)
from cosim.fmi.model_description import FMUDescription, describe
from cosim.unit import Phase, Unit
from cosim.variables import COERCE, Variable, settable


class UnsupportedVariableWarning(UserWarning):
    """An FMU declares variables the unit contract cannot carry (FMI 3 Binary, Clock): the unit
    runs without them, so they are neither recorded nor connectable."""

_ONCE_PER_PROCESS: dict[str, str] = {}  # instantiation token:kind -> unit holding the instance


class FMUUnit(Unit):
    """An FMU instance as a :class:`~cosim.unit.Unit`.

    ``fmu`` is a path (the unit owns and removes its extraction) or an open :class:`FMUArchive`
    shared between instances (the caller closes it). ``kind`` picks "CS" or "ME" when the FMU
    has both. ``start_values`` (name -> value) are applied after instantiation and after every
    reset. ``integrator`` configures ME integration (:class:`IntegratorOptions` or its fields).
    """

    def __init__(
        self,
        fmu: str | Path | FMUArchive,
        name: str | None = None,
        *,
        kind: Kind | None = None,
        start_values: dict[str, Any] | None = None,
        integrator: IntegratorOptions | None = None,
        limits: ExtractionLimits | None = None,
        workdir: str | Path | None = None,
        echo_log: bool = False,
        **integrator_options: Any,
    ) -> None:
        owns = not isinstance(fmu, FMUArchive)
        archive = FMUArchive(fmu, kind, limits=limits, workdir=workdir) if owns else fmu
        self.archive = archive
        self._owns_archive = owns
        self._binding: FMIBinding | None = None
        try:
            self._setup(name, kind, start_values, integrator, echo_log, integrator_options)
        except BaseException:
            self.close()  # nothing half-made stays behind: instance freed, own extraction gone
            raise

    def _setup(self, name: str | None, kind: Kind | None, start_values: dict[str, Any] | None,
               integrator: IntegratorOptions | None, echo_log: bool,
               integrator_options: dict[str, Any]) -> None:
        archive = self.archive
        if not self._owns_archive and kind is not None and kind != archive.kind:
            raise FMUError(f"{archive.path}: archive was opened for {archive.kind}, not {kind}")
        if archive.closed:
            raise FMUError(f"{archive.path}: the archive is closed")
        self.description: FMUDescription = describe(
            archive.model_description, archive.folder / "modelDescription.xml")
        self.kind: Kind = archive.kind
        super().__init__(name or self.description.model_name)
        unsupported = [t for t in self.description.skipped if "independent variable" not in t]
        if unsupported:
            warnings.warn(UnsupportedVariableWarning(
                f"unit '{self.name}': FMU variables {', '.join(unsupported)} are not recorded "
                "and cannot be connected (the unit contract carries Real, Integer, Boolean and "
                "String)"), stacklevel=4)
        caps = self.description.capabilities(self.kind)
        self.can_get_set_state = caps.can_get_set_state
        self.can_handle_variable_step = caps.can_handle_variable_step
        self.provides_directional_derivatives = caps.provides_directional_derivatives
        cs = archive.model_description.coSimulation
        self.can_interpolate_inputs = bool(
            self.kind == "CS" and self.description.fmi_version == "2.0" and cs is not None
            and cs.canInterpolateInputs)
        try:
            self.integrator = integrator or IntegratorOptions(**integrator_options)
        except (TypeError, ValueError) as exc:
            raise UnitError(f"bad integrator options: {exc}", unit=self.name) from None
        for var in self.description.variables:
            self._register(var)
        self._rate_inputs = self._paired_rate_inputs()
        self._start_values = dict(start_values or {})
        self._step_size: float | None = None
        self._me: MEState | None = None
        self._states_alive: dict[int, Any] = {}
        self._plans: dict[tuple[Any, ...], Any] = {}  # (type, vrs[, phase]) -> binding plan
        self._claim_process_slot(caps.can_be_instantiated_only_once_per_process)
        self._binding = self._guard(lambda: make_binding(
            self.description.fmi_version, folder=archive.folder, binary=archive.binary,
            model_identifier=caps.model_identifier, token=self.description.instantiation_token,
            kind=self.kind, instance_name=self.name, fmi_type=self.description.fmi_type,
            fmi_vr=self.description.fmi_vr, fmi_index=self.description.fmi_index,
            fmi_size=self.description.fmi_size, n_states=self.description.number_of_states,
            n_indicators=self.description.number_of_event_indicators, echo_log=echo_log),
            "instantiate")
        self._apply_start_values()

    def input_rates(self) -> tuple[tuple[str, str], ...]:
        """The pairs the model description declares (``InputRate``): the FMU (CS) or this
        importer's integration (ME) carries each input on with its rate within a step."""
        return self.description.input_rates

    def _paired_rate_inputs(self) -> RateInputs | None:
        """The input-rate pairs of an ME FMU's model description (None without any)."""
        if self.kind != "ME" or not self.description.input_rates:
            return None
        pairs = [(self.variable(v), self.variable(r)) for v, r in self.description.input_rates]
        return RateInputs(tuple(v.value_reference for v, _ in pairs),
                          tuple(r.value_reference for _, r in pairs),
                          np.array([[v.start or 0.0, r.start or 0.0] for v, r in pairs]))

    def _write_rate_inputs(self, t: float) -> None:
        """Give the model its rate-paired inputs as at ``t`` (s), once per time."""
        rates = self._rate_inputs
        if rates is None or rates.written == t:
            return
        plan = self._plans.get(("Real", rates.values, "rates"))
        if plan is None:
            plan = self._plans[("Real", rates.values, "rates")] = self._b.setter(
                "Real", rates.values)
        plan(rates.at(t))
        rates.written = t

    def _claim_process_slot(self, once_per_process: bool) -> None:
        """Refuse a second live instance of an FMU declaring canBeInstantiatedOnlyOncePerProcess."""
        self._slot: str | None = None
        if not once_per_process:
            return
        key = f"{self.description.instantiation_token}:{self.kind}"
        holder = _ONCE_PER_PROCESS.get(key)
        if holder is not None:
            raise UnitError(
                f"the FMU declares canBeInstantiatedOnlyOncePerProcess and unit '{holder}' "
                "already holds its one instance", unit=self.name)
        _ONCE_PER_PROCESS[key] = self.name
        self._slot = key

    # -- lifecycle hooks ------------------------------------------------------------------------
    def _enter_initialization(self, start_time: float, stop_time: float | None,
                              tolerance: float | None) -> None:
        self._step_size = None
        if self._rate_inputs is not None:
            self._rate_inputs.restart(start_time)
        self._guard(lambda: self._b.enter_initialization(start_time, stop_time, tolerance),
                    "enter_initialization_mode", start_time)

    def _exit_initialization(self) -> None:
        b = self._b
        self._guard(lambda: b.call("exitInitializationMode"), "exit_initialization_mode")
        if self.kind == "ME":
            self._adapter = _MEAdapter(self)
            next_event = self._guard(self._event_iteration, "exit_initialization_mode")
            self._me = MEState(t=self.time, x=b.states(), z=b.indicators(),
                               next_time_event=next_event)

    def _do_step(self, current_time: float, step_size: float) -> None:
        self._check_step_size(current_time, step_size)
        if self.kind == "CS":
            try:
                self._b.do_step(current_time, step_size)
            except FMUTerminated as exc:
                raise TerminationRequested(f"the FMU asked to terminate ({exc})", unit=self.name,
                                           time=exc.time) from None
            except FMICallFailed as exc:
                raise StepError(str(exc), unit=self.name, time=current_time) from None
            return
        self._me_step(current_time, step_size)

    def _terminate(self) -> None:
        self._guard(lambda: self._b.call("terminate"), "terminate")

    def _reset(self) -> None:
        """FMI reset; an FMU that refuses it is freed and instantiated again (no re-extraction)."""
        b = self._b
        self._free_states()
        try:
            b.call("reset")
        except FMICallFailed:
            b.free()
            self._guard(b.instantiate, "reset")
        self._plans.clear()
        self._me = None
        self._step_size = None
        if self._rate_inputs is not None:
            self._rate_inputs.clear()
        self.time = 0.0
        self.phase = Phase.INSTANTIATED  # Unit.reset() sets it too, after this hook
        self._apply_start_values()

    def close(self) -> None:
        """Free the FMU instance (FMI freeInstance) and remove an owned extraction."""
        if self._binding is not None:
            self._free_states()
            self._binding.free()
            self._binding = None
        if getattr(self, "_slot", None) is not None:
            _ONCE_PER_PROCESS.pop(self._slot, None)
            self._slot = None
        if self._owns_archive:
            self.archive.close()

    def __enter__(self) -> FMUUnit:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- state (only when the FMU declares canGetAndSetFMUstate) --------------------------------
    def _get_state(self) -> Any:
        b = self._b
        ptr = self._guard(lambda: b.call("getFMUState"), "get_state")
        snapshot = _FMUSnapshot(ptr, self.time, self.phase,
                                None if self._me is None else _copy_me(self._me), self._step_size,
                                None if self._rate_inputs is None else self._rate_inputs.copy())
        self._states_alive[id(snapshot)] = ptr
        weakref.finalize(snapshot, self._free_state, id(snapshot))
        return snapshot

    def _set_state(self, state: Any) -> None:
        if not isinstance(state, _FMUSnapshot) or id(state) not in self._states_alive:
            raise UnitError("set_state() needs a snapshot taken by get_state() on this unit",
                            unit=self.name, time=self.time)
        b = self._b
        self._guard(lambda: b.call("setFMUState", state.pointer), "set_state")
        self.time, self.phase, self._step_size = state.time, state.phase, state.step_size
        self._me = None if state.me is None else _copy_me(state.me)
        if state.rates is not None:
            self._rate_inputs = state.rates.copy()

    def _free_state(self, key: int) -> None:
        ptr = self._states_alive.pop(key, None)
        if ptr is not None and self._binding is not None:
            try:
                self._binding.call("freeFMUState", ptr)
            except FMICallFailed:
                pass  # the instance is going away; nothing else can be done with this state

    def _free_states(self) -> None:
        for key in list(self._states_alive):
            self._free_state(key)

    def _set_real_input_derivatives(self, vrs: Sequence[int], order: int,
                                    values: Sequence[float]) -> None:
        """fmi2SetRealInputDerivatives (only FMI 2 CS FMUs declaring canInterpolateInputs)."""
        key = vrs if type(vrs) is tuple else tuple(vrs)
        self._check_refs("Real", key, setting=True)
        try:
            self._b.set_real_input_derivatives(key, order, values)
        except FMICallFailed as exc:
            raise InputError(str(exc), unit=self.name, variable=self._names(key),
                             time=self.time) from None

    # -- values ---------------------------------------------------------------------------------
    def get_real(self, vrs: Sequence[int]) -> list[float]:
        return self._get("Real", vrs)

    def set_real(self, vrs: Sequence[int], values: Sequence[float]) -> None:
        self._set("Real", vrs, self._coerced("Real", vrs, values))

    def get_integer(self, vrs: Sequence[int]) -> list[int]:
        return self._get("Integer", vrs)

    def set_integer(self, vrs: Sequence[int], values: Sequence[int]) -> None:
        self._set("Integer", vrs, self._coerced("Integer", vrs, values))

    def get_boolean(self, vrs: Sequence[int]) -> list[bool]:
        return self._get("Boolean", vrs)

    def set_boolean(self, vrs: Sequence[int], values: Sequence[bool]) -> None:
        self._set("Boolean", vrs, self._coerced("Boolean", vrs, values))

    def get_string(self, vrs: Sequence[int]) -> list[str]:
        return self._get("String", vrs)

    def set_string(self, vrs: Sequence[int], values: Sequence[str]) -> None:
        self._set("String", vrs, self._coerced("String", vrs, values))

    def _coerced(self, vtype: str, vrs: Sequence[int], values: Sequence[Any]) -> list[Any]:
        """``values`` converted by the contract's rule; an InputError names the first bad one."""
        convert = COERCE[vtype]
        try:
            return [convert(v) for v in values]
        except ValueError:
            for vr, v in zip(vrs, values, strict=False):
                try:
                    convert(v)
                except ValueError as exc:
                    raise InputError(str(exc), unit=self.name, variable=self._name_of(vr),
                                     time=self.time) from None
            raise

    def _get(self, vtype: str, vrs: Sequence[int]) -> list[Any]:
        key = vrs if type(vrs) is tuple else tuple(vrs)
        plan = self._plans.get((vtype, key))
        if plan is None:
            self._check_refs(vtype, key, setting=False)
            plan = self._plans[(vtype, key)] = self._b.getter(vtype, key)
        if self._rate_inputs is not None and self._me is not None:
            self._write_rate_inputs(self.time)
        try:
            return plan()
        except FMICallFailed as exc:
            raise UnitError(str(exc), unit=self.name, variable=self._names(key),
                            time=self.time) from None

    def _set(self, vtype: str, vrs: Sequence[int], values: Sequence[Any]) -> None:
        key = vrs if type(vrs) is tuple else tuple(vrs)
        if len(key) != len(values):
            raise InputError(f"{len(key)} value references but {len(values)} values",
                             unit=self.name, time=self.time)
        plan_key = (vtype, key, self.phase)  # settable-ness depends on the phase
        plan = self._plans.get(plan_key)
        if plan is None:
            self._check_refs(vtype, key, setting=True)
            plan = self._plans[plan_key] = self._b.setter(vtype, key)
        try:
            plan(values)
        except FMICallFailed as exc:
            raise InputError(str(exc), unit=self.name, variable=self._names(key),
                             time=self.time) from None
        if self._rate_inputs is not None:
            self._rate_inputs.record(key, values, self.time)

    def _check_refs(self, vtype: str, key: tuple[int, ...], setting: bool) -> None:
        """Refuse unknown references, wrong types and variables that may not be set now."""
        for vr in key:
            var = self._lookup(vr, vtype)
            if setting:
                self._check_settable(var)

    def _check_settable(self, var: Variable) -> None:
        reason = settable(var, self.phase in (Phase.INSTANTIATED, Phase.INITIALIZATION))
        if reason:
            raise InputError(reason, unit=self.name, variable=var.name, time=self.time)

    def _name_of(self, vr: int) -> str | None:
        var = self._by_vr.get(vr)
        return var.name if var is not None else None

    def _names(self, key: tuple[int, ...]) -> str:
        return ", ".join(str(self._name_of(vr)) for vr in key)

    # -- helpers --------------------------------------------------------------------------------
    @property
    def _b(self) -> FMIBinding:
        b = self._binding
        if b is None:
            raise UnitError("the FMU instance is closed", unit=self.name, time=self.time)
        if b.fatal:
            raise UnitError("the FMU reported a Fatal error; FMI allows no further call on it",
                            unit=self.name, time=self.time)
        return b

    def _guard(self, fn: Any, call: str, time: float | None = None) -> Any:
        """Run an FMI call, turning fmpy/FMI failures into a UnitError naming unit and time."""
        try:
            return fn()
        except UnitError:
            raise
        except FMICallFailed as exc:
            raise UnitError(f"{call}: {exc}", unit=self.name,
                            time=self.time if time is None else time) from None
        except Exception as exc:  # fmpy raises plain Exception on load/instantiate failures
            raise UnitError(f"{call}: {type(exc).__name__}: {exc}", unit=self.name,
                            time=self.time if time is None else time) from None

    def _apply_start_values(self) -> None:
        for key, value in self._start_values.items():
            self.set(key, value)

    def _check_step_size(self, t: float, h: float) -> None:
        if self._step_size is None:
            self._step_size = h
        elif not self.can_handle_variable_step and abs(h - self._step_size) > 1e-12 * h:
            raise CapabilityError(
                f"step size {h} differs from the first step {self._step_size}, but the FMU "
                "does not declare canHandleVariableCommunicationStepSize", unit=self.name, time=t)

    # -- model exchange -------------------------------------------------------------------------
    def _event_iteration(self) -> float | None:
        """Iterate discrete states until settled; the next time event (s) or None."""
        b = self._b
        for _ in range(10_000):
            needs, terminate, next_time = b.update_discrete_states()
            if terminate:
                raise TerminationRequested(
                    "the FMU asked to terminate (updateDiscreteStates: terminateSimulation)",
                    unit=self.name, time=self.time)
            if not needs:
                b.call("enterContinuousTimeMode")
                return next_time
        raise StepError("event iteration did not settle in 10000 iterations", unit=self.name,
                        time=self.time)

    def _me_step(self, t0: float, h: float) -> None:
        st = self._me
        assert st is not None
        st.t = t0
        model = self._adapter
        try:
            self._write_rate_inputs(t0)
            if st.z.size:
                z_now = self._b.indicators()
                if crossed(st.z, z_now, st.mask()):  # an input set since the last step moved it
                    st.flipped = (st.z > 0.0) != (z_now > 0.0)
                    st.z = z_now
                    handle_event(model, st, t0)
                else:
                    st.z = z_now
            advance(model, st, t0 + h, self.integrator)
        except UnitError:
            raise
        except FMICallFailed as exc:
            raise StepError(str(exc), unit=self.name, time=st.t) from None
        except (RuntimeError, ValueError, ArithmeticError) as exc:
            raise StepError(f"ME integration failed: {exc}", unit=self.name, time=st.t) from None
        if not np.all(np.isfinite(st.x)):
            raise StepError("non-finite continuous state", unit=self.name, time=t0 + h)

    @property
    def events_handled(self) -> int:
        """State, time and step events handled since initialization (ME only; 0 for CS)."""
        return 0 if self._me is None else self._me.events

    @property
    def event_times(self) -> list[float]:
        """Times (s) of the events handled since initialization (ME only)."""
        return [] if self._me is None else list(self._me.event_times)


class _MEAdapter:
    """The continuous-time view of an ME FMUUnit that ``cosim.fmi.me_integration`` works on."""

    def __init__(self, unit: FMUUnit) -> None:
        self.unit = unit
        self.b = unit._b
        me = unit.archive.model_description.modelExchange
        self.needs_completed_step = bool(me.needsCompletedIntegratorStep)
        self.inputs_at = unit._write_rate_inputs  # rate-paired inputs as at t

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        self.inputs_at(t)
        self.b.set_time_and_states(t, x)
        return self.b.derivatives()

    def indicators(self, t: float, x: np.ndarray) -> np.ndarray:
        self.inputs_at(t)
        self.b.set_time_and_states(t, x)
        return self.b.indicators()

    def commit(self, t: float, x: np.ndarray) -> bool:
        self.inputs_at(t)
        self.b.set_time_and_states(t, x)
        if not self.needs_completed_step:
            return False
        enter_event, terminate = self.b.completed_integrator_step()
        if terminate:
            raise TerminationRequested(
                "the FMU asked to terminate (completedIntegratorStep: terminateSimulation)",
                unit=self.unit.name, time=t)
        return bool(enter_event)

    def handle_event(self, t: float) -> tuple[np.ndarray, np.ndarray, float | None]:
        self.inputs_at(t)
        self.b.call("setTime", t)
        self.b.call("enterEventMode")
        self.unit.time = t
        next_time = self.unit._event_iteration()
        return self.b.states(), self.b.indicators(), next_time


class _FMUSnapshot:
    """What get_state() returns: the FMU's own state plus the unit's time and ME bookkeeping."""

    __slots__ = ("pointer", "time", "phase", "me", "step_size", "rates", "__weakref__")

    def __init__(self, pointer: Any, time: float, phase: Phase, me: MEState | None,
                 step_size: float | None, rates: RateInputs | None = None) -> None:
        self.pointer = pointer
        self.time = time
        self.phase = phase
        self.me = me
        self.step_size = step_size
        self.rates = rates


def _copy_me(st: MEState) -> MEState:
    return MEState(t=st.t, x=st.x.copy(), z=st.z.copy(), next_time_event=st.next_time_event,
                   events=st.events, event_times=list(st.event_times),
                   band=None if st.band is None else st.band.copy(), flipped=st.flipped,
                   h=st.h)

