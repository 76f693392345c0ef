"""SSP 1.0 archives: write a system of FMUs, read it back equal, refuse malformed/unsafe files."""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from cosim.errors import SSPError, UnsafeArchiveError
from cosim.fmi import load_fmu
from cosim.master import Master
from cosim.scenario import DefaultExperiment
from cosim.ssp import SSD_NAME, read_ssp, write_ssp
from cosim.system import System
from cosim.unit import PythonUnit
from tests.fmu_builders import build_pythonfmu


@pytest.fixture(scope="module")
def fmus(tmp_path_factory) -> dict[str, Path]:
    """FMI 2.0 CS test FMUs with unique model names for this module."""
    folder = tmp_path_factory.mktemp("ssp_fmus")
    return {
        "msd": build_pythonfmu(folder, "MassSpringDamper", 2, name="SspMsd",
                               dependencies={"x": [], "v": []}),
        "gain": build_pythonfmu(folder, "Gain", 2, name="SspGain", dependencies={"y": ["u"]}),
        "counter": build_pythonfmu(folder, "Counter", 2, name="SspCounter"),
    }


def make_system(fmus: dict[str, Path]) -> System:
    s = System("chain")
    s.add_unit(load_fmu(fmus["msd"], "msd"))
    s.add_unit(load_fmu(fmus["gain"], "gain"), rate=2)
    s.add_unit(load_fmu(fmus["gain"], "gain2"))
    s.add_unit(load_fmu(fmus["counter"], "counter"))
    s.connect("msd.x", "gain.u")
    s.connect("gain.y", "gain2.u")
    s.set_parameter("gain.k", 3.0)
    s.set_parameter("gain2.k", -0.25)
    s.set_parameter("msd.c", 0.7)
    s.set_parameter("msd.n_sub", 2)
    s.set_parameter("counter.flag", True)
    return s


@pytest.fixture(scope="module")
def archive(fmus, tmp_path_factory) -> Path:
    return write_ssp(make_system(fmus), tmp_path_factory.mktemp("ssp") / "chain.ssp",
                     base_step=0.01, stop_time=0.5, algorithm="gauss-seidel")


def summary(built) -> dict:
    return {
        "units": [(u.name, sorted(v.name for v in u.variables)) for u in built.units],
        "rates": list(built.rates),
        "connections": [c.label for c in built.connections],
        "parameters": sorted((p.unit, p.variable.name, p.value) for p in built.parameters),
        "base_step": built.base_step,
    }


def rewritten(archive: Path, target: Path, edit=None, drop: str | None = None) -> Path:
    """A copy of ``archive``: SystemStructure.ssd through ``edit``, entry ``drop`` left out."""
    with zipfile.ZipFile(archive) as zin, zipfile.ZipFile(target, "w") as zout:
        for info in zin.infolist():
            if info.filename == drop:
                continue
            data = zin.read(info)
            if info.filename == SSD_NAME and edit is not None:
                data = edit(data.decode()).encode()
            zout.writestr(info.filename, data)
    return target


@pytest.mark.slow
def test_written_archive_reads_back_equal(fmus, archive):
    original = make_system(fmus).build(0.01)
    back = read_ssp(archive)
    assert summary(back.build()) == summary(original)
    assert back.experiment == DefaultExperiment(start_time=0.0, stop_time=0.5, base_step=0.01,
                                                algorithm="gauss-seidel")


def test_archive_holds_each_fmu_once_and_one_parameter_set_per_component(archive):
    with zipfile.ZipFile(archive) as z:
        names = sorted(z.namelist())
    assert names == [SSD_NAME, "resources/SspCounter.fmu", "resources/SspGain.fmu",
                     "resources/SspMsd.fmu", "resources/counter.ssv", "resources/gain.ssv",
                     "resources/gain2.ssv", "resources/msd.ssv"]


