"""tlfm: the planar two-link flexible manipulator for python-control."""

from . import metrics
from .controllers import BacksteppingLaw, backstepping_controller
from .model import TLFMModel
from .modes import ModeShapes, mode_shapes
from .parameters import TABLE2, TLFMParameters
from .plant import TLFMPlant, plant
from .scenarios import FusedClosedLoop, PaperScenario, closed_loop, paper_scenario
from .signals import disturbance, measurement_noise
from .uncertainty import UncertaintyBound, fit_uncertainty_bound, model_uncertainty
from .trajectories import (
    custom_trajectory,
    paper_trajectory,
    rest_to_rest_trajectory,
    trajectory_system,
)

__all__ = [
    "BacksteppingLaw",
    "FusedClosedLoop",
    "ModeShapes",
    "PaperScenario",
    "TABLE2",
    "TLFMModel",
    "TLFMParameters",
    "TLFMPlant",
    "UncertaintyBound",
    "backstepping_controller",
    "closed_loop",
    "custom_trajectory",
    "disturbance",
    "fit_uncertainty_bound",
    "measurement_noise",
    "mode_shapes",
    "model_uncertainty",
    "paper_scenario",
    "paper_trajectory",
    "plant",
    "rest_to_rest_trajectory",
    "trajectory_system",
]
__version__ = "0.1.0"
