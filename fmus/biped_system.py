"""The paper's biped system (babbling or tracking controller -> biped plant) as units, as FMUs
and as SSP.

The same system three ways, so tools can be checked against each other: Python units
(:func:`native_biped_system`), the units exported as FMI 2.0 CS Python FMUs
(:func:`export_biped_fmus`, :func:`fmu_biped_system`) and those FMUs in one SSP archive
(:func:`export_biped_ssp`) that the project's master, FMPy and libcosim all run. The controller
(``babbler`` for ``kind`` "naive"/"natural", ``tracker`` for "tracking") drives the six motor
PWMs of the monolithic plant; the step is the study's 5 ms. The tracker's native twin is built
from the unit folder inside its FMU (:func:`unit_from_fmu`), so both use the same designed
trajectory and maps.
"""

from __future__ import annotations

import tempfile
import zipfile
from collections.abc import Mapping
from pathlib import Path

from cosim.fmi import load_fmu
from cosim.ssp import write_ssp
from cosim.system import System
from cosim.unit import Unit
from fmus.errors import FMUExportError
from models import PAPER_BIPED
from models.tendon_motor import CHANNELS

STEP = 0.005  # s, the study's control/communication step
KINDS = ("naive", "natural", "tracking")


def controller_name(kind: str) -> str:
    """The controller unit's name in the system: ``babbler`` or ``tracker``."""
    if kind not in KINDS:
        raise FMUExportError(f"unknown controller kind '{kind}', expected one of {KINDS}")
    return "tracker" if kind == "tracking" else "babbler"


def connections(controller: str = "babbler") -> tuple[tuple[str, str], ...]:
    """The six PWM connections controller -> plant."""
    return tuple((f"{controller}.pwm_{ch}", f"plant.pwm_{ch}") for ch in CHANNELS)


CONNECTIONS = connections("babbler")


def _wire(system: System, controller: str, seed: int, hip_height: float) -> System:
    for source, target in connections(controller):
        system.connect(source, target)
    if controller == "babbler":
        system.set_parameter("babbler.seed", seed)
    system.set_parameter("plant.hip_height", hip_height)
    return system


def native_biped_system(kind: str = "naive", seed: int = 0, hip_height: float = 0.40,
                        tracker: Unit | None = None) -> System:
    """Controller unit -> monolithic BipedPlant, Python units (the reference run). ``tracking``
    takes the tracker unit (e.g. :func:`unit_from_fmu` of the exported tracker FMU)."""
    from fmus.registry import UNITS

    controller = controller_name(kind)
    if kind == "tracking" and tracker is None:
        raise FMUExportError("the tracking system needs its tracker unit (tracker=...)")
    system = System(f"biped_{kind}")
    system.add_unit(tracker if kind == "tracking" else UNITS.build(f"babbling-{kind}", "babbler"))
    system.add_unit(UNITS.build("plant", "plant", {"parameter_file": PAPER_BIPED}))
    return _wire(system, controller, seed, hip_height)


def export_biped_fmus(folder: str | Path, kind: str = "naive", fmi: int = 2,
                      weights: Mapping[str, str | Path] | None = None,
                      runtime: str = "tendon-cosim") -> dict[str, Path]:
    """The controller and the plant as Python FMUs in ``folder`` (unit name -> file);
    ``tracking`` needs ``weights={"l": map file, "r": map file}``; ``runtime``: see
    :func:`fmus.python_export.export_python_fmu`."""
    from fmus.python_export import export_python_fmu

    controller = controller_name(kind)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    unit_kind = "tracking" if kind == "tracking" else f"babbling-{kind}"
    return {controller: export_python_fmu(unit_kind, fmi, folder / f"{controller}_{kind}.fmu",
                                          args={"weights": dict(weights)} if weights else None,
                                          runtime=runtime),
            "plant": export_python_fmu("plant", fmi, folder / "plant.fmu", runtime=runtime)}


def unit_from_fmu(fmu: str | Path, name: str) -> Unit:
    """The Python unit that the tendon-cosim Python FMU ``fmu`` hosts, built outside the FMU."""
    from fmus.registry import UNIT_FOLDER, build_unit

    with zipfile.ZipFile(fmu) as z, tempfile.TemporaryDirectory(prefix="unit_") as tmp:
        prefix = f"resources/{UNIT_FOLDER}/"
        members = [n for n in z.namelist() if n.startswith(prefix) and not n.endswith("/")]
        if not members:
            raise FMUExportError(f"{fmu}: no {prefix} folder: not a tendon-cosim Python FMU")
        for member in members:
            target = Path(tmp, member[len(prefix):])
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(z.read(member))
        return build_unit(tmp, name)


def _controller_of(fmus: Mapping[str, Path]) -> str:
    found = [n for n in ("babbler", "tracker") if n in fmus]
    if len(found) != 1 or "plant" not in fmus:
        raise FMUExportError(f"expected FMUs for one controller (babbler or tracker) and the "
                             f"plant, got {sorted(fmus)}")
    return found[0]


def fmu_biped_system(fmus: Mapping[str, Path], seed: int = 0,
                     hip_height: float = 0.40) -> System:
    """The system of :func:`native_biped_system` built from the FMUs of
    :func:`export_biped_fmus`."""
    controller = _controller_of(fmus)
    system = System("biped_babbling" if controller == "babbler" else "biped_tracking")
    for name in (controller, "plant"):
        system.add_unit(load_fmu(fmus[name], name))
    return _wire(system, controller, seed, hip_height)


def export_biped_ssp(out: str | Path, fmus: Mapping[str, Path], seed: int = 0,
                     hip_height: float = 0.40, stop_time: float | None = None) -> Path:
    """The all-FMU system as an SSP archive at ``out`` (Jacobi master, 5 ms step)."""
    system = fmu_biped_system(fmus, seed, hip_height)
    return write_ssp(system, out, base_step=STEP, stop_time=stop_time, algorithm="jacobi")


def main(argv: list[str] | None = None) -> None:
    """``python -m fmus.biped_system --out DIR [--kind tracking --weights L R]``: write the FMUs
    and ``biped.ssp`` into DIR."""
    import argparse

    parser = argparse.ArgumentParser(description="Export the biped system as SSP.")
    parser.add_argument("--out", type=Path, required=True, help="folder for the FMUs and SSP")
    parser.add_argument("--kind", choices=KINDS, default="naive", help="controller kind")
    parser.add_argument("--weights", nargs=2, metavar=("MAP_L", "MAP_R"), type=Path,
                        help="tracking: the inverse-map files of legs l and r")
    parser.add_argument("--seed", type=int, default=0, help="babbling seed")
    parser.add_argument("--hip-height", type=float, default=0.40, help="gantry hip height, m")
    parser.add_argument("--stop-time", type=float, default=10.0, help="DefaultExperiment, s")
    args = parser.parse_args(argv)
    weights = dict(zip(("l", "r"), args.weights, strict=True)) if args.weights else None
    fmus = export_biped_fmus(args.out, args.kind, weights=weights)
    path = export_biped_ssp(args.out / "biped.ssp", fmus, args.seed, args.hip_height,
                            args.stop_time)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
