"""``tendon-cosim export-fmu``: a unit to a valid FMU; bad input exits non-zero, writes nothing."""

from __future__ import annotations

import importlib.util

import pytest
from click.testing import CliRunner

from cosim.fmi import validate_fmu
from experiments.cli import cli


def invoke(*args: str):
    return CliRunner().invoke(cli, ["export-fmu", *args])


@pytest.mark.parametrize("fmi", ("2", "3"))
def test_export_writes_a_valid_fmu(tmp_path, fmi):
    out = tmp_path / "babbler.fmu"
    result = invoke("babbling-naive", "--fmi", fmi, "--out", str(out))
    assert result.exit_code == 0, result.output
    assert f"wrote {out}" in result.output
    assert validate_fmu(out) == []
    assert [p.name for p in tmp_path.iterdir()] == ["babbler.fmu"]


def test_unknown_unit_exits_non_zero_naming_the_known_units(tmp_path):
    result = invoke("walker", "--fmi", "2", "--out", str(tmp_path / "w.fmu"))
    assert result.exit_code != 0
    assert "unknown unit 'walker'" in result.output and "inverse-map" in result.output
    assert list(tmp_path.iterdir()) == []


def test_inverse_map_without_weights_exits_non_zero(tmp_path):
    result = invoke("inverse-map", "--fmi", "3", "--out", str(tmp_path / "m.fmu"))
    assert result.exit_code == 2
    assert "needs --weights" in result.output
    assert list(tmp_path.iterdir()) == []


def test_fmi_version_other_than_2_or_3_exits_non_zero(tmp_path):
    result = invoke("plant", "--fmi", "4", "--out", str(tmp_path / "p.fmu"))
    assert result.exit_code != 0
    assert "'4' is not one of '2', '3'" in result.output
    assert list(tmp_path.iterdir()) == []


def test_missing_weights_file_exits_non_zero_and_keeps_the_old_fmu(tmp_path):
    out = tmp_path / "m.fmu"
    out.write_bytes(b"previous")
    result = invoke("inverse-map", "--fmi", "2", "--out", str(out), "--weights",
                    str(tmp_path / "none.npz"))
    assert result.exit_code == 2
    assert "none.npz: no such file" in result.output
    assert out.read_bytes() == b"previous"
    assert [p.name for p in tmp_path.iterdir()] == ["m.fmu"]


def test_tracking_weights_must_name_their_leg(tmp_path):
    result = invoke("tracking", "--fmi", "2", "--out", str(tmp_path / "t.fmu"), "--weights",
                    "map.npz")
    assert result.exit_code != 0
    assert "l=FILE" in result.output
    assert list(tmp_path.iterdir()) == []


def test_native_flag_hands_over_to_the_native_exporter(tmp_path):
    """``--native`` reaches fmus.native.export_native when installed, else says it is missing."""
    result = invoke("plant", "--native", "--fmi", "3", "--out", str(tmp_path / "n.fmu"))
    if importlib.util.find_spec("fmus.native") is None:
        assert result.exit_code == 1 and "native export is not available" in result.output
    else:
        assert result.exit_code == 2 and "no native FMU for unit 'plant'" in result.output
    assert list(tmp_path.iterdir()) == []


def test_arg_reaches_the_unit_kind_as_a_toml_value(tmp_path):
    from cosim.fmi import load_fmu

    out = tmp_path / "babbler.fmu"
    result = invoke("babbling-natural", "--fmi", "2", "--out", str(out), "--arg", "seed=5")
    assert result.exit_code == 0, result.output
    with load_fmu(out, "babbler") as fmu:
        assert fmu.variable("seed").start == 5


def test_arg_that_the_kind_does_not_take_exits_2_naming_it(tmp_path):
    result = invoke("babbling-natural", "--fmi", "2", "--out", str(tmp_path / "b.fmu"),
                    "--arg", "speed=2")
    assert result.exit_code == 2
    assert "takes no argument(s) speed; it takes seed, legs, config" in result.output
    assert list(tmp_path.iterdir()) == []
