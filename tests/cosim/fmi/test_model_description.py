"""modelDescription.xml -> unit-contract Variable records and capability flags (FMI 2.0 / 3.0)."""

from __future__ import annotations

from pathlib import Path

import pytest

from cosim.errors import FMUError
from cosim.fmi.model_description import read_description
from tests.fmu_builders import build_pythonfmu, rewrite_model_description


def test_fmi2_variables_carry_causality_variability_type_start(gain_fmu2: Path) -> None:
    desc = read_description(gain_fmu2)
    assert desc.fmi_version == "2.0" and desc.kinds == ("CS",)
    u, k, y = (desc.variable(n) for n in ("u", "k", "y"))
    assert (u.causality, u.variability, u.type, u.start) == ("input", "continuous", "Real", 0.0)
    assert (k.causality, k.variability, k.start) == ("parameter", "tunable", 2.0)
    assert (y.causality, y.type) == ("output", "Real")
    assert desc.variable("u").value_reference == 0  # FMI references kept when unique


def test_declared_output_dependencies_become_depends_on(gain_fmu2: Path, msd_fmu3: Path) -> None:
    assert read_description(gain_fmu2).variable("y").depends_on == ("u",)
    msd = read_description(msd_fmu3)
    assert msd.variable("x").depends_on == () and msd.variable("v").depends_on == ()


def test_undeclared_dependencies_mean_every_input(tmp_path: Path) -> None:
    fmu = build_pythonfmu(tmp_path, "Gain", 2, name="GainUndeclared2")
    assert read_description(fmu).variable("y").depends_on is None


def test_fmi3_types_map_onto_the_contract_types(counter_fmu3: Path) -> None:
    desc = read_description(counter_fmu3)
    n = desc.variable("n")
    assert n.type == "Integer" and desc.fmi_type[n.value_reference] == "Int32"
    assert desc.variable("flag").type == "Boolean" and desc.variable("flag").start is False
    assert desc.variable("doubled").depends_on == ("n",)
    assert desc.variable("steps").variability == "discrete"


def test_fmi3_independent_time_is_skipped_not_a_variable(gain_fmu3: Path) -> None:
    desc = read_description(gain_fmu3)
    assert "time (independent variable)" in desc.skipped
    with pytest.raises(FMUError, match="no variable 'time'"):
        desc.variable("time")


def test_capability_flags_are_read_per_interface(gain_fmu2: Path, gain_fmu3: Path,
                                                 msd_state_fmu2: Path, msd_state_fmu3: Path,
                                                 msd_me_fmu: Path) -> None:
    cs2 = read_description(gain_fmu2).capabilities("CS")
    assert not cs2.can_get_set_state and cs2.can_handle_variable_step and cs2.needs_execution_tool
    assert read_description(msd_state_fmu2).capabilities("CS").can_get_set_state
    assert read_description(msd_state_fmu3).capabilities("CS").can_get_set_state
    # pythonfmu3 declares canHandleVariableCommunicationStepSize="false"
    assert not read_description(gain_fmu3).capabilities("CS").can_handle_variable_step
    me = read_description(msd_me_fmu)
    assert me.kinds == ("ME",) and me.number_of_states == 2
    assert me.capabilities("ME").provides_directional_derivatives  # FMI 3 attribute name
    with pytest.raises(FMUError, match="no CS interface"):
        me.capabilities("CS")


def test_model_exchange_event_indicators_are_counted(ball_me_fmu: Path) -> None:
    desc = read_description(ball_me_fmu)
    assert desc.number_of_event_indicators == 1
    assert desc.variable("h").depends_on == ()  # depends on its own state, on no input


def test_clashing_value_references_are_renumbered(tmp_path: Path) -> None:
    """FMI 2 references are unique per type only: a clash makes the unit number by position."""
    fmu = build_pythonfmu(tmp_path, "Counter", 2, name="CounterClash2")

    def clash(xml: str) -> str:  # give Boolean 'flag' the Integer 'n' reference 0
        return xml.replace('name="flag" valueReference="1"', 'name="flag" valueReference="0"')

    rewrite_model_description(fmu, clash)
    desc = read_description(fmu)
    flag, n = desc.variable("flag"), desc.variable("n")
    assert flag.value_reference != n.value_reference
    assert desc.fmi_vr[flag.value_reference] == desc.fmi_vr[n.value_reference] == 0


def test_fmi2_per_type_value_references_get_unit_references(switch_me_fmu2: Path) -> None:
    desc = read_description(switch_me_fmu2)
    x, crossings, switched = (desc.variable(n) for n in ("x", "crossings", "switched"))
    assert len({x.value_reference, crossings.value_reference, switched.value_reference}) == 3
    assert desc.fmi_vr[x.value_reference] == desc.fmi_vr[crossings.value_reference] == 0
    assert (x.unit, x.start, crossings.type, switched.type) == ("m", 0.0, "Integer", "Boolean")
    assert desc.capabilities("ME").can_get_set_state and desc.number_of_event_indicators == 1
