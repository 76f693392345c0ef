"""``tendon-cosim summary RUN_DIR [--format table|csv|json]``: a run's results in the terminal.

The numbers are those of the HTML report (:mod:`experiments.analysis.summary`): per babbling type,
sweep point and condition the success rate (k/n, Wilson 95 %), successes by stepping, speed, DFA
alpha (mean [95 % t interval]) and tracking errors; the spread; this run beside the paper's numbers;
the DFA tests; the reference check and the failed trials. Beside the babbling types, the row
``perfect map``: the bound of the plant's own inverse map tracking the same path (one track per
sweep point and condition, no interval).

- ``table`` (default): aligned text, speeds in cm/s and foot errors in mm, as in the report.
- ``csv``: one row per babbling type x sweep point x condition, SI units, a column per swept key
  (see :data:`CSV_COLUMNS`); an undefined number is an empty cell; the bound's rows have
  ``babbling`` = ``perfect map`` (one row per condition and sweep point).
- ``json``: :func:`experiments.analysis.summary.summary_document`, keys documented there, SI units;
  with the refinement arm's learning curves under ``refinement`` when the run has them.

``--claims``: instead, the paper's claims judged on the run (:mod:`experiments.analysis.claims`):
a table, CSV of the same cells, or :func:`experiments.analysis.claims.claims_document` as JSON.
With ``--posterior-run DIR`` (a run of the same design over posterior draws) each claim also gets
its posterior-predictive probability of holding (:mod:`experiments.analysis.predictive_claims`);
a run over posterior draws itself gives those probabilities in place of a verdict per draw.
"""

from __future__ import annotations

import csv
import io
import json
import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import click

CSV_COLUMNS = (
    "babbling", "condition_id", "condition_name", "trials", "successes", "stepped",
    "success_rate", "success_low", "success_high", "speed_m_s", "speed_low_m_s",
    "speed_high_m_s", "dfa_alpha", "dfa_alpha_low", "dfa_alpha_high", "rmse_q_hip_rad",
    "rmse_q_knee_rad", "foot_rmse_m", "path_deviation_m", "max_displacement_m", "spread",
    "spread_low", "spread_high",
)
"""Columns of ``--format csv`` after ``babbling``: the swept keys come next, then the rest."""


@click.command()
@click.argument("run_dir", type=click.Path(file_okay=False, path_type=Path))
@click.option("--format", "fmt", type=click.Choice(["table", "csv", "json"]), default="table",
              show_default=True, help="table: as the report shows it; csv: one row per "
              "condition, SI units; json: every number, stable keys, SI units.")
@click.option("--claims", "show_claims", is_flag=True,
              help="Print the paper's claims judged on the run (holds / does not hold / "
              "undecided, 95 % intervals) instead of the per-condition results.")
@click.option("--posterior-run", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="With --claims: a run of the same design over posterior draws; each claim "
              "gets its posterior-predictive probability of holding beside the verdict.")
def summary(run_dir: Path, fmt: str, show_claims: bool, posterior_run: Path | None) -> None:
    """Print RUN_DIR's per-condition results and the comparison with the paper."""
    from experiments.analysis import predictive_claims as predictive
    from experiments.analysis.summary import summarise_run, summary_document

    if posterior_run is not None and not show_claims:
        raise click.UsageError("--posterior-run goes with --claims")
    run = summarise_run(run_dir)
    if show_claims and predictive.is_posterior_run(run):
        click.echo(_predictive(run, fmt), nl=fmt != "csv")
    elif show_claims:
        probabilities = (None if posterior_run is None
                         else predictive.probabilities_by_key(summarise_run(posterior_run)))
        click.echo(_claims(run, fmt, probabilities), nl=fmt != "csv")
    elif fmt == "json":
        click.echo(json.dumps(_document(run), indent=2, allow_nan=False))
    elif fmt == "csv":
        click.echo(_csv(summary_document(run)), nl=False)
    else:
        click.echo(_text(run))


