"""Summaries of a run's finished trials: per babbling type, sweep point and condition.

Reads the flat metric keys the protocol stores per trial (``spread_l``, ``c2.success``,
``c2.speed_m_s``, ``c2.max_displacement_m``, ``c2.dfa_alpha_l``, ``c2.rmse_q_hip_l``,
``c2.foot_rmse_l``, ``c2.path_deviation_l``, ...; ``None`` when undefined) and turns them into
success rates with Wilson intervals, mean speeds / spreads / alphas with t intervals, and Welch
tests of the DFA alpha change between conditions, as the paper compares them. Reference trials
(the twin check's repeats on the other plant backend) are kept out of the groups: their verdict is
the summary's ``reference``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cosim.errors import ReportError, StoreError
from experiments.config import ReferenceConfig
from experiments.metrics.statistics import (
    Interval,
    TestResult,
    compare_samples,
    mean_interval,
    wilson_interval,
)
from experiments.reference_check import ReferenceCheck, check_run
from experiments.store import ResultStore, TrialRow

LEGS = ("l", "r")
_CONDITION_KEY = re.compile(r"^c(\d+)\.")


@dataclass(frozen=True)
class ConditionSummary:
    """One condition for one group of trials: success rate, speeds, alphas, tracking errors.

    ``max_displacements_m`` holds each trial's largest forward hip displacement within the time
    limit (defined for failed trials too, unlike ``speeds_m_s``); the per-leg lists hold left
    and right values of every trial.
    """

    condition_id: int
    trials: int
    successes: int
    stepped: int
    """Successes made by stepping (travel spread over the path's cycles, not one push)."""
    success_rate: Interval
    speeds_m_s: list[float]
    speed: Interval | None
    alphas: list[float]
    alpha: Interval | None
    rmse_q_hip_rad: list[float]
    rmse_q_knee_rad: list[float]
    foot_rmse_m: list[float]
    path_deviation_m: list[float]
    max_displacements_m: list[float]


@dataclass(frozen=True)
class GroupSummary:
    """The trials of one babbling type at one sweep point."""

    babbling: str
    sweep: dict[str, Any]
    trial_ids: list[str]
    seeds: list[int]
    spread_by_leg: dict[str, list[float]]
    spread: Interval | None
    conditions: dict[int, ConditionSummary]
    dfa_tests: dict[tuple[int, int], TestResult] = field(default_factory=dict)


@dataclass(frozen=True)
class RunSummary:
    """Everything the report shows about one run directory."""

    run_dir: Path
    config: dict[str, Any]
    counts: dict[str, int]
    condition_names: dict[int, str]
    sweep_keys: list[str]
    groups: list[GroupSummary]
    failed: list[tuple[str, str]]
    rows: list[TrialRow]
    """The finished trials of the study (reference trials left out)."""
    reference: ReferenceCheck | None = None


def summarise_run(run_dir: str | Path) -> RunSummary:
    """Open RUN_DIR's store and summarise its finished trials; refuse a run with none."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ReportError(f"{run_dir}: no such run directory")
    try:
        store = ResultStore(run_dir)
    except StoreError as exc:
        raise ReportError(f"{run_dir}: no results to report ({exc})") from None
    with store:
        everything = store.trials()
        counts = store.counts()
        config = _config_or_empty(store)
    rows = [r for r in everything if r.status == "done" and r.reference_of is None]
    failed = [(r.trial_id, r.error or "") for r in everything if r.status == "failed"]
    if not rows:
        first = f"; first failure: {_last_line(failed[0][1])}" if failed else ""
        raise ReportError(
            f"{run_dir}: no finished trials to report (status counts: "
            + ", ".join(f"{k} {v}" for k, v in counts.items())
            + f"){first}"
        )
    sweep_keys = sorted({k for r in rows for k in r.sweep})
    groups = [_group(babbling, sweep, members) for (babbling, sweep), members in _grouped(rows)]
    return RunSummary(
        run_dir=run_dir,
        config=config,
        counts=counts,
        condition_names=_condition_names(config, rows),
        sweep_keys=sweep_keys,
        groups=groups,
        failed=failed,
        rows=rows,
        reference=reference_check_of(everything, config),
    )


def reference_check_of(rows: Sequence[TrialRow], config: dict[str, Any]) -> ReferenceCheck | None:
    """The twin check of a run's rows with the tolerances of its config (None: no reference)."""
    ref = ReferenceConfig.model_validate(config.get("reference") or {})
    return check_run(rows, rtol=ref.rtol, atol=ref.atol)


def condition_ids(rows: Sequence[TrialRow]) -> list[int]:
    """Condition ids found in the trials' metric keys, ascending."""
    found = {int(m.group(1)) for r in rows for k in r.metrics if (m := _CONDITION_KEY.match(k))}
    return sorted(found)


def _grouped(rows: Sequence[TrialRow]) -> list[tuple[tuple[str, dict[str, Any]], list[TrialRow]]]:
    groups: dict[tuple[str, str], tuple[dict[str, Any], list[TrialRow]]] = {}
    for r in rows:
        label = repr(sorted(r.sweep.items()))
        groups.setdefault((r.babbling, label), (r.sweep, []))[1].append(r)
    ordered = sorted(groups.items(), key=lambda kv: (_sweep_sort_key(kv[1][0]), kv[0][0]))
    return [((babbling, sweep), members) for (babbling, _), (sweep, members) in ordered]


def _sweep_sort_key(sweep: dict[str, Any]) -> tuple:
    return tuple((k, v if isinstance(v, int | float) else str(v)) for k, v in sorted(sweep.items()))


def _group(babbling: str, sweep: dict[str, Any], rows: list[TrialRow]) -> GroupSummary:
    spread_by_leg = {leg: _numbers(r.metrics.get(f"spread_{leg}") for r in rows) for leg in LEGS}
    all_spreads = [v for leg in LEGS for v in spread_by_leg[leg]]
    conditions = {cid: _condition(cid, rows) for cid in condition_ids(rows)}
    return GroupSummary(
        babbling=babbling,
        sweep=sweep,
        trial_ids=[r.trial_id for r in rows],
        seeds=[r.seed for r in rows],
        spread_by_leg=spread_by_leg,
        spread=_mean(all_spreads, bounds=(0.0, 1.0)),
        conditions=conditions,
        dfa_tests=_dfa_tests(conditions),
    )


def _condition(cid: int, rows: list[TrialRow]) -> ConditionSummary:
    p = f"c{cid}."
    outcomes = [r.metrics.get(p + "success") for r in rows]
    judged = [bool(o) for o in outcomes if o is not None]
    speeds = _numbers(r.metrics.get(p + "speed_m_s") for r in rows if r.metrics.get(p + "success"))
    alphas = _numbers(r.metrics.get(f"{p}dfa_alpha_{leg}") for r in rows for leg in LEGS)
    return ConditionSummary(
        condition_id=cid,
        trials=len(judged),
        successes=sum(judged),
        stepped=sum(bool(r.metrics.get(p + "stepped")) for r in rows),
        success_rate=wilson_interval(sum(judged), len(judged)) if judged else _empty_interval(),
        speeds_m_s=speeds,
        speed=_mean(speeds, bounds=(0.0, math.inf)),
        alphas=alphas,
        alpha=_mean(alphas),
        rmse_q_hip_rad=_per_leg(rows, p + "rmse_q_hip"),
        rmse_q_knee_rad=_per_leg(rows, p + "rmse_q_knee"),
        foot_rmse_m=_per_leg(rows, p + "foot_rmse"),
        path_deviation_m=_per_leg(rows, p + "path_deviation"),
        max_displacements_m=_numbers(r.metrics.get(p + "max_displacement_m") for r in rows),
    )


def _dfa_tests(conditions: dict[int, ConditionSummary]) -> dict[tuple[int, int], TestResult]:
    """Welch tests of alpha between consecutive conditions (the paper's 1 -> 2 and 2 -> 3)."""
    ids = sorted(conditions)
    tests = {}
    for a, b in zip(ids[:-1], ids[1:], strict=True):
        xa, xb = conditions[a].alphas, conditions[b].alphas
        if len(xa) >= 2 and len(xb) >= 2 and (len(set(xa)) > 1 or len(set(xb)) > 1):
            tests[(a, b)] = compare_samples(xa, xb, test="welch")
    return tests


def _condition_names(config: dict[str, Any], rows: Sequence[TrialRow]) -> dict[int, str]:
    names = {cid: f"Condition {cid}" for cid in condition_ids(rows)}
    for c in config.get("conditions", ()):
        if isinstance(c, dict) and c.get("id") in names and c.get("name"):
            names[c["id"]] = str(c["name"])
    return names


def _config_or_empty(store: ResultStore) -> dict[str, Any]:
    try:
        return store.config()
    except StoreError:
        return {}


def _last_line(text: str) -> str:
    lines = [line for line in text.strip().splitlines() if line.strip()]
    return lines[-1] if lines else "(no error text)"


def _numbers(values: Any) -> list[float]:
    return [float(v) for v in values if isinstance(v, int | float) and not isinstance(v, bool)]


def _per_leg(rows: Sequence[TrialRow], stem: str) -> list[float]:
    """Values of ``<stem>_l`` and ``<stem>_r`` over the rows (undefined ones left out)."""
    return _numbers(r.metrics.get(f"{stem}_{leg}") for r in rows for leg in LEGS)


def _mean(
    values: list[float], bounds: tuple[float, float] = (-math.inf, math.inf)
) -> Interval | None:
    return mean_interval(values, bounds=bounds) if values else None


def _empty_interval() -> Interval:
    nan = float("nan")
    return Interval(nan, nan, nan, 0.95, 0)
