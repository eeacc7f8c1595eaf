"""tlfm: the planar two-link flexible manipulator for python-control."""

from .controllers import BacksteppingLaw, backstepping_controller
from .estimation import KalmanEstimator, Sensors, kalman_estimator, sensors
from .model import TLFMModel
from .modes import ModeShapes, mode_shapes
from .output_feedback import (
    OutputFeedbackScenario,
    SampledLoop,
    output_feedback_loop,
    paper_output_feedback,
    sampled_state_feedback_loop,
)
from .parameters import TABLE2, TLFMParameters
from .plant import TLFMPlant, plant
from .sampled import SampledSystem, sampled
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
    "KalmanEstimator",
    "ModeShapes",
    "OutputFeedbackScenario",
    "PaperScenario",
    "SampledLoop",
    "SampledSystem",
    "Sensors",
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
    "kalman_estimator",
    "measurement_noise",
    "mode_shapes",
    "model_uncertainty",
    "output_feedback_loop",
    "paper_output_feedback",
    "paper_scenario",
    "paper_trajectory",
    "plant",
    "rest_to_rest_trajectory",
    "sampled",
    "sampled_state_feedback_loop",
    "sensors",
    "trajectory_system",
]
__version__ = "0.1.0"
