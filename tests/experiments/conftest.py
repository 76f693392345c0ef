"""Shared fixtures of the experiments tests: the tiny batch config (real protocol, short runs)."""

from __future__ import annotations

from pathlib import Path

import pytest

from experiments.config import ExperimentConfig, load_config

TINY = Path(__file__).with_name("tiny.toml")


def tiny_config(**overrides: object) -> ExperimentConfig:
    """The tiny test batch with dotted-key overrides."""
    return load_config(TINY, overrides=dict(overrides))


@pytest.fixture(scope="session")
def tiny() -> ExperimentConfig:
    return tiny_config()


@pytest.fixture(scope="session")
def tiny_sweep_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """RUN_DIR of a finished real tiny batch: seed 0, both babbling types, three conditions, two
    tendon stiffnesses (a sweep), on 2 local workers; shared by the report tests."""
    from experiments.runner import run_batch

    out = tmp_path_factory.mktemp("tiny_sweep_run")
    cfg = tiny_config(seeds=[0], **{"sweep": {"plant.tendon_stiffness": [2000.0, 20000.0]}})
    summary = run_batch(cfg, workers=2, out=out, show_progress=False)
    assert summary.counts["done"] == 4, summary.counts
    return summary.run_dir


TINY_SENSITIVITY = {"parameters": ["tendon.stiffness", "ground.friction_coefficient"],
                    "trajectories": 2}
"""A Morris sample of the tiny batch: 2 parameters x 2 trajectories = 6 sample rows."""


@pytest.fixture(scope="session")
def tiny_sensitivity_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """RUN_DIR of a finished real tiny Morris run (:data:`TINY_SENSITIVITY`): seed 0, both
    babbling types, three conditions, the compiled plant, on 2 local workers."""
    from experiments.runner import run_batch

    out = tmp_path_factory.mktemp("tiny_sensitivity_run")
    cfg = tiny_config(seeds=[0], sensitivity=TINY_SENSITIVITY,
                      **{"plant.backend": "compiled"})
    summary = run_batch(cfg, workers=2, out=out, show_progress=False)
    assert summary.failed == 0, summary.counts
    return summary.run_dir
