"""The one contract every unit must pass, native or FMU.

``check_unit_contract(make_unit, inputs, steps, step_size)`` checks lifecycle order, declared
variables, finite outputs, determinism across two fresh instances and across reset, determinism
per seed (a unit with a ``seed`` parameter: the same seed repeats its run, another seed changes
it) and (where the unit declares it) the get/set state round trip.
``tests/fmus/test_registry.py`` runs it on every registered unit kind, native and as FMUs.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import pytest

from cosim.errors import CapabilityError, LifecycleError
from cosim.unit import Unit


def _drive(unit: Unit, inputs: Mapping[str, float], steps: int, h: float) -> list[list[float]]:
    out_vrs = [v.value_reference for v in unit.outputs() if v.type == "Real"]
    rows = []
    for k in range(steps):
        for name, value in inputs.items():
            unit.set(name, value)
        unit.do_step(k * h, h)
        rows.append(unit.get_real(out_vrs))
    return rows


def _start(unit: Unit, seed: int | None = None) -> None:
    if seed is not None:
        unit.set("seed", seed)
    unit.enter_initialization_mode(0.0)
    unit.exit_initialization_mode()


def _seeded_run(make_unit: Callable[[], Unit], inputs: Mapping[str, float], steps: int, h: float,
                seed: int) -> list[list[float]]:
    unit = make_unit()
    _start(unit, seed)
    rows = _drive(unit, inputs, steps, h)
    unit.terminate()
    unit.close()
    return rows


def check_unit_contract(
    make_unit: Callable[[], Unit], inputs: Mapping[str, float], steps: int = 20, h: float = 0.005
) -> None:
    """Assert the unit contract on units built by ``make_unit``; raises AssertionError if broken."""
    unit = make_unit()
    names = [v.name for v in unit.variables]
    assert len(names) == len(set(names)), "variable names must be unique"
    vrs = [v.value_reference for v in unit.variables]
    assert len(vrs) == len(set(vrs)), "value references must be unique"
    assert unit.outputs(), "a unit declares at least one output"
    for var in unit.outputs():
        if var.depends_on is not None:
            unknown = set(var.depends_on) - {i.name for i in unit.inputs()}
            assert not unknown, f"{var.name} depends on undeclared inputs {unknown}"

    with pytest.raises(LifecycleError):
        unit.do_step(0.0, h)
    _start(unit)
    with pytest.raises(LifecycleError):
        unit.enter_initialization_mode(0.0)
    first = _drive(unit, inputs, steps, h)
    assert all(math.isfinite(x) for row in first for x in row), "outputs must be finite"

    other = make_unit()
    _start(other)
    assert _drive(other, inputs, steps, h) == first, "two fresh instances must agree bit for bit"
    other.terminate()
    other.close()

    unit.reset()
    _start(unit)
    assert _drive(unit, inputs, steps, h) == first, "reset must give the same run again"

    if unit.has_variable("seed"):
        seeded = _seeded_run(make_unit, inputs, steps, h, seed=7)
        assert _seeded_run(make_unit, inputs, steps, h, seed=7) == seeded, \
            "the same seed must give the same run"
        assert _seeded_run(make_unit, inputs, steps, h, seed=8) != seeded, \
            "another seed must give another run"

    if unit.can_get_set_state:
        snapshot = unit.get_state()
        ahead = _drive(unit, inputs, steps, h)
        unit.set_state(snapshot)
        assert _drive(unit, inputs, steps, h) == ahead, "set_state must restore the run exactly"
    else:
        with pytest.raises(CapabilityError):
            unit.get_state()
    unit.terminate()
    with pytest.raises(LifecycleError):
        unit.do_step(0.0, h)
    unit.close()
