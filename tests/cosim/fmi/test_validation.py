"""load_fmu and validate_fmu: findings from safe extraction, fmpy and this project's checks."""

from __future__ import annotations

import os
import zipfile
from pathlib import Path

from cosim.fmi import Finding, load_fmu, validate_fmu
from cosim.fmi.unit import FMUUnit
from tests.fmu_builders import build_pythonfmu, rewrite_model_description


def test_load_fmu_gives_a_named_unit_of_the_fmus_kind(msd_me_fmu: Path) -> None:
    with load_fmu(msd_me_fmu, "plant", substeps=3) as unit:
        assert isinstance(unit, FMUUnit)
        assert (unit.name, unit.kind, unit.integrator.substeps) == ("plant", "ME", 3)


def test_a_clean_fmu_has_no_findings(gain_fmu3: Path) -> None:
    assert validate_fmu(gain_fmu3) == []


def test_undeclared_dependencies_are_a_finding_per_output(tmp_path: Path) -> None:
    fmu = build_pythonfmu(tmp_path, "MassSpringDamper", 3, name="MsdUndeclared3")
    messages = [f.message for f in validate_fmu(fmu) if f.check == "model structure"]
    assert len(messages) == 2
    assert any("output 'x' declares no dependencies" in m for m in messages)


def test_fmpys_missing_initial_unknowns_finding_is_reported(gain_fmu2: Path) -> None:
    findings = validate_fmu(gain_fmu2)
    assert [f.check for f in findings] == ["fmpy"]
    assert "InitialUnknowns" in findings[0].message and "{y}" in findings[0].message


def test_an_fmi3_output_missing_from_initial_unknowns_is_a_finding(tmp_path: Path) -> None:
    fmu = build_pythonfmu(tmp_path, "Gain", 3, name="GainNoInit3", dependencies={"y": ["u"]})
    rewrite_model_description(fmu, lambda xml: "\n".join(
        line for line in xml.splitlines() if "<InitialUnknown" not in line))
    assert Finding("model structure",
                   "output 'y' (initial='calculated') is missing from InitialUnknown") \
        in validate_fmu(fmu)


def test_structured_naming_violations_are_findings(msd_me_fmu: Path) -> None:
    names = [f.message for f in validate_fmu(msd_me_fmu) if f.check == "fmpy"]
    assert any('"__assign__der(x)__"' in m and "structured" in m for m in names)


def test_an_unsafe_archive_is_one_archive_finding(tmp_path: Path) -> None:
    fmu = tmp_path / "evil.fmu"
    with zipfile.ZipFile(fmu, "w") as zf:
        zf.writestr("../evil.txt", b"x")
    findings = validate_fmu(fmu)
    assert len(findings) == 1 and findings[0].check == "archive"
    assert "'../evil.txt'" in findings[0].message


def test_a_binary_that_cannot_load_is_an_instantiation_finding(gain_fmu2: Path,
                                                                tmp_path: Path) -> None:
    broken = tmp_path / "broken.fmu"
    with zipfile.ZipFile(gain_fmu2) as zin, zipfile.ZipFile(broken, "w") as zout:
        for info in zin.infolist():
            data = zin.read(info)
            zout.writestr(info, b"not a shared library" if info.filename.endswith(".so") else data)
    cwd = os.getcwd()
    findings = [f for f in validate_fmu(broken) if f.check == "instantiation"]
    assert len(findings) == 1
    assert "unit 'validate'" in findings[0].message and "Gain2.so" in findings[0].message
    assert os.getcwd() == cwd  # fmpy's failed load must not leave us in the removed folder
