"""tlfm: the planar two-link flexible manipulator for python-control."""

from . import metrics
from .analysis import (
    GramianReport,
    ModalAnalysis,
    TrajectoryLinearization,
    TransferPair,
    controllability,
    frequency_map,
    gramian,
    linearize,
    linearize_along,
    modal_analysis,
    observability,
    operating_point,
    transfer_pair,
)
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
    "GramianReport",
    "KalmanEstimator",
    "ModalAnalysis",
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
    "TrajectoryLinearization",
    "TransferPair",
    "UncertaintyBound",
    "backstepping_controller",
    "closed_loop",
    "controllability",
    "custom_trajectory",
    "disturbance",
    "fit_uncertainty_bound",
    "frequency_map",
    "gramian",
    "kalman_estimator",
    "linearize",
    "linearize_along",
    "measurement_noise",
    "modal_analysis",
    "mode_shapes",
    "model_uncertainty",
    "observability",
    "operating_point",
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
    "transfer_pair",
]
__version__ = "0.1.0"
