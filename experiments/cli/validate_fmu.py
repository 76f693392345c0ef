"""``tendon-cosim validate-fmu FILE.fmu``: print every finding about an FMU; exit 0 only if none."""

from __future__ import annotations

from pathlib import Path

import click

from experiments.cli.errors import CliError, ExitCode


@click.command("validate-fmu")
@click.argument("fmu", type=click.Path(path_type=Path))
@click.option("--kind", type=click.Choice(["CS", "ME"]), default=None,
              help="Interface to check when the FMU has both (default: CS if present).")
def validate_fmu(fmu: Path, kind: str | None) -> None:
    """Check FMU (safe extraction, fmpy validation, model structure, a smoke instantiation)."""
    from cosim.fmi import validate_fmu as run_checks

    if not fmu.is_file():
        raise CliError(f"{fmu}: no such file", ExitCode.BAD_INPUT)
    findings = run_checks(fmu, kind)
    for finding in findings:
        click.echo(f"{fmu}: {finding}")
    if findings:
        raise CliError(f"{len(findings)} finding(s) in {fmu} (listed above)", ExitCode.FAILURE)
    click.echo(f"{fmu}: no findings")