def _document(run: Any) -> dict[str, Any]:
    """The summary's JSON document, with the refinement arm's learning curves if it has them."""
    from experiments.analysis import refinement_summary as rs
    from experiments.analysis.summary import summary_document

    document = summary_document(run)
    if rs.has_refinement(run.rows):
        document["refinement"] = rs.curves_document(rs.learning_curves(run), run.condition_names)
    return document


def _claims(run: Any, fmt: str, probabilities: dict[str, Any] | None) -> str:
    from experiments.analysis import predictive_claims as predictive
    from experiments.analysis.claims import (
        CLAIMS_HEAD,
        CLAIMS_NOTE,
        claim_rows,
        claims_document,
        evaluate_claims,
    )

    evaluated = evaluate_claims(run)
    extra = [] if probabilities is None else [predictive.PROBABILITY_HEAD]

    def rows(results: Any) -> list[list[str]]:
        cells = claim_rows(results)
        if probabilities is None:
            return cells
        return [[*row, predictive.probability_cell(probabilities, r.claim.key)]
                for row, r in zip(cells, results, strict=True)]

    if fmt == "json":
        document = claims_document(evaluated)
        for point in document if probabilities is not None else []:
            for claim in point["claims"]:
                p = probabilities.get(claim["key"])
                claim["posterior_predictive"] = (None if p is None
                                                 else predictive.probability_document(p))
        return json.dumps(document, indent=2, allow_nan=False)
    if fmt == "csv":
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(["sweep", *CLAIMS_HEAD, *extra])
        for point, results in evaluated:
            sweep = ", ".join(f"{k} = {v}" for k, v in sorted(point.items()))
            writer.writerows([sweep, *row] for row in rows(results))
        return buffer.getvalue()
    out = []
    for point, results in evaluated:
        label = f" at {', '.join(f'{k} = {v}' for k, v in sorted(point.items()))}" if point else ""
        out += [f"The paper's claims on this run{label}:", ""]
        for number, row in enumerate(rows(results), start=1):
            out += [*_claim_block(number, dict(zip([*CLAIMS_HEAD, *extra], row, strict=True))),
                    ""]
    note = CLAIMS_NOTE + ("" if probabilities is None else " " + predictive.PREDICTIVE_NOTE)
    return "\n".join([*out, *textwrap.wrap(note, CLAIMS_WIDTH)])


def _predictive(run: Any, fmt: str) -> str:
    """The claims of a run over posterior draws: each one's probability of holding."""
    from experiments.analysis import predictive_claims as predictive

    points = predictive.predictive_claims(run)
    if fmt == "json":
        return json.dumps(predictive.predictive_document(points), indent=2, allow_nan=False)
    head = ["sweep", "claim", "holds", "does not hold", "undecided", "draws", "probability",
            "low", "high"]
    if fmt == "csv":
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(head)
        for point, claims in points:
            sweep = ", ".join(f"{k} = {v}" for k, v in sorted(point.items()))
            writer.writerows([sweep, p.key, *p.verdicts.values(), p.draws,
                              p.probability.estimate, p.probability.low, p.probability.high]
                             for p in claims)
        return buffer.getvalue()
    out = []
    for point, claims in points:
        label = f" at {', '.join(f'{k} = {v}' for k, v in sorted(point.items()))}" if point else ""
        out += [f"The paper's claims over the posterior draws{label}:", ""]
        for number, p in enumerate(claims, start=1):
            out += textwrap.wrap(f"{number:>2}. {p.statement}", CLAIMS_WIDTH)
            out += [f"    P(holds) = {predictive.format_probability(p)}", ""]
    return "\n".join([*out, *textwrap.wrap(predictive.PREDICTIVE_NOTE, CLAIMS_WIDTH)])


CLAIMS_WIDTH = 100
"""Columns of the ``--claims`` text: one block of lines per claim, each line at most this wide."""


