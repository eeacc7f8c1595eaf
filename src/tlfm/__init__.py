"""tlfm: the planar two-link flexible manipulator for python-control."""

from .controllers import (
    BacksteppingLaw,
    ComputedTorqueLaw,
    JointPDLaw,
    LQRTrackingLaw,
    SlidingModeLaw,
    backstepping_controller,
    backstepping_error_polynomial,
    computed_torque_controller,
    lqr_controller,
    pd_controller,
    sliding_mode_controller,
)
from .comparison import (
    ComparisonResult,
    ComparisonStudy,
    comparison_controllers,
    perturbed_arms,
    run_comparison,
)
from .montecarlo import MonteCarloResult, SampleFailure, monte_carlo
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
    "ComparisonResult",
    "ComparisonStudy",
    "ComputedTorqueLaw",
    "JointPDLaw",
    "LQRTrackingLaw",
    "MonteCarloResult",
    "SampleFailure",
    "SlidingModeLaw",
    "backstepping_error_polynomial",
    "comparison_controllers",
    "computed_torque_controller",
    "lqr_controller",
    "monte_carlo",
    "pd_controller",
    "perturbed_arms",
    "run_comparison",
    "sliding_mode_controller",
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
