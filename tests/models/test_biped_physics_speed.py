"""The fast Exudyn callback route (``callback="entry"``) against the previous one (``"dispatch"``):
same bits in every signal, through contact, snapshots, split mode and odd step sizes."""

from __future__ import annotations

import exudyn as exu
import numpy as np
import pytest

from cosim.errors import InputError, StepError
from models import PAPER_BIPED, load_biped_parameters
from models.biped_forces import S_AUX
from models.biped_physics import BipedPhysics
from tests.models.force_law_edit import probe_around_an_edit

P = load_biped_parameters(PAPER_BIPED).with_values(hip_height=0.39)
START = np.array([0.0, 0.0, 0.3, 0.6, -0.2, 0.4] + [0.0] * 6)
VOLTS = P.pwm_max_voltage / P.pwm_max_count


def run(callback: str, split: bool = False, steps: tuple[float, ...] = (0.005,),
        n: int = 240) -> np.ndarray:
    """Signals after every step of a random-input run that snapshots halfway, runs on, goes back
    to the snapshot and runs 40 steps more (rows: steps)."""
    physics = BipedPhysics(P, split=split, callback=callback)
    physics.set_initial(START)
    rng = np.random.default_rng(3)
    rows, snapshot, u = [], None, None
    for k in range(n):
        if k % 20 == 0:
            u = list(rng.uniform(0.0, 4.0, 6) if split else rng.uniform(0.0, 255.0, 6))
        if split:
            physics.set_raw_inputs(u, np.inf, 1.0)
        else:
            physics.set_raw_inputs(u, 255.0, VOLTS)
        physics.advance(steps[k % len(steps)])
        rows.append(physics.signals().copy())
        if k == n // 2:
            snapshot = physics.get_state()
    physics.set_state(snapshot)
    for _ in range(40):
        physics.advance(0.005)
        rows.append(physics.signals().copy())
    return np.array(rows)


@pytest.mark.parametrize(("split", "steps"), [
    (False, (0.005,)),
    (True, (0.005,)),
    # shorter than the internal step, not a multiple of it, several steps per chunk
    (False, (0.005, 0.0013, 0.0002, 0.0021)),
])
def test_entry_callback_is_bit_identical_to_the_dispatch_route(split, steps):
    reference = run("dispatch", split, steps)
    fast = run("entry", split, steps)
    if not split:
        assert reference[:, S_AUX + 12:S_AUX + 14].max() > 1.0  # feet touched the ground
    assert np.array_equal(reference, fast)


def test_entry_callback_is_deterministic():
    assert np.array_equal(run("entry", n=60), run("entry", n=60))


def test_a_solver_with_another_stage_count_is_refused_not_silently_mistimed():
    """The friction anchors move at every fourth force call (RK44's first stage): a solver that
    calls the force law a different number of times per step must stop the run."""
    physics = BipedPhysics(P, callback="entry")
    physics.set_initial(START)
    physics._settings.timeIntegration.solverType = exu.DynamicSolverType.ExplicitMidpoint
    physics._solver = exu.MainSolverExplicit()
    physics._solver.InitializeSolver(physics._mbs, physics._settings)
    physics._it = physics._solver.it
    with pytest.raises(StepError, match="evaluated the forces 20 times in 10 RK44 steps"):
        physics.advance(0.005)


def test_unknown_callback_route_is_refused():
    with pytest.raises(InputError, match="callback must be"):
        BipedPhysics(P, callback="symbolic")


_PROBE = """
import numpy as np
from models import PAPER_BIPED, load_biped_parameters
from models.biped_forces import C_FORCES, make_context
from models.exudyn_callback import W_NEXT_STEP, W_SIZE, stage_call
p = load_biped_parameters(PAPER_BIPED)
q = [0.0] * 12
q[3] = p.knee_max + 0.02  # left knee 0.02 rad into its stop, at rest
ctx = make_context(p, split=True)  # split: tendon tensions are inputs, here zero
work = np.zeros(W_SIZE)
work[W_NEXT_STEP] = -1.0
stage_call()(tuple(q), (0.0,) * 12, work, ctx)
print(repr(float(ctx[C_FORCES + 3])))
"""


def test_exudyn_stage_follows_an_edit_of_the_force_law_despite_numba_cache(tmp_path):
    """The stage function (exudyn_callback.py) inlines biped_forces.py; numba stamps its cache
    with the stage's own file, so without the hash-keyed cache directory an edit of the force
    law would leave the Exudyn backend on the old one."""
    before, cached, edited = probe_around_an_edit(tmp_path, _PROBE)
    assert before == pytest.approx(-P.limit_stiffness * 0.02, rel=1e-6)
    assert cached == before
    assert edited == pytest.approx(2.0 * before, rel=1e-12)
