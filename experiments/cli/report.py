"""``tendon-cosim report RUN_DIR``: write the run's figures and HTML report, print its path."""

from __future__ import annotations

from pathlib import Path

import click

from experiments.cli.paths import OutputPath


@click.command()
@click.argument("run_dir", type=click.Path(file_okay=False, path_type=Path))
@click.option(
    "--out",
    "out_dir",
    type=OutputPath("dir"),
    default=None,
    help="Directory for the report (default: RUN_DIR/report).",
)
@click.option(
    "--animation-s",
    type=click.FloatRange(min=0.0),
    default=None,
    help="Simulated seconds shown in the walking GIF (0: none; default 6).",
)
@click.option("--posterior-run", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="A run of the same design over posterior draws: each claim's "
                   "posterior-predictive probability of holding beside this run's verdict.")
@click.option("--no-progress", is_flag=True,
              help="No progress on stderr (a bar on a terminal, else a line every few "
                   "seconds).")
def report(run_dir: Path, out_dir: Path | None, animation_s: float | None,
           posterior_run: Path | None, no_progress: bool) -> None:
    """Write PNG figures and a self-contained HTML report of RUN_DIR's finished trials."""
    from experiments.presentation.report import ANIMATION_SECONDS, write_report

    seconds = ANIMATION_SECONDS if animation_s is None else animation_s
    page = write_report(run_dir, out_dir, animation_s=seconds,
                        progress=not no_progress, posterior_run=posterior_run)
    click.echo(str(page))
