r"""The fused fast path: a tracking loop evaluated as one system.

python-control's `control.interconnect` evaluates every block's output
several times per right-hand side.  A loop made of blocks that expose their
computation to the loop can instead be *fused*: one
`control.NonlinearIOSystem` with the interconnection's states, inputs,
outputs and parameters, whose right-hand side evaluates the arm's terms once
and shares them with the controller when its nominal model is the plant's
(`FusedClosedLoop`, about ten times faster; the test suite checks that both
give the same trajectories).

The protocol
------------
A loop is fused when every block provides its computation this way
(`unfusable_reason` says which one does not):

==============  =================================================================
role            what the block provides
==============  =================================================================
plant           a `tlfm.TLFMPlant`: ``model_for(params)`` gives the
                `tlfm.TLFMModel` whose ``mass_and_forces`` and
                ``accelerations_from`` the loop evaluates
controller      a `tlfm.TrackingController` with the default ports
                (``default_ports``), for the plant's number of modes:
                ``law_for(params)`` gives a tracking law (see
                `tlfm.controllers.base`); `tlfm.tracking_controller` wraps a
                user's law
trajectory      a `tlfm.trajectories.TrajectoryBlock`: ``trajectory.at(t)``
                gives the reference; `tlfm.trajectory_system` wraps a user's
                `tlfm.trajectories.Trajectory`
disturbance     None, or a `tlfm.signals.DisturbanceBlock`: ``signal.at(t)``
                gives ``tau_d``; `tlfm.disturbance` wraps a user's function
noise           None, or a `tlfm.signals.NoiseBlock` on plant outputs:
                ``noise.at(t)`` gives the noise of its signals
==============  =================================================================

Any other python-control block is interconnected instead, with the same
ports: the fast path is an optimisation, never a different model.
"""

from __future__ import annotations

import math

import numpy as np
from control import NonlinearIOSystem

from .. import _compiled
from .._compat import CheckedParams, DirectEvaluation
from .._names import REFERENCE_SIGNALS, indexed
from ..arm import ExplicitStepWatch, TLFMPlant
from ..controllers.base import TrackingController
from ..signals import DisturbanceBlock, NoiseBlock
from ..trajectories import TrajectoryBlock
from ._assembly import loop_output_names, loop_projection
from .bridge import loop_kernel

__all__ = ["FusedClosedLoop", "unfusable_reason"]


def unfusable_reason(plant, controller, trajectory, disturbance=None, noise=None,
                     *, design_model=None):
    """Why a loop of these blocks cannot be fused, or None if it can.

    Parameters
    ----------
    plant, controller, trajectory : control.InputOutputSystem
        The loop's blocks.
    disturbance, noise : control.InputOutputSystem, optional
        Its disturbance and measurement-noise blocks, if any.
    design_model : TLFMModel, optional
        The model whose coordinates the controller reads when it is not the
        plant's (`tlfm.closed_loop`); the fused loop projects the arm's
        state onto it (`tlfm.modal_projection`).

    Returns
    -------
    str or None
        The first block that does not provide the fast path of the module
        notes, and what it lacks.

    Examples
    --------
    >>> import control as ct, tlfm
    >>> arm, ref = tlfm.plant(), tlfm.paper_trajectory()
    >>> print(tlfm.unfusable_reason(arm, tlfm.pd_controller(), ref))
    None
    >>> hold = ct.nlsys(None, lambda t, x, u, p: -u[6:8], name="hold",
    ...                 inputs=tlfm.pd_controller().input_labels, outputs=["tau[0]", "tau[1]"])
    >>> tlfm.unfusable_reason(arm, hold, ref)
    'the controller is not a tlfm.TrackingController'
    """
    if not isinstance(plant, TLFMPlant):
        return "the plant is not a tlfm.TLFMPlant"
    if not isinstance(controller, TrackingController):
        return "the controller is not a tlfm.TrackingController"
    if not controller.default_ports:
        return "the controller's ports are renamed"
    read = plant.n_modes if design_model is None else design_model.n_modes
    if controller.n_modes != read:
        return (f"the controller reads {controller.n_modes} modes per link, the "
                f"{'plant' if design_model is None else 'design model'} has {read}")
    if not isinstance(trajectory, TrajectoryBlock):
        return "the trajectory is not a tlfm TrajectoryBlock"
    if disturbance is not None and not isinstance(disturbance, DisturbanceBlock):
        return "the disturbance is not a tlfm DisturbanceBlock"
    if noise is not None:
        if not isinstance(noise, NoiseBlock):
            return "the noise is not a tlfm NoiseBlock"
        unknown = set(noise.input_labels) - set(plant.output_labels)
        if unknown:
            return f"the noise corrupts signals the plant lacks: {sorted(unknown)}"
    return None


