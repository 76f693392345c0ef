"""FMUUnit: FMI 2.0 / 3.0 CS and ME FMUs behind the unit contract, against fmpy and closed forms."""

from __future__ import annotations

import math
from pathlib import Path

import fmpy
import numpy as np
import pytest

from cosim.errors import (
    CapabilityError,
    FMUError,
    InputError,
    LifecycleError,
    StepError,
    TerminationRequested,
    UnitError,
)
from cosim.fmi import UnsupportedVariableWarning, load_fmu
from cosim.fmi.archive import FMUArchive
from cosim.fmi.unit import FMUUnit
from tests.fmu_builders import build_pythonfmu, rewrite_model_description
from tests.unit_contract import check_unit_contract

G = 9.81


def run(unit: FMUUnit, names: list[str], stop: float, h: float,
        inputs: dict[str, float] | None = None) -> np.ndarray:
    """Initialize, step to ``stop`` with ``h`` (integer tick count), record ``names`` each step."""
    unit.enter_initialization_mode(0.0)
    unit.exit_initialization_mode()
    vrs = [unit.vr(n) for n in names]
    rows = [unit.get_real(vrs)]
    for i in range(int(round(stop / h))):
        for name, value in (inputs or {}).items():
            unit.set(name, value)
        unit.do_step(i * h, h)
        rows.append(unit.get_real(vrs))
    return np.array(rows)


def msd_exact(t: float, k: float = 4.0, c: float = 0.5, m: float = 1.0) -> float:
    """x(t) of m x'' + c x' + k x = 0 with x(0) = 1, x'(0) = 0 (underdamped)."""
    a = c / (2 * m)
    wd = math.sqrt(k / m - a * a)
    return math.exp(-a * t) * (math.cos(wd * t) + a / wd * math.sin(wd * t))


# -- Co-Simulation against fmpy ------------------------------------------------------------------

