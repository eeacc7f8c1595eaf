r"""The sampled-data tracking loops: the arm as a lab runs it.

A continuous arm, sensors sampled at a fixed rate, a Kalman filter and a
tracking law fed with the filtered state, all at the same rate::

    trajectory ──theta_d, dtheta_d, ddtheta_d──────────────────┐
                                                               ▼
    [disturbance] ─tau_d─► arm (ZOH) ─x─► sensors ─y─► estimator ─x̂─► controller ─tau─┐
                           ▲                           ▲                              │
                           └───────────────────────────┴──────────────────────────────┘

At sample :math:`k`: the sensors read :math:`y_k` from the arm's state
:math:`x(t_k)`; the estimator corrects to :math:`\hat x_{k|k}`; the law
computes :math:`\tau_k` from :math:`\hat x_{k|k}` and the reference; the
torque is held while the arm is integrated to :math:`t_{k+1}` (RK4,
`tlfm.sampling`) and the estimator predicts :math:`\hat x_{k+1|k}` with
:math:`\tau_k`.  A disturbance block acts on the continuous arm (it is
evaluated at the integrator's stage times, not held).

`output_feedback_loop` returns this loop either as the python-control
interconnection of the sampled blocks or *fused* into one discrete-time
system with the same ports (`SampledLoop`), which evaluates each block once
per sample and shares the filter's mass matrix with the controller (the
test suite checks that both give the same trajectories).
`sampled_state_feedback_loop` is the same digital loop with the law on the
true sampled state: the baseline that separates what the filter costs from
what sampling costs.  The fast path is that of `tlfm.loops.fused`.
"""

from __future__ import annotations

import math

import numpy as np
import control as ct
from control import NonlinearIOSystem

from .. import _compiled
from .._compat import CheckedParams, DirectEvaluation
from .._names import REFERENCE_SIGNALS, indexed, state_names
from .._validation import as_float_array, check_positive_int, check_real
from ..controllers.base import nominal_model
from ..drives import JointDrives
from ..estimation import KalmanEstimator, Sensors
from ..sampling import rk4_substeps, sampled
from ._assembly import (check_controller_states, check_tracking_ports, design_of,
                        loop_output_names, loop_projection, projection_block, wire)
from .stepping import ArmStepper
from .fused import unfusable_reason

__all__ = ["output_feedback_loop", "sampled_state_feedback_loop", "SampledLoop",
           "arm_substeps"]


def arm_substeps(model, dt):
    r"""RK4 substeps per sample that keep the arm's fastest mode stable.

    The spectral radius of the arm linearised at rest
    (`tlfm.TLFMModel.rest_spectral_radius`) passed to
    `tlfm.sampling.rk4_substeps`.

    Parameters
    ----------
    model : TLFMModel
        The arm (parameters and assumed-mode basis).
    dt : float
        Sample time [s].

    Returns
    -------
    int
        8 for the paper's arm at 1 kHz (spectral radius
        :math:`1.76\times10^4` s⁻¹).

    Raises
    ------
    TypeError, ValueError
        If ``dt`` is not a positive real number.

    Examples
    --------
    >>> import tlfm
    >>> from tlfm.loops import arm_substeps
    >>> arm_substeps(tlfm.TLFMModel(), 1e-3)
    8
    """
    return rk4_substeps(dt, model.rest_spectral_radius())


