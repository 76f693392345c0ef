"""tendon-cosim controllers package."""

from controllers.babbling import BabblingUnit as BabblingUnit
from controllers.babbling import naive_babbling as naive_babbling
from controllers.babbling import natural_babbling as natural_babbling
from controllers.babbling_naive import NaiveConfig as NaiveConfig
from controllers.babbling_natural import NaturalConfig as NaturalConfig
from controllers.errors import TrainingDataError as TrainingDataError
from controllers.errors import TrajectoryInfeasibleError as TrajectoryInfeasibleError
from controllers.inverse_map_net import InverseMap as InverseMap
from controllers.inverse_map_unit import InverseMapUnit as InverseMapUnit
from controllers.leg_parameters import LegParameters as LegParameters
from controllers.tracking import JointMap as JointMap
from controllers.tracking import TrackingUnit as TrackingUnit
from controllers.trajectory import Trajectory as Trajectory
from controllers.trajectory import TrajectorySpec as TrajectorySpec
from controllers.trajectory import design_trajectory as design_trajectory

# Training needs torch (slow to import); loaded on first use so stepping-only users skip it.
_LAZY = {"train_inverse_map": "controllers.inverse_map_training",
         "TrainingOptions": "controllers.inverse_map_training",
         "TrainingResult": "controllers.inverse_map_training"}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'controllers' has no attribute '{name}'")
