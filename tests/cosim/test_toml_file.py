"""TOML files: every failure names the file and what is wrong, with the caller's error type."""

from __future__ import annotations

import pytest

from cosim.toml_file import read_toml
from experiments.errors import ConfigError


def test_missing_file_uses_the_callers_wording(tmp_path):
    with pytest.raises(ConfigError, match=r"nope\.toml: no such config file"):
        read_toml(tmp_path / "nope.toml", ConfigError, "no such config file")


def test_directory_bad_utf8_and_bad_toml_are_each_named(tmp_path):
    with pytest.raises(ConfigError, match="is a directory"):
        read_toml(tmp_path, ConfigError, "missing")
    latin = tmp_path / "latin.toml"
    latin.write_bytes(b'name = "\xe9"\n')
    with pytest.raises(ConfigError, match=r"latin\.toml: not valid (UTF-8 text|TOML)"):
        read_toml(latin, ConfigError, "missing")
    broken = tmp_path / "broken.toml"
    broken.write_text("[a\n")
    with pytest.raises(ConfigError, match=r"broken\.toml: not valid TOML"):
        read_toml(broken, ConfigError, "missing")


def test_good_file_gives_its_table(tmp_path):
    good = tmp_path / "good.toml"
    good.write_text('[a]\nb = 1\n')
    assert read_toml(good, ConfigError, "missing") == {"a": {"b": 1}}