def test_read_system_runs_like_the_original(fmus, archive):
    def run(built):
        master = Master(built, "gauss-seidel")
        rec = master.record(["msd.x", "gain2.y", "counter.negated"])
        master.initialize(0.0)
        master.run(0.3)
        master.close()
        return np.array([rec["msd.x"], rec["gain2.y"], rec["counter.negated"]])

    expected = run(make_system(fmus).build(0.01))
    np.testing.assert_array_equal(run(read_ssp(archive).build()), expected)


def test_ssd_file_beside_its_fmus_reads_like_the_archive(archive, tmp_path):
    with zipfile.ZipFile(archive) as z:
        z.extractall(tmp_path)
    back = read_ssp(tmp_path / SSD_NAME)
    assert summary(back.build()) == summary(read_ssp(archive).build())


@pytest.mark.parametrize(("edit", "message"), [
    (lambda t: t.replace('startElement="msd"', 'startElement="nobody"'),
     "unknown component 'nobody'"),
    (lambda t: t.replace('endConnector="u"', 'endConnector="w"', 1), "dangling connector 'w'"),
    (lambda t: t.replace('name="y" kind="output"', 'name="zz" kind="output"', 1),
     "connector 'zz' is not a variable"),
    (lambda t: t.replace('name="u" kind="input"', 'name="u" kind="output"', 1),
     "declared output but is a input"),
    (lambda t: t.replace("</ssd:System>", "</ssd:Sys>"), "malformed XML"),
    (lambda t: t.replace("SystemStructureDescription", "Other"), "expected <ssd:System"),
    (lambda t: t.replace('baseStepSize="0.01"', 'baseStepSize="fast"'), "baseStepSize"),
])
def test_malformed_ssd_is_refused_naming_the_problem(archive, tmp_path, edit, message):
    bad = rewritten(archive, tmp_path / "bad.ssp", edit)
    with pytest.raises(SSPError, match=message) as info:
        read_ssp(bad)
    assert str(bad) in str(info.value)


def test_missing_fmu_inside_the_archive_is_refused(archive, tmp_path):
    bad = rewritten(archive, tmp_path / "bad.ssp", drop="resources/SspGain.fmu")
    with pytest.raises(SSPError, match="component 'gain': FMU 'resources/SspGain.fmu' is "
                                       "missing from the archive"):
        read_ssp(bad)


def test_missing_or_wrong_parameter_set_is_refused(archive, tmp_path):
    with pytest.raises(SSPError, match="parameter set 'resources/msd.ssv' is missing"):
        read_ssp(rewritten(archive, tmp_path / "a.ssp", drop="resources/msd.ssv"))
    with zipfile.ZipFile(archive) as z:
        ssv = z.read("resources/msd.ssv").decode()
    target = tmp_path / "b.ssp"
    with zipfile.ZipFile(archive) as zin, zipfile.ZipFile(target, "w") as zout:
        for info in zin.infolist():
            data = zin.read(info)
            if info.filename == "resources/msd.ssv":
                data = ssv.replace('name="c"', 'name="damping"').encode()
            zout.writestr(info.filename, data)
    with pytest.raises(SSPError, match="parameter 'damping' is not a variable of component 'msd'"):
        read_ssp(target)


def test_unsafe_archive_is_refused_before_anything_is_written(archive, tmp_path):
    bad = tmp_path / "evil.ssp"
    with zipfile.ZipFile(archive) as zin, zipfile.ZipFile(bad, "w") as zout:
        for info in zin.infolist():
            zout.writestr(info.filename, zin.read(info))
        zout.writestr("../escaped.txt", b"outside")
    with pytest.raises(UnsafeArchiveError, match=r"\.\."):
        read_ssp(bad)
    assert not (tmp_path.parent / "escaped.txt").exists()


def test_not_a_zip_and_no_ssd_are_refused(tmp_path, archive):
    text = tmp_path / "text.ssp"
    text.write_text("hello")
    with pytest.raises(SSPError, match="not an SSP archive"):
        read_ssp(text)
    with pytest.raises(SSPError, match=f"has no {SSD_NAME}"):
        read_ssp(rewritten(archive, tmp_path / "empty.ssp", drop=SSD_NAME))


