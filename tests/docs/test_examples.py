"""Every ```python block of the README and the docs runs, each in a fresh process."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SOURCES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def _blocks() -> list[tuple[str, str]]:
    out = []
    for path in SOURCES:
        text = path.read_text(encoding="utf-8")
        for match in re.finditer(r"^```python\n(.*?)^```", text, re.S | re.M):
            line = text.count("\n", 0, match.start()) + 1
            out.append((f"{path.relative_to(ROOT)}:{line}", match.group(1)))
    return out


BLOCKS = _blocks()


def test_the_readme_and_the_docs_have_python_examples():
    where = {name.split(":")[0] for name, _ in BLOCKS}
    assert {"README.md", "docs/controller-unit.md", "docs/partner-fmu.md"} <= where


@pytest.mark.slow
@pytest.mark.parametrize(("where", "code"), BLOCKS, ids=[name for name, _ in BLOCKS])
def test_python_example_runs(where, code, tmp_path):
    """Run in a scratch directory that sees the repository's configs (as from a checkout)."""
    for folder in ("experiments", "models"):
        (tmp_path / folder).symlink_to(ROOT / folder, target_is_directory=True)
    script = tmp_path / "example.py"
    script.write_text(code, encoding="utf-8")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{where}:\n{done.stderr[-3000:]}"
