"""tlfm: the planar two-link flexible manipulator for python-control."""

from ._version import __version__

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
from .controllers import (
    BacksteppingLaw,
    ComputedTorqueLaw,
    DampedBacksteppingLaw,
    JointPDLaw,
    LQRTrackingLaw,
    RobustBacksteppingLaw,
    SlidingModeLaw,
    TrackingController,
    backstepping_controller,
    backstepping_error_polynomial,
    computed_torque_controller,
    damped_backstepping_controller,
    lqr_controller,
    pd_controller,
    robust_backstepping_controller,
    sliding_mode_controller,
    tracking_controller,
)
from .drives import (current_drive, drive_limits, driven_plant, joint_drives,
                     limit_report, torque_to_current, torque_to_voltage, voltage_drive)
from .estimation import KalmanEstimator, Sensors, kalman_estimator, quanser_sensors, sensors
from .model import TLFMModel
from .modes import ModeShapes, mode_shapes
from .projection import modal_projection, state_projection
from .loops import (
    FusedClosedLoop,
    NumpyPathWarning,
    RigLoop,
    rig_loop,
    SampledLoop,
    closed_loop,
    output_feedback_loop,
    sampled_state_feedback_loop,
    simulate,
    suggest_solver,
    unfusable_reason,
)
from .parameters import TABLE2, TLFMParameters
from .arm import StiffIntegrationWarning, TLFMPlant, plant
from .sampling import SampledSystem, sampled
from .scenarios import (OutputFeedbackScenario, PaperScenario, paper_output_feedback,
                        paper_scenario, quanser_output_feedback)
from . import output_feedback   # the earlier name of tlfm.scenarios.output_feedback
from .signals import disturbance, measurement_noise
from .trajectories import (
    custom_trajectory,
    paper_trajectory,
    rest_to_rest_trajectory,
    trajectory_system,
)
from .studies import (
    ComparisonResult,
    ComparisonStudy,
    MonteCarloResult,
    RigComparisonResult,
    RigStudy,
    SampleFailure,
    comparison_controllers,
    monte_carlo,
    perturbed_arms,
    run_comparison,
    run_rig_comparison,
)
from .analysis.robustness import (RobustnessMargins, closed_loop_abscissa,
                                  closed_loop_matrix, robustness_margins)
from .uncertainty import UncertaintyBound, fit_uncertainty_bound, model_uncertainty
from .shapers import (InputShaper, ShapedTrajectory, ei_shaper, residual_vibration,
                      shaped_trajectory, shaper_system, two_hump_ei_shaper, zv_shaper,
                      zvd_shaper)
from .analysis.shaping import (ScheduledShaper, ShaperSensitivity, design_shaper,
                               shaper_sensitivity)

# Measured runs of the real rig and the quick look at a free decay.
from . import recordings
from .analysis.ringing import FreeDecay, free_decay
from .recordings import Identification, Recording, Replay, identify, replay

from .references import continuous_sigmoid, smooth_rest_to_rest, time_scaled
from .analysis.reference_limits import (ReferenceCheck, check_reference,
                                        reference_torques, scale_to_limits)

# Quanser's controllers of the rig, and the 2026 unit's.
from .controllers import quanser_block_controller, quanser_lqr_controller
from .recordings import unit_2026_controller

__all__ = [
    "BacksteppingLaw",
    "ComparisonResult",
    "ComparisonStudy",
    "ComputedTorqueLaw",
    "DampedBacksteppingLaw",
    "FusedClosedLoop",
    "GramianReport",
    "JointPDLaw",
    "KalmanEstimator",
    "LQRTrackingLaw",
    "ModalAnalysis",
    "ModeShapes",
    "MonteCarloResult",
    "NumpyPathWarning",
    "RigLoop",
    "rig_loop",
    "OutputFeedbackScenario",
    "PaperScenario",
    "RobustnessMargins",
    "RobustBacksteppingLaw",
    "SampledLoop",
    "SampledSystem",
    "SampleFailure",
    "Sensors",
    "SlidingModeLaw",
    "StiffIntegrationWarning",
    "TABLE2",
    "TLFMModel",
    "TLFMParameters",
    "TLFMPlant",
    "TrackingController",
    "TrajectoryLinearization",
    "TransferPair",
    "UncertaintyBound",
    "backstepping_controller",
    "backstepping_error_polynomial",
    "closed_loop",
    "closed_loop_abscissa",
    "closed_loop_matrix",
    "comparison_controllers",
    "computed_torque_controller",
    "controllability",
    "current_drive",
    "custom_trajectory",
    "damped_backstepping_controller",
    "disturbance",
    "drive_limits",
    "driven_plant",
    "joint_drives",
    "fit_uncertainty_bound",
    "frequency_map",
    "gramian",
    "kalman_estimator",
    "limit_report",
    "linearize",
    "linearize_along",
    "lqr_controller",
    "measurement_noise",
    "modal_analysis",
    "mode_shapes",
    "modal_projection",
    "state_projection",
    "model_uncertainty",
    "monte_carlo",
    "observability",
    "operating_point",
    "output_feedback_loop",
    "paper_output_feedback",
    "quanser_output_feedback",
    "paper_scenario",
    "paper_trajectory",
    "pd_controller",
    "perturbed_arms",
    "plant",
    "quanser_sensors",
    "rest_to_rest_trajectory",
    "robustness_margins",
    "robust_backstepping_controller",
    "run_comparison",
    "RigStudy",
    "RigComparisonResult",
    "run_rig_comparison",
    "sampled",
    "sampled_state_feedback_loop",
    "sensors",
    "simulate",
    "sliding_mode_controller",
    "suggest_solver",
    "torque_to_current",
    "torque_to_voltage",
    "tracking_controller",
    "trajectory_system",
    "transfer_pair",
    "unfusable_reason",
    "voltage_drive",
    # Measured runs and the quick look at a free decay.
    "FreeDecay",
    "Identification",
    "Recording",
    "Replay",
    "free_decay",
    "identify",
    "replay",
    # input shaping
    "InputShaper",
    "ScheduledShaper",
    "ShapedTrajectory",
    "ShaperSensitivity",
    "design_shaper",
    "ei_shaper",
    "residual_vibration",
    "shaped_trajectory",
    "shaper_sensitivity",
    "shaper_system",
    "two_hump_ei_shaper",
    "zv_shaper",
    "zvd_shaper",
    # references within the rig's limits
    "continuous_sigmoid",
    "smooth_rest_to_rest",
    "time_scaled",
    "ReferenceCheck",
    "check_reference",
    "reference_torques",
    "scale_to_limits",
    # the rig's controllers
    "quanser_lqr_controller",
    "quanser_block_controller",
    "unit_2026_controller",
]
