r"""The paper's scenario in sampled-data output feedback.

`OutputFeedbackScenario` runs the paper's simulation (`tlfm.scenarios.paper`) as
a lab would: the arm sampled at a fixed rate by encoders and strain gauges
(`tlfm.sensors`), a Kalman filter (`tlfm.kalman_estimator`) feeding the law,
the torque held over each sample (`tlfm.loops.sampled`).
`output_feedback_metrics` reduces a run to its estimation and tracking
figures.

Sampling, not estimation, limits joint 2
----------------------------------------
The paper's continuous loop tracks joint 2 to rounding error.  With the
torque held over 1 ms samples, the law cannot cancel between samples the
coupling of the light elbow with the vibrating first link, and joint 2 keeps
an error that oscillates with link 1's first mode: after 1 s it stays below
about 1.4e-2 rad at 1 kHz, 1.8e-3 rad at 5 kHz and 2.7e-4 rad at 20 kHz (in
proportion to the sample time), and it hardly changes when the joint
damping, and with it the stiff joint mode, is cut a hundredfold.  The Kalman
filter adds only a few per cent to it (`tlfm estimate` shows both).  Once
the arm has settled, the encoders' resolution is what limits the estimate,
and so the tracking: joint 1 stays about 2e-4 rad off (a seventh of a count
at 4096 counts per revolution), where the law on the true state goes on
converging.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import control as ct

from .._validation import check_choice, check_real
from ..drives import DRIVE_KINDS, JointDrives, joint_drives
from ..estimation import kalman_estimator, quanser_sensors, sensors as make_sensors
from ..parameters import TLFMParameters
from ..metrics import signal
from ..loops import SampledLoop, output_feedback_loop, sampled_state_feedback_loop
from .base import attach_progress
from .paper import PaperScenario, paper_scenario

__all__ = [
    "paper_output_feedback",
    "quanser_output_feedback",
    "SENSOR_PRESETS",
    "OutputFeedbackScenario",
    "output_feedback_metrics",
    "DT_RANGE",
]

#: Sample times [s] of the digital loop: from 100 kHz to 100 Hz (the arm's
#: first mode, 2.3 Hz, and the filter need at least 100 Hz; the RK4 substeps
#: grow as 1/dt).
DT_RANGE = (1e-5, 1e-2)

#: Sensor models of `OutputFeedbackScenario`: ``"generic"`` (`tlfm.sensors`
#: with ``counts_per_revolution`` per joint) or ``"quanser"``
#: (`tlfm.estimation.quanser_sensors`: the rig's encoders behind the
#: gearboxes and its root strain gauges).
SENSOR_PRESETS = ("generic", "quanser")


# ----------------------------------------------------------------------
# The paper's scenario in output feedback
# ----------------------------------------------------------------------
@dataclass(frozen=True)
class OutputFeedbackScenario:
    r"""The paper's simulation (Section 4) run in sampled-data output feedback.

    The arm, trajectory and gains are those of `PaperScenario`; the law is
    fed with a Kalman filter's estimate from encoders and strain gauges
    sampled at ``1 / dt``.  The filter starts from the straight arm at rest
    at the encoders' zero, so its initial modal estimate is wrong (the arm
    starts with :math:`\delta_{12} = \delta_{22} = 10^{-4}` m, eq 26).

    Parameters
    ----------
    scenario : PaperScenario, optional
        Default `paper_scenario`.
    kind : {"ekf", "kf"}, default "ekf"
        Extended or linear Kalman filter, see `kalman_estimator`.
    sensor_kind : str, default "encoders+strain"
        See `sensors`.
    dt : float, default 1e-3
        Sample time of sensors, filter and controller [s], in `DT_RANGE`.
    counts_per_revolution : int or None, default 4096
        Encoder resolution; None for no quantisation.
    encoder_std, strain_std, position_std : float
        Sensor noise, see `sensors` (defaults 0 rad, 2e-4 rad, 1e-3 m).
    seed : int, default 0
        Seed of the sensor noise.
    Qn : array_like, default (1e-4, 1e-4)
        Filter's covariance of the disturbance torque held over a sample
        [N² m²]: (0.01 N m)², which covers the torque error of the held
        input and of the filter's discretisation (the run itself has no
        disturbance).
    x0_hat : array_like, optional
        Filter's initial prediction; zeros by default.
    P0 : array_like, optional
        Its covariance; `kalman_estimator`'s default.
    configuration : array_like, optional
        Where ``kind="kf"`` linearises; default the trajectory's final
        angles (π/4, π/6).
    substeps : int, optional
        RK4 substeps of the arm per sample; `arm_substeps` by default.
    disturbance : control.NonlinearIOSystem, optional
        A `disturbance` block acting on the arm.
    controller : control.NonlinearIOSystem, optional
        The tracking controller, built on the nominal arm (e.g.
        `tlfm.lqr_controller`); the scenario's backstepping law if None.
    sensor_preset : {"generic", "quanser"}, default "generic"
        One of `SENSOR_PRESETS`; ``"quanser"`` ignores
        ``counts_per_revolution`` (the rig's encoders count 4096 per motor
        revolution, behind the gearbox).
    drive : {None, "current", "voltage"} or JointDrives, default None
        The joints' drives: None for ideal torques, a kind for
        `tlfm.drives.joint_drives` of the true arm with the rig's limits, or
        drives of your own.  See `output_feedback_loop`.

    Examples
    --------
    >>> import tlfm
    >>> run = tlfm.paper_output_feedback(scenario=tlfm.paper_scenario(t_final=0.05))
    >>> resp = run.simulate()
    >>> float(resp.time[-1])
    0.05
    """

    scenario: PaperScenario = None
    kind: str = "ekf"
    sensor_kind: str = "encoders+strain"
    dt: float = 1e-3
    counts_per_revolution: int = 4096
    encoder_std: float = 0.0
    strain_std: float = 2e-4
    position_std: float = 1e-3
    seed: int = 0
    Qn: object = (1e-4, 1e-4)
    x0_hat: object = None
    P0: object = None
    configuration: object = None
    substeps: int = None
    disturbance: object = None
    controller: object = None
    sensor_preset: str = "generic"
    drive: object = None

    def __post_init__(self):
        scenario = paper_scenario() if self.scenario is None else self.scenario
        if not isinstance(scenario, PaperScenario):
            raise TypeError(f"scenario must be a PaperScenario, got {scenario!r}")
        object.__setattr__(self, "scenario", scenario)
        dt = check_real("dt", self.dt, positive=True)
        low, high = DT_RANGE
        if not low <= dt <= high:
            raise ValueError(f"dt must be in [{low:g}, {high:g}] s, got {self.dt!r}")
        if scenario.t_final < 10 * dt:
            raise ValueError(f"scenario.t_final = {scenario.t_final:g} s is less "
                             f"than 10 samples of dt = {dt:g} s")
        object.__setattr__(self, "dt", dt)
        check_choice("sensor_preset", self.sensor_preset, SENSOR_PRESETS)
        if not (self.drive is None or isinstance(self.drive, JointDrives)):
            check_choice("drive", self.drive, DRIVE_KINDS + (None,))
        # Build the filter once to validate every argument now.
        self.estimator()

    def replace(self, **changes):
        """A copy with some fields changed.

        Parameters
        ----------
        **changes
            New values of fields, by name.

        Returns
        -------
        OutputFeedbackScenario
        """
        return dataclasses.replace(self, **changes)

    def sensors(self, design=False):
        """The sampled sensors on the true arm.

        Parameters
        ----------
        design : bool, default False
            The same sensors on the design model instead (those the filter
            models; the same as the arm's unless the scenario's truth has
            other modes, ``PaperScenario.truth_modes``).

        Returns
        -------
        Sensors
        """
        s = self.scenario
        model = s.design_model() if design else s.truth_model()
        if self.sensor_preset == "quanser":
            return quanser_sensors(s.params, self.sensor_kind, model.n_modes,
                                   mode_shapes=model.mode_shape_kind,
                                   encoder_std=self.encoder_std,
                                   strain_std=self.strain_std,
                                   position_std=self.position_std, dt=self.dt,
                                   seed=self.seed)
        return make_sensors(s.params, self.sensor_kind, model.n_modes,
                            mode_shapes=model.mode_shape_kind,
                            counts_per_revolution=self.counts_per_revolution,
                            encoder_std=self.encoder_std, strain_std=self.strain_std,
                            position_std=self.position_std, dt=self.dt,
                            seed=self.seed)

    def estimator(self):
        """The Kalman filter on the nominal arm.

        Returns
        -------
        KalmanEstimator
        """
        s = self.scenario
        configuration = self.configuration
        if configuration is None and self.kind == "kf":
            configuration = s.trajectory.trajectory.final_value()
        return kalman_estimator(s.params, self.dt, self.sensors(design=True), self.Qn,
                                kind=self.kind, x0=self.x0_hat, P0=self.P0,
                                n_modes=s.n_modes, configuration=configuration,
                                mode_shapes=s.mode_shapes)

    @property
    def t_final(self):
        """The horizon [s]: the paper scenario's ``t_final``."""
        return self.scenario.t_final

    def loop(self, plant_params=None, fused=None, *, controller=None,
             disturbance=None):
        """The sampled-data loop (see `output_feedback_loop`).

        Parameters
        ----------
        plant_params : TLFMParameters, optional
            The true arm, if it differs from the nominal one.
        fused : bool, optional
            See `output_feedback_loop`.
        controller, disturbance : control.NonlinearIOSystem, optional
            In place of the fields of the same names, if given.

        Returns
        -------
        control.NonlinearIOSystem
        """
        s = self.scenario
        # The sensors read the arm (the truth); the filter and the law are
        # on the design model.
        return output_feedback_loop(s.plant(plant_params),
                                    self.tracking_controller(controller),
                                    s.trajectory, self.estimator(),
                                    self.sensors() if s.has_truth else None,
                                    disturbance=self._disturbance(disturbance),
                                    substeps=self.substeps, fused=fused,
                                    drive=self.joint_drives(plant_params))

    def state_feedback_loop(self, plant_params=None, fused=None, *, controller=None,
                            disturbance=None):
        """The same digital loop with the law on the true sampled state.

        Parameters
        ----------
        plant_params : TLFMParameters, optional
            The true arm, if it differs from the nominal one.
        fused : bool, optional
            See `sampled_state_feedback_loop`.
        controller, disturbance : control.NonlinearIOSystem, optional
            In place of the fields of the same names, if given.

        Returns
        -------
        control.NonlinearIOSystem
            See `sampled_state_feedback_loop`.
        """
        s = self.scenario
        controller = self.tracking_controller(controller)
        return sampled_state_feedback_loop(s.plant(plant_params), controller,
                                           s.trajectory, self.dt,
                                           design_model=s.loop_design_model(controller),
                                           disturbance=self._disturbance(disturbance),
                                           substeps=self.substeps, fused=fused,
                                           drive=self.joint_drives(plant_params))

    def _disturbance(self, disturbance):
        return self.disturbance if disturbance is None else disturbance

    def joint_drives(self, plant_params=None):
        """The joints' drives of the loops (None for ideal torques).

        Parameters
        ----------
        plant_params : TLFMParameters, optional
            The true arm, whose drive constants a ``drive`` kind takes; the
            nominal one if None.

        Returns
        -------
        JointDrives or None
        """
        if self.drive is None or isinstance(self.drive, JointDrives):
            return self.drive
        params = self.scenario.params if plant_params is None else plant_params
        return joint_drives(params, self.drive)

    def tracking_controller(self, controller=None):
        """The controller the loops use: ``controller``, or the scenario's law.

        Parameters
        ----------
        controller : control.NonlinearIOSystem, optional
            In place of the field ``controller``, if given.

        Returns
        -------
        control.NonlinearIOSystem
        """
        if controller is not None:
            return controller
        return self.scenario.controller() if self.controller is None else self.controller

    def time_points(self):
        """The sample instants from 0 to ``t_final``.

        Returns
        -------
        ndarray
        """
        return self.dt * np.arange(int(round(self.scenario.t_final / self.dt)) + 1)

    def initial_state(self, loop):
        """A loop's initial state: eq (26) for the arm, then the filter's.

        Parameters
        ----------
        loop : control.NonlinearIOSystem
            `loop` or `state_feedback_loop` (fused or not).

        Returns
        -------
        ndarray
        """
        x_arm = self.scenario.initial_state
        if loop.nstates == x_arm.size:
            return x_arm.copy()
        return np.concatenate((x_arm, self.estimator().initial_state))

    def _simulate(self, loop, progress):
        attach_progress(loop, progress, self.t_final)
        T, x0 = self.time_points(), self.initial_state(loop)
        if isinstance(loop, SampledLoop):
            response = loop.simulate(T, 0.0, x0)
        else:
            response = ct.input_output_response(loop, T, 0.0, x0)
        if progress is not None:
            progress(1.0)
        return response

    def simulate(self, plant_params=None, *, controller=None, disturbance=None,
                 progress=None, fused=None):
        """Run the scenario in output feedback (the `tlfm.scenarios.Scenario` protocol).

        A fused loop runs in one pass per sample (`SampledLoop.simulate`),
        any other through `control.input_output_response`.

        Parameters
        ----------
        plant_params : TLFMParameters, optional
            The true arm (the filter and the law keep the nominal one).
        controller, disturbance : control.NonlinearIOSystem, optional
            In place of the fields of the same names, if given.
        progress : callable, optional
            ``progress(fraction)`` with the simulated fraction of
            ``t_final`` (fused loops only), and 1 at the end.
        fused : bool, optional
            See `output_feedback_loop`.

        Returns
        -------
        control.TimeResponseData
            At the sample instants; outputs as in `output_feedback_loop`.

        Raises
        ------
        RuntimeError
            If the arm's integration fails.
        """
        return self._simulate(self.loop(plant_params, fused, controller=controller,
                                        disturbance=disturbance), progress)

    def simulate_state_feedback(self, plant_params=None, *, controller=None,
                                disturbance=None, progress=None, fused=None):
        """Run the same digital loop on the true sampled state.

        Takes the keywords of `simulate`.

        Parameters
        ----------
        plant_params : TLFMParameters, optional
            The true arm (the law keeps the nominal one).
        controller, disturbance : control.NonlinearIOSystem, optional
            In place of the fields of the same names, if given.
        progress : callable, optional
            ``progress(fraction)`` with the simulated fraction of
            ``t_final`` (fused loops only), and 1 at the end.
        fused : bool, optional
            See `sampled_state_feedback_loop`.

        Returns
        -------
        control.TimeResponseData
            At the sample instants; outputs as in
            `sampled_state_feedback_loop`.
        """
        return self._simulate(self.state_feedback_loop(
            plant_params, fused, controller=controller, disturbance=disturbance),
            progress)


