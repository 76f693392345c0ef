"""The force law's smoothness at onset and the integration order it buys.

A fixed-step RK44 keeps its order only where the right-hand side is continuous in the state: a
force that jumps when a joint enters its stop costs O(h) once per entry, and the babbling enters
the stops many times a second. These tests pin down the Hunt-Crossley joint stop (torque
continuous at entry) and that the error in the air then falls faster than first order in h,
and that the compiled backend never runs a stale cached copy of the force law.
"""

from __future__ import annotations

import numba
import numpy as np
import pytest

from models import PAPER_BIPED_PRIOR, load_biped_parameters
from models.biped_forces import _stop_torque, kernel_cache_dir
from tests.models.force_law_edit import probe_around_an_edit
from tests.models.plant_runs import drive, random_pwm, started

P = load_biped_parameters(PAPER_BIPED_PRIOR)
ANGLES = ["q_hip_l", "q_knee_l", "q_hip_r", "q_knee_r"]


def test_joint_stop_torque_matches_hunt_crossley_by_hand():
    k, a = P.limit_stiffness, P.limit_dissipation
    p, dp = 0.02, 0.5  # 0.02 rad beyond knee_max, moving further in at 0.5 rad/s
    assert _stop_torque(P.knee_max + p, dp, P.knee_min, P.knee_max, k, a) == pytest.approx(
        -k * p * (1.0 + a * dp), rel=1e-12)
    assert _stop_torque(P.knee_min - p, -dp, P.knee_min, P.knee_max, k, a) == pytest.approx(
        k * p * (1.0 + a * dp), rel=1e-12)
    # leaving the stop fast enough, the damping would pull: the stop only pushes
    assert _stop_torque(P.knee_max + p, -2.0 / a, P.knee_min, P.knee_max, k, a) == 0.0
    assert _stop_torque(0.5 * (P.knee_min + P.knee_max), 5.0, P.knee_min, P.knee_max, k, a) == 0.0


@pytest.mark.parametrize("rate", [0.5, 5.0, 50.0])
def test_joint_stop_torque_is_continuous_at_entry(rate):
    """Regression: k p + d dq jumped by d dq (0.5 N m at 5 rad/s) the moment a joint entered
    its stop; the torque must vanish with the penetration whatever the entry speed."""
    k, a = P.limit_stiffness, P.limit_dissipation
    for p in (1e-6, 1e-9):
        hi = _stop_torque(P.hip_max + p, rate, P.hip_min, P.hip_max, k, a)
        lo = _stop_torque(P.hip_min - p, -rate, P.hip_min, P.hip_max, k, a)
        assert abs(hi) <= 2.0 * k * p * (1.0 + a * rate)
        assert abs(lo) <= 2.0 * k * p * (1.0 + a * rate)


def _air_run(internal_step: float, pwm: np.ndarray) -> np.ndarray:
    plant = started(backend="compiled", internal_step=internal_step, hip_height=0.60,
                    start_q_knee_l=0.3, start_q_knee_r=0.3)
    out = drive(plant, pwm, ANGLES)
    return np.column_stack([out[a] for a in ANGLES])


def test_error_in_the_air_falls_faster_than_first_order_in_the_step():
    """Against a common reference at 0.02 ms, halving the RK44 step from 1 ms to 0.5 ms over 3 s
    of babbling in the air must cut the largest joint-angle error by more than 2^1.5 (it was
    2^1.1 with the Kelvin-Voigt stop, 2^2.2 with the Hunt-Crossley one)."""
    # seed 3: this schedule drives three joints into their stops at PWM 255 = 8.5 V
    pwm = random_pwm(np.random.default_rng(3), 3.0, hold=0.77)
    reference = _air_run(0.00002, pwm)
    limits = np.array([[P.hip_min, P.hip_max], [P.knee_min, P.knee_max]] * 2)
    beyond = (reference < limits[:, 0]) | (reference > limits[:, 1])
    assert beyond.any(axis=0).sum() >= 2  # the babbling really drives joints into their stops
    e1 = np.abs(_air_run(0.001, pwm) - reference).max()
    e05 = np.abs(_air_run(0.0005, pwm) - reference).max()
    print(f"air error vs 0.02 ms: {e1:.2e} rad at 1 ms, {e05:.2e} rad at 0.5 ms, "
          f"order {np.log2(e1 / e05):.2f}")
    assert e05 < 2.0 ** -1.5 * e1
    assert e05 < 1e-4  # was 3e-4 against step/10 with the Kelvin-Voigt stop


_PROBE = """
import numpy as np
from models import PAPER_BIPED_PRIOR, load_biped_parameters
from models.compiled_physics import accelerations, pack_inertia
from models.biped_forces import C_FORCES, make_context
p = load_biped_parameters(PAPER_BIPED_PRIOR)
y = np.zeros(24)
y[3] = p.knee_max + 0.02  # left knee 0.02 rad into its stop, at rest
ctx = make_context(p, split=True)  # split: tendon tensions are inputs, here zero
accelerations(y, ctx, pack_inertia(p, True), np.zeros(12))
print(repr(float(ctx[C_FORCES + 3])))
"""


