"""Calling a CasADi NLP solver so that an interrupt (Ctrl-C, or SIGTERM turned into
KeyboardInterrupt by the CLI) is not lost.

CasADi runs Python's signal handlers from inside ipopt's callbacks and catches the exception
they raise: depending on the callback, ipopt then stops early or takes it for a failed function
evaluation and goes on iterating, and either way the interrupt is gone, so a batch told to stop
would go on. :func:`solve` notes every SIGINT and SIGTERM whose handler is a Python function while
the solver runs, and calls that handler again once the solver has returned (for the default
SIGINT handler and the CLI's, that raises KeyboardInterrupt).
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable
from typing import Any

import casadi as ca

SIGNALS = (signal.SIGINT, signal.SIGTERM)


def solve(solver: ca.Function, **args: Any) -> tuple[dict[str, ca.DM], str]:
    """Run ``solver(**args)``; returns its result and ipopt's status. A signal that arrived
    during the solve is handled again after it, so its KeyboardInterrupt reaches the caller."""
    if threading.current_thread() is not threading.main_thread():
        result = solver(**args)  # signal handlers run in the main thread, never in CasADi's
        return result, str(solver.stats()["return_status"])
    caught: list[tuple[int, Callable[..., Any]]] = []
    previous = {s: signal.getsignal(s) for s in SIGNALS}
    for s, handler in previous.items():
        if callable(handler):
            signal.signal(s, _noting(handler, caught))
    try:
        result = solver(**args)
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    for signum, handler in caught[:1]:
        handler(signum, None)
    return result, str(solver.stats()["return_status"])


def _noting(handler: Callable[..., Any], caught: list) -> Callable[[int, Any], None]:
    """A handler that records the signal, then calls ``handler`` (whose exception CasADi may
    swallow)."""
    def note(signum: int, frame: Any) -> None:
        caught.append((signum, handler))
        handler(signum, frame)
    return note
