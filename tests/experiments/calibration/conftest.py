"""Shared helpers of the calibration tests: small calibration files written next to the test."""

from __future__ import annotations

from pathlib import Path

from models import PAPER_BIPED

PAPER_EXPERIMENT = Path(__file__).resolve().parents[3] / "experiments" / "configs" / "paper.toml"


def write_calibration(folder: Path, body: str, name: str = "calib.toml") -> Path:
    """A calibration file on the packaged paper experiment and parameter file, plus ``body``."""
    path = folder / name
    path.write_text(f'name = "t"\nexperiment = "{PAPER_EXPERIMENT}"\n'
                    f'parameter_file = "{PAPER_BIPED}"\n' + body, encoding="utf-8")
    return path
