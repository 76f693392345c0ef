"""One loader for every scenario file: a TOML system file, an SSP archive or .ssd, one FMU."""

from __future__ import annotations

import zipfile
from pathlib import Path

import pytest

from cosim.errors import SystemFileError
from cosim.fmi import load_fmu
from cosim.registry import UnitKind, UnitRegistry
from cosim.scenario import DefaultExperiment
from cosim.scenario_loader import load_scenario, read_scenario
from cosim.ssp import SSD_NAME, write_ssp
from cosim.system import System

DEMO = Path(__file__).parents[2] / "experiments" / "demos" / "two_mass.toml"


@pytest.fixture(scope="module")
def msd_ssp(msd_fmu2, tmp_path_factory) -> Path:
    system = System("one_msd")
    system.add_unit(load_fmu(msd_fmu2, "msd"))
    system.set_parameter("msd.c", 0.7)
    out = tmp_path_factory.mktemp("scenario") / "msd.ssp"
    return write_ssp(system, out, base_step=0.02, stop_time=0.4, algorithm="gauss-seidel")


def test_system_file_gives_its_system_and_experiment():
    built, experiment = load_scenario(DEMO)
    assert [u.name for u in built.units] == ["m1", "m2"] and built.base_step == 0.001
    assert experiment == DefaultExperiment(0.0, 10.0, 0.001, "gauss-seidel")


def test_ssp_archive_and_its_ssd_give_the_same_system_and_experiment(msd_ssp, tmp_path):
    built, experiment = load_scenario(msd_ssp)
    with zipfile.ZipFile(msd_ssp) as z:
        z.extractall(tmp_path)
    built_ssd, experiment_ssd = load_scenario(tmp_path / SSD_NAME)
    assert experiment == experiment_ssd == DefaultExperiment(0.0, 0.4, 0.02, "gauss-seidel")
    assert [p.value for p in built.parameters] == [p.value for p in built_ssd.parameters] == [0.7]


def test_single_fmu_is_a_system_of_one_unit_named_after_the_file(msd_fmu2):
    built, experiment = load_scenario(msd_fmu2, base_step=0.05)
    assert [u.name for u in built.units] == [msd_fmu2.stem]
    assert experiment.base_step == built.base_step == 0.05 and experiment.algorithm is None


def test_a_base_step_given_overrides_the_files():
    built, experiment = load_scenario(DEMO, base_step=0.002)
    assert built.base_step == experiment.base_step == 0.002


def test_kinds_in_a_system_file_are_built_by_the_registry_given(tmp_path):
    from cosim.examples import Mass

    path = tmp_path / "kinds.toml"
    path.write_text('[system]\nbase_step = 0.01\n[units.m]\nkind = "mass"\nargs = { m = 3.0 }\n')
    units = UnitRegistry((UnitKind("mass", "a mass", lambda name, m=1.0: Mass(name, m=m)),))
    scenario = read_scenario(path, units=units)
    assert scenario.build().unit("m").get("m") == 3.0


@pytest.mark.parametrize(("name", "message"), [
    ("missing.toml", "missing.toml: no such file"),
    ("system.txt", "a scenario is a .toml system file, an .ssp/.ssd or an .fmu, not '.txt'"),
])
def test_missing_file_and_unknown_suffix_are_named(tmp_path, name, message):
    if name.endswith(".txt"):
        (tmp_path / name).write_text("x")
    with pytest.raises(SystemFileError, match=message.replace(".", r"\.")):
        load_scenario(tmp_path / name)


def test_a_scenario_without_a_base_step_needs_one(msd_fmu2, tmp_path):
    system = System("no_step")
    system.add_unit(load_fmu(msd_fmu2, "msd"))
    ssp = write_ssp(system, tmp_path / "s.ssp", base_step=0.01)
    with zipfile.ZipFile(ssp) as z:
        ssd = z.read(SSD_NAME).decode()
        entries = {n: z.read(n) for n in z.namelist() if n != SSD_NAME}
    start = ssd.index("<ssd:DefaultExperiment")
    end = ssd.index("</ssd:DefaultExperiment>") + len("</ssd:DefaultExperiment>")
    with zipfile.ZipFile(tmp_path / "bare.ssp", "w") as z:
        z.writestr(SSD_NAME, ssd[:start] + ssd[end:])
        for name, data in entries.items():
            z.writestr(name, data)
    with pytest.raises(SystemFileError, match=r"bare.ssp: the file gives no base step"):
        load_scenario(tmp_path / "bare.ssp")
    built, _ = load_scenario(tmp_path / "bare.ssp", base_step=0.01)
    assert built.base_step == 0.01
