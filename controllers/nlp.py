"""Calling a CasADi NLP solver so that an interrupt (Ctrl-C, or SIGTERM turned into
KeyboardInterrupt by the CLI) is not lost.

CasADi runs Python's signal handlers from inside ipopt's callbacks and catches the exception
they raise: depending on the callback, ipopt then stops early or takes it for a failed function
evaluation and goes on iterating. :func:`solve` runs the solver under
:func:`cosim.interrupts.kept_interrupts`, so the interrupt reaches the caller once the solver
returns.
"""

from __future__ import annotations

from typing import Any

import casadi as ca

from cosim.interrupts import kept_interrupts


def solve(solver: ca.Function, **args: Any) -> tuple[dict[str, ca.DM], str]:
    """Run ``solver(**args)``; returns its result and ipopt's status. A signal that arrived
    during the solve is handled again after it, so its KeyboardInterrupt reaches the caller."""
    with kept_interrupts():
        result = solver(**args)
    return result, str(solver.stats()["return_status"])
