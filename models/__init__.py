"""Physical models as units: the Exudyn biped plant, tendon-motor dynamics, parameter sets."""

from models.biped import BipedPlant
from models.biped_params import BipedParameters, load_biped_parameters
from models.parameter_files import PAPER_BIPED, PARAMS_DIR

# tendon-motor unit and pictures, imported on first use (casadi / matplotlib load only if needed)
_LAZY = {
    "MotorParameters": "models.tendon_motor",
    "TendonMotorUnit": "models.tendon_motor",
    "fill_dae_builder": "models.tendon_motor",
    "tendon_motor_dae": "models.tendon_motor",
    "BipedPose": "models.render",
    "animate_run": "models.render",
    "load_run": "models.render",
    "render_state": "models.render",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'models' has no attribute '{name}'")


__all__ = ["PAPER_BIPED", "PARAMS_DIR", "BipedParameters", "BipedPlant", "load_biped_parameters",
           *_LAZY]
