"""The calibration's direct babble: the protocol's babbling run, sample for sample."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.parameters import load_parameters
from experiments.calibration.babble import COLUMNS, babble
from experiments.config import validate_config
from experiments.protocol import run_babbling


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["naive", "natural"])
def test_direct_babble_equals_the_protocols_babbling_run(kind):
    cfg = validate_config({"name": "t", "plant": {"backend": "compiled"},
                           "babbling": {"duration_s": 3.0}}, origin="<test>")
    params = load_parameters(cfg.parameter_path())
    ref = run_babbling(cfg, params, kind, 11, lambda text: None)
    got = babble(cfg, params, kind, 11)
    assert np.array_equal(ref["time"], got["time"])
    for name in COLUMNS:
        assert np.array_equal(ref[f"plant.{name}"], got[f"plant.{name}"]), name


def test_a_changed_parameter_changes_the_babble():
    cfg = validate_config({"name": "t", "plant": {"backend": "compiled"}}, origin="<test>")
    params = load_parameters(cfg.parameter_path())
    a = babble(cfg, params, "natural", 3, duration_s=2.0)
    b = babble(cfg, params.with_values({"gearhead.efficiency": 0.5}), "natural", 3, 2.0)
    assert not np.allclose(a["plant.q_hip_l"], b["plant.q_hip_l"])
