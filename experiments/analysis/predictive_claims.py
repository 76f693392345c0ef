"""Each paper claim's posterior-predictive probability of holding, from a run over posterior draws.

A run with ``[plant] posterior`` and ``draws = N`` runs the whole design at each of N draws of
the plant's stage-2 posterior: every draw is a robot the published observations leave possible,
and its trials (one per babbling type and seed) are a replicate of the experiment on that robot.
A claim's posterior-predictive probability of holding is the chance that the experiment,
repeated on a robot drawn from the posterior, gives the verdict "holds" by the rule of the
claims table (:mod:`experiments.analysis.claims`): the share of the draws whose own trials give
"holds", with its Wilson 95 % interval over the N draws (the Monte-Carlo uncertainty of the
share; it narrows with more draws, not with more seeds). The replicate is as large as the run's
seeds per draw: with the paper's 4 trials per babbling type it asks whether the paper's own
experiment on the twin would support each claim. A run that also sweeps keys of its own gets one
probability per value of those keys (the draws pooled at each).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Any

from experiments.analysis.claims import ClaimResult, Verdict, evaluate_claims
from experiments.analysis.statistics import Interval, wilson_interval
from experiments.analysis.summary import RunSummary
from experiments.errors import ReportError


@dataclass(frozen=True)
class PredictiveClaim:
    """One claim over the draws of a posterior run: how many gave each verdict."""

    key: str
    statement: str
    verdicts: dict[Verdict, int]
    draws: int
    probability: Interval
    """Share of the draws whose trials give "holds", Wilson 95 % over the draws."""


Point = dict[str, Any]


def is_posterior_run(summary: RunSummary) -> bool:
    """Whether the run ran its design over posterior draws (``[plant] posterior``)."""
    plant = summary.config.get("plant") or {}
    return bool(plant.get("posterior")) and int(plant.get("draws") or 0) > 0


def predictive_claims(summary: RunSummary) -> list[tuple[Point, list[PredictiveClaim]]]:
    """Per value of the run's own sweep (one point without a sweep), every claim's verdict
    counts over the draws and its probability of holding; ReportError unless a posterior run."""
    if not is_posterior_run(summary):
        raise ReportError(f"{summary.run_dir}: not a run over posterior draws (its config names "
                          "no [plant] posterior with draws > 0)")
    own = set(summary.config.get("sweep") or {})
    pooled: dict[str, tuple[Point, list[list[ClaimResult]]]] = {}
    for point, results in evaluate_claims(summary):
        mine = {k: v for k, v in point.items() if k in own}
        pooled.setdefault(repr(sorted(mine.items())), (mine, []))[1].append(results)
    return [(point, _counted(per_draw)) for point, per_draw in pooled.values()]


def _counted(per_draw: list[list[ClaimResult]]) -> list[PredictiveClaim]:
    out = []
    for column in zip(*per_draw, strict=True):
        counts = Counter(r.verdict for r in column)
        claim = column[0].claim
        out.append(PredictiveClaim(
            key=claim.key, statement=claim.statement,
            verdicts={v: counts.get(v, 0) for v in ("holds", "does not hold", "undecided")},
            draws=len(column), probability=wilson_interval(counts.get("holds", 0), len(column)),
        ))
    return out


def format_probability(p: PredictiveClaim) -> str:
    """``P [low, high] (h / d / u of N draws)``, P in %."""
    iv, v = p.probability, p.verdicts
    return (f"{100 * iv.estimate:.0f} % [{100 * iv.low:.0f}, {100 * iv.high:.0f}] "
            f"({v['holds']} / {v['does not hold']} / {v['undecided']} of {p.draws})")


def probability_cell(probabilities: dict[str, PredictiveClaim], key: str) -> str:
    """The claims table's cell of claim ``key``: :func:`format_probability`, or ``n/a``."""
    p = probabilities.get(key)
    return "n/a" if p is None else format_probability(p)


def probability_document(p: PredictiveClaim) -> dict[str, Any]:
    """JSON-able: the probability, its interval, the draws and the verdict counts."""
    return {"probability": p.probability.estimate, "low": p.probability.low,
            "high": p.probability.high, "draws": p.draws, "verdicts": dict(p.verdicts)}


PROBABILITY_HEAD = "P(holds), posterior predictive"
PREDICTIVE_NOTE = (
    "P(holds), posterior predictive: the share of the posterior draws at which the experiment, "
    "repeated on the twin with that draw's parameters (as many trials per babbling type as the "
    "posterior run has seeds), gives the verdict 'holds' by the rule above; in brackets its "
    "Wilson 95 % interval over the draws, then the draws that gave holds / does not hold / "
    "undecided."
)


def probabilities_by_key(summary: RunSummary) -> dict[str, PredictiveClaim]:
    """The claims' probabilities of a posterior run without a sweep of its own, by claim key;
    ReportError when it sweeps keys of its own (which point should stand beside a verdict?)."""
    points = predictive_claims(summary)
    if len(points) != 1:
        raise ReportError(f"{summary.run_dir}: the posterior run sweeps "
                          f"{', '.join(sorted(points[0][0]))}; give a run without a sweep")
    return {p.key: p for p in points[0][1]}


def predictive_document(points: list[tuple[Point, list[PredictiveClaim]]]) -> list[dict]:
    """JSON-able: per sweep point, per claim its key, verdict counts, draws and probability."""
    return [{"sweep": dict(point), "claims": [
        {"key": p.key, "statement": p.statement, **probability_document(p)} for p in claims]}
        for point, claims in points]
