"""Every plant-physics backend reproduces the stored reference trace and offers the same
named interface (``models/plant_physics.py``)."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.errors import CapabilityError
from models import PAPER_BIPED_PRIOR, load_biped_parameters
from models.biped import BACKENDS
from models.plant_physics import PlantPhysics, pose_coordinates
from tests.models import reference_trace as trace

REFERENCE = np.load(trace.DATA)


def trace_parameters():
    """The paper set with the actuator terms where they reduce to the trace's law."""
    return load_biped_parameters(PAPER_BIPED_PRIOR).with_values(
        hip_height=trace.HIP_HEIGHT, gear_efficiency=1.0, gear_efficiency_back=1.0,
        gear_coulomb_torque=0.0, decay_mode="brake", hip_damping=0.0, knee_damping=0.0)


@pytest.mark.parametrize("backend", sorted(BACKENDS))
@pytest.mark.parametrize("mode", ["monolithic", "split"])
def test_backend_reproduces_the_stored_reference_trace(backend, mode):
    """0.5 s through ground contact (monolithic: the legs lift the carriage): coordinates
    within 1e-9 m or rad, velocities within 1e-7 (measured when the trace was written: compiled
    2e-15 / 4e-13, Exudyn bit-identical)."""
    split = mode == "split"
    q, qd = trace.play(BACKENDS[backend](trace_parameters(), split=split), split)
    want_q, want_qd = REFERENCE[f"{mode}_q"], REFERENCE[f"{mode}_qd"]
    if not split:
        assert want_q[:, 1].max() > 1e-4  # the feet carried the carriage off its support
    assert np.abs(q - want_q).max() < 1e-9
    assert np.abs(qd - want_qd).max() < 1e-7


def test_backends_are_siblings_behind_one_interface():
    for cls in BACKENDS.values():
        assert issubclass(cls, PlantPhysics)
        assert all(not issubclass(cls, other) for other in BACKENDS.values() if other is not cls)


def test_named_accessors_read_the_pose_they_were_given():
    p = load_biped_parameters(PAPER_BIPED_PRIOR)
    angles = np.array([[0.2, 0.5], [-0.1, 0.3]])
    for cls in BACKENDS.values():
        physics = cls(p)
        physics.set_initial(pose_coordinates(p, angles, carriage_z=0.01))
        assert np.array_equal(physics.joint_angles(), angles)
        assert physics.hip_position() == pytest.approx((0.0, p.hip_height + 0.01))
        assert np.abs(physics.tendon_tensions()).max() < 1e-12  # just taut (rounding only)
        exc = np.concatenate([p.routing @ angles[0], p.routing @ angles[1]])
        np.testing.assert_allclose(physics.excursions(), exc, rtol=1e-15)
        np.testing.assert_allclose(physics.motor_angles(), exc / p.spool_radius, rtol=1e-15)
        foot_z = -p.thigh_length * np.cos(angles[:, 0]) - p.shank_length * np.cos(
            angles[:, 0] - angles[:, 1])
        np.testing.assert_allclose(physics.foot_positions_hip_frame()[:, 1], foot_z, rtol=1e-12)


def test_tree_kinematics_are_refused_by_a_backend_without_them():
    p = load_biped_parameters(PAPER_BIPED_PRIOR)
    with pytest.raises(CapabilityError, match="only in the Exudyn backend"):
        BACKENDS["compiled"](p).tree_foot_position(0)
