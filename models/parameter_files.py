"""The parameter files packaged with the models (TOML, SI units), by name."""

from pathlib import Path

PARAMS_DIR = Path(__file__).parent / "params"
PAPER_BIPED = PARAMS_DIR / "paper_biped.toml"
"""The paper's biped: geometry, masses, motors, tendons, ground (each value with its source)."""
PAPER_BIPED_PRIOR = PARAMS_DIR / "paper_biped_prior.toml"
"""The same biped before calibration: every estimate at its prior value, structural terms zero."""
