"""Input extrapolation: a connection's values over a step, from the source's past points.

Each extrapolated transfer keeps the source's values at its last ``order + 1`` communication
points and the polynomial through them, ``p(t0 + tau) = a0 + a1 tau + a2 tau^2`` about the start
``t0`` of the target's step ``[t0, t0 + h]``:
- a target that can interpolate inputs (``canInterpolateInputs``) receives ``p(t0)`` and the
  derivatives ``p'(t0) = a1`` and ``p''(t0) = 2 a2`` (FMI 2 ``fmi2SetRealInputDerivatives``),
  so its inputs follow the polynomial within the step: a coupling error of order ``order + 1``;
- any other target holds one value over the step, the polynomial's mean
  ``a0 + a1 h / 2 + a2 h^2 / 3``: a held value cannot do better than second order, which linear
  extrapolation already reaches;
- an input the target carries on itself with a paired rate input
  (:meth:`~cosim.unit.Unit.carried_inputs`, the tendon drive's excursions) receives ``p(t0)``:
  the mean would start the unit's own ramp half a step ahead, an offset of ``rate * h / 2`` that
  makes the coupling first order whatever the extrapolation.
Order 0 is the zero-order hold: the last value, as the fixed-step schemes move it.

The same history gives the coupling error estimate of an adaptive step: when the source reaches
a new communication point, the polynomial through the earlier points is evaluated there and
compared with the value actually obtained (:class:`ErrorGauge`), weighted by
``atol + rtol * max(|y|, |y_peak|)`` with ``y_peak`` the largest magnitude the value has had in
the run: ``rtol`` is a fraction of the signal's own size whatever its unit (PWM counts, N, m),
so one tolerance serves interface values of very different scales.
A non-finite value is a :class:`~cosim.errors.CouplingError` naming the connection and time, so
an unstable coupling is detected instead of passed on.
"""

from __future__ import annotations

import math
from typing import Any

from cosim.errors import CouplingError
from cosim.transfer import Transfer
from cosim.unit import Unit


class ErrorGauge:
    """The worst weighted coupling error seen since :meth:`reset` and where it was seen."""

    def __init__(self, rtol: float, atol: float) -> None:
        self.rtol = rtol
        self.atol = atol
        self.reset()

    def reset(self) -> None:
        self.worst = 0.0
        self.where = ""
        self.at = 0.0

    def add(self, predicted: list[float], actual: list[float], peak: list[float],
            labels: list[str], t: float) -> None:
        """Weigh the misses of ``predicted`` against ``actual`` (one label per value) at ``t``;
        ``peak`` is each value's largest magnitude so far."""
        atol, rtol, worst, where = self.atol, self.rtol, self.worst, -1
        for i, (p, a, m) in enumerate(zip(predicted, actual, peak, strict=True)):
            error = abs(p - a) / (atol + rtol * m)
            if error > worst:
                worst, where = error, i
        if where >= 0:
            self.worst, self.where, self.at = worst, labels[where], t


class History:
    """The last ``order + 1`` communication points (time s, values) of one source."""

    def __init__(self, order: int) -> None:
        self.order = order
        self.times: list[float] = []
        self.values: list[list[float]] = []

    def push(self, t: float, y: list[float]) -> None:
        """Add the point at ``t``; a second point at the same time replaces the first."""
        if self.times and t == self.times[-1]:
            self.values[-1] = y
            return
        self.times.append(t)
        self.values.append(y)
        if len(self.times) > self.order + 1:
            del self.times[0], self.values[0]

    def coefficients(self, t0: float) -> tuple[list[float], list[float], list[float]]:
        """(a0, a1, a2) of the polynomial through the points, in powers of ``t - t0``."""
        taus = [t - t0 for t in self.times]
        ys = self.values
        zero = [0.0] * len(ys[-1])
        if len(ys) == 1:
            return ys[0], zero, zero
        g = 1.0 / (taus[-1] - taus[-2])
        d1 = [(b - a) * g for a, b in zip(ys[-2], ys[-1], strict=True)]
        if len(ys) == 2:
            return [b - d * taus[-1] for b, d in zip(ys[-1], d1, strict=True)], d1, zero
        (t_0, t_1, t_2), (y0, y1, _) = taus, ys
        g0, g2 = 1.0 / (t_1 - t_0), 1.0 / (t_2 - t_0)
        first = [(b - a) * g0 for a, b in zip(y0, y1, strict=True)]
        a2 = [(d - f) * g2 for d, f in zip(d1, first, strict=True)]
        a0 = [a - f * t_0 + c * t_0 * t_1 for a, f, c in zip(y0, first, a2, strict=True)]
        a1 = [f - c * (t_0 + t_1) for f, c in zip(first, a2, strict=True)]
        return a0, a1, a2

    def predict(self, t: float) -> list[float]:
        """The polynomial's value at ``t``."""
        if len(self.values) == 1:
            return self.values[0]
        return self.coefficients(t)[0]

    def snapshot(self) -> tuple[list[float], list[list[float]]]:
        return list(self.times), list(self.values)

    def restore(self, saved: tuple[list[float], list[list[float]]]) -> None:
        self.times, self.values = list(saved[0]), list(saved[1])


