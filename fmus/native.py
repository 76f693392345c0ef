"""Native FMUs (compiled C, no Python at run time) of the tendon motors and a trained map.

``export_native(unit, fmi, out, weights)``: ``fmi`` 3 gives an FMI 3.0 Model Exchange FMU built
by CasADi's ``DaeBuilder`` export (:mod:`fmus.casadi_me`), ``fmi`` 2 an FMI 2.0 Co-Simulation
FMU of CasADi-generated C plus a fixed-step RK4 wrapper (:mod:`fmus.c_cosim`).
"""

from __future__ import annotations

from pathlib import Path

from fmus.errors import FMUExportError
from fmus.native_model import NativeModel, inverse_map_model, tendon_motor_model

NATIVE_UNITS: tuple[str, ...] = ("tendon-motor", "inverse-map")


def native_model(unit: str, weights: str | Path | None = None) -> NativeModel:
    """The :class:`NativeModel` of ``unit`` ("tendon-motor", or "inverse-map" with weights)."""
    if unit == "tendon-motor":
        if weights is not None:
            raise FMUExportError("tendon-motor takes no weights")
        return tendon_motor_model()
    if unit == "inverse-map":
        if weights is None:
            raise FMUExportError("inverse-map needs --weights FILE (InverseMap.save)")
        if isinstance(weights, dict):
            raise FMUExportError("inverse-map takes one weights file, not one per leg")
        return inverse_map_model(Path(weights))
    raise FMUExportError(f"no native FMU for unit '{unit}': native units are "
                         f"{', '.join(NATIVE_UNITS)}")


def export_native(unit: str, fmi: int, out: str | Path,
                  weights: str | Path | None = None) -> Path:
    """Write the native FMU of ``unit`` to ``out``: FMI 3.0 ME (``fmi=3``) or 2.0 CS (``2``)."""
    if fmi not in (2, 3):
        raise FMUExportError(f"native FMUs are FMI 2 (Co-Simulation) or 3 (Model Exchange), "
                             f"not {fmi}")
    model = native_model(unit, weights)
    if fmi == 3:
        from fmus.casadi_me import export_me_fmu

        return export_me_fmu(model, out)
    from fmus.c_cosim import export_cosim_fmu

    return export_cosim_fmu(model, out)
