r"""The rig's digital loop: any python-control controller, through the drives.

What a lab's real-time target runs, at one sample time :math:`\Delta t`
(Quanser's: 2 ms)::

    theta_ref ──► controller ──i_cmd──► current drives ──tau──► arm ──► sensors ──┐
                  ▲                     (limit, lag)                   (encoders, │
                  └─────────────── theta, gauge ◄──────────────────── root gauges)┘

At sample :math:`k`, in the order the rig's code runs it:

1. the sensors read the arm at :math:`t_k`: each encoder its hub angle,
   quantised to its count (:math:`2\pi/(4096 K_g)` on the rig); each root
   strain gauge :math:`g_i = \text{gain}_i\,\tfrac{L_i}{3} w_i''(0) +
   \text{slope}_i\,\theta_i` (the strain calibrated as a deflection angle,
   and the static reading that grows with its joint's angle:
   `gauge_rows`), read as 0 until the gauge is
   switched on at ``gauge_on[i]`` and then minus its mean over the samples
   before (the rig's bias removal);
2. the controller reads the signals its inputs name (``theta_ref[i]``,
   ``theta[i]``, ``gauge[i]``) and gives ``i_cmd[i]``, which each drive
   limits to :math:`\pm I_{max,i}`; a controller of a longer sample time
   (a multiple of :math:`\Delta t`) updates every so many samples and its
   output is held between;
3. the drive's current ``i_m[i]`` at :math:`t_k` is recorded (it answers
   the previous command), then relaxes to the new one with the time
   constant ``current_lag_i`` (an ideal current source by default) while
   the arm, under the torque :math:`K_{tg,i}\,i_i(t)`, is integrated to
   :math:`t_{k+1}` (`tlfm.loops.stepping.ArmStepper`: RK4 substeps with the
   joints' Coulomb friction applied exactly).

`RigLoop` is this loop as one discrete-time `control.NonlinearIOSystem`:
inputs ``theta_ref[i]``; outputs the channels a recording holds
(``theta_ref[i]``, ``theta[i]``, ``gauge[i]``, ``i_cmd[i]``, ``i_m[i]``),
then the controller's other outputs (e.g. its filtered signals); states the
arm's, the controller's, the drives' currents and the gauges' bias sums.
`rig_loop` builds it for any controller: static or with states, discrete at
a multiple of the loop's sample time, or continuous (sampled with a
zero-order hold: exactly for a `control.StateSpace`, by RK4 otherwise).
"""

from __future__ import annotations

import math

import numpy as np
import control as ct
from control import NonlinearIOSystem, StateSpace

from .. import _compiled
from .._compat import CheckedParams
from .._names import indexed
from .._validation import as_float_array, check_positive_int, check_real
from ..arm import TLFMPlant, plant as make_plant
from ..drives import QUANSER_CURRENT_LIMIT, drive_constants
from ..estimation.measurement import quanser_encoder_counts, root_strain_map
from ..parameters import QUANSER_2DSFL, TLFMParameters
from ..sampling import rk4_substeps, sampled
from .stepping import ArmStepper

__all__ = ["RigLoop", "rig_loop", "gauge_rows", "RIG_CHANNELS", "RIG_INPUTS", "RIG_STEP"]

#: What a rig controller may read: the reference, the encoders, the gauges.
RIG_INPUTS = tuple(indexed("theta_ref", 2) + indexed("theta", 2) + indexed("gauge", 2))

#: The loop's first outputs: the channels of a `tlfm.recordings.Recording`.
RIG_CHANNELS = tuple(indexed("theta_ref", 2) + indexed("theta", 2)
                     + indexed("gauge", 2) + indexed("i_cmd", 2) + indexed("i_m", 2))

#: The largest RK4 step of the arm [s]: the rig's links ring up to about
#: 60 Hz (h omega < 0.2) and the friction's stick and slip changes are
#: resolved to half a millisecond.
RIG_STEP = 5e-4


