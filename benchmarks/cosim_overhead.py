"""Master overhead per unit-step, measured side by side with hand-written loops in one run.

Native: a chain of N trivial PythonUnits run by the master, against a plain loop calling the same
units' ``do_step``; the difference per unit-step is what the master costs (value transfers,
scheduling, time keeping). FMU: a chain of N pythonfmu MassSpringDamper FMUs (FMI 2.0 CS, built
here with the shared test builders; x of one drives F of the next) run by the master, against a
plain Python loop of fmpy calls (setReal / doStep / getReal) on fresh fmpy instances of the same
FMU files. N = 1, 5, 20; both algorithms; best of ``--repeats`` interleaved runs
(default 5).

Targets (issue #2): native <= 3 us of master overhead per unit-step; FMU <= 1.3x the fmpy loop.

    python benchmarks/cosim_overhead.py [--json] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tqdm import tqdm  # noqa: E402

from cosim.fmi import load_fmu  # noqa: E402
from cosim.master import Master  # noqa: E402
from cosim.system import System  # noqa: E402
from cosim.unit import PythonUnit  # noqa: E402

SIZES = (1, 5, 20)
ALGORITHMS = ("jacobi", "gauss-seidel")
H = 0.001
NATIVE_UNIT_STEPS = 200_000
FMU_UNIT_STEPS = 20_000


class Increment(PythonUnit):
    """y = u + 1 at every step: as little work as a unit can do."""

    def declare(self) -> None:
        self.input("u", 0.0)
        self.output("y", 0.0)

    def step(self, current_time: float, step_size: float) -> None:
        self.values[1] = self.values[0] + 1.0


def chain(units: list, output: str, input_: str) -> System:
    s = System(f"chain{len(units)}")
    for unit in units:
        s.add_unit(unit)
    for a, b in zip(units, units[1:], strict=False):
        s.connect(f"{a.name}.{output}", f"{b.name}.{input_}")
    return s


def time_master(units: list, output: str, input_: str, algorithm: str, ticks: int) -> float:
    """Seconds for ``ticks`` macro steps of the chain under the master."""
    master = Master(chain(units, output, input_).build(H), algorithm)
    master.initialize()
    start = time.perf_counter()
    master.run(ticks * H)
    elapsed = time.perf_counter() - start
    master.reset()
    return elapsed


def time_bare_native(units: list[Increment], ticks: int) -> float:
    """Seconds for the same units stepped by a plain loop, no values moved."""
    for unit in units:
        unit.enter_initialization_mode(0.0)
        unit.exit_initialization_mode()
    start = time.perf_counter()
    for k in range(ticks):
        t = k * H
        for unit in units:
            unit.do_step(t, H)
    elapsed = time.perf_counter() - start
    for unit in units:
        unit.reset()
    return elapsed


class FmpyChain:
    """N fmpy FMU2Slave instances of one FMU file, stepped by a hand-written Python loop."""

    def __init__(self, path: Path, n: int) -> None:
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        md = read_model_description(str(path))
        self.folder = extract(str(path))
        vrs = {v.name: v.valueReference for v in md.modelVariables}
        self.vr_in, self.vr_out = [vrs["F"]], [vrs["x"]]
        self.fmus = [FMU2Slave(guid=md.guid, unzipDirectory=self.folder,
                               modelIdentifier=md.coSimulation.modelIdentifier,
                               instanceName=f"plain{i}") for i in range(n)]
        for fmu in self.fmus:
            fmu.instantiate()

    def _initialize(self) -> None:
        for fmu in self.fmus:
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()

    def run(self, algorithm: str, ticks: int) -> float:
        self._initialize()
        fmus, vr_in, vr_out = self.fmus, self.vr_in, self.vr_out
        start = time.perf_counter()
        if algorithm == "gauss-seidel":
            for k in range(ticks):
                t = k * H
                y = None
                for fmu in fmus:
                    if y is not None:
                        fmu.setReal(vr_in, y)
                    fmu.doStep(t, H)
                    y = fmu.getReal(vr_out)
        else:
            rest = fmus[1:]
            for k in range(ticks):
                t = k * H
                ys = [fmu.getReal(vr_out) for fmu in fmus[:-1]]
                for fmu, y in zip(rest, ys, strict=True):
                    fmu.setReal(vr_in, y)
                for fmu in fmus:
                    fmu.doStep(t, H)
        elapsed = time.perf_counter() - start
        for fmu in fmus:
            fmu.terminate()
            fmu.reset()
        return elapsed

    def close(self) -> None:
        import shutil

        for fmu in self.fmus:
            fmu.freeInstance()
        shutil.rmtree(self.folder, ignore_errors=True)


def build_fmu(folder: Path) -> Path:
    from tests.conftest import MSD_DEPENDENCIES
    from tests.fmu_builders import build_pythonfmu

    return build_pythonfmu(folder, "MassSpringDamper", 2, name="BenchMSD2",
                           dependencies=MSD_DEPENDENCIES)


def measure(repeats: int) -> dict:
    results: dict = {"native": {}, "fmu": {}}
    cases = [(kind, n, alg) for kind in ("native", "fmu") for n in SIZES for alg in ALGORITHMS]
    with tempfile.TemporaryDirectory() as tmp:
        fmu_path = build_fmu(Path(tmp))
        for kind, n, alg in tqdm(cases, desc="cosim overhead", file=sys.stderr):
            if kind == "native":
                units = [Increment(f"u{i}") for i in range(n)]
                ticks = NATIVE_UNIT_STEPS // n
                master_s = min(time_master(units, "y", "u", alg, ticks) for _ in range(repeats))
                bare_s = min(time_bare_native(units, ticks) for _ in range(repeats))
                per = 1e6 / (ticks * n)
                results["native"][f"{alg} N={n}"] = {
                    "master_us_per_unit_step": master_s * per,
                    "bare_us_per_unit_step": bare_s * per,
                    "overhead_us_per_unit_step": (master_s - bare_s) * per,
                }
            else:
                units = [load_fmu(fmu_path, f"m{i}") for i in range(n)]
                plain = FmpyChain(fmu_path, n)
                ticks = FMU_UNIT_STEPS // n
                pairs = []
                for r in range(repeats):  # alternate who goes first, against drifting load
                    if r % 2:
                        fmpy_first = plain.run(alg, ticks)
                        pairs.append((time_master(units, "x", "F", alg, ticks), fmpy_first))
                    else:
                        master_first = time_master(units, "x", "F", alg, ticks)
                        pairs.append((master_first, plain.run(alg, ticks)))
                master_s, fmpy_s = min(p[0] for p in pairs), min(p[1] for p in pairs)
                plain.close()
                for unit in units:
                    unit.close()
                per = 1e6 / (ticks * n)
                results["fmu"][f"{alg} N={n}"] = {
                    "master_us_per_unit_step": master_s * per,
                    "fmpy_loop_us_per_unit_step": fmpy_s * per,
                    "ratio_vs_fmpy": master_s / fmpy_s,
                }
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    parser.add_argument("--repeats", type=int, default=5, help="runs per case (best is kept)")
    args = parser.parse_args()
    results = measure(max(1, args.repeats))
    print(f"{'native case':24s} {'master us':>10s} {'bare us':>10s} {'overhead us':>12s}")
    for case, r in results["native"].items():
        print(f"{case:24s} {r['master_us_per_unit_step']:10.2f} "
              f"{r['bare_us_per_unit_step']:10.2f} {r['overhead_us_per_unit_step']:12.2f}")
    print(f"{'FMU case':24s} {'master us':>10s} {'fmpy us':>10s} {'ratio':>12s}")
    for case, r in results["fmu"].items():
        print(f"{case:24s} {r['master_us_per_unit_step']:10.2f} "
              f"{r['fmpy_loop_us_per_unit_step']:10.2f} {r['ratio_vs_fmpy']:12.3f}")
    summary = {
        "native_us_per_unit_step": max(r["overhead_us_per_unit_step"]
                                       for r in results["native"].values()),
        "fmu_ratio_vs_fmpy": max(r["ratio_vs_fmpy"] for r in results["fmu"].values()),
        "native_target_us": 3.0,
        "fmu_target_ratio": 1.3,
        "cases": results,
    }
    print(f"worst native overhead {summary['native_us_per_unit_step']:.2f} us/unit-step "
          f"(target 3), worst FMU ratio {summary['fmu_ratio_vs_fmpy']:.3f} (target 1.3)")
    if args.json:
        print(json.dumps(summary))


if __name__ == "__main__":
    main()