def _check_blocks(plant, controller, trajectory, estimator, sensors, disturbance,
                  design_model=None):
    """The checks of both loops; the controller's model if it is not the plant's."""
    if not isinstance(plant, ct.NonlinearIOSystem) or plant.isdtime(strict=True):
        raise TypeError(f"plant must be a continuous python-control system, got "
                        f"{plant!r}")
    states = list(plant.state_labels)
    design = None
    if estimator is not None:
        if not isinstance(estimator, KalmanEstimator):
            raise TypeError("estimator must come from tlfm.kalman_estimator, "
                            f"got {estimator!r}")
        if not isinstance(sensors, Sensors):
            raise TypeError(f"sensors must come from tlfm.sensors, got {sensors!r}")
        if list(estimator.input_labels[:sensors.noutputs]) != list(sensors.output_labels):
            raise ValueError(f"estimator reads {estimator.input_labels}, but the "
                             f"sensors output {sensors.output_labels}")
        if list(sensors.input_labels) != states:
            raise ValueError(f"sensors read {sensors.input_labels}, but the plant "
                             f"state is {states}")
        if not math.isclose(estimator.dt, sensors.dt, rel_tol=1e-12):
            raise ValueError(f"estimator dt={estimator.dt} differs from sensors "
                             f"dt={sensors.dt}")
        # The law reads the filter's estimate, in the filter's model: the
        # sensors read the arm (the truth), which may have other modes.
        law_model = nominal_model(controller)
        if law_model is not None and not law_model.same_basis(estimator.model):
            raise ValueError(f"the controller's model {law_model!r} is not in the "
                             f"basis of the estimator's model {estimator.model!r}")
        wanted = REFERENCE_SIGNALS + state_names(estimator.model.n_modes)
        if list(controller.input_labels) != wanted:
            raise ValueError(f"controller inputs must be the reference and the "
                             f"estimator's state: {wanted}, got "
                             f"{controller.input_labels}")
    else:
        design = design_of(plant, controller, design_model)
        check_controller_states(controller, design, states)
    check_tracking_ports(controller, trajectory, disturbance)
    return design


def _check_drive(drive):
    if drive is not None and not isinstance(drive, JointDrives):
        raise TypeError("drive must be JointDrives (from tlfm.drives.joint_drives) "
                        f"or None, got {drive!r}")


def _disturbed_plant(plant, disturbance):
    """The plant driven by the disturbance block, as one continuous system."""
    return ct.interconnect(
        [plant, disturbance],
        connections=[[f"{plant.name}.tau_d[{i}]", f"{disturbance.name}.tau_d[{i}]"]
                     for i in range(2)],
        inplist=[f"{plant.name}.tau[{i}]" for i in range(2)],
        inputs=indexed("tau", 2),
        outlist=[f"{plant.name}.{s}" for s in plant.output_labels]
        + [f"{disturbance.name}.tau_d[{i}]" for i in range(2)],
        outputs=list(plant.output_labels) + indexed("tau_d", 2),
        name=plant.name + "_disturbed")


def _interconnect(plant, controller, trajectory, estimator, sensors, dt,
                  substeps, disturbance, name, design=None):
    arm_c = plant if disturbance is None else _disturbed_plant(plant, disturbance)
    arm = sampled(arm_c, dt, substeps, name="arm")
    ctrl = sampled(controller, dt, name="controller")
    traj = sampled(trajectory, dt, name="trajectory")
    states = list(plant.state_labels)
    conn = [[f"controller.{s}", f"trajectory.{s}"] for s in REFERENCE_SIGNALS]
    projection = projection_block(plant, design, "controller_projection")
    if estimator is None:
        blocks = [arm, ctrl, traj]
        read, source = states, "arm"
        if projection is not None:
            # The arm's state read in the controller's model.
            conn += [[f"{projection.name}.{s}", f"arm.{s}"] for s in states]
            read, source = projection.output_labels, projection.name
        conn += [[f"controller.{s}", f"{source}.{s}"] for s in read]
    else:
        blocks = [arm, sensors, estimator, ctrl, traj]
        conn += [[f"{sensors.name}.{s}", f"arm.{s}"] for s in states]
        conn += [[f"{estimator.name}.{s}", f"{sensors.name}.{s}"]
                 for s in sensors.output_labels]
        conn += [[f"controller.{s}", f"{estimator.name}.{s.replace('[', '_hat[')}"]
                 for s in state_names(estimator.model.n_modes)]
        conn += [[f"{estimator.name}.tau[{i}]", f"controller.tau[{i}]"]
                 for i in range(2)]
    names = states + ([] if estimator is None else list(estimator.state_labels))
    # The disturbance block, if any, is inside the sampled arm.
    return wire(blocks, conn, "arm", ctrl, "inputs" if disturbance is None else None,
                name, names, dt=dt,
                hidden=() if projection is None else (projection,))