def gauge_rows(model, params):
    r"""The rows that give what the rig's root gauges read, before bias removal.

    .. math:: g_i = \text{gain}_i\,\tfrac{L_i}{3} w_i''(0)
              + \text{slope}_i\,\theta_i,

    the strain calibrated as a deflection angle (``gauge_gain1``,
    ``gauge_gain2``), plus the static reading that grows with the gauge's
    own joint angle (``gauge_slope1``, ``gauge_slope2``; see
    `tlfm.TLFMParameters`).  Linear in the arm's coordinates :math:`q`.

    Parameters
    ----------
    model : TLFMModel
        The arm.
    params : mapping
        The rig's parameters, with ``gauge_gain1``, ``gauge_gain2``,
        ``gauge_slope1`` and ``gauge_slope2``.

    Returns
    -------
    ndarray, shape (2, nq)
        :math:`g = G q`.

    Examples
    --------
    >>> import numpy as np, tlfm
    >>> from tlfm.loops.rig import gauge_rows
    >>> from tlfm.estimation.measurement import root_strain_map
    >>> p = tlfm.TLFMParameters.quanser_2dsfl().replace(gauge_gain1=2.0, gauge_slope2=-0.01)
    >>> model = tlfm.TLFMModel(p)
    >>> G, strain = gauge_rows(model, p.as_dict()), root_strain_map(model)
    >>> bool(np.allclose(G[0], 2.0 * strain[0])), float(G[1, 1] - strain[1, 1])
    (True, -0.01)
    """
    gain = np.array([params["gauge_gain1"], params["gauge_gain2"]])
    rows = gain[:, None] * root_strain_map(model)
    # q starts with the joint angles theta_1, theta_2.
    rows[[0, 1], [0, 1]] += [params["gauge_slope1"], params["gauge_slope2"]]
    return rows


class _Controller:
    """A controller's evaluation per loop sample (its own rate, its inputs)."""

    def __init__(self, system, dt):
        if system.isctime(strict=True) or system.dt is None:
            if system.nstates == 0:
                system = ct.nlsys(system) if isinstance(system, StateSpace) else system
            elif isinstance(system, StateSpace):
                system = ct.c2d(system, dt, "zoh")
            else:
                system = sampled(system, dt)
        period = dt if system.dt is True else system.dt
        ratio = period / dt
        if not math.isclose(ratio, round(ratio), rel_tol=1e-9) or round(ratio) < 1:
            raise ValueError(f"controller sample time {period!r} must be a multiple "
                             f"of the loop's dt={dt!r}")
        self.system, self.every = system, int(round(ratio))
        self.linear = isinstance(system, StateSpace)
        if self.linear:
            self.A, self.B = np.asarray(system.A), np.asarray(system.B)
            self.C, self.D = np.asarray(system.C), np.asarray(system.D)

    def output(self, t, x, u, params):
        if self.linear:
            return self.C @ x + self.D @ u
        return np.asarray(self.system.outfcn(t, x, u, params), dtype=float).reshape(-1)

    def update(self, t, x, u, params):
        if self.system.nstates == 0:
            return x
        if self.linear:
            return self.A @ x + self.B @ u
        return np.asarray(self.system.updfcn(t, x, u, params), dtype=float).reshape(-1)


