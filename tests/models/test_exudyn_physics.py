"""The Exudyn backend's stepping: determinism, the stage count its anchors rely on, and a force
law edited on disk reaching its compiled stage despite numba's cache."""

from __future__ import annotations

import exudyn as exu
import numpy as np
import pytest

from cosim.errors import StepError
from models import PAPER_BIPED_PRIOR, load_biped_parameters
from models.exudyn_physics import ExudynPhysics
from tests.models.force_law_edit import probe_around_an_edit

P = load_biped_parameters(PAPER_BIPED_PRIOR).with_values(hip_height=0.39)
START = np.array([0.0, 0.0, 0.3, 0.6, -0.2, 0.4] + [0.0] * 6)
VOLTS = P.pwm_max_voltage / P.pwm_max_count


def run(n: int = 60) -> np.ndarray:
    """Signals after every step of a random-PWM run that snapshots halfway, runs on, goes back
    to the snapshot and runs 20 steps more (rows: steps)."""
    physics = ExudynPhysics(P)
    physics.set_initial(START)
    rng = np.random.default_rng(3)
    rows, snapshot, u = [], None, None
    for k in range(n):
        if k % 20 == 0:
            u = list(rng.uniform(0.0, 255.0, 6))
        physics.set_raw_inputs(u, 255.0, VOLTS)
        physics.advance(0.005)
        rows.append(physics.signals().copy())
        if k == n // 2:
            snapshot = physics.get_state()
    physics.set_state(snapshot)
    for _ in range(20):
        physics.advance(0.005)
        rows.append(physics.signals().copy())
    return np.array(rows)


def test_exudyn_backend_is_deterministic_and_restorable():
    first, again = run(), run()
    assert np.array_equal(first, again)
    n, same_input = 60, 40 - (60 // 2 + 1)  # steps after the snapshot before the PWM changes
    assert np.array_equal(first[n // 2 + 1:n // 2 + 1 + same_input], first[n:n + same_input])


def test_a_solver_with_another_stage_count_is_refused_not_silently_mistimed():
    """The friction anchors move at every fourth force call (RK44's first stage): a solver that
    calls the force law a different number of times per step must stop the run."""
    physics = ExudynPhysics(P)
    physics.set_initial(START)
    physics._settings.timeIntegration.solverType = exu.DynamicSolverType.ExplicitMidpoint
    physics._solver = exu.MainSolverExplicit()
    physics._solver.InitializeSolver(physics._mbs, physics._settings)
    physics._it = physics._solver.it
    with pytest.raises(StepError, match="evaluated the forces 20 times in 10 RK44 steps"):
        physics.advance(0.005)


_PROBE = """
import numpy as np
from models import PAPER_BIPED_PRIOR, load_biped_parameters
from models.biped_forces import C_FORCES, make_context
from models.exudyn_callback import W_NEXT_STEP, W_SIZE, stage_call
p = load_biped_parameters(PAPER_BIPED_PRIOR)
q = [0.0] * 12
q[3] = p.knee_max + 0.02  # left knee 0.02 rad into its stop, at rest
ctx = make_context(p, split=True)  # split: tendon tensions are inputs, here zero
work = np.zeros(W_SIZE)
work[W_NEXT_STEP] = -1.0
stage_call()(tuple(q), (0.0,) * 12, work, ctx)
print(repr(float(ctx[C_FORCES + 3])))
"""


@pytest.mark.slow  # compiles the kernels three times in a fresh copy: ~20-40 s
def test_exudyn_stage_follows_an_edit_of_the_force_law_despite_numba_cache(tmp_path):
    """The stage function (exudyn_callback.py) inlines biped_forces.py; numba stamps its cache
    with the stage's own file, so without the hash-keyed cache directory an edit of the force
    law would leave the Exudyn backend on the old one."""
    before, cached, edited = probe_around_an_edit(tmp_path, _PROBE)
    assert before == pytest.approx(-P.limit_stiffness * 0.02, rel=1e-6)
    assert cached == before
    assert edited == pytest.approx(2.0 * before, rel=1e-12)