def test_component_source_outside_the_archive_is_refused(archive, tmp_path):
    bad = rewritten(archive, tmp_path / "bad.ssp",
                    lambda t: t.replace('source="resources/SspMsd.fmu"', 'source="../SspMsd.fmu"'))
    with pytest.raises(SSPError, match="must be a relative path inside"):
        read_ssp(bad)


class Constant(PythonUnit):
    """A Python unit (not an FMU): output y = 1."""

    def declare(self) -> None:
        self.output("y", 1.0, depends_on=())


def test_unit_that_is_not_an_fmu_needs_its_fmu_file(tmp_path):
    s = System("py")
    s.add_unit(Constant("src"))
    with pytest.raises(SSPError, match="unit 'src' is not an FMU"):
        write_ssp(s, tmp_path / "py.ssp", base_step=0.01)
    assert not (tmp_path / "py.ssp").exists()


def test_cli_simulates_an_ssp_archive(archive, tmp_path):
    from experiments.cli import cli

    out = tmp_path / "run.csv"
    result = CliRunner().invoke(cli, ["simulate", str(archive), "--out", str(out)])
    assert result.exit_code == 0, result.output
    header = out.read_text().splitlines()[0].split(",")
    assert header[0] == "time" and "gain2.y" in header
    assert len(out.read_text().splitlines()) == 52  # header + t = 0 .. 0.5 s at 0.01 s


def test_cli_tolerance_on_an_ssp_of_stateless_fmus_names_each_missing_capability(archive,
                                                                                tmp_path):
    from experiments.cli import cli

    out = tmp_path / "run.csv"
    result = CliRunner().invoke(cli, ["simulate", str(archive), "--out", str(out),
                                      "--tolerance", "1e-3"])
    assert result.exit_code == 2
    for unit in ("msd", "gain", "gain2", "counter"):
        assert f"unit '{unit}' cannot get/set state (canGetAndSetFMUstate)" in result.output
    assert not out.exists()


def test_cli_refuses_a_malformed_ssp_with_a_clear_message(archive, tmp_path):
    from experiments.cli import cli

    bad = rewritten(archive, tmp_path / "bad.ssp", drop="resources/SspMsd.fmu")
    result = CliRunner().invoke(cli, ["simulate", str(bad), "--out", str(tmp_path / "o.csv")])
    assert result.exit_code != 0
    assert "SspMsd.fmu' is missing from the archive" in result.output
    assert not (tmp_path / "o.csv").exists()


def test_coupling_settings_survive_an_ssp_round_trip(tmp_path):
    from cosim.coupling import StepControl

    msd = build_pythonfmu(tmp_path, "MassSpringDamper", 2, name="SspMsdState",
                          dependencies={"x": [], "v": []}, canGetAndSetFMUstate=True)
    gain = build_pythonfmu(tmp_path, "Gain", 2, name="SspGainState", dependencies={"y": ["u"]},
                           canGetAndSetFMUstate=True)
    s = System("coupled")
    s.add_unit(load_fmu(msd, "msd"))
    s.add_unit(load_fmu(gain, "gain"))
    s.connect("msd.x", "gain.u", extrapolation="quadratic")
    s.connect("gain.y", "msd.F")
    s.set_step_control(StepControl(rtol=1e-4, atol=1e-5, min_step=0.01, max_step=0.05))
    s.add_power_bond(("gain.y", "msd.F"), ("msd.x", "gain.u"), correct=True, flow_floor=0.2,
                     name="bond")
    path = write_ssp(s, tmp_path / "coupled.ssp", base_step=0.01)
    built = read_ssp(path).build()
    assert [c.extrapolation for c in built.connections] == [2, 0]
    assert built.step_control == StepControl(rtol=1e-4, atol=1e-5, min_step=0.01,
                                             max_step=0.05)
    assert built.power_bonds == s.build(0.01).power_bonds
