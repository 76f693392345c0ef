"""``kept_interrupts``: a Ctrl-C that a library swallows is raised once the block ends."""

import os
import signal
import threading

import casadi as ca
import numpy as np
import pytest

from cosim.interrupts import kept_interrupts


def swallowing_library() -> None:
    """What CasADi's argument conversion does with an exception raised in Python code it
    calls: catch it and go on."""
    try:
        signal.raise_signal(signal.SIGINT)
    except KeyboardInterrupt:
        pass


def test_a_sigint_a_library_swallowed_is_raised_when_the_block_ends(python_sigint):
    with pytest.raises(KeyboardInterrupt):
        with kept_interrupts():
            swallowing_library()


def test_a_sigterm_a_library_swallowed_reaches_its_python_handler_again(python_sigint):
    calls = []

    def handler(signum, frame):
        calls.append(signum)
        raise KeyboardInterrupt

    before = signal.signal(signal.SIGTERM, handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            with kept_interrupts():
                try:
                    signal.raise_signal(signal.SIGTERM)
                except KeyboardInterrupt:
                    pass
    finally:
        signal.signal(signal.SIGTERM, before)
    assert calls == [signal.SIGTERM, signal.SIGTERM]


def test_an_error_after_a_swallowed_interrupt_gives_way_to_the_interrupt(python_sigint):
    with pytest.raises(KeyboardInterrupt) as caught:
        with kept_interrupts():
            swallowing_library()
            raise RuntimeError("the solver failed, since its callback was interrupted")
    assert isinstance(caught.value.__context__, RuntimeError)


def test_an_error_without_a_signal_passes_through(python_sigint):
    with pytest.raises(ValueError, match="bad input"):
        with kept_interrupts():
            raise ValueError("bad input")


def test_an_interrupt_the_block_raises_itself_is_raised_once(python_sigint):
    calls = []

    def handler(signum, frame):
        calls.append(signum)
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, handler)
    with pytest.raises(KeyboardInterrupt):
        with kept_interrupts():
            signal.raise_signal(signal.SIGINT)
    assert calls == [signal.SIGINT]


def test_the_handlers_are_restored_after_the_block(python_sigint):
    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    with pytest.raises(KeyboardInterrupt):
        with kept_interrupts():
            swallowing_library()
    assert {s: signal.getsignal(s) for s in before} == before


def test_a_block_without_a_signal_returns_its_value_untouched(python_sigint):
    def value():
        with kept_interrupts():
            return 42
    assert value() == 42


def test_an_ignored_sigint_stays_ignored_inside_the_block():
    before = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with kept_interrupts():
            assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
            signal.raise_signal(signal.SIGINT)
    finally:
        signal.signal(signal.SIGINT, before)


def test_nested_blocks_raise_a_swallowed_interrupt_at_the_inner_end(python_sigint):
    reached_outer_body = False
    with pytest.raises(KeyboardInterrupt):
        with kept_interrupts():
            with kept_interrupts():
                swallowing_library()
            reached_outer_body = True
    assert not reached_outer_body


def test_outside_the_main_thread_the_block_only_runs():
    ran = []
    thread = threading.Thread(target=lambda: ran.append(_in_block()))
    thread.start()
    thread.join()
    assert ran == [7]


def _in_block() -> int:
    with kept_interrupts():
        return 7


def casadi_expressions(n: int) -> None:
    """Build CasADi expressions from numpy arguments, whose conversion runs Python code."""
    x = ca.SX.sym("x", 3)
    ones = np.ones(3)
    for _ in range(n):
        ca.sumsqr(x - ones) / (ca.DM(2) * np.float64(3.0) ** 2)


def test_every_sigint_during_casadi_expression_building_raises(python_sigint):
    """Without the block, CasADi's argument conversion swallows about 60 % of them."""
    lost = 0
    for i in range(200):
        timer = threading.Timer(1e-4 * (i % 20), os.kill, (os.getpid(), signal.SIGINT))
        try:
            with kept_interrupts():
                timer.start()
                casadi_expressions(400)
                timer.join()
            lost += 1
        except KeyboardInterrupt:
            timer.join()
    assert lost == 0
