"""Input extrapolation: the polynomial by hand, then the order of accuracy on the split two-mass
system (slope of the final-state error against the macro step, exact solution by expm)."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.algorithms.extrapolation import History
from cosim.errors import CouplingError, SystemDefinitionError
from cosim.master import Master, run
from cosim.system import System
from tests.cosim.algorithms.conftest import NAMES, exact, two_mass
from tests.cosim.mock_units import FunctionUnit, clock

T_END = 2.0
STEPS = (0.02, 0.01, 0.005, 0.0025)


def test_history_polynomial_through_three_points_is_the_quadratic():
    h = History(2)
    for t in (0.0, 0.5, 2.0):  # y = 1 - 2 t + 3 t^2, unevenly spaced
        h.push(t, [1 - 2 * t + 3 * t * t])
    a0, a1, a2 = h.coefficients(1.0)  # about t0 = 1: y = 2 + 4 tau + 3 tau^2
    assert (a0[0], a1[0], a2[0]) == pytest.approx((2.0, 4.0, 3.0), abs=1e-12)
    assert h.predict(3.0)[0] == pytest.approx(1 - 6 + 27, abs=1e-12)


def test_history_keeps_order_plus_one_points_and_replaces_a_repeated_time():
    h = History(1)
    for t, y in ((0.0, 5.0), (1.0, 7.0), (1.0, 8.0), (2.0, 10.0)):
        h.push(t, [y])
    assert h.times == [1.0, 2.0]
    assert h.predict(3.0)[0] == pytest.approx(12.0)


def slope(algorithm: str, order: int, interpolating: bool = True) -> tuple[float, list[float]]:
    errors = []
    for h in STEPS:
        rec = run(two_mass(order, interpolating), T_END, h, algorithm, record=NAMES)
        errors.append(float(np.max(np.abs([rec[n][-1] for n in NAMES] - exact(T_END)))))
    return float(np.polyfit(np.log(STEPS), np.log(errors), 1)[0]), errors


@pytest.mark.parametrize(("order", "low", "high"), [(0, 0.9, 1.1), (1, 1.9, 2.1)])
def test_jacobi_extrapolation_of_order_p_converges_at_order_p_plus_one(order, low, high):
    s, errors = slope("jacobi", order)
    assert low < s < high, (s, errors)


def test_gauss_seidel_quadratic_extrapolation_converges_at_third_order():
    s, errors = slope("gauss-seidel", 2)
    linear, linear_errors = slope("gauss-seidel", 1)
    assert 2.85 < s < 3.15, (s, errors)
    assert 1.85 < linear < 2.15, (linear, linear_errors)
    assert errors[-1] < linear_errors[-1] / 10


def test_held_inputs_get_the_polynomial_mean_over_the_step():
    s = System("ramp")
    s.add_unit(clock("src"))  # y = t
    s.add_unit(FunctionUnit("dst", {"u": 0.0}, {"y": lambda t, u: u["u"]}))
    s.connect("src.y", "dst.u", extrapolation="linear")
    master = Master(s.build(0.1), "jacobi")
    master.initialize()
    master.run(0.3)
    # at t = 0.2 the history is (0.1, 0.1), (0.2, 0.2): the mean of y = t over [0.2, 0.3]
    assert master.value("dst.u") == pytest.approx(0.25, abs=1e-15)


class Carrying(FunctionUnit):
    """Carries its input ``u`` on itself within a step (as the tendon drive its excursions)."""

    def carried_inputs(self) -> frozenset[int]:
        return frozenset({self.vr("u")})


def test_inputs_a_unit_carries_on_itself_get_the_polynomial_value_at_the_step_start():
    s = System("ramp")
    s.add_unit(clock("src"))  # y = t
    s.add_unit(Carrying("dst", {"u": 0.0, "w": 0.0}, {"y": lambda t, u: u["u"]}))
    s.connect("src.y", "dst.u", extrapolation="linear")
    s.connect("src.y", "dst.w", extrapolation="linear")
    master = Master(s.build(0.1), "jacobi")
    master.initialize()
    master.run(0.3)
    # the step [0.2, 0.3]: the carried input gets y(0.2), the other one the mean 0.25
    assert master.value("dst.u") == pytest.approx(0.2, abs=1e-15)
    assert master.value("dst.w") == pytest.approx(0.25, abs=1e-15)


def test_extrapolating_an_integer_connection_is_refused():
    s = System("types")
    s.add_unit(FunctionUnit("src", {}, {"n": lambda t, u: 1}, starts={"n": 0}))
    s.add_unit(FunctionUnit("dst", {"n": 0}, {}))
    with pytest.raises(SystemDefinitionError, match="only Real connections.*Integer"):
        s.connect("src.n", "dst.n", extrapolation=1)


def test_unknown_extrapolation_is_refused_with_the_choices():
    with pytest.raises(SystemDefinitionError, match="'cubic' is not one of zoh, linear, "
                                                    "quadratic"):
        System("s").set_extrapolation("cubic")


def test_a_non_finite_interface_value_is_a_coupling_error_naming_the_connection():
    s = System("blow")
    s.add_unit(FunctionUnit("src", {}, {"y": lambda t, u: 1.0 / (0.3 - t) if t < 0.3
                                        else float("inf")}))
    s.add_unit(FunctionUnit("dst", {"u": 0.0}, {"y": lambda t, u: u["u"]}))
    s.connect("src.y", "dst.u", extrapolation="linear")
    master = Master(s.build(0.1))
    master.initialize()
    with pytest.raises(CouplingError, match=r"src.y -> dst.u gives a non-finite value at "
                                            r"t = 0.3"):
        master.run(1.0)