class FusedClosedLoop(CheckedParams, DirectEvaluation, NonlinearIOSystem):
    """The loop of `closed_loop` as one system (same ports as the interconnect).

    Built by `closed_loop` for blocks that provide the fast path (see the
    module notes).  A controller on another model than the plant's
    (``design_model``) reads ``projection @ x``, the arm's state in that
    model's coordinates (`tlfm.modal_projection`).  When the law's nominal model is equivalent to the
    plant's (`tlfm.TLFMModel.equivalent`) and reads the true state (no noise),
    the loop passes the plant's ``terms = (N, g)`` to the law and, for an
    exact computed-torque law (``commanded_accelerations``), takes the
    plant's accelerations from it.

    Parameters
    ----------
    plant : TLFMPlant
        The arm.
    controller : TrackingController
        The controller.
    trajectory : TrajectoryBlock
        The reference.
    disturbance : DisturbanceBlock or None
        None makes ``tau_d[i]`` the loop's inputs.
    noise : NoiseBlock or None
        Noise on signals the controller reads.
    name : str
        System name.
    design_model : TLFMModel or None, default None
        The model whose coordinates the controller reads, if not the
        plant's (see `closed_loop`).

    Attributes
    ----------
    plant, controller, trajectory, disturbance, noise
        The blocks it was built from.
    design_model : TLFMModel or None
        The controller's model when it differs from the plant's basis.
    projection : ndarray or None
        ``modal_projection(plant.model, design_model)``, shape
        (2 nq_design, 2 nq_plant); None when the controller reads the
        plant's own coordinates.
    progress : callable or None
        If set, called as ``progress(t)`` with the solver's time, at most
        every 1 % of ``progress_span`` seconds; for progress bars.
    progress_span : float
        Time span [s] of the progress reports (1 by default).

    Examples
    --------
    `closed_loop` builds it for this package's blocks; it follows the
    trajectories of the `control.interconnect` of the same blocks:

    >>> import numpy as np, control as ct, tlfm
    >>> blocks = tlfm.plant(), tlfm.backstepping_controller(), tlfm.paper_trajectory()
    >>> fused = tlfm.closed_loop(*blocks)
    >>> wired = tlfm.closed_loop(*blocks, fused=False)
    >>> type(fused).__name__, fused.output_labels == wired.output_labels
    ('FusedClosedLoop', True)
    >>> T, x0 = np.linspace(0, 0.01, 11), tlfm.paper_scenario().initial_state
    >>> a = ct.input_output_response(fused, T, 0, x0)
    >>> b = ct.input_output_response(wired, T, 0, x0)
    >>> bool(np.allclose(a.states, b.states) and np.allclose(a.outputs, b.outputs))
    True
    """

    def __init__(self, plant, controller, trajectory, disturbance, noise, name,
                 design_model=None):
        self.plant, self.controller = plant, controller
        self.design_model = design_model
        self.projection = loop_projection(plant, design_model)
        self.trajectory, self.disturbance, self.noise = trajectory, disturbance, noise
        self.progress, self.progress_span, self._next_report = None, 1.0, 0.0
        self._reference = trajectory.trajectory.at
        self._dist = None if disturbance is None else disturbance.signal.at
        self._nq = plant.nstates // 2
        # State entries the noise block corrupts (the controller reads the
        # plant state in order: `unfusable_reason` checks the ports).
        self._noisy = None
        if noise is not None:
            states = list(plant.state_labels)
            noisy = [(states.index(s), j) for j, s in enumerate(noise.input_labels)
                     if s in states]
            self._noisy = (np.array([k for k, _ in noisy], dtype=int),
                           np.array([j for _, j in noisy], dtype=int))
            self._noise_in = [plant.output_labels.index(s)
                              for s in noise.input_labels]
        self._last = (None, None, False)
        self._watch = ExplicitStepWatch(name, plant.model.stiff_rate())
        self._kernel, self._kernel_params = (None, None, None), (None, None)
        super().__init__(
            self._update, self._output,
            inputs=indexed("tau_d", 2) if disturbance is None else 0,
            outputs=loop_output_names([plant, controller, trajectory,
                                       disturbance, noise]),
            states=list(plant.state_labels),
            params={**plant.params, **controller.params}, name=name)

    def _evaluators(self, params):
        """The plant's model, the law, and whether they share the terms."""
        model, law = self.plant.model_for(params), self.controller.law_for(params)
        last_model, last_law, shared = self._last
        if model is not last_model or law is not last_law:
            nominal = law.model
            shared = (self._noisy is None and self.projection is None
                      and nominal is not None and model.equivalent(nominal))
            self._last = (model, law, shared)
        return model, law, shared

    def _compiled_rhs(self, params):
        """The compiled right-hand side, or None (numpy path).

        Decided once per ``params`` object, i.e. once per simulation.
        """
        last_params, kernel = self._kernel_params
        if params is last_params:
            return kernel
        model, law, shared = self._evaluators(params)
        kernel = None
        if _compiled.enabled():
            last_model, last_law, kernel = self._kernel
            if model is not last_model or law is not last_law:
                kernel = loop_kernel(self, model, law, shared)
                self._kernel = (model, law, kernel)
        self._kernel_params = (params, kernel)
        return kernel

    def _measured(self, x, noise):
        # The state the controller reads: x with the noise on its signals
        # (one state or a batch, with the noise at the same times), in the
        # controller's model.
        if noise is not None:
            x = x.copy()
            k, j = self._noisy
            x[..., k] += noise[..., j]
        if self.projection is not None:
            x = x @ self.projection.T
        return x

    def _noise_at(self, t):
        return None if self.noise is None else self.noise.noise.at(t)

    def _tau_d(self, t, u):
        return u[:2] if self._dist is None else self._dist(t)

    def _simulation_started(self):
        self._watch.reset()

    def _update(self, t, x, u, params):
        self._watch.tick(t)
        if self.progress is not None and t >= self._next_report:
            self._next_report = t + 0.01 * self.progress_span
            self.progress(t)
        kernel = self._compiled_rhs(params)
        if kernel is not None:
            xdot = kernel(t, x, u)
            if not math.isfinite(xdot[self._nq]):   # as below: NaN reaches it
                self._refuse_non_finite(t, x, np.asarray(self._reference(t)),
                                        self._tau_d(t, u))
            return xdot
        model, law, shared = self._evaluators(params)
        reference = self._reference(t)
        terms = model.mass_and_forces(x)
        tau_d = self._tau_d(t, u)
        commanded = getattr(law, "commanded_accelerations", None) if shared else None
        if commanded is not None:
            # The nominal model is the plant and reads the true state: the
            # plant accelerates exactly as the law commands (computed
            # torque), so N^-1 (b tau - g) need not be formed; only a
            # disturbance adds to it.
            qdd = commanded(x, reference, terms)[1]
            if tau_d[0] or tau_d[1]:
                qdd = qdd + model.accelerations_from(terms[0], 0.0 * terms[1], tau_d)
        elif shared:
            tau = law(x, reference, terms)[0]
            qdd = model.accelerations_from(*terms, tau + tau_d)
        else:
            tau = law(self._measured(x, self._noise_at(t)), reference)[0]
            qdd = model.accelerations_from(*terms, tau + tau_d)
        if not math.isfinite(qdd[0]):       # any NaN or inf reaches qdd[0]
            self._refuse_non_finite(t, x, reference, tau_d)
        return np.concatenate((x[self._nq:], qdd))

    def _refuse_non_finite(self, t, x, reference, tau_d):
        """ValueError naming the signal that is not finite at time ``t``."""
        labels = (list(self.state_labels) + list(REFERENCE_SIGNALS)
                  + indexed("tau_d", 2))
        values = np.concatenate((x, reference, tau_d))
        bad = [name for name, v in zip(labels, values) if not np.isfinite(v)]
        where = (f"{bad[0]} is {float(values[labels.index(bad[0])])!r}" if bad
                 else "the arm's accelerations overflowed (a state far outside "
                      "the model's range)")
        raise ValueError(f"{self.name}: at t = {t:.6g} s {where}")

    def _output(self, t, x, u, params):
        reference = np.array(self._reference(t))
        tau_d = None if self.disturbance is None else self._tau_d(t, u)
        return self._outputs(x, reference, tau_d, self._noise_at(t), params)

    def _outputs(self, x, reference, tau_d, noise, params):
        # The outputs at one state (x of shape (n,)) or a batch ((k, n)),
        # with the reference, disturbance and noise at the same times.
        y_plant = self.plant.outputs_at(x, params)
        law = self.controller.law_for(params)
        tau, e1, e2, V = law(self._measured(x, noise), reference)
        parts = [y_plant, tau, e1, e2, np.asarray(V)[..., None], reference]
        if tau_d is not None:
            parts.append(tau_d)
        if noise is not None:
            parts.append(y_plant[..., self._noise_in] + noise)
        return np.concatenate(parts, axis=-1)

    def output_series(self, T, X, params=None):
        """The loop's outputs at many times, in one batched evaluation.

        What `output_function` gives at each time, for a loop without
        external inputs (or with them held at zero), e.g. of a response.

        Parameters
        ----------
        T : array_like, shape (k,)
            Times [s].
        X : array_like, shape (nstates, k)
            The loop's states at those times (a response's ``states``).
        params : dict, optional
            Overrides of the loop's parameters.

        Returns
        -------
        ndarray, shape (noutputs, k)
            In the order of ``output_labels``.

        Examples
        --------
        >>> import numpy as np, tlfm
        >>> s = tlfm.paper_scenario()
        >>> loop, x0 = s.closed_loop(), s.initial_state
        >>> X = np.column_stack([x0, 2 * x0])
        >>> Y = loop.output_series([0.0, 0.5], X)
        >>> y = loop.output_function()
        >>> bool(np.allclose(Y[:, 1], y(0.5, 2 * x0), rtol=1e-12, atol=0))
        True
        """
        _, merged = self._held(None, params)
        T = np.asarray(T, dtype=float)
        X = np.asarray(X, dtype=float)
        if T.ndim != 1 or X.shape != (self.nstates, T.size):
            raise ValueError(f"X must have shape (nstates, len(T)) = "
                             f"({self.nstates}, {T.size}), got {X.shape}")
        reference = self.trajectory.trajectory.evaluate(T).reshape(6, -1).T
        noise = None if self.noise is None else self.noise.noise.evaluate(T).T
        tau_d = None
        if self.disturbance is not None:
            tau_d = self.disturbance.signal.evaluate(T).T
        return self._outputs(X.T.copy(), reference, tau_d, noise, merged).T

    def compiled_kernel(self, params=None, event=None):
        """The loop's compiled right-hand side for a simulation, or None.

        Parameters
        ----------
        params : dict, optional
            Overrides of the loop's parameters.
        event : callable, optional
            A `tlfm.loops.divergence_event` packed with it, for the
            compiled integrators.

        Returns
        -------
        LoopKernel or None
            The compiled loop; None when the compiled core is disabled
            (numba missing, or ``TLFM_COMPILED=0``) or a block has no
            kernel (the loop then runs on the numpy path).
        """
        if not _compiled.enabled():
            return None
        _, merged = self._held(None, params)
        model, law, shared = self._evaluators(merged)
        return loop_kernel(self, model, law, shared, event)

    def vector_field(self, u=None, params=None):
        """The loop's right-hand side as a function ``f(t, x)`` for a solver.

        The function python-control integrates, with the external inputs
        held and the parameters resolved once, for code that steps a
        `scipy.integrate` solver itself.

        Parameters
        ----------
        u : array_like, shape (ninputs,), optional
            Held inputs (``tau_d[i]`` when the loop has no disturbance
            block); zero if None.
        params : dict, optional
            Overrides of the loop's parameters.

        Returns
        -------
        callable
            ``f(t, x) -> ndarray``, the time derivative of the loop state.

        Examples
        --------
        >>> import numpy as np, tlfm
        >>> loop = tlfm.paper_scenario().closed_loop()
        >>> f = loop.vector_field()
        >>> x0 = tlfm.paper_scenario().initial_state
        >>> bool(np.allclose(f(0.0, x0), loop.dynamics(0.0, x0, [0.0, 0.0])))
        True
        """
        u, merged = self._held(u, params)
        update = self._update
        return lambda t, x: update(t, x, u, merged)

    def output_function(self, u=None, params=None):
        """The loop's outputs as a function ``y(t, x)`` (see `vector_field`).

        Parameters
        ----------
        u : array_like, shape (ninputs,), optional
            Held inputs; zero if None.
        params : dict, optional
            Overrides of the loop's parameters.

        Returns
        -------
        callable
            ``y(t, x) -> ndarray``, in the order of ``output_labels``.
        """
        u, merged = self._held(u, params)
        output = self._output
        return lambda t, x: output(t, x, u, merged)

    def _held(self, u, params):
        u = np.zeros(self.ninputs) if u is None else np.asarray(u, dtype=float)
        if u.shape != (self.ninputs,):
            raise ValueError(f"u must have shape ({self.ninputs},), got {u.shape}")
        return u, {**self.params, **(params or {})}
