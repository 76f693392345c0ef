"""The sensitivity section of a run's report, on a real tiny Morris run."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from experiments.report import write_report
from experiments.store import ResultStore


@pytest.mark.slow
def test_the_report_of_a_sensitivity_run_has_the_ranking_and_its_charts(
        tiny_sensitivity_run: Path, tmp_path: Path):
    page = write_report(tiny_sensitivity_run, tmp_path, animation_s=0, progress=False)
    text = page.read_text(encoding="utf-8")
    assert "<h2>Global sensitivity</h2>" in text and "Morris, 2 trajectories" in text
    for name in ("sensitivity_indices.png", "sensitivity_natural_only_c2.png",
                 "sensitivity_natural_only_c3.png"):
        assert (tmp_path / name).stat().st_size > 1000
        assert f"({name})" in text
    tables = (tmp_path / "tables.md").read_text(encoding="utf-8")
    assert "### C2 path deviation (m)" in tables and "natural mu*" in tables
    assert "| tendon.stiffness |" in tables and "All trials at" not in text


@pytest.mark.slow
def test_the_section_names_the_failed_trial_instead_of_indices(
        tiny_sensitivity_run: Path, tmp_path: Path):
    run = tmp_path / "run"
    shutil.copytree(tiny_sensitivity_run, run)
    with ResultStore(run) as store:
        victim = store.trials()[0].trial_id
        store.mark_failed(victim, "RuntimeError: diverged", None)
    text = write_report(run, tmp_path / "report", animation_s=0, progress=False).read_text(
        encoding="utf-8")
    assert f"No sensitivity analysis: trial {victim}" in text
    assert "sensitivity_indices.png" not in text