class RigLoop(CheckedParams, NonlinearIOSystem):
    """The rig's digital loop as one discrete-time system (see the module notes).

    Create it with `rig_loop`, which checks the arguments.

    Parameters
    ----------
    plant : TLFMPlant
        The arm.
    controller : control.InputOutputSystem
        The rig controller (inputs among `RIG_INPUTS`, outputs with
        ``i_cmd[i]``).
    dt : float
        The loop's sample time [s].
    substeps : int
        RK4 steps of the arm per sample.
    i_max : ndarray, shape (2,)
        The drives' current limits [A].
    gauge_on : tuple of (float or None)
        When each gauge is switched on [s] (None: from the first sample,
        without bias removal).
    encoder_quantum : ndarray, shape (2,)
        Each encoder's count [rad] (0: no quantisation).
    gauge_quantum : ndarray, shape (2,)
        Each gauge's resolution [rad] (0: none).
    name : str
        System name.

    Attributes
    ----------
    plant, controller, dt, substeps, i_max, gauge_on
        As given (``controller`` as the loop runs it: discrete, at a
        multiple of ``dt``).

    Examples
    --------
    >>> import numpy as np, tlfm
    >>> import control as ct
    >>> hold = ct.ss([], [], [], [[5.0, -5.0]], 0.002, inputs=["theta_ref[0]",
    ...              "theta[0]"], outputs=["i_cmd[0]"], name="hold")
    >>> loop = tlfm.rig_loop(hold)
    >>> loop.output_labels[:4]
    ['theta_ref[0]', 'theta_ref[1]', 'theta[0]', 'theta[1]']
    >>> x0 = loop.initial_state(theta=(0.1, 0.0))
    >>> r = loop.simulate(np.arange(0, 0.1, 0.002), np.zeros((2, 50)), x0)
    >>> bool(r.outputs[loop.output_labels.index("i_cmd[0]"), 0] < 0)  # back to 0
    True
    """

    def __init__(self, plant, controller, dt, substeps, i_max, gauge_on,
                 encoder_quantum, gauge_quantum, name):
        self.plant = plant
        self._ctrl = _Controller(controller, dt)
        self.controller = self._ctrl.system
        self.substeps, self.i_max, self.gauge_on = substeps, i_max, gauge_on
        self._quantum, self._gauge_quantum = encoder_quantum, gauge_quantum
        self._arm = ArmStepper(plant, None, dt / substeps, substeps)
        self._nx = plant.nstates
        self._nc = self.controller.nstates
        labels = list(self.controller.input_labels)
        index = {name: k for k, name in enumerate(RIG_INPUTS)}
        self._reads = np.array([index[s] for s in labels], dtype=int)
        outputs = list(self.controller.output_labels)
        self._commands = [outputs.index(s) if s in outputs else -1
                          for s in indexed("i_cmd", 2)]
        self._extra = [k for k, s in enumerate(outputs) if s not in RIG_CHANNELS]
        states = (list(plant.state_labels)
                  + [f"{self.controller.name}.{s}" for s in self.controller.state_labels]
                  + indexed("i_drive", 2) + indexed("gauge_bias_sum", 2))
        self._key, self._cached, self._held = None, None, None
        self._params, self._const = None, None
        self._driven = np.array([j >= 0 for j in self._commands])
        self._commands = np.array([max(j, 0) for j in self._commands])
        self._quantised = bool(np.any(encoder_quantum > 0))
        self._denominator = np.where(encoder_quantum > 0, encoder_quantum, 1.0)
        self._quantum = np.where(encoder_quantum > 0, encoder_quantum, 1.0)
        self._gauge_step = gauge_quantum
        self._gauge_denominator = np.where(gauge_quantum > 0, gauge_quantum, 1.0)
        # Each gauge's switch-on time, as the first sample's time at or
        # after it (a tolerance of a millionth of a sample absorbs the time
        # stamps' rounding), and the number of samples before it.
        # A gauge on from the start has no samples before: its zero is the
        # initial bias sum itself (0 unless the initial state sets it).
        self._switch = tuple(
            (-math.inf, 1) if on is None else
            (math.ceil(on / dt - 1e-6) * dt - 1e-6 * dt,
             max(1, math.ceil(on / dt - 1e-6)))
            for on in gauge_on)
        super().__init__(
            self._update, self._output, inputs=indexed("theta_ref", 2),
            outputs=list(RIG_CHANNELS) + [outputs[k] for k in self._extra],
            states=states, params={**plant.params, **self.controller.params}, dt=dt,
            name=name)

    # ------------------------------------------------------------------
    def initial_state(self, theta=(0.0, 0.0), controller_state=None,
                      gauge_zero=(0.0, 0.0)):
        """The loop's state with the arm at rest at ``theta``.

        Parameters
        ----------
        theta : array_like, shape (2,), default (0, 0)
            The hub angles [rad] (the links straight, at rest).
        controller_state : array_like, optional
            The controller's state; zero (its filters at rest) if None.
        gauge_zero : array_like, shape (2,), default (0, 0)
            For a gauge on from the start (``gauge_on`` None): what it adds
            to `gauge_rows` :math:`G q` [rad] (the zero an earlier bias
            removal left it; its reading with the links straight at zero
            hub angles).

        Returns
        -------
        ndarray
        """
        theta = as_float_array("theta", theta, trailing=(2,))
        x = np.zeros(self.nstates)
        x[:2] = theta
        if controller_state is not None:
            xc = as_float_array("controller_state", controller_state,
                                trailing=(self._nc,))
            x[self._nx:self._nx + self._nc] = xc
        zero = as_float_array("gauge_zero", gauge_zero, trailing=(2,))
        for i, (on, _) in enumerate(self._switch):
            if on == -math.inf:
                x[-2 + i] = -zero[i]
        return x

    def _split(self, x):
        nx, nc = self._nx, self._nc
        return (x[:nx], x[nx:nx + nc], x[nx + nc:nx + nc + 2],
                x[nx + nc + 2:nx + nc + 4])

    def _constants(self, params):
        # What a simulation's parameters fix: the arm's model, the rows of
        # the gauges' readings, the torque constants, the drives' lag.
        if params is self._params:
            return self._const
        model = self.plant.model_for(params)
        lag = np.array([params["current_lag1"], params["current_lag2"]])
        # exp(-dt / lag), 0 for an ideal current source (lag 0).
        decay = np.where(lag > 0, np.exp(-self.dt / np.where(lag > 0, lag, 1.0)), 0.0)
        self._params = params
        self._const = (model, gauge_rows(model, params), drive_constants(params)[0],
                       lag, decay)
        return self._const

    def _gauges(self, t, q, bias_sum, rows):
        # What each gauge reads at t, and the bias sums after this sample.
        raw = rows @ q
        if self._gauge_step.any():
            raw = np.where(self._gauge_step > 0,
                           self._gauge_step * np.round(raw / self._gauge_denominator),
                           raw)
        reading, sums = raw.copy(), bias_sum
        for i, (on, n) in enumerate(self._switch):
            if t < on:
                reading[i] = 0.0
                if sums is bias_sum:
                    sums = bias_sum.copy()
                sums[i] += raw[i]
            else:
                reading[i] = raw[i] - sums[i] / n
        return reading, sums

    def _sample(self, t, x, u, params):
        key = (t, x.tobytes(), u.tobytes())
        if key == self._key:
            return self._cached
        model, rows, _, _, _ = self._constants(params)
        nx, nc = self._nx, self._nc
        arm, xc = x[:nx], x[nx:nx + nc]
        current, bias = x[nx + nc:nx + nc + 2], x[nx + nc + 2:]
        theta = self._quantum * np.round(arm[:2] / self._denominator)
        if not self._quantised:
            theta = arm[:2]
        gauge, sums = self._gauges(t, arm[:model.nq], bias, rows)
        signals = np.concatenate((u[:2], theta, gauge))
        uc = signals[self._reads]
        k = int(round(t / self.dt))
        every = self._ctrl.every
        if self._held is None or k % every == 0:
            yc = self._ctrl.output(t, xc, uc, params)
            xc_next = self._ctrl.update(t, xc, uc, params)
        else:
            yc, xc_next = self._held, xc
        command = np.where(self._driven, yc[self._commands], 0.0)
        i_cmd = np.minimum(np.maximum(command, -self.i_max), self.i_max)
        self._key = key
        self._cached = (signals, yc, i_cmd, current, xc_next, sums)
        self._held = yc if (k + 1) % every else None
        return self._cached

    def _update(self, t, x, u, params):
        signals, yc, i_cmd, current, xc_next, sums = self._sample(t, x, u, params)
        _, _, ktg, lag, decay = self._constants(params)
        arm = x[:self._nx]
        arm_next = self._arm(t, arm, ktg * i_cmd, params, start=ktg * current, lag=lag)
        if not np.isfinite(arm_next).all():
            raise RuntimeError(f"{self.name}: the arm's integration diverged over "
                               f"the sample starting at t={t:g}")
        current_next = i_cmd + (current - i_cmd) * decay
        return np.concatenate((arm_next, xc_next, current_next, sums))

    def _output(self, t, x, u, params):
        signals, yc, i_cmd, current, _, _ = self._sample(t, x, u, params)
        return np.concatenate((signals, i_cmd, current, yc[self._extra]))

    def simulate(self, T, U, X0, params=None):
        """The response at the sample instants ``T``, in one pass per sample.

        What ``control.input_output_response(loop, T, U, X0, params=params)``
        gives (the test suite checks it), without its per-sample overhead.

        Parameters
        ----------
        T : array_like, shape (K,)
            Sample instants, spaced by ``dt``, from 0 (the gauges' switch-on
            times count from there).
        U : array_like, shape (2, K)
            The reference ``theta_ref[i]`` at the samples [rad].
        X0 : array_like, shape (nstates,)
            The initial state, e.g. `initial_state`.
        params : dict, optional
            Parameters to override (the plant's and the controller's).

        Returns
        -------
        control.TimeResponseData

        Raises
        ------
        ValueError
            If ``T`` is not spaced by ``dt`` or a shape is wrong.
        RuntimeError
            If the arm's integration diverges.
        """
        T = as_float_array("T", T)
        if T.ndim != 1 or T.size < 1:
            raise ValueError(f"T must be a 1-D array of times, got shape {T.shape}")
        if T.size > 1 and not np.allclose(np.diff(T), self.dt, rtol=1e-6, atol=0):
            raise ValueError(f"T must be spaced by dt={self.dt}")
        U = as_float_array("U", U)
        if U.shape != (2, T.size):
            raise ValueError(f"U must have shape (2, {T.size}), got {U.shape}")
        x = np.array(as_float_array("X0", X0, trailing=(self.nstates,)))
        merged = dict(self.params)
        if params:
            self._update_params(params)
            merged.update(params)
        X = np.empty((self.nstates, T.size))
        Y = np.empty((self.noutputs, T.size))
        self._key, self._held, self._params = None, None, None
        with _compiled.decided():
            if not self._run_compiled(T, U, x, merged, X, Y):
                for k, t in enumerate(T.tolist()):
                    u = U[:, k]
                    X[:, k] = x
                    Y[:, k] = self._output(t, x, u, merged)
                    if k + 1 < T.size:
                        x = self._update(t, x, u, merged)
        return ct.TimeResponseData(
            T, Y, X, U, params=merged, issiso=False, output_labels=self.output_labels,
            input_labels=self.input_labels, state_labels=self.state_labels,
            sysname=self.name, title="Input/output response for " + self.name)

    def _run_compiled(self, T, U, x0, params, X, Y):
        # The whole run in one compiled call (a linear controller, the
        # compiled core enabled); False: run it on the numpy path.
        if not (_compiled.enabled() and self._ctrl.linear and T[0] == 0.0):
            return False
        model, rows, ktg, lag, decay = self._constants(params)
        kernel = self._arm.compiled_kernel(model)
        if kernel is None:
            return False
        from .._compiled.rig import run
        nx, nc = self._nx, self._nc
        switch_t = np.array([on for on, _ in self._switch])
        switch_n = np.array([float(n) for _, n in self._switch])
        c = self._ctrl
        reached = run(
            kernel.F, kernel.I, kernel.record, self._arm.h, self.substeps, self.dt,
            np.ascontiguousarray(U), x0[:nx].copy(), x0[nx:nx + nc].copy(),
            x0[nx + nc:nx + nc + 2].copy(), x0[nx + nc + 2:].copy(),
            np.ascontiguousarray(c.A, dtype=float), np.ascontiguousarray(c.B, dtype=float),
            np.ascontiguousarray(c.C, dtype=float), np.ascontiguousarray(c.D, dtype=float),
            self._reads.astype(np.int64), self._commands.astype(np.int64),
            self._driven.copy(), c.every, np.array(self._extra, dtype=np.int64),
            self._quantum, self._quantised, np.ascontiguousarray(rows),
            self._gauge_step.astype(float), switch_t, switch_n, self.i_max, ktg,
            lag, decay, Y, X)
        if reached < T.size:
            raise RuntimeError(f"{self.name}: the arm's integration diverged over "
                               f"the sample starting at t={T[reached]:g}")
        return True

    def _simulation_started(self):
        self._key, self._held, self._params = None, None, None


