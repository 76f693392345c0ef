"""A unit whose outputs follow its latest inputs between steps, and whose rate-paired inputs
are carried on from the time they were last set (the tendon drive's excursions).

Setting any input marks the outputs stale; reading recomputes them once (``_refresh_outputs``).
Setting one of ``_aged_vrs`` restarts ``_input_age`` (s), the time the unit's extrapolation of
those inputs has run; the step advances it. Restoring a state marks the outputs stale too.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from cosim.unit import PythonUnit


class InputFollowingUnit(PythonUnit):
    """Base of the drive units: the numba tendon-motor unit and the Modelica unit."""

    _aged_vrs: frozenset[int] | set[int] = frozenset()

    def _refresh_outputs(self) -> None:
        raise NotImplementedError

    def set_real(self, vrs: Sequence[int], values: Sequence[float]) -> None:
        super().set_real(vrs, values)
        if any(self._by_vr[vr].causality == "input" for vr in vrs):
            self._dirty = True
        if self._aged_vrs.intersection(vrs):
            self._input_age = 0.0

    def get_real(self, vrs: Sequence[int]) -> list[float]:
        if hasattr(self, "_p"):  # parameters are packed at initialisation
            self._refresh_outputs()
        return super().get_real(vrs)

    def _set_state(self, state: Any) -> None:
        super()._set_state(state)
        self._dirty = True