@pytest.mark.slow  # compiles the kernels three times in a fresh copy: ~20-40 s
def test_compiled_kernel_follows_an_edit_of_the_force_law_despite_numba_cache(tmp_path):
    """Regression: numba's cache stamps a function with its own file only, so the compiled
    backend (compiled_physics.py, which inlines biped_forces.py) kept running the old force law
    after biped_forces.py was edited, until its cache files were deleted by hand. In a copy of
    the package: compile and cache, edit the stop law, run again."""
    before, cached, edited = probe_around_an_edit(tmp_path, _PROBE)
    assert before == pytest.approx(-P.limit_stiffness * 0.02, rel=1e-6)
    assert cached == before
    assert edited == pytest.approx(2.0 * before, rel=1e-12)


def test_kernel_cache_dir_changes_with_every_source_and_is_not_left_set(tmp_path):
    caller = tmp_path / "caller.py"
    caller.write_text("x = 1\n")
    first = kernel_cache_dir(caller)
    caller.write_text("x = 2\n")
    assert kernel_cache_dir(caller) != first
    caller.write_text("x = 1\n")
    assert kernel_cache_dir(caller) == first
    assert kernel_cache_dir(caller) != kernel_cache_dir()
    assert "plant-kernels-" not in (numba.config.CACHE_DIR or "")  # restored after the imports


def _knee_forces(q_knee: float, dq_knee: float, tensions: np.ndarray, **changes) -> tuple:
    """(knee force, excursions (6,)) of the force law in split mode (tensions in) with the left
    knee at q_knee rad moving at dq_knee rad/s, everything else at rest."""
    from models.biped_forces import A_EXCURSION, C_AUX, C_FORCES, C_INPUTS, evaluate, make_context

    p = P.with_values(**changes)
    ctx = make_context(p, split=True)
    ctx[C_INPUTS:C_INPUTS + 6] = tensions
    y = np.zeros(24)
    y[3], y[12 + 3] = q_knee, dq_knee
    evaluate(y, ctx)
    return float(ctx[C_FORCES + 3]), ctx[C_AUX + A_EXCURSION:C_AUX + A_EXCURSION + 6].copy()


def test_structural_terms_at_their_defaults_change_nothing():
    assert (P.knee_arm_taper, P.knee_spring_stiffness, P.knee_pretension, P.wrap_friction) == (
        0.0, 0.0, 0.0, 0.0)


def test_knee_arms_taper_toward_the_ends_of_the_range_and_keep_virtual_work():
    """Via-point routing: the knee torque per tension is arm (1 - taper u^2), 1 - taper at both
    limits; the excursion is its integral, so d(excursion)/dq equals that torque per tension."""
    taper, tension = 0.4, np.array([0.0, 5.0, 0.0, 0.0, 0.0, 0.0])  # M2 flexes the knee
    arm = P.routing[1, 1]
    for q, u in ((P.knee_min, -1.0), (P.knee_max, 1.0), (0.5 * (P.knee_min + P.knee_max), 0.0)):
        force, _ = _knee_forces(q, 0.0, tension, knee_arm_taper=taper, knee_damping=0.0,
                                limit_stiffness=0.0)
        assert force == pytest.approx(arm * (1.0 - taper * u * u) * 5.0, rel=1e-12)
    q, dq = 1.3, 1e-6
    force, _ = _knee_forces(q, 0.0, tension, knee_arm_taper=taper, knee_damping=0.0)
    _, e_hi = _knee_forces(q + dq, 0.0, tension, knee_arm_taper=taper)
    _, e_lo = _knee_forces(q - dq, 0.0, tension, knee_arm_taper=taper)
    assert (e_hi[1] - e_lo[1]) / (2 * dq) * 5.0 == pytest.approx(force, rel=1e-8)


def test_knee_spring_torque_is_pretension_minus_stiffness_times_angle():
    force, _ = _knee_forces(0.8, 0.0, np.zeros(6), knee_spring_stiffness=0.2,
                            knee_pretension=0.05)
    assert force == pytest.approx(0.05 - 0.2 * 0.8, rel=1e-12)


def test_wrap_friction_opposes_the_joint_speed_in_proportion_to_the_wrapped_tension():
    """M2 (knee arm 0.015 m) at 5 N, knee turning at 0.25 rad/s: wrap friction
    -mu |R| T tanh(dq / v_w) = -0.2 * 0.075 * tanh(0.5) = -7.0e-3 N*m, beside R T and -b dq."""
    tension = np.array([0.0, 5.0, 0.0, 0.0, 0.0, 0.0])
    force, _ = _knee_forces(0.8, 0.25, tension, wrap_friction=0.2, wrap_friction_speed=0.5)
    arm = P.routing[1, 1]
    expected = arm * 5.0 - 0.2 * abs(arm) * 5.0 * np.tanh(0.5) - P.knee_damping * 0.25
    assert force == pytest.approx(expected, rel=1e-12)
