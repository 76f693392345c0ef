"""The Modelica unit: TendonMotor.mo compiled into a unit runs as the numba tendon-motor unit
(states and outputs over a PWM step and a chirp with a moving excursion), passes the unit
contract, and comes from a system file like any unit."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.master import Master
from cosim.system_file import load_system_file
from fmus.registry import UNITS
from models import PAPER_BIPED
from models.modelica import TENDON_MOTOR_MO
from models.modelica.unit import ModelicaUnit
from tests.models.modelica.drive_runs import numba_run, run
from tests.unit_contract import check_unit_contract


@pytest.mark.parametrize("backend", ["native", "casadi"])
def test_tendon_motor_mo_runs_as_the_numba_unit(backend):
    y_ref, x_ref = numba_run()
    unit = ModelicaUnit("drive", TENDON_MOTOR_MO, "TendonMotor", parameter_file=PAPER_BIPED,
                        backend=backend)
    y, x = run(unit, lambda u: u.states())
    assert unit.substeps_for(0.005) == 50
    assert np.abs(y_ref[:, :6]).max() > 30.0 and (y_ref[:, :6] == 0.0).any()  # taut and slack
    np.testing.assert_allclose(x, x_ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(y, y_ref, rtol=0.0, atol=1e-9)


def test_modelica_unit_passes_the_unit_contract():
    inputs = {"pwm_l1": 80.0, "excursion_l1": 0.002, "excursion_rate_l1": 0.01}
    check_unit_contract(lambda: ModelicaUnit("drive", TENDON_MOTOR_MO, "TendonMotor"), inputs,
                        steps=20, h=0.005)


def test_a_system_file_builds_a_modelica_unit_with_its_parameters(tmp_path):
    (tmp_path / "Drive.mo").write_text(TENDON_MOTOR_MO.read_text())
    system = tmp_path / "drive.toml"
    system.write_text('[system]\nbase_step = 0.005\nstop_time = 0.1\n\n[units.drive]\n'
                      'kind = "modelica"\nfile = "Drive.mo"\nmodel = "TendonMotor"\n\n'
                      '[parameters]\n"drive.tendon_stiffness" = 5000.0\n'
                      '"drive.pwm_l1" = 150.0\n"drive.excursion_rate_l1" = -0.02\n')
    scenario = load_system_file(system, units=UNITS)
    master = Master(scenario.system.build(base_step=0.005))
    rec = master.record(["drive.tension_l1", "drive.current_l1"], every=1)
    master.initialize(0.0)
    master.run(0.1)
    reference = ModelicaUnit("ref", TENDON_MOTOR_MO, "TendonMotor", tendon_stiffness=5000.0,
                             pwm_l1=150.0, excursion_rate_l1=-0.02)
    y, _ = _steps(reference, 20)
    default, _ = _steps(ModelicaUnit("default", TENDON_MOTOR_MO, "TendonMotor", pwm_l1=150.0,
                                     excursion_rate_l1=-0.02), 20)
    assert rec["drive.tension_l1"][-1] > 1.0 and not np.array_equal(default, y)
    np.testing.assert_array_equal(rec["drive.tension_l1"][1:], y)  # the file's stiffness


def _steps(unit: ModelicaUnit, n: int) -> tuple[np.ndarray, None]:
    unit.enter_initialization_mode(0.0)
    unit.exit_initialization_mode()
    out = []
    for k in range(n):
        unit.do_step(k * 0.005, 0.005)
        out.append(unit.get("tension_l1"))
    return np.array(out), None


def test_file_and_model_beside_a_non_kind_unit_are_refused(tmp_path):
    from cosim.errors import SystemFileError

    system = tmp_path / "bad.toml"
    system.write_text('[system]\nbase_step = 0.005\n\n[units.m]\npython = "cosim.examples:Mass"\n'
                      'file = "Drive.mo"\n')
    with pytest.raises(SystemFileError, match=r"\[units.m\] 'file' and 'model' go with 'kind'"):
        load_system_file(system, units=UNITS)
