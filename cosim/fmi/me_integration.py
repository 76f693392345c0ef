"""Integration of a Model Exchange model over one communication step, with events.

The model is seen through :class:`MEModel` (FMI's continuous-time interface in a few calls), so
this module knows nothing about FMI versions. Inputs are held constant over the step.

- ``"rk4"``: classical fixed-step Runge-Kutta, ``substeps`` per communication step (order 4).
- ``"scipy"``: adaptive ``scipy.integrate.solve_ivp`` (``method``, ``rtol``, ``atol``) with
  dense output.
State events: an event indicator changing its side of zero ((z > 0) flips) between two accepted
points is located by bisection to ``event_tolerance`` seconds on the integrator's own solution,
then the model handles the event at the first point past the crossing; time events end a
sub-interval exactly at the announced time. Steps the model flags in
``completedIntegratorStep`` are handled as events too. As in CVODE, an indicator left within
a hair of zero by an event is masked until it moves clearly away, so the located point sitting
just past zero does not fire a second, spurious event when the solution leaves it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

Array = np.ndarray


class MEModel(Protocol):
    """The continuous-time view of an ME model that the integrators need."""

    def derivatives(self, t: float, x: Array) -> Array: ...

    def indicators(self, t: float, x: Array) -> Array: ...

    def commit(self, t: float, x: Array) -> bool:
        """Leave the model at (t, x) after an accepted step; True if it asks for an event."""
        ...

    def handle_event(self, t: float) -> tuple[Array, Array, float | None]:
        """Run event mode at ``t``; the new states, indicators and next time event (or None)."""
        ...


@dataclass(frozen=True)
class IntegratorOptions:
    """How an ME FMU is integrated inside its unit (times in s)."""

    method: str = "rk4"  # "rk4" or "scipy"
    substeps: int = 1  # RK4 steps per communication step
    scipy_method: str = "RK45"
    rtol: float = 1e-8
    atol: float = 1e-10
    event_tolerance: float = 1e-10
    max_events_per_step: int = 1000

    def __post_init__(self) -> None:
        if self.method not in ("rk4", "scipy"):
            raise ValueError(f"integrator must be 'rk4' or 'scipy', not {self.method!r}")
        if self.substeps < 1:
            raise ValueError(f"substeps must be >= 1, got {self.substeps}")


@dataclass
class MEState:
    """Where the integration stands: time (s), states, indicators, next time event (s)."""

    t: float
    x: Array
    z: Array
    next_time_event: float | None = None
    events: int = 0  # state/time/step events handled so far
    event_times: list[float] = field(default_factory=list)  # when they were handled (s)
    band: Array | None = None  # per indicator: masked while |z| <= band (0: not masked)
    flipped: Array | None = None  # indicators whose crossing triggered the pending event

    def mask(self) -> Array | None:
        return None if self.band is None else np.abs(self.z) <= self.band


def rk4_step(model: MEModel, t: float, x: Array, h: float) -> Array:
    """One classical Runge-Kutta step of size ``h`` from (t, x)."""
    k1 = model.derivatives(t, x)
    k2 = model.derivatives(t + 0.5 * h, x + 0.5 * h * k1)
    k3 = model.derivatives(t + 0.5 * h, x + 0.5 * h * k2)
    k4 = model.derivatives(t + h, x + h * k3)
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def crossed(z_before: Array, z_after: Array, masked: Array | None = None) -> bool:
    """True if any indicator not ``masked`` changed its side of zero."""
    flipped = (z_before > 0.0) != (z_after > 0.0)
    if masked is not None:
        flipped &= ~masked
    return bool(np.any(flipped))


def locate(t_lo: float, t_hi: float, z_lo: Array, state_at: Callable[[float], Array],
           indicators: Callable[[float, Array], Array], tol: float,
           masked: Array | None = None) -> tuple[float, Array]:
    """Bisect [t_lo, t_hi] (no crossing at t_lo, a crossing at t_hi) down to ``tol``.

    Returns the first bracketing point past the crossing and the state there.
    """
    x_hi = state_at(t_hi)
    while t_hi - t_lo > tol:
        t_mid = 0.5 * (t_lo + t_hi)
        x_mid = state_at(t_mid)
        if crossed(z_lo, indicators(t_mid, x_mid), masked):
            t_hi, x_hi = t_mid, x_mid
        else:
            t_lo = t_mid
    return t_hi, x_hi


def advance(model: MEModel, st: MEState, t_end: float, opts: IntegratorOptions) -> None:
    """Integrate ``st`` to ``t_end``, handling events; ``st`` is updated in place."""
    h_grid = (t_end - st.t) / opts.substeps
    t_start = st.t
    grid = [t_start + (i + 1) * h_grid for i in range(opts.substeps)]
    grid[-1] = t_end
    budget = st.events + opts.max_events_per_step
    for t_target in grid:
        while st.t < t_target:
            if st.events > budget:
                raise RuntimeError(f"more than {opts.max_events_per_step} events in one step "
                                   "(chattering?)")
            stop = t_target
            te = st.next_time_event
            timed = te is not None and st.t < te <= t_target
            if timed:
                stop = te
            if opts.method == "rk4":
                event_at = _rk4_piece(model, st, stop, opts)
            else:
                event_at = _scipy_piece(model, st, stop, opts)
            if event_at is None and timed and st.t >= te:
                event_at = te
            if event_at is not None:
                handle_event(model, st, event_at)


def _accept(model: MEModel, st: MEState, t: float, x: Array, z: Array) -> bool:
    st.t, st.x, st.z = t, x, z
    if st.band is not None:
        st.band = np.where(np.abs(z) > st.band, 0.0, st.band)
        if not st.band.any():
            st.band = None
    return model.commit(t, x)


def _accept_crossing(model: MEModel, st: MEState, t: float, x: Array) -> None:
    """Accept the located point just past a crossing, remembering which indicators flipped."""
    z = model.indicators(t, x)
    st.flipped = (st.z > 0.0) != (z > 0.0)
    _accept(model, st, t, x, z)


def handle_event(model: MEModel, st: MEState, t: float) -> None:
    """Handle an event at ``t``; mask the triggering indicators the event leaves next to zero."""
    z_pre = st.z
    st.x, st.z, st.next_time_event = model.handle_event(t)
    st.t = t
    st.events += 1
    st.event_times.append(t)
    flipped, st.flipped = st.flipped, None
    if st.z.size and flipped is not None:
        band = 10.0 * np.abs(z_pre) + 1e-12
        near = flipped & (np.abs(st.z) <= band)
        st.band = np.where(near, band, 0.0) if near.any() else None


def _rk4_piece(model: MEModel, st: MEState, stop: float, opts: IntegratorOptions) -> float | None:
    """One RK4 step to ``stop``; the event time if an event must be handled, else None."""
    t0, x0, z0, masked = st.t, st.x, st.z, st.mask()
    h = stop - t0
    x1 = rk4_step(model, t0, x0, h)
    if z0.size:
        z1 = model.indicators(stop, x1)
        if crossed(z0, z1, masked):
            te, xe = locate(t0, stop, z0, lambda s: rk4_step(model, t0, x0, s - t0),
                            model.indicators, opts.event_tolerance, masked)
            _accept_crossing(model, st, te, xe)
            return te
    else:
        z1 = z0
    step_event = _accept(model, st, stop, x1, z1)
    return stop if step_event else None


def _scipy_piece(model: MEModel, st: MEState, stop: float, opts: IntegratorOptions) -> float | None:
    """solve_ivp to ``stop``; the event time if an event must be handled, else None."""
    from scipy.integrate import solve_ivp

    t0, x0, z0, masked = st.t, st.x, st.z, st.mask()
    events = [_indicator_fn(model, i) for i in range(z0.size)]
    sol = solve_ivp(model.derivatives, (t0, stop), x0, method=opts.scipy_method, rtol=opts.rtol,
                    atol=opts.atol, dense_output=True, events=events or None)
    if sol.status < 0:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    x1 = sol.y[:, -1].copy()
    if z0.size:
        roots = [float(te[0]) for te in sol.t_events if len(te)]
        z1 = model.indicators(stop, x1)
        if roots or crossed(z0, z1, masked):
            t_hi = _first_crossed_point(model, sol.sol, t0, stop, z0, min(roots, default=stop),
                                        opts.event_tolerance, masked)
            if t_hi is not None:
                te, xe = locate(t0, t_hi, z0, lambda s: np.asarray(sol.sol(s), dtype=float),
                                model.indicators, opts.event_tolerance, masked)
                _accept_crossing(model, st, te, xe)
                return te
    else:
        z1 = z0
    step_event = _accept(model, st, stop, x1, z1)
    return stop if step_event else None


def _first_crossed_point(model: MEModel, dense: Callable[[float], Array], t0: float, stop: float,
                         z0: Array, root: float, tol: float,
                         masked: Array | None) -> float | None:
    """A time in (t0, stop] at which an indicator has crossed, searched outward from ``root``."""
    offset = tol
    t = root
    while True:
        t = min(t, stop)
        x = np.asarray(dense(t), dtype=float)
        if t > t0 and crossed(z0, model.indicators(t, x), masked):
            return t
        if t >= stop:
            return None
        t = root + offset
        offset *= 2.0


def _indicator_fn(model: MEModel, i: int) -> Callable[[float, Array], float]:
    def fn(t: float, x: Array) -> float:
        return float(model.indicators(t, x)[i])
    return fn
