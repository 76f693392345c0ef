"""Posterior-predictive probabilities of the claims: counted over the draws of a hand-built
posterior run in a real results store, refused for a plain run, and shown by the CLI and the
report beside a run's verdicts."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from experiments.analysis.claims import CLAIMS
from experiments.analysis.predictive_claims import (
    PROBABILITY_HEAD,
    predictive_claims,
    probabilities_by_key,
)
from experiments.analysis.statistics import wilson_interval
from experiments.analysis.summary import summarise_run
from experiments.batch.store import ResultStore
from experiments.cli import cli
from experiments.errors import ReportError
from experiments.presentation.report import TABLES_NAME, write_report
from tests.experiments.analysis.test_claims import _opposite, _paper_like

SEEDS = range(20)


def _posterior_run(path, draws, sweep=None, posterior=True):
    """``draws``: per draw the metrics function its trials follow; ``sweep``: the run's own
    swept values of plant.tendon_stiffness (every draw at each); ``posterior`` False: a plain
    run of the same trials (no posterior named)."""
    plant = {"posterior": "post.npz", "draws": len(draws)} if posterior else {
        "posterior": None, "draws": 0}
    config = {"name": "post", "plant": plant,
              "sweep": {} if sweep is None else {"plant.tendon_stiffness": list(sweep)}}
    store = ResultStore(path, create=True)
    trials, metrics = [], {}
    points = [{}] if sweep is None else [{"plant.tendon_stiffness": k} for k in sweep]
    for j, follows in enumerate(draws):
        for point in points:
            for kind in ("naive", "natural"):
                for s in SEEDS:
                    tid = f"d{j}_{point.get('plant.tendon_stiffness', '')}_{kind}_{s}"
                    trials.append({"trial_id": tid, "index": len(trials), "config_hash": "h",
                                   "seed": s, "babbling": kind, "config": {},
                                   "sweep": {"gearhead.coulomb_torque": 0.01 + j, **point}})
                    metrics[tid] = follows(kind, s)
    with store:
        store.bind("post", config)
        store.register(trials)
        for t in trials:
            store.mark_done(t["trial_id"], metrics[t["trial_id"]], {}, {})
    return path


def test_a_claims_probability_is_the_share_of_draws_whose_trials_hold_it(tmp_path):
    run = _posterior_run(tmp_path / "post", [_paper_like, _opposite, _paper_like, _paper_like])
    [(point, results)] = predictive_claims(summarise_run(run))
    assert point == {}
    assert [p.key for p in results] == [c.key for c in CLAIMS]
    for p in results:
        assert p.verdicts == {"holds": 3, "does not hold": 1, "undecided": 0}, p.key
        assert p.draws == 4
        assert p.probability == wilson_interval(3, 4)


def test_the_runs_own_sweep_gets_one_probability_per_value_with_the_draws_pooled(tmp_path):
    run = _posterior_run(tmp_path / "post", [_paper_like, _opposite], sweep=(2000.0, 20000.0))
    points = predictive_claims(summarise_run(run))
    assert [point for point, _ in points] == [{"plant.tendon_stiffness": 2000.0},
                                              {"plant.tendon_stiffness": 20000.0}]
    assert all(p.draws == 2 and p.verdicts["holds"] == 1 for _, ps in points for p in ps)
    with pytest.raises(ReportError, match="sweeps plant.tendon_stiffness"):
        probabilities_by_key(summarise_run(run))


def test_a_run_without_posterior_draws_has_no_predictive_probabilities(tmp_path):
    store = ResultStore(tmp_path / "plain", create=True)
    with store:
        store.bind("plain", {"name": "plain", "plant": {"posterior": None, "draws": 0}})
        store.register([{"trial_id": "t", "index": 0, "config_hash": "h", "seed": 0,
                         "babbling": "naive", "sweep": {}, "config": {}}])
        store.mark_done("t", _paper_like("naive", 0), {}, {})
    with pytest.raises(ReportError, match="names no \\[plant\\] posterior"):
        predictive_claims(summarise_run(tmp_path / "plain"))


def test_summary_claims_of_a_posterior_run_prints_each_claims_probability(tmp_path):
    run = _posterior_run(tmp_path / "post", [_paper_like, _paper_like, _opposite])
    out = CliRunner().invoke(cli, ["summary", str(run), "--claims"])
    assert out.exit_code == 0, out.output
    assert out.output.count("P(holds) = 67 % [21, 94] (2 / 1 / 0 of 3)") == len(CLAIMS)
    doc = json.loads(CliRunner().invoke(
        cli, ["summary", str(run), "--claims", "--format", "json"]).output)
    assert [c["probability"] for c in doc[0]["claims"]] == pytest.approx([2 / 3] * len(CLAIMS))


def test_summary_claims_puts_the_posterior_runs_probability_beside_each_verdict(tmp_path):
    post = _posterior_run(tmp_path / "post", [_paper_like, _opposite])
    plain = _posterior_run(tmp_path / "plain", [_paper_like], posterior=False)
    out = CliRunner().invoke(cli, ["summary", str(plain), "--claims", "--posterior-run",
                                   str(post)])
    assert out.exit_code == 0, out.output
    assert out.output.count("HOLDS") == len(CLAIMS)
    assert out.output.count("P(holds), posterior predictive: 50 % [9, 91] (1 / 1 / 0 of 2)") \
        == len(CLAIMS)
    doc = json.loads(CliRunner().invoke(cli, [
        "summary", str(plain), "--claims", "--format", "json", "--posterior-run",
        str(post)]).output)
    assert {c["posterior_predictive"]["verdicts"]["holds"] for c in doc[0]["claims"]} == {1}


def test_posterior_run_without_claims_is_a_usage_error(tmp_path):
    post = _posterior_run(tmp_path / "post", [_paper_like])
    out = CliRunner().invoke(cli, ["summary", str(post), "--posterior-run", str(post)])
    assert out.exit_code == 2
    assert "--posterior-run goes with --claims" in out.output


@pytest.mark.slow
def test_the_report_shows_the_posterior_probability_beside_each_verdict(tiny_sweep_run,
                                                                       tmp_path):
    post = _posterior_run(tmp_path / "post", [_paper_like, _opposite])
    page = write_report(tiny_sweep_run, tmp_path / "report", animation_s=0.0, progress=False,
                        posterior_run=post)
    tables = (page.parent / TABLES_NAME).read_text()
    assert tables.count(f"| {PROBABILITY_HEAD} |") == 2  # a claims table per sweep point
    assert tables.count("50 % [9, 91] (1 / 1 / 0 of 2)") == 2 * len(CLAIMS)
    assert PROBABILITY_HEAD in page.read_text()


def test_a_posterior_run_that_is_not_one_is_refused_by_the_cli_with_exit_2(tmp_path):
    plain = _posterior_run(tmp_path / "plain", [_paper_like], posterior=False)
    out = CliRunner().invoke(cli, ["summary", str(plain), "--claims", "--posterior-run",
                                   str(plain)])
    assert out.exit_code == 2
    assert "not a run over posterior draws" in out.output
