"""``tendon-cosim validate-fmu``: findings printed, exit 0 only without findings."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from click.testing import CliRunner

from experiments.cli import cli
from tests.fmu_builders import build_pythonfmu, rewrite_model_description


def invoke(*args: str):
    return CliRunner().invoke(cli, ["validate-fmu", *args])


def test_a_clean_fmu_exits_zero(gain_fmu3: Path) -> None:
    result = invoke(str(gain_fmu3))
    assert result.exit_code == 0, result.output
    assert "no findings" in result.output


def test_findings_are_printed_and_exit_one(gain_fmu2: Path) -> None:
    result = invoke(str(gain_fmu2))
    assert result.exit_code == 1
    assert "[fmpy] ModelStructure/InitialUnknowns" in result.output


def test_two_inputs_sharing_a_value_reference_are_flagged(tmp_path: Path) -> None:
    fmu = build_pythonfmu(tmp_path, "Gain", 2, name="GainClash2", dependencies={"y": ["u"]})
    rewrite_model_description(fmu, lambda xml: xml.replace(
        'name="k" valueReference="1"', 'name="k" valueReference="0"'))
    result = invoke(str(fmu))
    assert result.exit_code == 1
    assert "[model structure] variables 'u' (input), 'k' (parameter) share value reference 0 " \
        "(Real): more than one input or parameter (u, k)" in result.output


def test_a_file_that_is_not_an_fmu_exits_one_saying_so(tmp_path: Path) -> None:
    bad = tmp_path / "notes.fmu"
    bad.write_text("hello")
    result = invoke(str(bad))
    assert result.exit_code == 1
    assert "not a zip archive" in result.output


def test_a_missing_file_exits_non_zero_with_a_message(tmp_path: Path) -> None:
    result = invoke(str(tmp_path / "missing.fmu"))
    assert result.exit_code == 2
    assert "no such file" in result.output


def test_the_console_script_runs_the_command(gain_fmu3: Path) -> None:
    done = subprocess.run([sys.executable, "-c", "from experiments.cli import main; main()",
                           "validate-fmu", str(gain_fmu3)], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert "no findings" in done.stdout
