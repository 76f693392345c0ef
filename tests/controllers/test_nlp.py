import os
import signal
import threading

import casadi as ca
import pytest

from controllers.nlp import solve


def slow_solver() -> ca.Function:
    """A real ipopt problem (a 2000-variable Rosenbrock chain from -1.2) that takes about
    3000 iterations, seconds."""
    x = ca.MX.sym("x", 2000)
    f = ca.sumsqr(1 - x[:-1]) + 100 * ca.sumsqr(x[1:] - x[:-1] ** 2)
    return ca.nlpsol("slow", "ipopt", {"x": x, "f": f}, {
        "print_time": False, "ipopt": {"print_level": 0, "sb": "yes", "tol": 1e-12},
    })


@pytest.mark.parametrize("delay_s", [0.02, 0.1, 0.25, 0.5])
def test_a_sigint_during_the_solve_raises_keyboard_interrupt_instead_of_being_swallowed(
        delay_s, python_sigint):
    """Wherever in ipopt's callbacks the signal lands (the delays hit different ones)."""
    solver = slow_solver()
    timer = threading.Timer(delay_s, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            solve(solver, x0=-1.2)
    finally:
        timer.cancel()


def test_the_signal_handlers_are_restored_after_the_solve():
    before = signal.getsignal(signal.SIGINT)
    x = ca.MX.sym("x", 2)
    solve(ca.nlpsol("small", "ipopt", {"x": x, "f": ca.sumsqr(x - 1)},
                    {"print_time": False, "ipopt": {"print_level": 0, "sb": "yes"}}), x0=0)
    assert signal.getsignal(signal.SIGINT) is before


def test_an_uninterrupted_solve_returns_the_result_and_ipopts_status():
    x = ca.MX.sym("x", 2)
    solver = ca.nlpsol("small", "ipopt", {"x": x, "f": ca.sumsqr(x - 1)},
                       {"print_time": False, "ipopt": {"print_level": 0, "sb": "yes"}})
    result, status = solve(solver, x0=0)
    assert status == "Solve_Succeeded"
    assert float(ca.norm_2(result["x"] - 1)) < 1e-8
