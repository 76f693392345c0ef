"""The ``tendon-cosim`` command line. Each command lives in its own module of this package."""

from __future__ import annotations

import importlib
import sys

import click

# command name -> "module:attribute"; imported lazily so `tendon-cosim --help` stays fast.
COMMANDS: dict[str, str] = {
    "simulate": "experiments.cli.simulate:simulate",
    "validate-fmu": "experiments.cli.validate_fmu:validate_fmu",
    "animate": "experiments.cli.animate:animate",
    "run": "experiments.cli.run:run",
    "report": "experiments.cli.report:report",
    "export-fmu": "experiments.cli.export_fmu:export_fmu",
    "calibrate": "experiments.cli.calibrate:calibrate",
}


class LazyGroup(click.Group):
    """A click group whose sub-commands are imported only when used."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(COMMANDS)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        target = COMMANDS.get(cmd_name)
        if target is None:
            return None
        module_name, attr = target.split(":")
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name == module_name:
                return None
            raise
        return getattr(module, attr)


@click.group(cls=LazyGroup)
@click.version_option(package_name="tendon-cosim")
def cli() -> None:
    """tendon-cosim: co-simulation of tendon-driven legged robots."""


def main() -> None:
    """Console entry point; errors of the framework exit with status 1 and a one-line message."""
    from cosim.errors import CosimError

    try:
        cli.main(standalone_mode=False)
    except click.exceptions.Abort:
        click.echo("aborted", err=True)
        sys.exit(130)
    except click.ClickException as exc:
        exc.show()
        sys.exit(exc.exit_code)
    except CosimError as exc:
        click.echo(f"error: {exc}", err=True)
        sys.exit(1)
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