def paper_output_feedback(**kwargs):
    """The paper's scenario in sampled-data output feedback.

    Parameters
    ----------
    **kwargs
        Fields of `OutputFeedbackScenario`.

    Returns
    -------
    OutputFeedbackScenario

    See Also
    --------
    paper_scenario : The scenario in continuous time on the true state.
    output_feedback_loop : The loop it builds.

    Examples
    --------
    >>> import tlfm
    >>> run = tlfm.paper_output_feedback(kind="kf")
    >>> run.estimator().kind, run.dt, run.scenario.t_final
    ('kf', 0.001, 10.0)
    """
    return OutputFeedbackScenario(**kwargs)


def quanser_output_feedback(drive="current", **kwargs):
    """The paper's scenario on Quanser's 2DSFL rig, as the rig runs it.

    The arm is `TLFMParameters.quanser_2dsfl` (unless ``scenario`` says
    otherwise), read at 1 kHz by the rig's sensors
    (`tlfm.estimation.quanser_sensors`) and driven through its amplifiers
    (`tlfm.drives.joint_drives` with the rig's current limits and voltage
    rail); the trajectory, gains and initial state are the paper's.

    Parameters
    ----------
    drive : {"current", "voltage"} or JointDrives or None, default "current"
        The joints' drives (Quanser drives the 2DSFL in current).
    **kwargs
        Other fields of `OutputFeedbackScenario`.

    Returns
    -------
    OutputFeedbackScenario

    See Also
    --------
    tlfm.studies.rig.run_rig_comparison : Every law of the comparison on it.

    Examples
    --------
    >>> import tlfm
    >>> run = tlfm.quanser_output_feedback()
    >>> run.sensor_preset, run.drive
    ('quanser', 'current')
    >>> run.scenario.params == tlfm.TLFMParameters.quanser_2dsfl()
    True
    """
    if kwargs.get("scenario") is None:
        kwargs["scenario"] = paper_scenario(params=TLFMParameters.quanser_2dsfl())
    kwargs.setdefault("sensor_preset", "quanser")
    return OutputFeedbackScenario(drive=drive, **kwargs)