def _pair(name, value, *, positive=False):
    arr = as_float_array(name, value)
    arr = np.broadcast_to(arr, (2,)).astype(float) if arr.ndim == 0 else arr
    if arr.shape != (2,):
        raise ValueError(f"{name} must be a number or a pair, got shape {arr.shape}")
    if np.any(arr < 0) or (positive and np.any(arr <= 0)):
        raise ValueError(f"{name} must be {'> 0' if positive else '>= 0'}, got "
                         f"{arr.tolist()}")
    return arr


def rig_loop(controller, params=None, *, dt=QUANSER_2DSFL["sample_rate"] ** -1,
             n_modes=2, mode_shapes="clamped-mass", i_max=QUANSER_CURRENT_LIMIT,
             gauge_on=(None, None), encoder_counts=None, gauge_quantum=0.0,
             substeps=None, name="rig"):
    r"""The rig's digital loop around a controller (see the module notes).

    Parameters
    ----------
    controller : control.InputOutputSystem
        Any python-control system whose inputs are among ``theta_ref[i]``,
        ``theta[i]`` and ``gauge[i]`` (`RIG_INPUTS`) and whose outputs
        include ``i_cmd[0]`` and ``i_cmd[1]`` [A] (a joint without its
        ``i_cmd`` gets no current): static or with states, discrete-time at
        a multiple of ``dt``, or continuous (then sampled: exactly with a
        zero-order hold for a `control.StateSpace`, by RK4 otherwise).
        E.g. `tlfm.quanser_lqr_controller`.
    params : TLFMParameters or TLFMPlant, optional
        The rig; `TLFMParameters.quanser_2dsfl` if None.  Its drive
        constants give the torque per ampere, ``current_lag1``,
        ``current_lag2`` the drives' lag, ``gauge_gain1``,
        ``gauge_gain2`` the gauges' gains and ``gauge_slope1``,
        ``gauge_slope2`` their slopes (`gauge_rows`).
    dt : float, default 0.002
        The loop's sample time [s] (Quanser's 500 Hz).
    n_modes : int, default 2
        Modes per link of the arm built from ``params``.
    mode_shapes : {"clamped-mass", "clamped-free"}, default "clamped-mass"
        Its basis: the rig's links carry heavy tip bodies.
    i_max : float or pair, default (0.94, 1.2)
        The drives' current limits [A].
    gauge_on : pair of float or None, default (None, None)
        When each gauge is switched on [s]: it reads 0 before, then minus
        its mean over the samples before (the rig's bias removal); None
        reads from the first sample.
    encoder_counts : pair of int, optional
        Counts per joint revolution; :math:`4096 K_{g,i}` (the rig's motor
        encoders) if None.
    gauge_quantum : float or pair, default 0
        The gauges' resolution [rad], 0 for none.
    substeps : int, optional
        RK4 steps of the arm per sample; enough for steps of at most
        `RIG_STEP` and for the arm's fastest rate if None.
    name : str, default "rig"
        System name.

    Returns
    -------
    RigLoop
        A discrete-time `control.NonlinearIOSystem`: inputs
        ``theta_ref[i]``; outputs `RIG_CHANNELS` then the controller's
        other outputs; ``simulate`` runs it.

    Raises
    ------
    TypeError
        If ``controller`` is not a python-control system, or ``params`` is
        neither parameters nor a plant.
    ValueError
        If the controller reads a signal the rig does not give, has no
        ``i_cmd`` output, runs at a sample time that is not a multiple of
        ``dt``, or an argument is out of range.

    Examples
    --------
    A joint PD law in amperes, as a static controller:

    >>> import numpy as np, control as ct, tlfm
    >>> pd = ct.nlsys(None, lambda t, x, u, p: 20 * (u[:2] - u[2:4]), name="pd",
    ...               inputs=["theta_ref[0]", "theta_ref[1]", "theta[0]", "theta[1]"],
    ...               outputs=["i_cmd[0]", "i_cmd[1]"], dt=0.002)
    >>> loop = tlfm.rig_loop(pd)
    >>> T = np.arange(0, 1.0, 0.002)
    >>> U = np.zeros((2, T.size)); U[0] = 0.2
    >>> r = loop.simulate(T, U, loop.initial_state())
    >>> bool(abs(r.outputs[loop.output_labels.index("theta[0]"), -1] - 0.2) < 0.05)
    True
    """
    if not isinstance(controller, (NonlinearIOSystem, StateSpace)):
        raise TypeError("controller must be a python-control system, got "
                        f"{type(controller).__name__}")
    unknown = [s for s in controller.input_labels if s not in RIG_INPUTS]
    if unknown:
        raise ValueError(f"controller reads {unknown}, which the rig does not give; "
                         f"it may read {list(RIG_INPUTS)}")
    if not any(s in controller.output_labels for s in indexed("i_cmd", 2)):
        raise ValueError(f"controller outputs {controller.output_labels}: it must "
                         "output i_cmd[0] and/or i_cmd[1] [A]")
    dt = check_real("dt", dt, positive=True)
    if params is None:
        params = TLFMParameters.quanser_2dsfl()
    if isinstance(params, TLFMPlant):
        arm = params
    elif isinstance(params, TLFMParameters):
        arm = make_plant(params, n_modes=n_modes, mode_shapes=mode_shapes)
    else:
        raise TypeError(f"params must be TLFMParameters, a TLFMPlant or None, got "
                        f"{type(params).__name__}")
    p = arm.model.params
    i_max = _pair("i_max", i_max, positive=True)
    if len(gauge_on) != 2:
        raise ValueError(f"gauge_on must be a pair, got {gauge_on!r}")
    gauge_on = tuple(None if g is None else check_real("gauge_on", g, nonnegative=True)
                     for g in gauge_on)
    if encoder_counts is None:
        counts = np.array(quanser_encoder_counts(p), dtype=float)
    else:
        counts = np.array([check_positive_int("encoder_counts", int(c)) if c else 0
                           for c in encoder_counts], dtype=float)
        if counts.shape != (2,):
            raise ValueError(f"encoder_counts must be a pair, got {encoder_counts!r}")
    quantum = np.where(counts > 0, 2 * math.pi / np.where(counts > 0, counts, 1.0), 0.0)
    gauge_quantum = _pair("gauge_quantum", gauge_quantum)
    if substeps is None:
        radius = arm.model.frictionless().rest_spectral_radius()
        substeps = max(rk4_substeps(dt, radius), math.ceil(dt / RIG_STEP - 1e-9))
    substeps = check_positive_int("substeps", substeps)
    if not isinstance(name, str):
        raise TypeError(f"name must be a string, got {name!r}")
    return RigLoop(arm, controller, dt, substeps, i_max, gauge_on, quantum,
                   gauge_quantum, name)
