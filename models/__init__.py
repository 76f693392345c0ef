"""Physical models as units: the Exudyn biped plant, tendon-motor dynamics, parameter sets."""

from models.parameter_files import PAPER_BIPED, PAPER_BIPED_PRIOR, PARAMS_DIR

# everything is imported on first use: the plant (Exudyn, compiled kernels), the tendon-motor unit
# (casadi) and the pictures (matplotlib) load only if needed, and importing the leg's geometry
# (models.leg, models.motor_parameters) loads no plant code
_LAZY = {
    "RenderError": "models.errors",
    "BipedPlant": "models.biped",
    "BipedParameters": "models.biped_params",
    "load_biped_parameters": "models.biped_params",
    "PlantInverseMap": "models.perfect_map",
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


__all__ = ["PAPER_BIPED", "PAPER_BIPED_PRIOR", "PARAMS_DIR", *_LAZY]
