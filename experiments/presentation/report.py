"""The report of one run: PNG figures and one self-contained HTML page (images inlined base64).

``write_report(RUN_DIR)`` -> ``RUN_DIR/report/index.html`` beside ``RUN_DIR/report/*.png``: the
reference check's verdict (trials repeated on the other plant backend), the paper's claims each
judged on this run (:mod:`experiments.analysis.claims`), the paper's Figures 5-7 for one example
trial (the first seed run with both babbling types), success rates with Wilson 95 % intervals,
successes made by stepping, speeds, spreads, a table of this run beside the paper's numbers, DFA
tests, tracking errors, failed trials, and for sweep configs a success-rate and speed vs
swept-parameter figure and a spread, path-deviation and hip-displacement one. A run with
``[sensitivity]`` gets the sensitivity section (``experiments.presentation.sensitivity_report``) in
place of the per-point tables and sweep figures; a run with G2P refinement (not the paper's
protocol) its learning curves, in a section of their own
(:mod:`experiments.presentation.refinement_figure`). The HTML is written last and atomically, so a
report page never refers to figures that are not there.
"""

from __future__ import annotations

import base64
import functools
import hashlib
import html
import math
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from cosim.parameters import load_parameters
from experiments import paper_reference
from experiments.analysis import claims
from experiments.analysis import predictive_claims as predictive
from experiments.analysis.refinement_summary import has_refinement
from experiments.analysis.statistics import Interval, mean_interval
from experiments.analysis.summary import (
    BOUND,
    CONDITION_COLUMNS,
    GroupSummary,
    RunSummary,
    bound_cells,
    condition_cells,
    format_interval,
    format_paper_value,
    paper_comparison,
    point_bound,
    summarise_run,
)
from experiments.batch.progress import progress_bar
from experiments.batch.reference_check import ReferenceCheck
from experiments.batch.store import ResultStore, TrialRow
from experiments.presentation import figures, trial_figure

REPORT_DIR_NAME = "report"
TABLES_NAME = "tables.md"
"""The report's tables as Markdown, beside index.html: what the project's docs quote."""
SUCCESS_CONDITION = 2
"""The condition of the paper's headline success comparison and of sweep figures."""
SWEEP_CONDITIONS = (2, 3)
"""Conditions shown against a swept parameter (those where the paper's biped walks)."""
ANIMATED_CONDITION = 3
"""The condition of the walking animation (the paper: both babbling types walk there)."""
ANIMATION_SECONDS = 6.0
"""Simulated time shown in the animation: the last seconds of the condition's record."""
ANIMATION_FPS = 10.0
REPORT_PROGRESS_EVERY_S = 0.0
"""Seconds between two progress lines of the report where stderr is not a terminal: none, a
line per part (a report has a dozen or so)."""


def write_report(
    run_dir: str | Path,
    out_dir: str | Path | None = None,
    *,
    animation_s: float = ANIMATION_SECONDS,
    progress: bool | None = None,
    posterior_run: str | Path | None = None,
) -> Path:
    """Write the figures and the HTML report of RUN_DIR; return the HTML file's path.

    ``animation_s`` is the simulated time shown in the tracking GIF (0: no animation).
    ``posterior_run``: a run of the same design over posterior draws, whose claims'
    posterior-predictive probabilities of holding stand beside this run's verdicts
    (:mod:`experiments.analysis.predictive_claims`). A run over posterior draws shows its own.
    ``progress`` shows the report's parts on stderr as they are built: a bar on a terminal, a
    line every few seconds elsewhere (None: only on a terminal).
    """
    summary = summarise_run(run_dir)
    probabilities = (None if posterior_run is None else
                     predictive.probabilities_by_key(summarise_run(posterior_run)))
    out = Path(out_dir) if out_dir is not None else summary.run_dir / REPORT_DIR_NAME
    out.mkdir(parents=True, exist_ok=True)
    sections = _Sections(summary, out, animation_s, probabilities)
    sections.build(progress)
    _write_atomically(out / TABLES_NAME, sections.markdown_text())
    page = out / "index.html"
    _write_atomically(page, sections.html())
    return page


