"""``tendon-cosim validate-fmu FILE.fmu``: print every finding about an FMU; exit 0 only if none."""

from __future__ import annotations

import sys
from pathlib import Path

import click


@click.command("validate-fmu")
@click.argument("fmu", type=click.Path(path_type=Path))
@click.option("--kind", type=click.Choice(["CS", "ME"]), default=None,
              help="Interface to check when the FMU has both (default: CS if present).")
def validate_fmu(fmu: Path, kind: str | None) -> None:
    """Check FMU (safe extraction, fmpy validation, model structure, a smoke instantiation)."""
    from cosim.fmi import validate_fmu as run_checks

    if not fmu.is_file():
        click.echo(f"error: {fmu}: no such file", err=True)
        sys.exit(2)
    findings = run_checks(fmu, kind)
    for finding in findings:
        click.echo(f"{fmu}: {finding}")
    if findings:
        click.echo(f"{len(findings)} finding(s) in {fmu}", err=True)
        sys.exit(1)
    click.echo(f"{fmu}: no findings")