@pytest.mark.parametrize("fixture", ["msd_fmu2", "msd_fmu3"])
def test_a_cs_fmu_stepped_by_the_unit_equals_fmpy_simulate(fixture: str,
                                                          request: pytest.FixtureRequest) -> None:
    fmu = request.getfixturevalue(fixture)
    ref = fmpy.simulate_fmu(fmu, stop_time=1.0, output_interval=0.01, start_values={"k": 9.0})
    with load_fmu(fmu, "msd", start_values={"k": 9.0}) as unit:
        ours = run(unit, ["x", "v"], 1.0, 0.01)
    assert ours.shape == (len(ref), 2)
    np.testing.assert_allclose(ours[:, 0], ref["x"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(ours[:, 1], ref["v"], rtol=0, atol=1e-12)


@pytest.mark.parametrize("fixture", ["counter_fmu2", "counter_fmu3"])
def test_integer_and_boolean_values_pass_through_typed_accessors(fixture: str,
                                                                 request: pytest.FixtureRequest
                                                                 ) -> None:
    with load_fmu(request.getfixturevalue(fixture), "counter") as unit:
        unit.enter_initialization_mode(0.0)
        unit.exit_initialization_mode()
        n, flag = unit.vr("n"), unit.vr("flag")
        out = [unit.vr("doubled"), unit.vr("steps")]
        unit.set_integer([n], [21])
        unit.set_boolean([flag], [True])
        unit.do_step(0.0, 0.1)
        unit.do_step(0.1, 0.1)
        assert unit.get_integer(out) == [42, 2]
        assert unit.get_boolean([unit.vr("negated")]) == [False]
        assert isinstance(unit.get_boolean([unit.vr("negated")])[0], bool)


@pytest.mark.parametrize("fixture", ["greeter_fmu2", "greeter_fmu3"])
def test_string_values_pass_through_typed_accessors(fixture: str,
                                                    request: pytest.FixtureRequest) -> None:
    with load_fmu(request.getfixturevalue(fixture), "greeter",
                  start_values={"prefix": "hi "}) as unit:
        unit.enter_initialization_mode(0.0)
        unit.exit_initialization_mode()
        assert unit.get_string([unit.vr("greeting")]) == ["hi world"]
        unit.set_string([unit.vr("who")], ["biped"])
        unit.do_step(0.0, 0.1)
        assert unit.get_string([unit.vr("greeting"), unit.vr("who")]) == ["hi biped", "biped"]
        with pytest.raises(InputError, match="variable 'who'.*expected a String"):
            unit.set_string([unit.vr("who")], [3])


def test_outputs_follow_inputs_through_direct_feedthrough(gain_fmu3: Path) -> None:
    with load_fmu(gain_fmu3, "gain") as unit:
        unit.enter_initialization_mode(0.0)
        unit.exit_initialization_mode()
        unit.set_real([unit.vr("u")], [1.5])
        unit.do_step(0.0, 0.01)
        assert unit.get("y") == 3.0
        assert unit.variable("y").depends_on == ("u",)


# -- Model Exchange ------------------------------------------------------------------------------

def test_me_rk4_converges_with_order_four(msd_me_fmu: Path) -> None:
    errors = []
    with FMUArchive(msd_me_fmu) as archive:
        for h in (0.1, 0.05, 0.025):
            with load_fmu(archive, "msd", method="rk4") as unit:
                errors.append(abs(run(unit, ["x"], 2.0, h)[-1, 0] - msd_exact(2.0)))
    orders = [math.log2(a / b) for a, b in zip(errors, errors[1:], strict=False)]
    assert all(3.7 < p < 4.3 for p in orders), (errors, orders)


def test_me_rk4_substeps_equal_smaller_communication_steps(msd_me_fmu: Path) -> None:
    with load_fmu(msd_me_fmu, "a", method="rk4", substeps=4) as unit:
        coarse = run(unit, ["x", "v"], 1.0, 0.1)[-1]
    with load_fmu(msd_me_fmu, "b", method="rk4") as unit:
        fine = run(unit, ["x", "v"], 1.0, 0.025)[-1]
    np.testing.assert_allclose(coarse, fine, rtol=0, atol=1e-12)


def test_me_force_input_moves_the_equilibrium(msd_me_fmu: Path) -> None:
    with load_fmu(msd_me_fmu, "msd", start_values={"c": 4.0}) as unit:
        x = run(unit, ["x"], 20.0, 0.01, inputs={"F": 2.0})[-1, 0]
    assert x == pytest.approx(2.0 / 4.0, abs=1e-6)  # F / k


@pytest.mark.parametrize("rtol", [1e-5, 1e-7, 1e-9])
def test_the_default_me_integrator_meets_its_tolerance(msd_me_fmu: Path, rtol: float) -> None:
    with load_fmu(msd_me_fmu, "msd", rtol=rtol, atol=rtol * 1e-2) as unit:
        assert unit.integrator.method == "dopri5"
        x = run(unit, ["x"], 2.0, 0.1)[:, 0]
    exact = [msd_exact(t) for t in np.arange(21) * 0.1]
    assert np.max(np.abs(x - exact)) < 10 * rtol


def test_me_scipy_integrator_is_selectable_and_accurate(msd_me_fmu: Path) -> None:
    with load_fmu(msd_me_fmu, "msd", method="scipy", rtol=1e-10, atol=1e-12) as unit:
        x_scipy = run(unit, ["x"], 2.0, 0.1)[-1, 0]
    with load_fmu(msd_me_fmu, "msd", method="rk4", substeps=1) as unit:
        x_rk4 = run(unit, ["x"], 2.0, 0.1)[-1, 0]
    assert abs(x_scipy - msd_exact(2.0)) < 1e-8
    assert abs(x_rk4 - msd_exact(2.0)) > 1e-6  # the two really are different integrators


@pytest.mark.parametrize("method, tol", [("dopri5", 1e-9), ("rk4", 1e-9), ("scipy", 1e-6)])
def test_a_state_event_is_located_within_tolerance(ball_me_fmu: Path, method: str,
                                                   tol: float) -> None:
    t_hit = math.sqrt(2.0 / G)  # h(0) = 1 m, free fall
    with load_fmu(ball_me_fmu, "ball", method=method, rtol=1e-10, atol=1e-12) as unit:
        out = run(unit, ["h", "v"], 0.6, 0.01)
        assert unit.events_handled == 1
        assert abs(unit.event_times[0] - t_hit) < max(tol, 1e-10)
    v_after = 0.8 * G * t_hit - G * (0.6 - t_hit)  # rebound at 0.8 of the impact speed
    assert out[-1, 1] == pytest.approx(v_after, abs=tol * 10)
    assert out[:, 0].min() > -1e-6  # never sinks through the floor


def test_the_ball_bounces_once_per_impact(ball_me_fmu: Path) -> None:
    with load_fmu(ball_me_fmu, "ball") as unit:
        run(unit, ["h"], 2.0, 0.005)
        times = unit.event_times
    t1 = math.sqrt(2.0 / G)
    expected = [t1, t1 + 2 * 0.8 * t1, t1 + 2 * 0.8 * t1 + 2 * 0.64 * t1]
    np.testing.assert_allclose(times, expected, atol=1e-8)


@pytest.mark.parametrize("method", ["dopri5", "rk4", "scipy"])
def test_fmi2_me_time_and_state_events_are_handled(switch_me_fmu2: Path, method: str) -> None:
    with load_fmu(switch_me_fmu2, "switch", method=method) as unit:
        x = run(unit, ["x"], 1.0, 0.01)[:, 0]
        times = unit.event_times
        assert unit.get_integer([unit.vr("crossings")]) == [2]
        assert unit.get_boolean([unit.vr("switched")]) == [True]
    t = np.arange(101) * 0.01
    np.testing.assert_allclose(x, np.where(t <= 0.5, t, 1.0 - t), atol=1e-9)
    assert times[1] == 0.5  # the time event is hit exactly
    np.testing.assert_allclose([times[0], times[2]], [0.3, 0.7], atol=1e-9)


def test_an_me_state_with_a_start_takes_a_start_value_before_initialization(
        switch_me_fmu2: Path) -> None:
    with load_fmu(switch_me_fmu2, "switch", start_values={"x": 0.25}) as unit:
        x = run(unit, ["x"], 0.1, 0.01)[:, 0]
        assert unit.event_times == [pytest.approx(0.3 - 0.25, abs=1e-9)]
        with pytest.raises(InputError, match="variable 'x'.*causality 'output'"):
            unit.set("x", 1.0)  # stepping: the integrator owns the state
    assert x[0] == 0.25 and x[-1] == pytest.approx(0.35, abs=1e-12)


def test_an_input_changes_an_me_model_between_steps(switch_me_fmu2: Path) -> None:
    with load_fmu(switch_me_fmu2, "switch", start_values={"t_switch": 10.0}) as unit:
        x = run(unit, ["x"], 0.2, 0.01, inputs={"u": 1.0})[-1, 0]
    assert x == pytest.approx(0.4, abs=1e-12)  # der(x) = rate + u = 2


# -- lifecycle, reuse, state ---------------------------------------------------------------------

@pytest.mark.parametrize("fixture", ["msd_fmu2", "msd_fmu3", "msd_me_fmu", "ball_me_fmu",
                                     "switch_me_fmu2"])
def test_reset_and_reuse_give_identical_results_without_re_extracting(
        fixture: str, request: pytest.FixtureRequest) -> None:
    fmu = request.getfixturevalue(fixture)
    names = {"ball_me_fmu": ["h", "v"], "switch_me_fmu2": ["x"]}.get(fixture, ["x", "v"])
    with load_fmu(fmu, "u") as unit:
        folder = unit.archive.folder
        first = run(unit, names, 1.0, 0.01)
        unit.terminate()
        unit.reset()
        second = run(unit, names, 1.0, 0.01)
        assert unit.archive.folder == folder and folder.is_dir()
    np.testing.assert_array_equal(first, second)
    assert not folder.exists()


def test_reset_restores_construction_start_values(msd_fmu2: Path) -> None:
    with load_fmu(msd_fmu2, "u", start_values={"x0": 0.5}) as unit:
        a = run(unit, ["x"], 0.1, 0.01)
        unit.reset()
        b = run(unit, ["x"], 0.1, 0.01)
    assert a[0, 0] == b[0, 0] == 0.5


def test_two_instances_of_one_archive_do_not_share_state(msd_fmu2: Path, gain_fmu2: Path) -> None:
    with FMUArchive(msd_fmu2) as archive:
        with load_fmu(archive, "alone", start_values={"k": 9.0}) as unit:
            alone = run(unit, ["x"], 0.5, 0.01)
        a = load_fmu(archive, "a", start_values={"k": 9.0})
        b = load_fmu(archive, "b", start_values={"k": 1.0})
        for u in (a, b):
            u.enter_initialization_mode(0.0)
            u.exit_initialization_mode()
        xa, xb = [a.get("x")], [b.get("x")]
        for i in range(50):
            a.do_step(i * 0.01, 0.01)
            b.do_step(i * 0.01, 0.01)
            xa.append(a.get("x"))
            xb.append(b.get("x"))
        a.close()
        b.close()
    np.testing.assert_array_equal(np.array(xa), alone[:, 0])
    assert abs(xa[-1] - xb[-1]) > 0.1
    with FMUArchive(gain_fmu2) as archive:
        g1, g2 = load_fmu(archive, "g1"), load_fmu(archive, "g2")
        for g, u in ((g1, 1.0), (g2, -3.0)):
            g.enter_initialization_mode(0.0)
            g.exit_initialization_mode()
            g.set("u", u)
            g.do_step(0.0, 0.1)
        assert (g1.get("y"), g2.get("y")) == (2.0, -6.0)


def _fmi_calls(unit: FMUUnit) -> list[str]:
    """Record the names of FMI functions the unit calls through fmpy from now on."""
    calls: list[str] = []
    unit._binding.fmu.fmiCallLogger = lambda message: calls.append(message.split("(")[0])
    return calls


def test_get_state_is_never_called_on_an_fmu_without_the_flag(gain_fmu2: Path) -> None:
    with load_fmu(gain_fmu2, "g") as unit:
        calls = _fmi_calls(unit)
        assert not unit.can_get_set_state
        with pytest.raises(CapabilityError, match="canGetAndSetFMUstate"):
            unit.get_state()
        with pytest.raises(CapabilityError):
            unit.set_state(object())
        run(unit, ["y"], 0.05, 0.01)
        unit.terminate()
        unit.reset()
    assert calls and not [c for c in calls if "FMUstate" in c or "FMUState" in c]


def test_me_state_round_trip_restores_integration_and_events(switch_me_fmu2: Path) -> None:
    with load_fmu(switch_me_fmu2, "switch") as unit:
        assert unit.can_get_set_state
        run(unit, ["x"], 0.45, 0.01)
        snapshot = unit.get_state()
        ahead = [(unit.do_step(0.45 + i * 0.01, 0.01), unit.get("x"))[1] for i in range(40)]
        events = unit.event_times
        unit.set_state(snapshot)
        assert unit.event_times == [pytest.approx(0.3)]
        again = [(unit.do_step(0.45 + i * 0.01, 0.01), unit.get("x"))[1] for i in range(40)]
        assert unit.event_times == events and len(events) == 3
    assert again == ahead


@pytest.mark.parametrize("fixture", ["msd_state_fmu2", "msd_state_fmu3"])
def test_state_round_trip_rewinds_an_fmu_that_declares_it(fixture: str,
                                                          request: pytest.FixtureRequest) -> None:
    with load_fmu(request.getfixturevalue(fixture), "s") as unit:
        assert unit.can_get_set_state
        unit.enter_initialization_mode(0.0)
        unit.exit_initialization_mode()
        for i in range(10):
            unit.do_step(i * 0.01, 0.01)
        snapshot = unit.get_state()
        ahead = []
        for i in range(10, 20):
            unit.do_step(i * 0.01, 0.01)
            ahead.append(unit.get("x"))
        unit.set_state(snapshot)
        assert unit.time == pytest.approx(0.1)
        again = []
        for i in range(10, 20):
            unit.do_step(i * 0.01, 0.01)
            again.append(unit.get("x"))
    assert again == ahead


# -- errors name unit, variable and time ---------------------------------------------------------

@pytest.mark.parametrize("fixture", ["faulty_fmu2", "faulty_fmu3"])
def test_a_failing_step_raises_step_error_naming_unit_and_time(fixture: str,
                                                               request: pytest.FixtureRequest
                                                               ) -> None:
    with load_fmu(request.getfixturevalue(fixture), "faulty") as unit:
        unit.enter_initialization_mode(0.0)
        unit.exit_initialization_mode()
        with pytest.raises(StepError) as info:
            for i in range(10):
                unit.do_step(i * 0.01, 0.01)
        assert "Error" in str(info.value)  # not Fatal: the instance can be reset
        unit.reset()
    assert info.value.unit == "faulty" and info.value.time == pytest.approx(0.05)
    assert "DoStep" in str(info.value) and "deliberate failure" in str(info.value)


def test_non_finite_and_wrongly_typed_inputs_are_refused_naming_the_variable(
        msd_fmu2: Path, counter_fmu2: Path) -> None:
    with load_fmu(msd_fmu2, "msd") as unit:
        with pytest.raises(InputError, match="variable 'F'.*non-finite"):
            unit.set_real([unit.vr("F")], [float("nan")])
        with pytest.raises(InputError, match="variable 'n_sub'.*is Integer, accessed as Real"):
            unit.set_real([unit.vr("n_sub")], [1.0])
        with pytest.raises(InputError, match="variable 'x'.*causality 'output' cannot be set"):
            unit.set_real([unit.vr("x")], [1.0])
        run(unit, ["x"], 0.01, 0.01)
        with pytest.raises(InputError, match="variable 'k'.*fixed parameter"):
            unit.set_real([unit.vr("k")], [1.0])
    with load_fmu(counter_fmu2, "c") as unit:
        with pytest.raises(InputError, match="variable 'n'.*expected an Integer"):
            unit.set_integer([unit.vr("n")], [1.5])


def test_calls_out_of_lifecycle_order_raise(gain_fmu2: Path) -> None:
    with load_fmu(gain_fmu2, "g") as unit:
        with pytest.raises(LifecycleError):
            unit.do_step(0.0, 0.01)


def test_changing_the_step_needs_the_variable_step_capability(msd_fmu3: Path,
                                                              msd_fmu2: Path) -> None:
    with load_fmu(msd_fmu3, "fixed") as unit:  # pythonfmu3: canHandleVariable... = false
        unit.enter_initialization_mode(0.0)
        unit.exit_initialization_mode()
        unit.do_step(0.0, 0.01)
        with pytest.raises(CapabilityError, match="canHandleVariableCommunicationStepSize"):
            unit.do_step(0.01, 0.02)
    with load_fmu(msd_fmu2, "variable") as unit:
        unit.enter_initialization_mode(0.0)
        unit.exit_initialization_mode()
        unit.do_step(0.0, 0.01)
        unit.do_step(0.01, 0.02)
        assert unit.time == pytest.approx(0.03)


def test_a_closed_unit_refuses_calls_and_removes_its_extraction(gain_fmu2: Path) -> None:
    unit = load_fmu(gain_fmu2, "g")
    folder = unit.archive.folder
    unit.close()
    assert not folder.exists()
    with pytest.raises(UnitError, match="closed"):
        unit.get("y")


# -- the contract every unit passes --------------------------------------------------------------

@pytest.mark.parametrize("fixture, inputs", [
    ("gain_fmu2", {"u": 0.5}), ("gain_fmu3", {"u": 0.5}), ("msd_fmu2", {"F": 0.3}),
    ("msd_state_fmu2", {"F": 0.3}), ("msd_state_fmu3", {"F": 0.3}), ("counter_fmu3", {}),
    ("msd_me_fmu", {"F": 0.3}), ("ball_me_fmu", {}), ("switch_me_fmu2", {"u": 0.2}),
])
def test_fmu_units_pass_the_unit_contract(fixture: str, inputs: dict[str, float],
                                          request: pytest.FixtureRequest) -> None:
    made: list[FMUUnit] = []

    def make() -> FMUUnit:
        made.append(load_fmu(archive, f"u{len(made)}"))
        return made[-1]

    with FMUArchive(request.getfixturevalue(fixture)) as archive:
        try:
            check_unit_contract(make, inputs, steps=20, h=0.05)
        finally:
            for unit in made:
                unit.close()


def test_a_failed_construction_leaves_nothing_behind(gain_fmu2: Path, tmp_path: Path) -> None:
    with pytest.raises(UnitError, match="variable 'nope'"):
        load_fmu(gain_fmu2, "g", start_values={"nope": 1.0}, workdir=tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_an_only_once_per_process_fmu_refuses_a_second_live_instance(tmp_path: Path) -> None:
    fmu = build_pythonfmu(tmp_path, "Gain", 2, name="GainOnce2",
                          canBeInstantiatedOnlyOncePerProcess=True)
    with FMUArchive(fmu) as archive:
        first = load_fmu(archive, "first")
        with pytest.raises(UnitError, match="unit 'first' already holds its one instance"):
            load_fmu(archive, "second")
        first.close()
        load_fmu(archive, "third").close()


# -- FMI 3 arrays, unsupported types, interfaces ---------------------------------------------------

ARRAY_K = (1.0, 2.0, 4.0)  # Arrays3: der(x[i]) = -k[i] x[i] + u[i], x(0) = 1


def arrays_exact(t: float, i: int, u: float = 0.0) -> float:
    """x[i+1](t) of Arrays3 with u[i+1] held at ``u``."""
    k = ARRAY_K[i]
    return u / k + (1.0 - u / k) * math.exp(-k * t)


def test_fmi3_array_elements_are_variables_named_with_one_based_indices(arrays_fmu3: Path) -> None:
    with pytest.warns(UnsupportedVariableWarning):
        unit = load_fmu(arrays_fmu3, "arr")
    with unit:
        names = [v.name for v in unit.variables]
        assert names[:9] == ["k[1]", "k[2]", "k[3]", "u[1]", "u[2]", "u[3]", "x[1]", "x[2]",
                             "x[3]"]
        assert [unit.variable(f"k[{i}]").start for i in (1, 2, 3)] == list(ARRAY_K)
        assert [v.name for v in unit.outputs()] == ["x[1]", "x[2]", "x[3]", "interface"]
        assert unit.variable("u[2]").causality == "input"


@pytest.mark.parametrize(("kind", "interface"), [("CS", 1), ("ME", 2)])
def test_both_interfaces_of_an_array_fmu_follow_the_closed_form(arrays_fmu3: Path, kind: str,
                                                                interface: int) -> None:
    with pytest.warns(UnsupportedVariableWarning), \
            load_fmu(arrays_fmu3, "arr", kind=kind) as unit:
        assert unit.description.number_of_states == 3  # one array of 3 states
        x = run(unit, ["x[1]", "x[2]", "x[3]"], 1.0, 0.05, inputs={"u[2]": 3.0})
        assert unit.get("interface") == interface
        assert unit.get_real([unit.vr("u[1]"), unit.vr("u[3]")]) == [0.0, 0.0]
    exact = [[arrays_exact(k * 0.05, i, 3.0 if i == 1 else 0.0) for i in range(3)]
             for k in range(21)]
    exact[0][1] = 1.0  # the input is set from the first step on
    np.testing.assert_allclose(x, exact, rtol=0, atol=1e-12 if kind == "CS" else 1e-6)


def test_an_array_input_element_is_connected_and_its_outputs_recorded(arrays_fmu3: Path) -> None:
    from cosim.master import Master
    from cosim.system import System
    from tests.cosim.mock_units import FunctionUnit

    system = System("arrays")
    system.add_unit(FunctionUnit("src", {}, {"y": lambda t, u: 2.0}, starts={"y": 2.0}))
    with pytest.warns(UnsupportedVariableWarning):
        system.add_unit(load_fmu(arrays_fmu3, "arr"))
    system.connect("src.y", "arr.u[3]")
    master = Master(system.build(0.05))
    rec = master.record(["arr.x[1]", "arr.x[3]"])
    master.initialize(0.0)
    master.run(1.0)
    master.close()
    np.testing.assert_allclose(rec["arr.x[3]"], [arrays_exact(k * 0.05, 2, 2.0)
                                                 for k in range(21)], rtol=0, atol=1e-12)
    np.testing.assert_allclose(rec["arr.x[1]"][-1], math.exp(-1.0), rtol=0, atol=1e-12)


def test_binary_and_clock_variables_are_named_in_a_warning(arrays_fmu3: Path) -> None:
    with pytest.warns(UnsupportedVariableWarning,
                      match=r"unit 'arr': FMU variables blob \(type Binary\), tick \(type Clock\) "
                            "are not recorded"):
        load_fmu(arrays_fmu3, "arr").close()


def test_a_scheduled_execution_only_fmu_is_refused_saying_so(arrays_fmu3: Path,
                                                             tmp_path: Path) -> None:
    fmu = tmp_path / "se.fmu"
    fmu.write_bytes(arrays_fmu3.read_bytes())

    def scheduled_only(xml: str) -> str:
        start, end = xml.index("<ModelExchange"), xml.index("<UnitDefinitions>")
        return xml[:start] + '<ScheduledExecution modelIdentifier="Arrays3"/>\n  ' + xml[end:]

    rewrite_model_description(fmu, scheduled_only)
    with pytest.raises(FMUError, match="offers only the ScheduledExecution interface, which "
                                       "this importer does not run"):
        load_fmu(fmu, "se")


# -- FMUs that end the run -------------------------------------------------------------------------

def test_an_fmi2_fmu_ending_the_run_raises_termination_requested(stop_fmu2: Path) -> None:
    with load_fmu(stop_fmu2, "stop") as unit:
        with pytest.raises(TerminationRequested, match="fmi2Discard with fmi2Terminated") as exc:
            run(unit, ["y"], 1.0, 0.05)
        assert (exc.value.unit, exc.value.time) == ("stop", pytest.approx(0.35, abs=1e-12))
        assert unit.get("y") == pytest.approx(0.35, abs=1e-12)  # outputs stay readable
        unit.terminate()  # FMI: fmi2Terminate is the call that follows


def test_an_fmi3_fmu_returning_early_to_terminate_names_its_last_time(arrays_fmu3: Path) -> None:
    with pytest.warns(UnsupportedVariableWarning), \
            load_fmu(arrays_fmu3, "arr", start_values={"t_stop": 0.37}) as unit:
        with pytest.raises(TerminationRequested, match="terminateSimulation with earlyReturn") \
                as exc:
            run(unit, ["x[1]"], 1.0, 0.05)
        assert exc.value.time == pytest.approx(0.37, abs=1e-12)
        assert unit.get("x[1]") == pytest.approx(math.exp(-0.37), abs=1e-12)
        unit.terminate()


def test_an_me_fmu_asking_to_terminate_after_an_integrator_step_ends_the_run(
        arrays_fmu3: Path) -> None:
    with pytest.warns(UnsupportedVariableWarning), \
            load_fmu(arrays_fmu3, "arr", kind="ME", start_values={"t_stop": 0.37}) as unit:
        with pytest.raises(TerminationRequested, match="completedIntegratorStep") as exc:
            run(unit, ["x[1]"], 1.0, 0.05)
        assert 0.37 <= exc.value.time <= 0.40  # the first accepted integrator step past t_stop
        assert unit.time == pytest.approx(0.35)  # the last communication point reached