def _write_atomically(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


class _Sections:
    """Builds figures and HTML fragments of a report in order; knows where files go."""

    def __init__(self, summary: RunSummary, out: Path, animation_s: float,
                 probabilities: dict[str, predictive.PredictiveClaim] | None = None) -> None:
        self.s = summary
        self.probabilities = probabilities
        self.out = out
        self.animation_s = animation_s
        self.parts: list[str] = []
        self.markdown: list[str] = []
        self.example = _example_trials(summary)
        self.store = ResultStore(summary.run_dir)

    def build(self, progress: bool | None = None) -> None:
        """Build every part in page order, with a progress bar naming the part being built."""
        steps: list[tuple[str, Callable[[], None]]] = [
            ("summary", self._header),
            ("reference check", self._reference_check),
        ]
        if self.s.config.get("sensitivity"):
            steps += [("example figures", self._example_figures),
                      ("sensitivity", self._sensitivity)]
        elif predictive.is_posterior_run(self.s):  # the pooled claims first, then each draw
            steps += [("the paper's claims", self._claims),
                      ("comparison with the paper", self._headline_table),
                      ("example figures", self._example_figures),
                      ("posterior draws", self._posterior_draws)]
        else:
            steps += [("comparison with the paper", self._headline_table),
                      ("the paper's claims", self._claims),
                      ("example figures", self._example_figures)]
            for point, groups in _by_sweep_point(self.s.groups):
                label = f"trials at {_kv(point)}" if point else "all trials"
                steps.append((label, functools.partial(self._point_section, point, groups)))
            steps.append(("sweep figures", self._sweep_figures))
        if has_refinement(self.s.rows):
            steps.append(("refinement learning curves", self._refinement))
        steps += [
            ("best and worst trials", self._trial_figures),
            ("animation", self._animation),
            ("failed trials", self._failures),
        ]
        enabled = sys.stderr.isatty() if progress is None else progress
        bar = progress_bar(len(steps), "report", "part", enabled=enabled,
                           every_s=REPORT_PROGRESS_EVERY_S)
        try:
            for label, step in steps:
                bar.set_postfix_str(label)
                step()
                bar.update(1)
        finally:
            bar.close()
            self.store.close()

    def html(self) -> str:
        title = html.escape(
            f"tendon-cosim report: {self.s.config.get('name', self.s.run_dir.name)}"
        )
        return (
            "<!DOCTYPE html>\n<html><head><meta charset='utf-8'>"
            f"<title>{title}</title><style>{_CSS}</style></head><body>"
            f"<h1>{title}</h1>" + "\n".join(self.parts) + "</body></html>\n"
        )

    def markdown_text(self) -> str:
        """The run's tables in Markdown: the reference verdict, this run beside the paper and
        the per-condition results, per sweep point."""
        name = self.s.config.get("name", self.s.run_dir.name)
        return f"# tendon-cosim tables: {name}\n\n" + "\n\n".join(self.markdown) + "\n"

    # -- sections ------------------------------------------------------------------------------
    def _header(self) -> None:
        c = self.s.counts
        versions = self.s.rows[0].versions if self.s.rows else {}
        walls = [r.durations["total"] for r in self.s.rows if "total" in r.durations]
        total = float(np.mean(walls)) if walls else math.nan
        self.parts.append(
            "<p>Simulation results of this run, beside the paper's hardware results. "
            "A simulation is not the hardware: the numbers below are what the model gave, with "
            "95 % intervals; nothing was tuned to match the paper.</p>"
            f"<p>Run directory: <code>{html.escape(str(self.s.run_dir.resolve()))}</code>. "
            "Trials: "
            + ", ".join(f"{k} {v}" for k, v in c.items())
            + f". Mean trial wall time: {total:.1f} s.</p>"
            + (f"<p>Package versions: {html.escape(_kv(versions))}</p>" if versions else "")
            + (
                f"<p>Swept: {html.escape(', '.join(self.s.sweep_keys))}</p>"
                if self.s.sweep_keys
                else ""
            )
        )

    def _reference_check(self) -> None:
        check = self.s.reference
        if check is not None:
            self.parts.append(_reference_section(check))
            pairs = len(check.pairs)
            verdict = "every metric agrees" if check.ok else "the check FAILED"
            self.markdown.append(
                f"Reference check: {pairs} trial(s) repeated on the other plant backend; "
                f"{verdict} within {check.atol:g} + {check.rtol:g} x |value|."
            )

    def _headline_table(self) -> None:
        posterior = predictive.is_posterior_run(self.s)
        for j, (point, groups) in enumerate(_by_sweep_point(self.s.groups)):
            label = f" (posterior draw {j})" if posterior else f" ({_kv(point)})" if point else ""
            self.parts.append(f"<h2>This run beside the paper{html.escape(label)}</h2>")
            self.parts.append(_comparison_table(groups, self._rows()))
            table = markdown_table(COMPARISON_HEAD, comparison_rows(groups, self._rows()))
            self.markdown.append(f"## This run beside the paper{label}\n\n{table}")

    def _claims(self) -> None:
        if predictive.is_posterior_run(self.s):
            self._predictive_claims()
            return
        head, note = list(claims.CLAIMS_HEAD), claims.CLAIMS_NOTE
        if self.probabilities is not None:
            head.append(predictive.PROBABILITY_HEAD)
            note += " " + predictive.PREDICTIVE_NOTE
        for point, results in claims.evaluate_claims(self.s):
            label = f" ({_kv(point)})" if point else ""
            rows = claims.claim_rows(results)
            if self.probabilities is not None:
                rows = [[*row, predictive.probability_cell(self.probabilities, r.claim.key)]
                        for row, r in zip(rows, results, strict=True)]
            self._claims_table(f"The paper's claims on this run{label}", head, rows, note)

    def _predictive_claims(self) -> None:
        """A run over posterior draws: each claim's probability of holding, not a table per
        draw."""
        by_key = {c.key: c for c in claims.CLAIMS}
        head = ["claim", "paper", "paper source", "quantity", "relation",
                predictive.PROBABILITY_HEAD]
        for point, results in predictive.predictive_claims(self.s):
            label = f" ({_kv(point)})" if point else ""
            rows = [[p.statement, by_key[p.key].paper, by_key[p.key].source,
                     by_key[p.key].quantity,
                     f"{by_key[p.key].relation} {by_key[p.key].boundary * by_key[p.key].scale:g}",
                     predictive.format_probability(p)] for p in results]
            self._claims_table(f"The paper's claims over the posterior draws{label}", head,
                               rows, f"{claims.CLAIMS_NOTE} {predictive.PREDICTIVE_NOTE}")

    def _claims_table(self, title: str, head: Sequence[str], rows: list[list[str]],
                      note: str) -> None:
        self.parts.append(f"<h2>{html.escape(title, quote=False)}</h2>")
        self.parts.append(_html_table(head, rows) + f"<p class='note'>{html.escape(note)}</p>")
        self.markdown.append(f"## {title}\n\n{markdown_table(head, rows)}\n\n{note}")

    def _example_figures(self) -> None:
        if not self.example:
            self.parts.append("<p>No seed ran with every babbling type: no example figures.</p>")
            return
        series = {kind: self.store.load_series(row_id) for kind, row_id in self.example.items()}
        rows = {r.trial_id: r for r in self.s.rows}
        spreads = {
            kind: {leg: rows[tid].metrics.get(f"spread_{leg}") for leg in ("l", "r")}
            for kind, tid in self.example.items()
        }
        seeds = sorted({rows[t].seed for t in self.example.values()})
        self.parts.append(f"<h2>Example trial (seed {', '.join(map(str, seeds))})</h2>")
        if _has(series, "babbling.q_hip_l", "desired.q", "desired.foot"):
            fig = figures.babbling_figure(series, spreads, _joint_limits(self.s.config))
            self._figure("fig5_babbling.png", fig, "Babbling data and desired path (Figure 5)")
        if _has(series, "desired.foot"):
            fig = figures.foot_paths_figure(
                series, self.s.condition_names, _hip_heights(self.s.config),
                foot_radius_m=_foot_radius(self.s.config),
            )
            self._figure("fig6_foot_paths.png", fig, "Desired vs obtained foot paths (Figure 6)")

    def _point_section(self, point: dict[str, Any], groups: list[GroupSummary]) -> None:
        tag = _slug(point)
        label = f" at {_kv(point)}" if point else ""
        self.parts.append(f"<h2>All trials{html.escape(label)}</h2>")
        self.parts.append(_condition_table(groups, self.s.condition_names))
        table = markdown_table(CONDITION_HEAD, condition_rows(groups, self.s.condition_names))
        bound = f"\n\n{BOUND_NOTE}" if point_bound(groups) else ""
        self.markdown.append(f"## All trials{label}\n\n{table}\n\n{spread_line(groups)}{bound}")
        alphas = {g.babbling: {c: v.alphas for c, v in g.conditions.items()} for g in groups}
        rates = {g.babbling: {c: v.success_rate for c, v in g.conditions.items()} for g in groups}
        speeds = {g.babbling: {c: v.speeds_m_s for c, v in g.conditions.items()} for g in groups}
        spreads = {g.babbling: g.spread_by_leg for g in groups}
        self._figure(f"success{tag}.png", figures.success_rate_figure(rates), "Success rates")
        if any(v for by_c in speeds.values() for v in by_c.values()):
            self._figure(f"speed{tag}.png", figures.speed_figure(speeds), "Walking speeds")
        else:
            self.parts.append(
                "<p>Walking speed: no trial reached its success distance in the time limit, so "
                "there is no speed to show.</p>"
            )
        self._figure(f"spread{tag}.png", figures.spread_figure(spreads), "Spread per leg")
        self._figure(f"fig7_dfa{tag}.png", figures.dfa_figure(alphas), "DFA alpha (Figure 7)")
        self.parts.append(_dfa_test_table(groups))

    def _posterior_draws(self) -> None:
        """A run over posterior draws: one line in place of a section per draw."""
        draws = len(_by_sweep_point(self.s.groups))
        self.parts.append(
            f"<h2>Posterior draws</h2><p>{draws} sweep points: the design at each posterior "
            "draw, numbered as above (its parameters are the point's keys, in "
            "<code>tendon-cosim summary RUN_DIR --format json</code>). The claims above pool "
            "them.</p>")

    def _sweep_figures(self) -> None:
        if len(self.s.sweep_keys) > 1:
            self.parts.append(
                "<p>Several parameters swept together: no figure against one of them; see the "
                "per-point tables above.</p>"
            )
        if len(self.s.sweep_keys) != 1:
            return
        key = self.s.sweep_keys[0]
        kinds = sorted({g.babbling for g in self.s.groups})
        values = sorted({g.sweep[key] for g in self.s.groups})
        cids = sorted({c for g in self.s.groups for c in g.conditions if c in SWEEP_CONDITIONS})
        rates: dict[int, dict[str, list[Interval | None]]] = {c: {} for c in cids}
        speeds: dict[int, dict[str, list[Interval | None]]] = {c: {} for c in cids}
        for kind in kinds:
            by_value = {g.sweep[key]: g for g in self.s.groups if g.babbling == kind}
            for cid in cids:
                conds = [by_value[v].conditions.get(cid) if v in by_value else None for v in values]
                rates[cid][kind] = [c.success_rate if c else None for c in conds]
                speeds[cid][kind] = [c.speed if c else None for c in conds]
        self.parts.append(f"<h2>Sweep over {html.escape(key)}</h2>")
        if cids:
            walked = any(iv is not None for by_k in speeds.values() for v in by_k.values()
                         for iv in v)
            fig = figures.sweep_figure(key, values, rates, speeds if walked else None)
            caption = f"Success rate and speed vs {key}" if walked else f"Success rate vs {key}"
            self._figure("sweep.png", fig, caption)
            if not walked:
                self.parts.append(
                    "<p>No trial at any swept value reached its success distance: no speed "
                    "to show.</p>"
                )
        self._sweep_tracking_figure(key, kinds, values)

    def _sweep_tracking_figure(self, key: str, kinds: list[str], values: list[Any]) -> None:
        """Spread, path deviation and hip displacement vs the swept value: what the success
        figure cannot show when no trial walks. Every condition, the air included (the inverse
        map's tracking without contact is the baseline of the others)."""
        cids = sorted({c for g in self.s.groups for c in g.conditions})
        spreads: dict[str, list[Interval | None]] = {}
        deviations: dict[int, dict[str, list[Interval | None]]] = {c: {} for c in cids}
        displacements: dict[int, dict[str, list[Interval | None]]] = {c: {} for c in cids}
        for kind in kinds:
            by_value = {g.sweep[key]: g for g in self.s.groups if g.babbling == kind}
            groups = [by_value.get(v) for v in values]
            spreads[kind] = [g.spread if g else None for g in groups]
            for cid in cids:
                conds = [g.conditions.get(cid) if g else None for g in groups]
                deviations[cid][kind] = [_mean(c.path_deviation_m) if c else None for c in conds]
                displacements[cid][kind] = [
                    _mean(c.max_displacements_m) if c else None for c in conds
                ]
        fig = figures.sweep_tracking_figure(key, values, spreads, deviations, displacements)
        self._figure("sweep_tracking.png", fig, f"Spread, tracking and displacement vs {key}")
        self.parts.append(
            "<p class='note'>Why trials walk or not: spread of the babbling data (mean over "
            "trials and legs), RMS distance of the foot to the desired path (mean over trials "
            "and legs) and the largest forward hip displacement in the time limit (mean over "
            "trials; a walk is the condition's success distance, 40 cm in the paper), each with "
            "a 95 % t interval.</p>"
        )

    def _trial_figures(self) -> None:
        picks = trial_figure.pick_trials(self.s, pooled=bool(self.s.config.get("sensitivity")))
        if not picks:
            return
        self.parts.append(
            "<h2>Best and worst trial of each babbling type and condition</h2><p class='note'>"
            "Best: the largest peak hip travel in the time limit (to 1 mm; ties: the sooner at "
            "the success distance, then the smaller path deviation); worst: the smallest. Each "
            "title gives the net travel (where the hip ended) beside the peak: a push can carry "
            "the hip forward and let it roll back. Success is the hip reaching the success "
            "distance from its start within the time limit (the record stops there, so a "
            "success's net travel is that distance). Joint angles against the desired ones, the "
            "six motors' PWM and the feet's normal loads over the last seconds of the record, "
            "hip travel over all of it.</p>"
        )
        distances = _success_distances(self.s.config)
        for pick in picks:
            series = self.store.load_series(pick.trial_id)
            if not trial_figure.has_series(series, pick.condition_id):
                continue
            title = trial_figure.pick_title(
                pick, self.s.condition_names.get(pick.condition_id, ""),
                trial_figure.net_travel(series, pick.condition_id))
            fig = trial_figure.trial_figure(
                series, pick.condition_id, title, distances.get(pick.condition_id),
                colour=trial_figure.colour_of(pick.babbling),
            )
            self._figure(trial_figure.file_name(pick, _slug(pick.sweep)), fig, title)

    def _refinement(self) -> None:
        """The refinement arm (not the paper's protocol): learning curves and their table."""
        from experiments.analysis.refinement_summary import CURVE_HEAD, curve_rows, learning_curves
        from experiments.presentation.refinement_figure import learning_curve_figure

        curves = learning_curves(self.s)
        names = self.s.condition_names
        title = "G2P refinement: a second arm, not the paper's protocol"
        self.parts.append(
            f"<h2>{title}</h2><p class='note'>After each attempt, the attempt's samples join "
            "the leg's training set and the map is retrained from its weights; round 0 is the "
            "paper's attempt. Every number above is the paper's protocol; these are not.</p>")
        self._figure("refinement.png", learning_curve_figure(curves, names),
                     "Success rate, path deviation and speed vs refinement round")
        rows = curve_rows(curves, names)
        self.parts.append(_html_table(CURVE_HEAD, rows))
        self.markdown.append(f"## {title}\n\n{markdown_table(CURVE_HEAD, rows)}")

    def _sensitivity(self) -> None:
        from experiments.presentation.sensitivity_report import sensitivity_section

        self.markdown.append(sensitivity_section(self.s.run_dir, self.parts.append,
                                                 self._figure, markdown_table))

    def _animation(self) -> None:
        if not self.example or self.animation_s <= 0:
            return
        kind, trial_id = _animated_trial(self.example, self._rows())
        series = self.store.load_series(trial_id)
        run = _condition_run(series, ANIMATED_CONDITION, self.animation_s)
        if run is None:
            self.parts.append(f"<p>No Condition {ANIMATED_CONDITION} record to animate.</p>")
            return
        from models.render import animate_run

        ground = (self.s.config.get("plant") or {}).get("ground_height")
        gif = animate_run(
            run,
            self.out / "walking.gif",
            params=_parameter_file(self.s.config),
            fps=ANIMATION_FPS,
            ground_height=None if ground is None else float(ground),
        )
        data = base64.b64encode(gif.read_bytes()).decode("ascii")
        span = run["time"][-1] - run["time"][0]
        what = _animation_title(self._rows()[trial_id].metrics)
        self.parts.append(
            f"<h2>{what}: {kind} babbling, Condition {ANIMATED_CONDITION}, last {span:.3g} s "
            f"(trial {html.escape(trial_id)})</h2>"
            f"<img alt='{what.split(' ')[0].lower()} animation' "
            f"src='data:image/gif;base64,{data}'>"
            "<p class='note'>walking.gif</p>"
        )

    def _rows(self) -> dict[str, TrialRow]:
        return {r.trial_id: r for r in self.s.rows}

    def _failures(self) -> None:
        if not self.s.failed:
            return
        items = "".join(
            f"<li><code>{html.escape(t)}</code>: <pre>{html.escape(e[-2000:])}</pre></li>"
            for t, e in self.s.failed
        )
        self.parts.append(f"<h2>Failed trials ({len(self.s.failed)})</h2><ul>{items}</ul>")

    def _figure(self, name: str, fig: Any, caption: str) -> None:
        path = figures.save_figure(fig, self.out / name)
        data = base64.b64encode(path.read_bytes()).decode("ascii")
        self.parts.append(
            f"<figure><img alt='{html.escape(caption)}' src='data:image/png;base64,{data}'>"
            f"<figcaption>{html.escape(caption)} ({html.escape(name)})</figcaption></figure>"
        )


COMPARISON_HEAD = ("quantity", "paper, naive", "this run, naive", "paper, natural",
                   "this run, natural", "paper source")
CONDITION_HEAD = ("babbling", "condition", *(heading for _, heading in CONDITION_COLUMNS))


def comparison_rows(groups: list[GroupSummary], rows: dict[str, TrialRow]) -> list[list[str]]:
    """Cells (plain text) of the table of this run beside the paper, in ``COMPARISON_HEAD``
    order: one row per quantity of ``paper_reference.comparison_rows()``."""
    by_kind = {g.babbling: g for g in groups}
    ours = {kind: paper_comparison(by_kind.get(kind), rows) for kind in ("naive", "natural")}
    out = []
    for i, ref in enumerate(paper_reference.comparison_rows()):
        cells = [ref.quantity]
        for kind in ("naive", "natural"):
            cells += [format_paper_value(ref.quantity, getattr(ref, kind)), ours[kind][i]]
        cells.append(ref.source)
        out.append(cells)
    return out


def _comparison_table(groups: list[GroupSummary], rows: dict[str, TrialRow]) -> str:
    return _html_table(COMPARISON_HEAD, comparison_rows(groups, rows)) + (
        "<p class='note'>This run: mean [95 % CI]; success rates k/n [Wilson 95 %]; p from "
        "a paired t-test of the per-trial alphas (mean of the legs), the same trials in both "
        "conditions, as in the claims table (the paper does not name its test).</p>"
    )


def _html_table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A table of plain-text cells, escaped."""
    th = "".join(f"<th>{html.escape(h)}</th>" for h in head)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in rows
    )
    return f"<table><tr>{th}</tr>{body}</table>"


def markdown_table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """The same cells as a Markdown (pipe) table."""
    def line(cells: Sequence[str]) -> str:
        return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"

    return "\n".join([line(head), line(["---"] * len(head)), *(line(r) for r in rows)])


def condition_rows(groups: list[GroupSummary], names: dict[int, str]) -> list[list[str]]:
    """Cells (plain text) of the per-condition table, in ``CONDITION_HEAD`` order: each group's
    conditions, then the perfect-map bound's (one track each)."""
    out = []
    for g in groups:
        for cid, c in g.conditions.items():
            out.append([g.babbling, f"{cid}: {names.get(cid, '')}",
                        *condition_cells(c).values()])
    for cid, c in sorted(point_bound(groups).items()):
        out.append([BOUND, f"{cid}: {names.get(cid, '')}", *bound_cells(c).values()])
    return out


BOUND_NOTE = (
    "Perfect-map bound: the same path tracked, open loop from the same start, through the "
    "plant's own inverse map (inverse dynamics, tendon tensions and the tendon-motor law, "
    "models/perfect_map.py) instead of a learned one; one track per condition. Where it walks "
    "and a learned map does not, the map limits walking; where it fails too, the plant and the "
    "open-loop protocol do."
)


def spread_line(groups: list[GroupSummary]) -> str:
    """Mean spread per babbling type, one line."""
    spreads = "; ".join(f"{g.babbling}: {format_interval(g.spread)}" for g in groups)
    return f"Spread, mean [95 % CI] over legs and trials: {spreads}"


def _condition_table(groups: list[GroupSummary], names: dict[int, str]) -> str:
    table = _html_table(CONDITION_HEAD, condition_rows(groups, names))
    note = f"<p class='note'>{html.escape(BOUND_NOTE)}</p>" if point_bound(groups) else ""
    return f"{table}<p>{html.escape(spread_line(groups))}</p>{note}"


def _reference_section(check: ReferenceCheck) -> str:
    """The twin check: each reference pair, how many metrics agree and the largest difference."""
    head = ("<tr><th>trial</th><th>plant</th><th>reference trial</th><th>reference plant</th>"
            "<th>metrics compared</th><th>largest difference</th><th>verdict</th></tr>")
    rows = []
    for p in check.pairs:
        w = p.worst
        worst = (f"{w.difference:.3g} in {html.escape(w.key)} ({html.escape(repr(w.value))} "
                 f"against {html.escape(repr(w.reference))})" if w is not None else "")
        verdict = {"agree": "agree", "differ": f"<b>differ in {len(p.mismatches)}</b>",
                   "unfinished": "<b>not finished</b>"}[p.status]
        cells = [f"<code>{html.escape(p.trial_id)}</code>", html.escape(p.backend),
                 f"<code>{html.escape(p.reference_id)}</code>", html.escape(p.reference_backend),
                 str(p.compared), worst, verdict]
        rows.append("<tr>" + "".join(f"<td>{x}</td>" for x in cells) + "</tr>")
    verdict = ("Every metric agrees" if check.ok else "<b>The check failed</b>: the results "
               "below are not vouched for by the reference plant")
    return (
        "<h2>Reference check</h2>"
        "<p>Trials run again on the other plant backend (the same equations, integrated by "
        f"Exudyn or by the compiled twin). {verdict} within {check.atol:g} + {check.rtol:g} "
        "x |value| (SI units). The reference trials are not counted in the results below.</p>"
        f"<table>{head}{''.join(rows)}</table>"
    )


def _dfa_test_table(groups: list[GroupSummary]) -> str:
    rows = []
    for g in groups:
        for (a, b), t in g.dfa_tests.items():
            paper = paper_reference.DFA_P_VALUE_C2_C3.get(g.babbling) if (a, b) == (2, 3) else None
            rows.append(
                f"<tr><td>{g.babbling}</td><td>{a} -> {b}</td><td>{t.statistic:.3g}</td>"
                f"<td>{t.p_value:.3g}</td><td>{t.n_a}, {t.n_b}</td>"
                f"<td>{'' if paper is None else f'~{paper}'}</td></tr>"
            )
    if not rows:
        return "<p>DFA tests: too few alpha values for a test.</p>"
    head = (
        "<tr><th>babbling</th><th>conditions</th><th>paired t</th><th>p</th><th>n (trials)</th>"
        "<th>paper p</th></tr>"
    )
    title = ("<h3>DFA alpha between conditions (paired t-test of the per-trial alphas, mean of "
             "the legs)</h3>")
    return f"{title}<table>{head}{''.join(rows)}</table>"


def _example_trials(summary: RunSummary) -> dict[str, str]:
    """Babbling type -> trial id of the first seed run with every type, at the first sweep point."""
    first_point = summary.groups[0].sweep
    kinds = sorted({g.babbling for g in summary.groups})
    groups = [g for g in summary.groups if g.sweep == first_point]
    seed_sets = [set(g.seeds) for g in groups]
    common = sorted(set.intersection(*seed_sets)) if len(groups) == len(kinds) else []
    if not common:
        return {}
    seed = common[0]
    return {g.babbling: g.trial_ids[g.seeds.index(seed)] for g in groups}


def _animated_trial(example: dict[str, str], rows: dict[str, Any]) -> tuple[str, str]:
    """The example trial to animate: one that walked in the animated condition, natural first."""
    kinds = sorted(example, key=lambda k: k != "natural")
    walked = [k for k in kinds if rows[example[k]].metrics.get(f"c{ANIMATED_CONDITION}.success")]
    kind = (walked or kinds)[0]
    return kind, example[kind]


def _animation_title(metrics: dict[str, Any]) -> str:
    """What the animated trial does in the animated condition, in the words of its metrics."""
    c = ANIMATED_CONDITION
    if metrics.get(f"c{c}.stepped"):
        return "Walking"
    if metrics.get(f"c{c}.success"):
        return "Reaching the success distance without stepping"
    return "Tracking (no example trial reached the success distance)"


def _condition_run(
    series: dict[str, np.ndarray], cid: int, seconds: float
) -> dict[str, np.ndarray] | None:
    """The last ``seconds`` of condition ``cid``'s record, keys without the ``c<k>.`` prefix."""
    prefix = f"c{cid}."
    run = {
        k[len(prefix) :]: np.asarray(v, float) for k, v in series.items() if k.startswith(prefix)
    }
    if "time" not in run or len(run["time"]) < 2:
        return None
    keep = run["time"] >= run["time"][-1] - seconds
    return {k: v[keep] for k, v in run.items() if v.shape == keep.shape}


def _by_sweep_point(groups: list[GroupSummary]) -> list[tuple[dict[str, Any], list[GroupSummary]]]:
    points: list[tuple[dict[str, Any], list[GroupSummary]]] = []
    for g in groups:
        if points and points[-1][0] == g.sweep:
            points[-1][1].append(g)
        else:
            points.append((g.sweep, [g]))
    return points


def _hip_heights(config: dict[str, Any]) -> dict[int, float]:
    """Condition id -> hip height (m) of the gantry support, from the run's config."""
    out = {}
    for c in config.get("conditions", ()):
        if isinstance(c, dict) and "id" in c and "hip_height_m" in c:
            out[int(c["id"])] = float(c["hip_height_m"])
    return out


def _foot_radius(config: dict[str, Any]) -> float:
    """The foot ball's radius (m) of the run's parameter file."""
    return float(load_parameters(_parameter_file(config)).value("geometry.foot_radius"))


def _success_distances(config: dict[str, Any]) -> dict[int, float]:
    """Condition id -> success distance (m), from the run's config."""
    return {int(c["id"]): float(c["success_distance_m"]) for c in config.get("conditions", ())
            if isinstance(c, dict) and "id" in c and "success_distance_m" in c}


def _joint_limits(config: dict[str, Any]) -> figures.JointLimits | None:
    p = load_parameters(_parameter_file(config))
    keys = ("hip_min", "hip_max", "knee_min", "knee_max")
    if not all(f"joint_limits.{k}" in p for k in keys):
        return None
    return figures.JointLimits(*(float(p.value(f"joint_limits.{k}")) for k in keys))


def _parameter_file(config: dict[str, Any]) -> Path:
    """The run's parameter file: the config's, else the packaged paper biped."""
    if config.get("parameter_file"):
        return Path(config["parameter_file"])
    from models import PAPER_BIPED

    return Path(PAPER_BIPED)


def _has(series: dict[str, dict[str, np.ndarray]], *keys: str) -> bool:
    return all(k in s for s in series.values() for k in keys)


def _mean(values: Sequence[float]) -> Interval | None:
    """Mean of values with its plain 95 % t interval (not cut at 0); None without values."""
    return mean_interval(values) if values else None


def _kv(mapping: dict[str, Any]) -> str:
    return ", ".join(f"{k} = {v}" for k, v in sorted(mapping.items()))


SLUG_CHARACTERS = 80
"""Longest sweep label in a file name; a longer one (a posterior draw sets a dozen leaves) is
named by its hash, so that no figure's name exceeds what a file system takes."""


def _slug(point: dict[str, Any]) -> str:
    if not point:
        return ""
    text = "_".join(f"{k.split('.')[-1]}-{v}" for k, v in sorted(point.items()))
    if len(text) > SLUG_CHARACTERS:
        return "_point-" + hashlib.sha256(text.encode()).hexdigest()[:12]
    return "_" + "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in text)


_CSS = """
body { font-family: sans-serif; max-width: 1200px; margin: 2em auto; padding: 0 1em;
       color: #222; overflow-wrap: break-word; }
table { border-collapse: collapse; margin: 0.5em 0 1em; font-size: 0.9em; max-width: 100%; }
td, th { border: 1px solid #bbb; padding: 3px 8px; text-align: left; }
code { overflow-wrap: anywhere; }
th { background: #eee; }
figure { margin: 1em 0; }
img { max-width: 100%; }
figcaption, .note { font-size: 0.85em; color: #555; }
pre { white-space: pre-wrap; font-size: 0.8em; }
"""
