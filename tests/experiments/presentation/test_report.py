"""The report of a real tiny run: self-contained HTML, one PNG per figure, the paper beside it."""

from __future__ import annotations

import re

import pytest
from PIL import Image

from experiments.batch.store import ResultStore
from experiments.errors import ReportError
from experiments.presentation.report import write_report

pytestmark = pytest.mark.slow  # every test here runs a batch of trials

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def report(tiny_sweep_run, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    return write_report(tiny_sweep_run, out, animation_s=0.5)


def _successes(run_dir, stiffness: float) -> int:
    with ResultStore(run_dir) as store:
        rows = store.trials(status="done")
    return sum(
        bool(r.metrics.get(f"c{c}.success"))
        for r in rows
        if r.sweep["plant.tendon_stiffness"] == stiffness
        for c in (1, 2, 3)
    )


def test_report_page_is_written_with_every_figure_as_a_png(report, tiny_sweep_run):
    names = {p.name for p in report.parent.glob("*.png")}
    expected = {"fig5_babbling.png", "fig6_foot_paths.png", "sweep.png", "sweep_tracking.png"}
    assert expected <= names
    for stiffness in (2000.0, 20000.0):
        stems = ["success", "spread", "fig7_dfa"]
        if _successes(tiny_sweep_run, stiffness):
            stems.append("speed")
        assert {f"{stem}_tendon_stiffness-{stiffness}.png" for stem in stems} <= names
    for png in report.parent.glob("*.png"):
        assert png.read_bytes()[:8] == PNG_MAGIC


def test_report_says_in_a_sentence_that_there_is_no_speed_where_nothing_walked(
    report, tiny_sweep_run
):
    page = report.read_text(encoding="utf-8")
    without = [s for s in (2000.0, 20000.0) if not _successes(tiny_sweep_run, s)]
    assert without, "the tiny run walked at every stiffness: this test needs a point without"
    for stiffness in without:
        assert not (report.parent / f"speed_tendon_stiffness-{stiffness}.png").exists()
    sentence = "no trial reached its success distance in the time limit, so there is no speed"
    assert page.count(sentence) == len(without)


def test_report_titles_the_animation_walking_only_if_the_trial_walked(report, tiny_sweep_run):
    page = report.read_text(encoding="utf-8")
    with ResultStore(tiny_sweep_run) as store:
        stepped = any(r.metrics.get("c3.stepped") for r in store.trials(status="done"))
    title = re.search(r"<h2>([^<]*Condition 3, last[^<]*)</h2>", page).group(1)
    if stepped:
        assert title.startswith(("Walking", "Tracking"))
    else:
        assert not title.startswith("Walking") and "Walking" not in title


@pytest.mark.slow
def test_report_shows_its_progress_on_stderr_naming_each_part(tiny_sweep_run, tmp_path, capsys):
    write_report(tiny_sweep_run, tmp_path, animation_s=0.0, progress=True)
    err = capsys.readouterr().err
    for part in ("summary", "example figures", "sweep figures", "trials at"):
        assert part in err
    assert "report" in err and "part" in err


def test_report_of_a_sweep_shows_spread_tracking_and_displacement_beside_the_success_figure(
    report,
):
    page = report.read_text(encoding="utf-8")
    success = re.search(r"Success rate (and speed )?vs plant.tendon_stiffness \(sweep.png\)",
                        page).start()
    tracking = page.index(
        "Spread, tracking and displacement vs plant.tendon_stiffness (sweep_tracking.png)"
    )
    assert page[success:tracking].count("<figure>") == 1  # the next figure after sweep.png
    assert "largest forward hip displacement in the time limit" in page


def test_report_page_is_self_contained(report):
    page = report.read_text(encoding="utf-8")
    sources = re.findall(r"src='([^']*)'", page)
    assert sources and all(s.startswith("data:image/") for s in sources)
    assert not re.search(r"(href|src)=['\"]?(http|//|file:)", page)
    assert len(sources) == len(list(report.parent.glob("*.png"))) + 1  # + the walking GIF


def test_report_holds_a_walking_animation_of_one_trial(report):
    with Image.open(report.parent / "walking.gif") as gif:
        assert gif.n_frames >= 5
    assert "data:image/gif;base64," in report.read_text(encoding="utf-8")


def test_report_puts_the_papers_numbers_beside_this_runs(report):
    page = report.read_text(encoding="utf-8")
    for paper_number in ("0.14, 0.18", "0.60, 0.53", "4.99", "2.23", "75 %", "~0.03", "~0.22"):
        assert paper_number in page
    assert page.count("This run beside the paper") == 2  # one table per stiffness


def test_report_shows_each_trials_success_as_k_of_n_with_a_wilson_interval(report, tiny_sweep_run):
    with ResultStore(tiny_sweep_run) as store:
        rows = store.trials(status="done")
    page = report.read_text(encoding="utf-8")
    for row in rows:
        k = int(bool(row.metrics["c2.success"]))
        assert f"{k}/1 = {100 * k} % [" in page


def test_report_of_a_directory_without_results_names_it(tmp_path):
    with pytest.raises(ReportError, match="no results database"):
        write_report(tmp_path)


def test_report_of_the_same_run_is_reproduced_byte_for_byte(report, tiny_sweep_run, tmp_path):
    again = write_report(tiny_sweep_run, tmp_path, animation_s=0.5)
    assert again.read_bytes() == report.read_bytes()
    for png in report.parent.glob("*.png"):
        assert (tmp_path / png.name).read_bytes() == png.read_bytes(), png.name


def test_report_writes_its_tables_as_markdown_with_the_cells_of_the_page(report):
    import html

    from experiments.analysis.claims import CLAIMS

    tables = (report.parent / "tables.md").read_text(encoding="utf-8")
    page = report.read_text(encoding="utf-8")
    assert tables.count("## This run beside the paper") == 2
    assert tables.count("## All trials") == 2
    rows = [ln for ln in tables.splitlines() if ln.startswith("| ") and "---" not in ln]
    # heads + quantities, heads + claims, heads + kinds x conditions + the perfect-map bound's
    # conditions
    assert len(rows) == 2 * (1 + 8) + 2 * (1 + len(CLAIMS)) + 2 * (1 + 6 + 3)
    for row in rows:
        for cell in row.strip("| ").split(" | "):
            assert f">{html.escape(cell)}</t" in page, cell


def test_report_judges_the_papers_claims_in_the_page_and_in_its_markdown(report):
    from experiments.analysis.claims import CLAIMS

    page = report.read_text(encoding="utf-8")
    tables = (report.parent / "tables.md").read_text(encoding="utf-8")
    assert page.count("The paper's claims on this run") == 2  # one table per stiffness
    assert tables.count("## The paper's claims on this run") == 2
    for claim in CLAIMS:
        assert claim.statement in page and claim.statement in tables



def test_report_draws_the_best_and_worst_trial_of_each_cell_from_its_series(
    report, tiny_sweep_run
):
    from experiments.analysis.summary import summarise_run
    from experiments.presentation.trial_figure import pick_trials

    picks = pick_trials(summarise_run(tiny_sweep_run))
    # one trial per babbling type and stiffness: one figure per cell, 2 x 2 x 3 conditions
    assert len(picks) == 12 and {p.rank for p in picks} == {"only"}
    names = sorted(p.name for p in report.parent.glob("trial_*.png"))
    assert len(names) == len(picks)
    page = report.read_text(encoding="utf-8")
    for name in names:
        assert (report.parent / name).read_bytes()[:8] == PNG_MAGIC
        assert f"({name})</figcaption>" in page
    for pick in picks:
        assert f"only trial {pick.trial_id}" in page


def test_a_sweep_label_too_long_for_a_file_name_is_named_by_its_hash():
    from experiments.presentation.report import SLUG_CHARACTERS, _slug

    short = _slug({"plant.tendon_stiffness": 2000.0})
    assert short == "_tendon_stiffness-2000.0"
    draw = {f"plant.leaves.part{i}.quantity_{i}": 0.123456789 * i for i in range(16)}
    long = _slug(draw)
    assert long.startswith("_point-") and len(long) < SLUG_CHARACTERS
    assert long == _slug(dict(reversed(list(draw.items()))))  # the same point, the same name
    assert long != _slug({**draw, "plant.leaves.part0.quantity_0": 1.0})