def _claim_block(number: int, cells: dict[str, str]) -> list[str]:
    """One claim as lines: number, statement and verdict; the paper's value; this run's quantity,
    estimate and relation; n per cell; the perfect-map bound."""
    indent = " " * 4
    verdict = cells["verdict"].upper()
    head = textwrap.wrap(cells["claim"], CLAIMS_WIDTH - len(verdict) - 6)
    lines = [f"{number:>2}. {head[0]:<{CLAIMS_WIDTH - len(verdict) - 5}} {verdict}"]
    lines += [indent + more for more in head[1:]]
    for text in (f"paper: {cells['paper']} ({cells['paper source']})",
                 f"this run: {cells['this run: quantity']} = {cells['estimate [95 % CI]']}, "
                 f"claim {cells['relation']}",
                 f"n: {cells['n']}",
                 f"perfect-map bound: {cells['perfect-map bound']}",
                 *(f"P(holds), posterior predictive: {cells[k]}" for k in cells
                   if k.startswith("P(holds)"))):
        lines += textwrap.wrap(text, CLAIMS_WIDTH, initial_indent=indent,
                               subsequent_indent=indent + "  ", break_on_hyphens=False)
    return lines


def _csv(doc: dict[str, Any]) -> str:
    columns = [CSV_COLUMNS[0], *doc["sweep_keys"], *CSV_COLUMNS[1:]]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for g, kind, conditions, spread in _csv_groups(doc):
        for c in conditions:
            rate, speed, alpha = (c[k] or {} for k in ("success_rate", "speed_m_s", "dfa_alpha"))
            row = {
                "babbling": kind, **{k: g["sweep"].get(k) for k in doc["sweep_keys"]},
                "condition_id": c["id"], "condition_name": c["name"], "trials": c["trials"],
                "successes": c["successes"], "stepped": c["stepped"],
                "success_rate": rate.get("estimate"), "success_low": rate.get("low"),
                "success_high": rate.get("high"), "speed_m_s": speed.get("estimate"),
                "speed_low_m_s": speed.get("low"), "speed_high_m_s": speed.get("high"),
                "dfa_alpha": alpha.get("estimate"), "dfa_alpha_low": alpha.get("low"),
                "dfa_alpha_high": alpha.get("high"),
                **{k: c[k] for k in ("rmse_q_hip_rad", "rmse_q_knee_rad", "foot_rmse_m",
                                     "path_deviation_m", "max_displacement_m")},
                "spread": spread.get("estimate"), "spread_low": spread.get("low"),
                "spread_high": spread.get("high"),
            }
            writer.writerow({k: ("" if v is None else v) for k, v in row.items()})
    return buffer.getvalue()


def _csv_groups(doc: dict[str, Any]) -> list[tuple[dict[str, Any], str, list[Any], dict]]:
    """(group, babbling label, conditions, spread) of each CSV block: every group, then the
    bound of each sweep point once (the groups of a point share it)."""
    from experiments.analysis.summary import BOUND

    out = [(g, g["babbling"], g["conditions"], g["spread"] or {}) for g in doc["groups"]]
    seen: list[dict[str, Any]] = []
    for g in doc["groups"]:
        if g["perfect_map"] and g["sweep"] not in seen:
            seen.append(g["sweep"])
            out.append((g, BOUND, g["perfect_map"], {}))
    return out


