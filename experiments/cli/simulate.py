"""``tendon-cosim simulate SYSTEM --out FILE.csv``: run a TOML system file, an SSP or one FMU.

Every output of every unit is recorded at every base step into a CSV whose first column is
``time`` (columns ``unit.variable``); ``--plot`` also draws them into a PNG. The stop time and
step default to the system file's ``[system]`` values (an SSP's DefaultExperiment and base-step
annotation, or an FMU's DefaultExperiment). Files
are written to temporary names and renamed at the end, so a failed run leaves nothing behind.
"""

from __future__ import annotations

import os
from pathlib import Path

import click

from cosim.errors import CosimError, MasterError
from cosim.temp_files import temp_beside


@click.command()
@click.argument("system", type=click.Path(path_type=Path))
@click.option("--stop-time", type=float, default=None, help="Stop time, s.")
@click.option("--step", type=float, default=None, help="Base (communication) step, s.")
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), required=True,
              help="CSV file to write (time first, then unit.variable columns).")
@click.option("--plot", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="PNG file to plot the outputs into, one panel per variable family and unit.")
@click.option("--plot-vars", multiple=True, metavar="PATTERN",
              help="Plot only the outputs matching PATTERN, shell-style on unit.variable, e.g. "
                   "'plant.q_*' (repeatable; default: every output).")
@click.option("--algorithm", type=click.Choice(["jacobi", "gauss-seidel"]), default=None,
              help="Master algorithm (default: the system file's, else jacobi).")
def simulate(system: Path, stop_time: float | None, step: float | None, out: Path,
             plot: Path | None, plot_vars: tuple[str, ...], algorithm: str | None) -> None:
    """Simulate SYSTEM (a .toml system file, an .ssp/.ssd or a single .fmu), write its outputs."""
    try:
        if plot is not None and plot.suffix.lower() != ".png":
            raise MasterError(f"--plot {plot}: the plot must be a .png file")
        if plot_vars and plot is None:
            raise MasterError("--plot-vars needs --plot FILE.png")
        built, start, stop, algo = _load(system, stop_time, step, algorithm)
        rec = _run(built, start, stop, algo)
        tmp_plot = _plot_to_temp(rec, built, plot, plot_vars) if plot is not None else None
        try:
            rec.to_csv(out)
        except BaseException:
            if tmp_plot is not None:
                Path(tmp_plot).unlink(missing_ok=True)
            raise
        if tmp_plot is not None:
            os.replace(tmp_plot, plot)
    except CosimError as exc:
        raise click.ClickException(str(exc)) from None
    click.echo(f"{out}: {len(rec)} samples of {len(rec.variables)} outputs, t = {start} .. "
               f"{rec.time[-1]:g} s" + (f"; plot {plot}" if plot is not None else ""))


def _load(path: Path, stop_time: float | None, step: float | None, algorithm: str | None):
    """(built system, start time, stop time, algorithm) from a system file or an FMU."""
    if not path.is_file():
        raise MasterError(f"{path}: no such file")
    suffix = path.suffix.lower()
    if suffix == ".toml":
        from cosim.system_file import load_system_file

        spec = load_system_file(path)
        start, stop = spec.start_time, stop_time if stop_time is not None else spec.stop_time
        base = step if step is not None else spec.base_step
        algorithm = algorithm or spec.algorithm
        where = f"{path} ([system] stop_time)"
        built = spec.build(_positive(base, "--step"))
    elif suffix in (".ssp", ".ssd"):
        from cosim.ssp import read_ssp

        spec = read_ssp(path)
        start, stop = spec.start_time, stop_time if stop_time is not None else spec.stop_time
        base = step if step is not None else spec.base_step
        if base is None:
            raise MasterError(f"{path}: give --step (the SSP has no osp:FixedStepAlgorithm)")
        algorithm = algorithm or spec.algorithm
        where = f"{path} (DefaultExperiment stopTime)"
        built = spec.build(_positive(base, "--step"))
    elif suffix == ".fmu":
        from cosim.fmu import load_fmu
        from cosim.system import System

        unit = load_fmu(path, path.stem.replace(".", "_"))
        default = getattr(getattr(unit, "description", None), "default_experiment", {}) or {}
        start = default.get("startTime") or 0.0
        stop = stop_time if stop_time is not None else default.get("stopTime")
        base = step if step is not None else default.get("stepSize")
        if base is None:
            raise MasterError(f"{path}: give --step (the FMU has no DefaultExperiment stepSize)")
        where = f"{path} (DefaultExperiment stopTime)"
        system = System(unit.name)
        system.add_unit(unit)
        built = system.build(_positive(base, "--step"))
    else:
        raise MasterError(f"{path}: SYSTEM must be a .toml system file, an .ssp/.ssd or an .fmu, "
                          f"not '{suffix}'")
    if stop is None:
        raise MasterError(f"give --stop-time; none in {where}")
    if not stop > start:
        raise MasterError(f"--stop-time {stop} s must be after the start time {start} s")
    return built, start, stop, algorithm or "jacobi"


def _positive(value: float, option: str) -> float:
    if not value > 0:
        raise MasterError(f"{option} {value} must be > 0 s")
    return value


def _run(built, start: float, stop: float, algorithm: str):
    """Run with a progress bar; every output recorded at every tick."""
    from tqdm import tqdm

    from cosim.master import Master

    master = Master(built, algorithm)
    rec = master.record(built.outputs())
    master.initialize(start)
    total = master.tick_of(stop)
    chunk = max(1, total // 200)
    try:
        with tqdm(total=total, unit="step", desc=built.name, disable=None) as bar:
            while master.tick < total:
                target = min(master.tick + chunk, total)
                master.run(start + target * built.base_step)
                bar.update(target - bar.n)
    finally:
        master.close()
    return rec


def _plot_to_temp(rec, built, plot: Path, patterns: tuple[str, ...]) -> str:
    """Draw the recorded outputs matching ``patterns`` (all without) into a temporary PNG beside
    ``plot``; a pattern that matches no output is an error naming it."""
    from fnmatch import fnmatchcase

    from experiments.figures import outputs_figure, save_figure

    names = list(rec.variables)
    for pattern in patterns:
        if not any(fnmatchcase(n, pattern) for n in names):
            raise MasterError(f"--plot-vars {pattern!r} matches no output of system "
                              f"'{built.name}' (outputs: {', '.join(names)})")
    if patterns:
        names = [n for n in names if any(fnmatchcase(n, p) for p in patterns)]
    units = {n: built.resolve(n)[1].unit for n in names}
    fig = outputs_figure(rec.time, {n: rec[n] for n in names}, units, built.name)
    plot.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = temp_beside(plot, suffix=".png")
    os.close(fd)
    try:
        save_figure(fig, Path(tmp))
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return tmp