class SampledLoop(CheckedParams, DirectEvaluation, NonlinearIOSystem):
    """A sampled-data tracking loop as one discrete-time system.

    Built by `output_feedback_loop` (sensors and a Kalman filter feed the
    law) or `sampled_state_feedback_loop` (the law reads the arm's state at
    the samples).  Same states, inputs, outputs and parameters as the
    interconnect of the sampled blocks, and `simulate` gives what
    `control.input_output_response` gives; each sample evaluates the sensors,
    the filter, the law and the trajectory once.  When the controller's
    model is the filter's (an ``"ekf"`` on the nominal arm), the law reuses
    the mass matrix and forces the filter evaluates for its Jacobian.

    Parameters
    ----------
    plant : TLFMPlant
        The continuous arm.
    controller : control.NonlinearIOSystem
        A static controller with a ``law`` (see `FusedClosedLoop`), e.g.
        `backstepping_controller`.
    trajectory : control.NonlinearIOSystem
        A trajectory block of this package, e.g. `paper_trajectory`.
    estimator : KalmanEstimator or None
        The filter feeding the law; None for state feedback.
    sensors : Sensors or None
        The sensors the filter reads; None for state feedback.
    dt : float
        Sample time [s].
    substeps : int
        RK4 substeps of the arm per sample.
    disturbance : control.NonlinearIOSystem or None
        A `disturbance` block acting on the continuous arm; None makes
        ``tau_d[i]`` the loop's inputs.
    name : str
        System name.
    drive : JointDrives or None, default None
        The joints' drives (`tlfm.drives.joint_drives`); None applies the
        law's torque to the joints as it is.
    design_model : TLFMModel or None, default None
        For state feedback: the model whose coordinates the controller
        reads, if not the plant's (see `sampled_state_feedback_loop`).

    Attributes
    ----------
    plant, controller, trajectory, estimator, sensors, disturbance, drive
        The blocks it was built from (``estimator`` and ``sensors`` are None
        for state feedback, ``drive`` None for ideal torques).
    design_model : TLFMModel or None
        The state-feedback controller's model when it is not the plant's.
    projection : ndarray or None
        ``tlfm.modal_projection(plant.model, design_model)``: what the law
        reads is ``projection @ x`` at the samples; None when it reads the
        arm's state as it is (and always with a filter, whose estimate is
        in its own model).
    substeps : int
        RK4 substeps of the arm per sample.
    progress : callable or None
        If set, called as ``progress(t)`` at most every 1 % of
        ``progress_span`` seconds.
    progress_span : float
        Time span [s] of the progress reports (1 by default).

    Examples
    --------
    >>> import numpy as np, tlfm
    >>> loop = tlfm.sampled_state_feedback_loop(
    ...     tlfm.plant(), tlfm.backstepping_controller(), tlfm.paper_trajectory(), 1e-3)
    >>> r = loop.simulate(np.arange(0, 0.01, 1e-3), X0=tlfm.paper_scenario().initial_state)
    >>> r.states.shape
    (12, 10)
    """

    def __init__(self, plant, controller, trajectory, estimator, sensors, dt,
                 substeps, disturbance, name, drive=None, design_model=None):
        _check_drive(drive)
        self.design_model = design_model
        self.projection = loop_projection(plant, design_model)
        self.plant, self.controller, self.trajectory = plant, controller, trajectory
        self.estimator, self.sensors, self.disturbance = estimator, sensors, disturbance
        self.drive = drive
        self.substeps = substeps
        self.progress, self.progress_span, self._next_report = None, 1.0, 0.0
        self._h = dt / substeps
        self._arm = ArmStepper(plant, disturbance, self._h, substeps, drive)
        self._reference = trajectory.trajectory.at
        self._np = plant.nstates
        states = list(plant.state_labels)
        if estimator is not None:
            states += list(estimator.state_labels)
            self._nx = 2 * estimator.model.nq
        self._last_law, self._share = None, False
        self._key, self._step = None, None
        super().__init__(
            self._update, self._output,
            inputs=indexed("tau_d", 2) if disturbance is None else 0,
            outputs=loop_output_names([plant, disturbance, sensors, estimator,
                                       controller, trajectory, drive]),
            states=states, params={**plant.params, **controller.params}, dt=dt,
            name=name)

    def _law_for(self, params):
        # The law, and whether it may reuse the mass matrix and forces the
        # filter evaluates for its Jacobian (an EKF on the law's model).
        law = self.controller.law_for(params)
        if law is not self._last_law:
            estimator = self.estimator
            self._share = (estimator is not None and estimator.kind == "ekf"
                           and law.model is not None
                           and law.model.equivalent(estimator.model))
            self._last_law = law
        return law

    def initial_state(self, plant_state):
        """The loop's state from the arm's initial state (and the filter's).

        Parameters
        ----------
        plant_state : array_like, shape (2 nq,)
            The arm's initial state.

        Returns
        -------
        ndarray
            ``plant_state``, then the filter's initial prediction and its
            covariance (row-major) when the loop has a filter.
        """
        x0 = as_float_array("plant_state", plant_state, trailing=(self._np,))
        if self.estimator is None:
            return x0.copy()
        return np.concatenate((x0, self.estimator.initial_state))

    def simulate(self, T, U=0.0, X0=0.0, params=None):
        """The response at the sample instants ``T``, in one pass per sample.

        Gives what ``control.input_output_response(loop, T, U, X0,
        params=params)`` gives for this discrete-time system (the test suite
        checks it), without its generic per-sample work: input interpolation
        and separate output and update calls.

        Parameters
        ----------
        T : array_like
            Sample instants, spaced by ``dt``.
        U : float or array_like, shape (ninputs, len(T)), default 0
            ``tau_d[i]`` held over each sample (when the loop has inputs).
        X0 : float or array_like, shape (nstates,), default 0
            Initial state, e.g. ``loop.initial_state(x0)``.
        params : dict, optional
            Plant parameters to override.

        Returns
        -------
        control.TimeResponseData

        Raises
        ------
        ValueError
            If ``T`` is not spaced by ``dt`` or ``U``, ``X0`` have the wrong
            shape.
        """
        T = as_float_array("T", T)
        if T.ndim != 1 or T.size < 1:
            raise ValueError(f"T must be a 1-D array of times, got shape {T.shape}")
        if T.size > 1 and not np.allclose(np.diff(T), self.dt, rtol=1e-9, atol=0):
            raise ValueError(f"T must be spaced by dt={self.dt}")
        U = np.broadcast_to(as_float_array("U", U), (self.ninputs, T.size)) \
            if self.ninputs else np.zeros((0, T.size))
        x = np.array(np.broadcast_to(as_float_array("X0", X0), (self.nstates,)))
        merged = dict(self.params)
        merged.update(params or {})
        X = np.empty((self.nstates, T.size))
        Y = np.empty((self.noutputs, T.size))
        with _compiled.decided():            # compiled or not, for the whole run
            for k, t in enumerate(T.tolist()):
                u = U[:, k]
                X[:, k] = x
                Y[:, k] = self._output(t, x, u, merged)
                if k + 1 < T.size:
                    x = self._update(t, x, u, merged)
        return ct.TimeResponseData(
            T, Y, X, np.array(U), params=merged, issiso=False,
            output_labels=self.output_labels, input_labels=self.input_labels,
            state_labels=self.state_labels, sysname=self.name,
            title="Input/output response for " + self.name)

    def _sample(self, t, x, u, params):
        # Everything that happens at the sampling instant t, once.
        law = self._law_for(params)
        key = (t, x.tobytes(), u.tobytes(), law)
        if key == self._key:
            return self._step
        if self.progress is not None and t >= self._next_report:
            self._next_report = t + 0.01 * self.progress_span
            self.progress(t)
        np_ = self._np
        reference = np.array(self._reference(t))
        y = P = terms = None
        if self.estimator is None:
            xhat = x[:np_] if self.projection is None else self.projection @ x[:np_]
        else:
            nx = self._nx
            y = self.sensors.sample(t, x[:np_])
            xhat, P = self.estimator.correct(
                x[np_:np_ + nx], x[np_ + nx:].reshape(nx, nx), y)
        if self._share:
            terms = self.estimator.jacobian_terms(xhat)
            tau, e1, e2, V = law(xhat, reference, (terms[2][0], terms[3][0]))
        else:
            tau, e1, e2, V = law(xhat, reference)
        command, tau_applied = None, tau
        if self.drive is not None:
            # The converter compensates the back-EMF with the estimated
            # rates; the filter predicts with the torque the drives deliver
            # at those rates (no windup of the observer while saturated).
            dtheta_hat = xhat[xhat.size // 2:][:2]
            command = self.drive.command(tau, dtheta_hat)
            tau_applied = self.drive.deliver(command, dtheta_hat)[0]
        self._key = key
        self._step = (y, xhat, P, reference, tau, e1, e2, V, terms, command,
                      tau_applied)
        return self._step

    def _update(self, t, x, u, params):
        (y, xhat, P, reference, tau, e1, e2, V, terms, command,
         tau_applied) = self._sample(t, x, u, params)
        if self.drive is not None:
            arm_u = np.concatenate((command, np.zeros(2) if self.disturbance
                                    is not None else u))
        else:
            arm_u = tau if self.disturbance is not None else tau + u
        x_arm = self._arm(t, x[:self._np], arm_u, params)
        if not np.isfinite(x_arm).all():
            raise RuntimeError(
                f"{self.name}: RK4 integration of the arm diverged over the "
                f"sample starting at t={t:g} (substeps={self.substeps}); "
                "increase substeps")
        if self.estimator is None:
            return x_arm
        xn, Pn = self.estimator.predict(xhat, P, tau_applied, terms)
        return np.concatenate((x_arm, xn, Pn.ravel()))

    def _output(self, t, x, u, params):
        (y, xhat, P, reference, tau, e1, e2, V, _, command,
         _) = self._sample(t, x, u, params)
        xp = x[:self._np]
        parts = [self.plant.outputs_at(xp, params)]
        if self.disturbance is not None:
            parts.append(self.disturbance.signal.at(t))
        if self.estimator is not None:
            parts += [y, xhat, np.sqrt(np.clip(np.diag(P), 0.0, None))]
        parts += [tau, e1, e2, [V], reference]
        if self.drive is not None:
            nq = self.plant.model.nq
            parts.append(self.drive.signals(command, xp[nq:nq + 2]))
        return np.concatenate(parts)


def _build(plant, controller, trajectory, estimator, sensors, dt, disturbance,
           substeps, name, fused, drive, design_model=None):
    design = _check_blocks(plant, controller, trajectory, estimator, sensors,
                           disturbance, design_model)
    _check_drive(drive)
    if substeps is None:
        model = getattr(plant, "model", None)
        if model is None and estimator is not None:
            model = estimator.model
        if model is None:
            raise ValueError("substeps must be given for a plant without a "
                             "TLFMModel")
        substeps = arm_substeps(model, dt)
    substeps = check_positive_int("substeps", substeps)
    # The continuous loop's conditions, without measurement noise (the
    # sensors model it here).
    # The model whose coordinates the law reads: the filter's with one (its
    # estimate, as it is), else `design` (the projected arm's state).
    read = design
    if estimator is not None and not estimator.model.same_basis(
            getattr(plant, "model", estimator.model)):
        read = estimator.model
    reason = unfusable_reason(plant, controller, trajectory, disturbance,
                              design_model=read)
    if drive is not None and reason is not None:
        raise ValueError(f"drive= needs the fused loop, but {reason}; put "
                         "tlfm.drives.driven_plant in front of the plant instead")
    if drive is not None and fused is False:
        raise ValueError("drive= needs the fused loop (fused=None or True); "
                         "put tlfm.drives.driven_plant in front of the plant "
                         "for an interconnection")
    if fused is None:
        fused = reason is None
    elif fused and reason is not None:
        raise ValueError(f"fused=True, but {reason}; use fused=False")
    if not isinstance(name, str):
        raise TypeError(f"name must be a string, got {name!r}")
    if fused:
        return SampledLoop(plant, controller, trajectory, estimator, sensors, dt,
                           substeps, disturbance, name, drive, design)
    return _interconnect(plant, controller, trajectory, estimator, sensors, dt,
                         substeps, disturbance, name, design)


def output_feedback_loop(plant, controller, trajectory, estimator, sensors=None,
                         dt=None, *, disturbance=None, substeps=None,
                         name="output_feedback", fused=None, drive=None):
    r"""The sampled-data output-feedback tracking loop.

    .. math::

        y_k = s(x(t_k)), \quad
        \hat x_{k|k} = \kappa(\hat x_{k|k-1}, y_k), \quad
        \tau_k = \mu(\hat x_{k|k}, r(t_k)), \quad
        \dot x = f(x, \tau_k + \tau_d) \ \text{on}\ [t_k, t_{k+1})

    with sensors :math:`s`, the filter's correction :math:`\kappa`, the
    control law :math:`\mu` and the reference :math:`r`.

    Parameters
    ----------
    plant : TLFMPlant or control.NonlinearIOSystem
        The continuous arm (true parameters, any modes: the truth).
    controller : control.NonlinearIOSystem
        A static law on the estimator's model's state, e.g.
        `backstepping_controller`; it is fed ``theta_hat[i]``, ... in place
        of ``theta[i]``, ...  The filter and the law may be built on fewer
        modes, or another basis, than the arm: the sensors read the arm,
        the filter estimates its own model's coordinates, which the law
        reads (design model and truth apart).
    trajectory : control.NonlinearIOSystem
        E.g. `paper_trajectory`.
    estimator : KalmanEstimator
        From `kalman_estimator` (its ``dt`` is the loop's).
    sensors : Sensors, optional
        The sensors on the arm, reading the plant's state; default
        ``estimator.sensors`` (which must then read the plant's state: give
        the arm's own sensors when the filter has another model).
    dt : float, optional
        Sample time [s]; must equal the estimator's if given.
    disturbance : control.NonlinearIOSystem, optional
        A `disturbance` block acting on the continuous arm.  Without one,
        ``tau_d[i]`` are the loop's inputs (held over each sample).
    substeps : int, optional
        RK4 substeps of the arm per sample; default `arm_substeps` (the
        fewest that keep the arm's stiff joint mode stable, with margin).
    name : str, default "output_feedback"
        System name.
    fused : bool, optional
        Return a `SampledLoop` (True), the `control.interconnect` of the
        sampled blocks (False), or decide (None: fused when the blocks are
        this package's).
    drive : JointDrives, optional
        The joints' drives (`tlfm.drives.joint_drives`): the law's torque
        becomes a drive command once per sample (current limit, or voltage
        with the estimated back-EMF, within the rail), the amplifiers hold
        it and the joints get the torque it delivers at their rates;
        the filter predicts with the torque the drives deliver at the
        estimated rates.  Fused loops only.  None: ideal torques.

    Returns
    -------
    control.NonlinearIOSystem
        Discrete-time (``dt`` set), with ports

        * inputs: ``tau_d[i]`` when there is no disturbance block, else
          none;
        * states: the plant's, then the estimator's (``theta_prior[i]``,
          ..., ``P[i,j]``); ``loop.initial_state(x0)`` (fused) or
          ``np.r_[x0, estimator.initial_state]`` starts them;
        * outputs: the plant's (true state, ``y_tip[i]``, ``p_tip[i]``),
          ``tau_d[i]`` with a disturbance block, the measurements, the
          estimator's (``theta_hat[i]``, ..., ``theta_std[i]``, ...), the
          controller's (``tau[i]``, ``e1[i]``, ``e2[i]``, ``V``: errors of
          the estimate) and the reference, then, with ``drive``, the drives'
          ``tau_m[i]``, ``i_m[i]``, ``v_m[i]`` (with a rail), ``sat[i]``
          and the command ``i_cmd[i]`` or ``v_cmd[i]`` (`JointDrives`);
        * params: the plant's.

    Raises
    ------
    TypeError
        If ``estimator``, ``sensors`` or ``plant`` is not of the documented
        kind, or ``name`` is not a string.
    ValueError
        If the blocks' signals or sample times do not match,
        ``fused=True`` for blocks that cannot be fused, or ``substeps`` is
        None for a plant without a model.

    See Also
    --------
    sampled_state_feedback_loop : The same loop with the true sampled state.

    Examples
    --------
    >>> import numpy as np, control as ct, tlfm
    >>> s = tlfm.sensors(dt=1e-3)
    >>> est = tlfm.kalman_estimator(None, 1e-3, s, Qn=[1e-4, 1e-4])
    >>> loop = tlfm.output_feedback_loop(tlfm.plant(), tlfm.backstepping_controller(),
    ...                                  tlfm.paper_trajectory(), est)
    >>> loop.dt, loop.input_labels
    (0.001, ['tau_d[0]', 'tau_d[1]'])
    >>> T = np.arange(0, 0.02, 1e-3)
    >>> r = ct.input_output_response(loop, T, 0, loop.initial_state(np.zeros(12)))
    >>> r.outputs.shape[1]
    20
    """
    if not isinstance(estimator, KalmanEstimator):
        raise TypeError("estimator must come from tlfm.kalman_estimator, got "
                        f"{estimator!r}")
    sensors = estimator.sensors if sensors is None else sensors
    if dt is not None and not math.isclose(check_real("dt", dt, positive=True),
                                           estimator.dt, rel_tol=1e-12):
        raise ValueError(f"dt={dt!r} differs from the estimator's dt={estimator.dt!r}")
    return _build(plant, controller, trajectory, estimator, sensors, estimator.dt,
                  disturbance, substeps, name, fused, drive)


def sampled_state_feedback_loop(plant, controller, trajectory, dt, *,
                                disturbance=None, substeps=None,
                                name="state_feedback", fused=None, drive=None,
                                design_model=None):
    r"""The sampled-data tracking loop with the law on the true state.

    .. math::

        \tau_k = \mu(x(t_k), r(t_k)), \qquad
        \dot x = f(x, \tau_k + \tau_d) \ \text{on}\ [t_k, t_{k+1})

    The baseline of `output_feedback_loop`: the same digital controller and
    zero-order hold, with perfect measurements.

    Parameters
    ----------
    plant : TLFMPlant or control.NonlinearIOSystem
        The continuous arm (true parameters).
    controller : control.NonlinearIOSystem
        A static law on the plant state, e.g. `backstepping_controller`;
        it is fed the arm's state at the samples.
    trajectory : control.NonlinearIOSystem
        E.g. `paper_trajectory`.
    dt : float
        Sample time [s].
    disturbance : control.NonlinearIOSystem, optional
        A `disturbance` block acting on the continuous arm.  Without one,
        ``tau_d[i]`` are the loop's inputs (held over each sample).
    substeps : int, optional
        RK4 substeps of the arm per sample; default `arm_substeps`.
    name : str, default "state_feedback"
        System name.
    fused : bool, optional
        Return a `SampledLoop` (True), the `control.interconnect` of the
        sampled blocks (False), or decide (None: fused when the blocks are
        this package's).
    drive : JointDrives, optional
        The joints' drives (`tlfm.drives.joint_drives`): the law's torque
        becomes a drive command once per sample, the amplifiers hold it and
        the joints get the torque it delivers at their rates.  Fused loops
        only.  None: ideal torques.
    design_model : TLFMModel, optional
        The model whose coordinates the controller reads, when it is not
        the plant's; default the law's nominal model (see `closed_loop`).
        The law then reads the arm's sampled state through
        `tlfm.modal_projection`.

    Returns
    -------
    control.NonlinearIOSystem
        Discrete-time; states the plant's; inputs ``tau_d[i]`` without a
        disturbance block; outputs the plant's (``tau_d[i]`` with a
        disturbance block), the controller's and the reference, then the
        drives' signals with ``drive`` (see `output_feedback_loop`).

    Raises
    ------
    TypeError
        If ``plant`` is not a continuous python-control system or ``name``
        is not a string.
    ValueError
        If ``dt`` is not positive, the blocks' signals do not match,
        ``fused=True`` for blocks that cannot be fused, or ``substeps`` is
        None for a plant without a model.

    See Also
    --------
    output_feedback_loop : The same loop on the filter's estimate.

    Examples
    --------
    >>> import numpy as np, control as ct, tlfm
    >>> loop = tlfm.sampled_state_feedback_loop(
    ...     tlfm.plant(), tlfm.backstepping_controller(), tlfm.paper_trajectory(), 1e-3)
    >>> loop.nstates, loop.dt
    (12, 0.001)
    """
    dt = check_real("dt", dt, positive=True)
    return _build(plant, controller, trajectory, None, None, dt, disturbance,
                  substeps, name, fused, drive, design_model)
