"""The compiled side of the Exudyn force callback: one RK44 stage per call, called without numba's
argument dispatch.

Exudyn calls the force function of the plant's ``ObjectGenericODE2`` from C++ four times per RK44
step, with q and q_t as Python lists of 12 floats. A numba dispatcher called with tuples types
every element of both tuples on every call (``typeof`` on tuples has no fast path), about 1 us of
the 2.3 us a stage cost in Python. Here the stage function is compiled once for its one signature
and called through that compiled overload's entry point, which only unboxes the arguments.

The first stage of each step moves the friction anchors. The stage counts its calls to find it
(a PreStep function would cost a Python call per step): Exudyn's RK44 evaluates the forces
exactly four times per step, at the step's start state first, and
:meth:`ExudynPhysics.advance` checks the count after every chunk, so a change of that pattern is
an error, not a silent shift of the anchor updates.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, types

from models.biped_forces import (
    N_COORDINATES,
    evaluate_with,
    kernel_cache_dir,
    leg_trig,
    update_anchors_with,
)

# inlines the force law: cached by the hash of both files (see kernel_cache_dir); numba's own
# stamp is this file's, so without this an edit of biped_forces.py would leave the Exudyn
# backend on the old force law
_CACHE_DIR_OUTSIDE = numba.config.CACHE_DIR
numba.config.CACHE_DIR = kernel_cache_dir(__file__)

STAGES_PER_STEP = 4
"""Force evaluations per RK44 step (Exudyn calls the force function once per stage)."""

# layout of the stage work vector: the stage state [q, qd], the number of calls so far and the
# call number that starts the next step (the anchors move there; negative: never)
W_STATE = 0
W_CALLS = 2 * N_COORDINATES
W_NEXT_STEP = W_CALLS + 1
W_SIZE = W_NEXT_STEP + 1

_VECTOR = types.UniTuple(types.float64, N_COORDINATES)
_ARRAY = types.Array(types.float64, 1, "C")


@njit(types.void(_VECTOR, _VECTOR, _ARRAY, _ARRAY), cache=True, error_model="numpy")
def stage(q: tuple, qd: tuple, work: np.ndarray, ctx: np.ndarray) -> None:
    """One integrator stage: copy q, qd (12 each) into ``work``, move the friction anchors if this
    call starts a step (then the next step starts ``STAGES_PER_STEP`` calls later), evaluate the
    forces and diagnostics into ``ctx`` (:func:`biped_forces.evaluate_with`)."""
    for i in range(N_COORDINATES):
        work[W_STATE + i] = q[i]
        work[W_STATE + N_COORDINATES + i] = qd[i]
    trig = leg_trig(work)
    calls = work[W_CALLS]
    work[W_CALLS] = calls + 1.0
    if calls == work[W_NEXT_STEP]:
        work[W_NEXT_STEP] = calls + STAGES_PER_STEP
        update_anchors_with(work, ctx, False, trig)
    evaluate_with(work, ctx, trig)


@njit(types.boolean(_VECTOR, _VECTOR, _ARRAY, _ARRAY), cache=True, error_model="numpy")
def store_state(q: tuple, qd: tuple, q_out: np.ndarray, qd_out: np.ndarray) -> bool:
    """Copy Exudyn's coordinates and velocities (12 each) into the accessor arrays; False if any
    velocity is not finite (one compiled call instead of two slice stores and ``np.isfinite``)."""
    finite = True
    for i in range(N_COORDINATES):
        q_out[i] = q[i]
        v = qd[i]
        qd_out[i] = v
        if not math.isfinite(v):
            finite = False
    return finite


numba.config.CACHE_DIR = _CACHE_DIR_OUTSIDE


def entry_point(dispatcher):
    """The Python-callable entry of a dispatcher's only compiled overload: it unboxes the
    arguments for that signature without typing them first (numba's ``overloads`` mapping)."""
    (signature,) = dispatcher.signatures
    return dispatcher.overloads[signature].entry_point


def stage_call():
    """:func:`stage` without dispatch (see :func:`entry_point`)."""
    return entry_point(stage)


def store_state_call():
    """:func:`store_state` without dispatch."""
    return entry_point(store_state)
