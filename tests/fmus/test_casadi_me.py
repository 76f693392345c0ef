"""FMI 3.0 Model Exchange FMUs through CasADi's export: legal calls succeed on the compiled C."""

from __future__ import annotations

import ctypes
from pathlib import Path

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Model

from fmus.casadi_me import export_me_fmu
from fmus.native_model import tendon_motor_model


@pytest.fixture(scope="module")
def tendon_motor_me(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The tendon-motor unit as a native FMI 3.0 ME FMU (no zero crossings in its equations)."""
    return export_me_fmu(tendon_motor_model(), tmp_path_factory.mktemp("me") / "tm.fmu")


def test_get_event_indicators_with_zero_indicators_returns_ok(tendon_motor_me, tmp_path):
    md = read_model_description(str(tendon_motor_me))
    assert md.numberOfEventIndicators == 0
    folder = extract(str(tendon_motor_me), unzipdir=str(tmp_path / "x"))
    fmu = FMU3Model(guid=md.guid, unzipDirectory=folder,
                    modelIdentifier=md.modelExchange.modelIdentifier, instanceName="ev")
    fmu.instantiate()
    try:
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.enterContinuousTimeMode()
        # fmpy raises FMICallException for any status worse than fmi3Warning
        assert fmu.getEventIndicators((ctypes.c_double * 1)(), 0) == 0  # fmi3OK
        fmu.terminate()
    finally:
        fmu.freeInstance()
