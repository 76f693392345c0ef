"""docs/make_images.py draws the overview picture, and docs/make_results.py splices a run's
tables into the results page."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
from PIL import Image

ROOT = Path(__file__).resolve().parents[2]


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "docs" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_overview_picture_is_a_png_with_the_biped_and_the_diagram(tmp_path):
    make_images = _load("make_images")
    out = make_images.overview(tmp_path / "overview.png")
    with Image.open(out) as image:
        assert image.format == "PNG" and image.size[0] > 2 * image.size[1]


def test_results_page_gets_the_runs_tables_between_its_markers():
    make_results = _load("make_results")
    page = f"intro\n{make_results.BEGIN}\nold\n{make_results.END}\noutro\n"
    tables = "# tendon-cosim tables: x\n\n## All trials\n\n| a |\n| --- |\n| 1 |\n"
    spliced = make_results.splice(page, tables)
    assert spliced.startswith("intro\n") and spliced.endswith("outro\n")
    assert "old" not in spliced and "tendon-cosim tables" not in spliced
    assert "### All trials\n\n| a |\n| --- |\n| 1 |" in spliced


def test_results_page_without_markers_is_refused():
    make_results = _load("make_results")
    with pytest.raises(SystemExit, match="markers"):
        make_results.splice("no markers here", "# t\n")


def test_the_results_page_holds_tables_of_a_run():
    page = (ROOT / "docs" / "results.md").read_text(encoding="utf-8")
    inside = page.split("<!-- begin: tables.md -->")[1].split("<!-- end: tables.md -->")[0]
    assert "### This run beside the paper" in inside and "### All trials" in inside


def _condition(cid: int, successes: int, trials: int, speed: float | None) -> dict:
    from experiments.analysis.statistics import wilson_interval

    rate = wilson_interval(successes, trials)
    return {"id": cid, "trials": trials, "successes": successes,
            "success_rate": {"estimate": rate.estimate, "low": rate.low, "high": rate.high},
            "speed_m_s": None if speed is None else {"estimate": speed, "low": None,
                                                     "high": speed + 0.01}}


def test_compliance_table_puts_each_stiffness_kind_and_condition_split_beside_monolithic():
    make_compliance = _load("make_compliance")
    split = {"groups": [{"sweep": {"plant.tendon_stiffness": 500.0}, "babbling": "naive",
                         "conditions": [_condition(2, 3, 4, 0.021)]}]}
    mono = {"groups": [{"sweep": {"plant.tendon_stiffness": 500.0}, "babbling": "naive",
                        "conditions": [_condition(2, 0, 4, None)]}]}
    lines = make_compliance.table(split, mono).splitlines()
    assert lines[2] == ("| 500 | naive | 2 | 3/4 = 75 % [30, 95]; 2.1 [?, 3.1] cm/s | "
                        "0/4 = 0 % [0, 49] |")