class ExtrapolatedTransfer:
    """A Real :class:`~cosim.transfer.Transfer` moved through its source's extrapolation."""

    def __init__(self, transfer: Transfer, source: Unit, target: Unit, labels: list[str],
                 gauge: ErrorGauge | None) -> None:
        self.transfer = transfer
        self.source_unit = transfer.source_unit
        self.target_unit = transfer.target_unit
        self.order = transfer.order
        self.source = source
        self.labels = labels
        self.gauge = gauge
        self.history = History(transfer.order)
        self.peak = [0.0] * len(transfer.source_vrs)
        self.derivatives = target.can_interpolate_inputs and transfer.order > 0
        carried = target.carried_inputs()
        self.held_mean = [vr not in carried for vr in transfer.target_vrs]
        self.all_mean = all(self.held_mean)
        self.refresh = False  # read again once the inputs at the start of a step are written
        self._set_derivatives = target.set_real_input_derivatives

    def start(self, t: float) -> None:
        """A run begins at ``t`` (s): the history is the source's initial values only."""
        self.history = History(self.order)
        self.peak = [0.0] * len(self.transfer.source_vrs)
        self.read(t)

    def read(self, t: float) -> None:
        """Take the source's values at its communication point ``t`` (s)."""
        tr = self.transfer
        y = [float(v) for v in tr.get(tr.source_vrs)]
        if not all(map(math.isfinite, y)):
            bad = self.labels[[math.isfinite(v) for v in y].index(False)]
            raise CouplingError(f"the coupling went unstable: connection {bad} gives a "
                                f"non-finite value at t = {t:.9g} s")
        history = self.history
        if self.gauge is not None:
            self.peak = [max(m, abs(v)) for m, v in zip(self.peak, y, strict=True)]
            if history.times and t > history.times[-1]:
                self.gauge.add(history.predict(t), y, self.peak, self.labels, t)
        history.push(t, y)

    def reread(self, t: float) -> None:
        """Replace the point at ``t`` (s) by the source's values now (no error is measured)."""
        tr = self.transfer
        self.history.push(t, [float(v) for v in tr.get(tr.source_vrs)])

    def read_latest(self) -> None:
        """Take the source's values at its current communication point."""
        self.read(self.source.time)

    def write(self, t: float, h: float) -> None:
        """Set the target's inputs for its step ``[t, t + h]`` (s)."""
        tr = self.transfer
        history = self.history
        if self.order == 0 or len(history.values) == 1:
            tr.set(tr.target_vrs, history.values[-1])
            return
        a0, a1, a2 = history.coefficients(t)
        if self.derivatives:
            tr.set(tr.target_vrs, a0)
            self._set_derivatives(tr.target_vrs, 1, a1)
            if self.order == 2:
                self._set_derivatives(tr.target_vrs, 2, [2.0 * c for c in a2])
            return
        half, third = 0.5 * h, h * h / 3.0
        if self.all_mean:
            tr.set(tr.target_vrs, [a + half * b + third * c for a, b, c in zip(a0, a1, a2,
                                                                               strict=True)])
            return
        tr.set(tr.target_vrs, [a + half * b + third * c if mean else a
                               for a, b, c, mean in zip(a0, a1, a2, self.held_mean,
                                                        strict=True)])

    def snapshot(self) -> Any:
        return self.history.snapshot(), self.peak

    def restore(self, saved: Any) -> None:
        self.history.restore(saved[0])
        self.peak = saved[1]
