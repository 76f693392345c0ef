"""Calling a CasADi NLP solver so that an interrupt (Ctrl-C, or SIGTERM turned into
KeyboardInterrupt by the CLI) is not lost.

CasADi runs Python's signal handlers from inside ipopt's iterations and catches the exception
they raise: the solve then returns early with status ``NonIpopt_Exception_Thrown`` (or
``User_Requested_Stop``) and the interrupt is gone, so a batch told to stop would go on with an
unconverged design. Our NLPs have no Python callbacks, so such a status can only come from a
signal handler; :func:`solve` raises the interrupt again.
"""

from __future__ import annotations

from typing import Any

import casadi as ca

INTERRUPTED = ("NonIpopt_Exception_Thrown", "User_Requested_Stop")
"""ipopt statuses that mean an exception from a signal handler stopped the solve."""


def solve(solver: ca.Function, **args: Any) -> tuple[dict[str, ca.DM], str]:
    """Run ``solver(**args)``; returns its result and ipopt's status, and raises
    KeyboardInterrupt if a signal handler stopped it."""
    result = solver(**args)
    status = str(solver.stats()["return_status"])
    if status in INTERRUPTED:
        raise KeyboardInterrupt(f"ipopt stopped by an interrupt ({status})")
    return result, status
