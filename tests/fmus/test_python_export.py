"""Python units exported as FMI 2.0 / 3.0 CS FMUs: clean (fmpy and tendon-cosim validation),
round trip bit-identical to the native unit, state, isolation of instances, errors."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from cosim.errors import StepError, UnitError
from cosim.fmi import load_fmu, validate_fmu
from cosim.unit import Unit
from fmus.errors import FMUExportError
from fmus.python_export import export_python_fmu
from fmus.registry import UNITS

from .conftest import export_arguments

pytestmark = pytest.mark.slow  # every test here exports Python FMUs of every kind

CASES = [(kind, fmi) for kind in UNITS for fmi in (2, 3)]
IDS = [f"{kind}-fmi{fmi}" for kind, fmi in CASES]
H = 0.005  # s, the study's control step
STEPS = {"plant": 40}  # every other kind: DEFAULT_STEPS
DEFAULT_STEPS = 200
# Parameters set away from their start values in both runs: they must reach the unit inside.
PARAMETERS = {"plant": {"hip_height": 0.6}, "tendon-motor": {"tendon_stiffness": 9000.0},
              "babbling-naive": {"seed": 5}, "babbling-natural": {"seed": 11}}
# Input ranges by unit (PWM, excursion, rates, joint kinematics).
RANGES = {"1": (0.0, 255.0), "m": (-0.01, 0.01), "m/s": (-0.05, 0.05), "rad": (-0.5, 0.5),
          "rad/s": (-2.0, 2.0), "rad/s2": (-20.0, 20.0)}


def native_unit(kind: str, maps: dict[str, Path]) -> Unit:
    """The unit the registry builds in this process, as a native System would use it."""
    return UNITS.build(kind, kind.replace("-", "_"), export_arguments(kind, maps))


def inputs_at(unit: Unit, step: int, seed: int = 0) -> dict[str, float]:
    """Input values of one step: a seeded draw per step, held for 10 steps, in each unit's range."""
    rng = np.random.default_rng([seed, step // 10])
    return {v.name: float(rng.uniform(*RANGES.get(v.unit, (-1.0, 1.0)))) for v in unit.inputs()}


def side_by_side(natives: list[Unit], fmus: list[Unit], steps: int, seeds: list[int],
                 parameters: list[dict] | None = None) -> tuple[list[np.ndarray], ...]:
    """Native units and their FMUs (pair k: ``natives[k]``, ``fmus[k]``, set to
    ``parameters[k]``, inputs drawn with ``seeds[k]``) initialised, then stepped in turn, one
    step of each; the FMUs are closed at the end. The output rows after every step: (natives',
    FMUs')."""
    units = natives + fmus
    rows: list[list[list[float]]] = [[] for _ in units]
    try:
        for unit, values in zip(units, (parameters or [{}] * len(natives)) * 2, strict=True):
            for name, value in values.items():
                unit.set(name, value)
            unit.enter_initialization_mode(0.0)
            unit.exit_initialization_mode()
        for i in range(steps):
            for unit, seed, out in zip(units, seeds * 2, rows, strict=True):
                for name, value in inputs_at(unit, i, seed=seed).items():
                    unit.set(name, value)
                unit.do_step(i * H, H)
                out.append([unit.get(v.name) for v in unit.outputs()])
    finally:
        for fmu in fmus:
            fmu.close()
    arrays = [np.array(r) for r in rows]
    return arrays[:len(natives)], arrays[len(natives):]


def run(unit: Unit, steps: int, parameters: dict | None = None, seed: int = 0) -> np.ndarray:
    """Initialise, then step with the seeded inputs: rows of every output, first row initial."""
    for name, value in (parameters or {}).items():
        unit.set(name, value)
    unit.enter_initialization_mode(0.0)
    unit.exit_initialization_mode()
    names = [v.name for v in unit.outputs()]
    rows = [[unit.get(n) for n in names]]
    for i in range(steps):
        for name, value in inputs_at(unit, i, seed).items():
            unit.set(name, value)
        unit.do_step(i * H, H)
        rows.append([unit.get(n) for n in names])
    return np.array(rows)


# -- clean FMUs -------------------------------------------------------------------------------

@pytest.mark.parametrize(("kind", "fmi"), CASES, ids=IDS)
def test_exported_fmu_has_no_fmpy_validation_findings(python_fmus, kind, fmi):
    from fmpy.validation import validate_fmu as fmpy_validate

    assert fmpy_validate(str(python_fmus[kind, fmi])) == []


@pytest.mark.slow
@pytest.mark.parametrize(("kind", "fmi"), CASES, ids=IDS)
def test_exported_fmu_has_no_tendon_cosim_validation_findings(python_fmus, kind, fmi):
    assert [str(f) for f in validate_fmu(python_fmus[kind, fmi])] == []


@pytest.mark.parametrize(("kind", "fmi"), CASES, ids=IDS)
def test_fmu_declares_the_units_variables_dependencies_and_capabilities(python_fmus, map_files,
                                                                       kind, fmi):
    native = native_unit(kind, map_files)
    with load_fmu(python_fmus[kind, fmi], "fmu") as fmu:
        assert [v.name for v in fmu.variables] == [v.name for v in native.variables]
        for mine, theirs in zip(fmu.variables, native.variables, strict=True):
            assert (mine.causality, mine.type, mine.unit, mine.description) == \
                (theirs.causality, theirs.type, theirs.unit, theirs.description), mine.name
            if mine.causality in ("parameter", "input"):
                assert mine.start == native.get(theirs.name), mine.name
            if mine.causality == "output":
                assert set(mine.depends_on) == set(theirs.depends_on), mine.name
        assert fmu.can_get_set_state == native.can_get_set_state
        assert fmu.can_handle_variable_step == native.can_handle_variable_step
        assert fmu.input_rates() == native.input_rates()  # the tendon drive's excursions
        assert bool(native.input_rates()) == (kind in ("tendon-motor", "modelica"))


def test_fmi2_model_structure_lists_dependencies_and_initial_unknowns(python_fmus):
    from fmpy import read_model_description

    md = read_model_description(str(python_fmus["inverse-map", 2]))
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    assert len(md.outputs) == 3 and len(md.initialUnknowns) == 3
    for unknown in md.outputs:
        assert {v.name for v in unknown.dependencies} == inputs
    md = read_model_description(str(python_fmus["plant", 2]))
    assert all(u.dependencies == [] for u in md.outputs)  # states only: no feedthrough
    assert {u.variable.name for u in md.initialUnknowns} == \
        {v.name for v in md.modelVariables if v.causality == "output"}


def test_fmu_description_says_it_needs_python_with_tendon_cosim(python_fmus):
    from fmpy import read_model_description

    for (kind, fmi), path in python_fmus.items():
        text = read_model_description(str(path)).description
        assert "tendon-cosim" in text and "Python" in text and "installed" in text, (kind, fmi)


# -- round trip -------------------------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize(("kind", "fmi"), CASES, ids=IDS)
def test_fmu_reproduces_the_native_unit_bit_identically(python_fmus, map_files, kind, fmi):
    steps = STEPS.get(kind, DEFAULT_STEPS)
    parameters = PARAMETERS.get(kind)
    expected = run(native_unit(kind, map_files), steps, parameters)
    with load_fmu(python_fmus[kind, fmi], "fmu") as fmu:
        got = run(fmu, steps, parameters)
    assert got.shape == expected.shape
    assert np.array_equal(got, expected)
    assert np.ptp(expected, axis=0).max() > 0.0  # outputs actually moved


@pytest.mark.parametrize("fmi", (2, 3))
def test_fmu_reset_runs_again_from_start_values(python_fmus, map_files, fmi):
    with load_fmu(python_fmus["babbling-natural", fmi], "fmu") as fmu:
        first = run(fmu, 100, {"seed": 3})
        fmu.reset()
        again = run(fmu, 100, {"seed": 3})
        fmu.reset()
        default_seed = run(fmu, 100)
    assert np.array_equal(first, again)
    assert np.array_equal(default_seed, run(native_unit("babbling-natural", map_files), 100))
    assert not np.array_equal(first, default_seed)


@pytest.mark.parametrize(("kind", "fmi"), [(k, f) for k in ("plant", "tendon-motor")
                                            for f in (2, 3)])
def test_fmu_state_round_trip_repeats_the_same_steps(python_fmus, kind, fmi):
    with load_fmu(python_fmus[kind, fmi], "fmu") as fmu:
        assert fmu.can_get_set_state
        run(fmu, 10)
        names = [v.name for v in fmu.outputs()]

        def branch() -> np.ndarray:
            rows = []
            for i in range(10, 20):
                for name, value in inputs_at(fmu, i, seed=1).items():
                    fmu.set(name, value)
                fmu.do_step(i * H, H)
                rows.append([fmu.get(n) for n in names])
            return np.array(rows)

        snapshot = fmu.get_state()
        first = branch()
        fmu.set_state(snapshot)
        assert fmu.time == pytest.approx(10 * H)
        second = branch()
    assert np.array_equal(first, second)
    assert np.ptp(first, axis=0).max() > 0.0


# -- isolation --------------------------------------------------------------------------------

@pytest.mark.parametrize("fmi", (2, 3))
def test_instances_of_one_fmu_do_not_share_state(python_fmus, map_files, fmi):
    """Three tendon-motor instances with their own parameters and inputs, stepped interleaved."""
    stiffness = (6000.0, 9000.0, 12000.0)
    natives = [native_unit("tendon-motor", map_files) for _ in stiffness]
    fmus = [load_fmu(python_fmus["tendon-motor", fmi], f"motors{i}") for i in range(3)]
    natives, fmus = side_by_side(natives, fmus, 100, seeds=[0, 1, 2],
                                 parameters=[{"tendon_stiffness": k} for k in stiffness])
    for native, fmu in zip(natives, fmus, strict=True):
        assert np.array_equal(fmu, native)
    assert not np.array_equal(fmus[0], fmus[1])


@pytest.mark.slow
@pytest.mark.parametrize("fmi", (2, 3))
def test_different_python_fmus_in_one_process_do_not_share_state(python_fmus, map_files,
                                                                tmp_path, fmi):
    """Both babbling kinds and two inverse maps (same kind, other weights) loaded together."""
    from controllers.inverse_map import InverseMap, InverseMapUnit

    right = export_python_fmu("inverse-map", fmi, tmp_path / "right.fmu",
                              args={"weights": map_files["r"]})
    pairs = [
        (native_unit("babbling-naive", map_files), python_fmus["babbling-naive", fmi]),
        (native_unit("babbling-natural", map_files), python_fmus["babbling-natural", fmi]),
        (native_unit("inverse-map", map_files), python_fmus["inverse-map", fmi]),
        (InverseMapUnit("map_r", InverseMap.load(map_files["r"])), right),
    ]
    fmus = [load_fmu(path, f"fmu{i}") for i, (_, path) in enumerate(pairs)]
    natives, fmus = side_by_side([n for n, _ in pairs], fmus, 150, seeds=[0] * 4)
    for native, fmu in zip(natives, fmus, strict=True):  # natives and FMUs interleaved
        assert np.array_equal(fmu, native)
    assert not np.array_equal(fmus[2], fmus[3])  # the two inverse maps


# -- errors inside a step ---------------------------------------------------------------------

def drive_to_failure(unit: Unit) -> None:
    """Four good steps, then an excursion that makes the motor state non-finite in step 5."""
    unit.set("substeps", 1)
    unit.enter_initialization_mode(0.0)
    unit.exit_initialization_mode()
    for i in range(6):
        if i == 4:
            unit.set("excursion_l1", -1e306)
            unit.set("excursion_rate_l1", -1e306)
        unit.do_step(i * H, H)


@pytest.mark.parametrize("fmi", (2, 3))
def test_exception_inside_a_step_is_a_step_error_naming_the_unit(python_fmus, map_files, fmi):
    with pytest.raises(StepError, match="non-finite motor state"):
        drive_to_failure(native_unit("tendon-motor", map_files))
    with load_fmu(python_fmus["tendon-motor", fmi], "motors") as fmu:
        with pytest.raises(UnitError) as info:
            drive_to_failure(fmu)
    assert info.value.time == pytest.approx(4 * H)
    assert "non-finite motor state of motor l1" in str(info.value)
    assert "Error" in str(info.value) and "Fatal" not in str(info.value)


_FMPY_FAILURE = textwrap.dedent("""
    import sys
    import numpy as np
    from fmpy import simulate_fmu
    signals = np.array([(0.0, 0.0), (0.019, 0.0), (0.02, -1e306), (1.0, -1e306)],
                       dtype=[("time", float), ("excursion_l1", float)])
    try:
        simulate_fmu(sys.argv[1], stop_time=0.05, output_interval=0.005,
                     start_values={"substeps": 1}, input=signals)
    except Exception as exc:
        print("RAISED", type(exc).__name__, exc)
    else:
        print("NO ERROR")
""")


@pytest.mark.slow
@pytest.mark.parametrize("fmi", (2, 3))
def test_exception_inside_a_step_makes_fmpy_raise_without_hanging(python_fmus, fmi):
    """In a fresh interpreter, so that a hang would show as the timeout; the step fails with
    Error (not Fatal) and the process still exits cleanly."""
    path = str(python_fmus["tendon-motor", fmi])
    done = subprocess.run([sys.executable, "-c", _FMPY_FAILURE, path], capture_output=True,
                          text=True, timeout=120)
    expected = f"RAISED FMICallException fmi{fmi}DoStep failed with status 3 (error)"
    assert expected in done.stdout, done.stdout + done.stderr
    assert done.returncode == 0, done.stderr[-2000:]


# -- fmpy as the importer -----------------------------------------------------------------------

@pytest.mark.parametrize("fmi", (2, 3))
def test_fmpy_simulate_reproduces_the_babbling_unit(python_fmus, map_files, fmi):
    from fmpy import simulate_fmu

    result = simulate_fmu(str(python_fmus["babbling-natural", fmi]), stop_time=1.0,
                          output_interval=H, step_size=H, start_values={"seed": 4})
    native = run(native_unit("babbling-natural", map_files), len(result) - 1, {"seed": 4})
    names = [f"pwm_{leg}{m}" for leg in "lr" for m in (1, 2, 3)]
    got = np.column_stack([result[n] for n in names])
    assert np.array_equal(got, native)


# -- export errors ------------------------------------------------------------------------------

def test_unknown_unit_kind_is_refused_with_the_known_ones(tmp_path):
    with pytest.raises(FMUExportError, match="unknown unit 'walker'.*plant, tendon-motor"):
        export_python_fmu("walker", 2, tmp_path / "w.fmu")
    assert list(tmp_path.iterdir()) == []


def test_inverse_map_without_weights_is_refused(tmp_path):
    with pytest.raises(FMUExportError, match="needs --weights"):
        export_python_fmu("inverse-map", 3, tmp_path / "m.fmu")
    assert list(tmp_path.iterdir()) == []


def test_fmi_version_other_than_2_or_3_is_refused(tmp_path):
    with pytest.raises(FMUExportError, match="--fmi must be 2 or 3"):
        export_python_fmu("plant", 1, tmp_path / "p.fmu")


def test_unreadable_weights_are_refused_and_the_old_fmu_is_kept(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a map")
    out = tmp_path / "m.fmu"
    out.write_bytes(b"previous")
    with pytest.raises(FMUExportError, match="bad.npz"):
        export_python_fmu("inverse-map", 2, out, args={"weights": bad})
    assert out.read_bytes() == b"previous"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.npz", "m.fmu"]


def test_weights_or_params_for_a_unit_that_takes_none_are_refused(tmp_path, map_files):
    with pytest.raises(FMUExportError, match="unit 'plant': .*'weights': no such variable"):
        export_python_fmu("plant", 2, tmp_path / "p.fmu", args={"weights": map_files["l"]})
    with pytest.raises(FMUExportError, match="takes no argument\\(s\\) parameter_file"):
        export_python_fmu("babbling-naive", 2, tmp_path / "b.fmu",
                          args={"parameter_file": tmp_path / "x.toml"})
    with pytest.raises(FMUExportError, match="one weights file per leg"):
        export_python_fmu("tracking", 2, tmp_path / "t.fmu",
                          args={"weights": {"l": map_files["l"]}})
    assert not any(p.suffix == ".fmu" for p in tmp_path.iterdir())