# ----------------------------------------------------------------------
# Metrics of an output-feedback run
# ----------------------------------------------------------------------
def output_feedback_metrics(response, baselines=None, after=2.0):
    r"""Estimation and tracking figures of an output-feedback run.

    Parameters
    ----------
    response : control.TimeResponseData
        From the output-feedback loop (true states, estimates, reference).
    baselines : dict of str to control.TimeResponseData, optional
        Other runs of the scenario (e.g. state feedback) whose tracking is
        reported alongside, with the ratio of the error norms.
    after : float, default 2
        Tracking figures are taken over :math:`t \ge` ``after`` (the paper:
        "tracking is achieved within 2 s"), or over the last half of a run
        no longer than that; estimation figures over the last half.

    Returns
    -------
    dict
        ``estimation``: per coordinate, the RMS error of the estimates of
        ``theta``, ``delta``, ``dtheta``, ``ddelta`` over the last half, the
        filter's mean standard deviation there and the fraction of errors
        within :math:`\pm2\sigma`; ``tracking``: per joint, the RMS and
        largest :math:`|\theta_d - \theta|` after ``after`` and the RMS of
        the error norm, for this run (``"output_feedback"``) and each
        baseline, and ``ratio_to_<baseline>`` of the error norms.

    Examples
    --------
    >>> import tlfm
    >>> from tlfm.scenarios import output_feedback_metrics
    >>> r = tlfm.paper_output_feedback(scenario=tlfm.paper_scenario(t_final=0.05)).simulate()
    >>> sorted(output_feedback_metrics(r))
    ['estimation', 'tracking']
    """
    t = np.asarray(response.time)
    half = t >= t[-1] / 2
    estimation = {}
    for base in ("theta", "delta", "dtheta", "ddelta"):
        err = signal(response, base) - signal(response, base + "_hat")
        std = signal(response, base + "_std")
        estimation[base] = {
            "rms_error_last_half": np.sqrt((err[:, half] ** 2).mean(1)).tolist(),
            "mean_std_last_half": std[:, half].mean(1).tolist(),
            "fraction_within_2_sigma": (np.abs(err[:, half])
                                        <= 2 * std[:, half]).mean(1).tolist(),
        }
    start = after if after < t[-1] else t[-1] / 2

    def tracking(resp):
        e = signal(resp, "theta_d") - signal(resp, "theta")
        late = np.asarray(resp.time) >= start - 1e-12
        return {"rms_error": np.sqrt((e[:, late] ** 2).mean(1)).tolist(),
                "max_abs_error": np.abs(e[:, late]).max(1).tolist(),
                "rms_error_norm": float(np.sqrt((e[:, late] ** 2).sum(0).mean()))}

    track = {"after_s": float(start), "output_feedback": tracking(response)}
    for name, resp in (baselines or {}).items():
        track[name] = tracking(resp)
        track[f"ratio_to_{name}"] = (track["output_feedback"]["rms_error_norm"]
                                     / track[name]["rms_error_norm"])
    return {"estimation": estimation, "tracking": track}