def _text(run: Any) -> str:
    from experiments import paper_reference
    from experiments.analysis.summary import (
        BOUND,
        CONDITION_COLUMNS,
        bound_cells,
        by_sweep_point,
        condition_cells,
        format_interval,
        format_paper_value,
        last_line,
        paper_comparison,
        point_bound,
    )

    counts = ", ".join(f"{k} {v}" for k, v in run.counts.items())
    out = [f"run {run.config.get('name', run.run_dir.name)}: {run.run_dir}", f"trials: {counts}"]
    if run.reference is not None:
        out.append(run.reference.describe())
    rows_by_id = {r.trial_id: r for r in run.rows}
    for point, groups in by_sweep_point(run.groups):
        label = f" at {', '.join(f'{k} = {v}' for k, v in sorted(point.items()))}" if point else ""
        out += ["", f"Per condition{label} (mean [95 % CI]; success k/n = % [Wilson 95 %]):"]
        body = []
        for g in groups:
            for cid, c in sorted(g.conditions.items()):
                cells = condition_cells(c)
                body.append([g.babbling, f"{cid}: {run.condition_names.get(cid, '')}",
                             *(cells[key] for key, _ in CONDITION_COLUMNS)])
        for cid, c in sorted(point_bound(groups).items()):
            cells = bound_cells(c)
            body.append([BOUND, f"{cid}: {run.condition_names.get(cid, '')}",
                         *(cells[key] for key, _ in CONDITION_COLUMNS)])
        out.append(_table(["babbling", "condition", *(h for _, h in CONDITION_COLUMNS)], body))
        out.append("spread, mean [95 % CI] over legs and trials: "
                   + "; ".join(f"{g.babbling}: {format_interval(g.spread)}" for g in groups))
        by_kind = {g.babbling: g for g in groups}
        ours = {k: paper_comparison(by_kind.get(k), rows_by_id) for k in ("naive", "natural")}
        body = [
            [ref.quantity, format_paper_value(ref.quantity, ref.naive), ours["naive"][i],
             format_paper_value(ref.quantity, ref.natural), ours["natural"][i], ref.source]
            for i, ref in enumerate(paper_reference.comparison_rows())
        ]
        out += ["", f"This run beside the paper{label}:",
                _table(["quantity", "paper, naive", "this run, naive", "paper, natural",
                        "this run, natural", "paper source"], body)]
        tests = [[g.babbling, f"{a} -> {b}", f"{t.statistic:.3g}", f"{t.p_value:.3g}",
                  f"{t.n_a}, {t.n_b}", _paper_p(g.babbling, (a, b))]
                 for g in groups for (a, b), t in sorted(g.dfa_tests.items())]
        if tests:
            out += ["", "DFA alpha between conditions (paired t-test of the per-trial alphas, "
                    "mean of the legs):",
                    _table(["babbling", "conditions", "paired t", "p", "n (trials)", "paper p"],
                           tests)]
    out += _refinement_text(run)
    if run.failed:
        out += ["", f"failed trials ({len(run.failed)}):"]
        out += [f"  {trial_id}: {last_line(error)}" for trial_id, error in run.failed]
    return "\n".join(out)


def _refinement_text(run: Any) -> list[str]:
    """The refinement arm's learning curves, apart from the paper protocol's tables."""
    from experiments.analysis.refinement_summary import (
        CURVE_HEAD,
        curve_rows,
        has_refinement,
        learning_curves,
    )

    if not has_refinement(run.rows):
        return []
    rows = curve_rows(learning_curves(run), run.condition_names)
    return ["", "G2P refinement, NOT the paper's protocol (round 0: the paper's attempt; "
            "mean [95 % CI]):", _table(list(CURVE_HEAD), rows)]


def _paper_p(babbling: str, step: tuple[int, int]) -> str:
    from experiments import paper_reference

    p = paper_reference.DFA_P_VALUE_C2_C3.get(babbling) if step == (2, 3) else None
    return "" if p is None else f"~{p}"


def _table(headers: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """Columns padded to their widest cell, two spaces apart, a rule under the headings."""
    widths = [max(len(str(x)) for x in column) for column in zip(headers, *rows, strict=True)]
    lines = [headers, ["-" * w for w in widths], *rows]
    return "\n".join("  ".join(str(x).ljust(w) for x, w in zip(line, widths, strict=True)).rstrip()
                     for line in lines)
