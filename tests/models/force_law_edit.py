"""Helper for the numba cache regression tests: a kernel probe run before and after an edit of
the force law, in a copy of the package (so the real cache and sources stay untouched)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

STOP_LAW = "return -_hunt_crossley(q - hi, dq, k, a)"
DOUBLED_STOP_LAW = "return -2.0 * _hunt_crossley(q - hi, dq, k, a)"


def probe_around_an_edit(tmp_path: Path, probe: str) -> tuple[float, float, float]:
    """The number ``probe`` (Python source printing one float) prints in a copy of cosim/ and
    models/: compiled and cached, loaded from the cache, and after the upper joint-stop torque
    in models/biped_forces.py was doubled."""
    root = Path(__file__).resolve().parents[2]
    for package in ("cosim", "models"):
        shutil.copytree(root / package, tmp_path / package,
                        ignore=shutil.ignore_patterns("__pycache__"))
    first, cached = _run(tmp_path, probe), _run(tmp_path, probe)
    forces = tmp_path / "models" / "biped_forces.py"
    text = forces.read_text()
    if text.count(STOP_LAW) != 1:
        raise AssertionError(f"{forces}: expected the stop law {STOP_LAW!r} once")
    forces.write_text(text.replace(STOP_LAW, DOUBLED_STOP_LAW))
    return first, cached, _run(tmp_path, probe)


def _run(tree: Path, probe: str) -> float:
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    out = subprocess.run([sys.executable, "-c", probe], cwd=tree, env=env, check=True,
                         capture_output=True, text=True, timeout=600)
    return float(out.stdout.strip().splitlines()[-1])
