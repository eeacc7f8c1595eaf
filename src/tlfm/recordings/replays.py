r"""Replaying a recorded run: the model in the loop the rig ran, side by side.

`replay` simulates the run a `Recording` documents: the rig's digital loop
(`tlfm.rig_loop`) with the recording's controller, its sample time, its
reference (the recorded ``theta_ref[i]``, held over each sample), the
drives with their limits, and the sensors as the rig reads them (the
encoders' counts, the gauges at the roots, each gauge reading 0 until it
was switched on in the recording and bias-removed then), from the first
measured state: the hubs at their first recorded angles, at rest, the links
straight, the controller's filters at their steady state for the first
samples' readings (at rest for a run that starts at rest).

It returns the simulated channels as a `Recording` of the same times beside
the measured one, with metrics per channel (`ReplayMetrics`): the RMS error
over the run and over the moves, each step's overshoot and settling time,
each gauge's peak, ringing frequency, damping and residual ringing after
each move, each drive's peak current and time at its limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import control as ct

from .._labels import HOLD_SETTLE
from .._validation import check_positive_int, check_real
from ..analysis.modal import natural_frequencies
from ..analysis.ringing import free_decay, modal_decays, ringing_bands, zero_phase
from ..arm import TLFMPlant
from ..drives import QUANSER_CURRENT_LIMIT, quanser_lumped_stage
from ..estimation.measurement import quanser_encoder_counts
from ..loops.rig import RIG_CHANNELS, gauge_rows, rig_loop
from ..metrics import settling_time
from ..parameters import TLFMParameters
from .recording import CHANNELS, Recording

__all__ = ["replay", "Replay", "ReplayMetrics", "SETTLE_AFTER", "replay_metrics",
           "hold_bands"]

#: How long after a move's end its settling is judged, and from when its
#: residual ringing is measured [s] (the rig study's `HOLD_SETTLE`).
SETTLE_AFTER = HOLD_SETTLE

#: The cutoff [Hz] of the zero-phase low-pass through which the ringing's
#: frequency and damping are read (the residual ringing is read unfiltered).
RINGING_CUTOFF = 10.0


def _steady_controller_state(controller, u):
    """A linear discrete controller's state at rest for constant inputs u."""
    if not isinstance(controller, ct.StateSpace) or controller.nstates == 0:
        return None
    A, B = np.asarray(controller.A), np.asarray(controller.B)
    try:
        return np.linalg.solve(np.eye(A.shape[0]) - A, B @ u)
    except np.linalg.LinAlgError:           # an integrator: no rest state
        return None


@dataclass(frozen=True)
class ReplayMetrics:
    """Per-channel metrics of a replay: simulated, measured, and their error.

    Made by `replay_metrics` (and by `replay`, as ``Replay.metrics``).

    Parameters
    ----------
    errors : dict
        ``{channel: {"rms": ..., "rms_moves": ...}}``: the RMS of
        simulated minus measured over the run and over the moves (each from
        its start to `SETTLE_AFTER` after its end) [rad or A].
    steps : list of dict
        One per move of each stage's reference: ``stage``, ``start``,
        ``stop``, ``target``, and for ``"simulated"`` and ``"measured"`` the
        ``overshoot`` (beyond the target, as a fraction of the step) and
        ``settling`` (after the move's end, 2 % of the step; NaN if never
        within it before the next move).
    gauges : dict
        ``{channel: {"peak": (sim, meas), "ringing": [...]}}``; each ringing
        entry, after a move, holds for ``"simulated"`` and ``"measured"``
        the `tlfm.free_decay` frequency [Hz] and damping ratio (None where
        the window holds too few cycles) and the residual ringing (RMS
        about the mean from `SETTLE_AFTER` after the move's end to the next
        move) [rad]; and under ``"modes"``, one entry per mode of the
        arm's model (when `replay_metrics` is given ``bands``), its pass
        ``band`` [Hz] and, for each side, the frequency and damping read in
        it (`tlfm.analysis.ringing.modal_decays`), so that a gauge where
        two links' modes ring is read mode by mode.
    currents : dict
        ``{channel: {"peak": (sim, meas), "peak_low_passed": (sim, meas),
        "at_limit": (sim, meas)}}``: the largest absolute current [A], the
        same through the zero-phase low-pass of `RINGING_CUTOFF` (the
        moves' current without what changes faster: the loop's small fast
        oscillations, a breakaway's transient) and the time the command
        spent at the drive's limit [s].

    Examples
    --------
    >>> import numpy as np
    >>> from tlfm.recordings import Recording, replay_metrics
    >>> t = np.arange(0, 1, 0.002)
    >>> measured = Recording(t, {"i_m[0]": 0.5 * np.sin(t)})
    >>> simulated = Recording(t, {"i_m[0]": 0.6 * np.sin(t)})
    >>> metrics = replay_metrics(measured, simulated)
    >>> [round(p, 3) for p in metrics.currents["i_m[0]"]["peak"]]   # (simulated, measured)
    [0.504, 0.42]
    """

    errors: dict
    steps: list
    gauges: dict
    currents: dict

    def table(self):
        """The metrics as text: one line per channel, then the steps.

        Returns
        -------
        str
        """
        lines = ["channel          RMS error (run)  RMS error (moves)"]
        for name, e in self.errors.items():
            lines.append(f"{name:<16} {e['rms']:>15.4g}  {e['rms_moves']:>17.4g}")
        for name, g in self.gauges.items():
            sim, meas = g["peak"]
            lines.append(f"{name} peak: simulated {sim:.4g}, measured {meas:.4g}")
        for name, c in self.currents.items():
            (ps, pm), (fs, fm), (ls, lm) = c["peak"], c["peak_low_passed"], c["at_limit"]
            lines.append(f"{name} peak: simulated {ps:.3f} A, measured {pm:.3f} A "
                         f"(low-passed {fs:.3f} / {fm:.3f} A); at limit {ls:.2f} / "
                         f"{lm:.2f} s")
        return "\n".join(lines)

    def ringing(self, channel, mode=None):
        """The median ringing frequency [Hz] after the moves, (simulated, measured).

        Over the moves after which both sides rang enough cycles to read
        one: through the low-pass of `RINGING_CUTOFF` (``mode=None``), or
        in the pass band of the arm's mode ``mode`` (0: link 1's, 1: link
        2's; see ``gauges``).

        Parameters
        ----------
        channel : str
            A gauge, ``"gauge[0]"`` or ``"gauge[1]"``.
        mode : int, optional
            The mode, when the metrics read them.

        Returns
        -------
        tuple of float
            NaN, NaN if no move left both sides ringing enough.

        Raises
        ------
        KeyError
            If the metrics hold no such gauge or mode.

        Examples
        --------
        >>> import numpy as np
        >>> from tlfm.recordings import Recording, replay_metrics
        >>> t = np.arange(0, 1, 0.002)
        >>> rec = Recording(t, {"gauge[0]": np.zeros_like(t)})
        >>> replay_metrics(rec, rec).ringing("gauge[0]")      # no move: nothing read
        (nan, nan)
        """
        entries = self.gauges[channel]["ringing"]
        if mode is not None:
            entries = [r["modes"][mode] for r in entries if len(r.get("modes", ())) > mode]
        pairs = [(r["simulated"]["frequency"], r["measured"]["frequency"])
                 for r in entries]
        pairs = [(s, m) for s, m in pairs if s is not None and m is not None]
        if not pairs:
            return math.nan, math.nan
        s, m = np.array(pairs).T
        return float(np.median(s)), float(np.median(m))

    def as_dict(self):
        """The metrics as plain data (for JSON).

        Returns
        -------
        dict
        """
        return {"errors": self.errors, "steps": self.steps, "gauges": self.gauges,
                "currents": self.currents}


def _rms(values):
    return float(np.sqrt(np.mean(values * values))) if values.size else math.nan


def _move_mask(time, moves, after):
    mask = np.zeros(time.size, dtype=bool)
    for m in moves:
        mask |= (time >= m.start) & (time <= m.stop + after)
    return mask


def _step_metrics(time, y, move, until):
    window = (time >= move.start) & (time < until)
    travel = move.target - move.origin
    if not window.any() or travel == 0:
        return {"overshoot": math.nan, "settling": math.nan}
    beyond = (y[window] - move.target) * math.copysign(1.0, travel)
    after = window & (time >= move.stop)
    settle = math.nan
    if after.sum() > 1:
        settle = float(settling_time(time[after], y[after], move.target, move.origin)
                       - move.stop)
    return {"overshoot": float(max(beyond.max(), 0.0) / abs(travel)),
            "settling": settle}


def _smoothed(time, y):
    # A channel low-passed at RINGING_CUTOFF with zero phase (forward and
    # backward Butterworth): a link's ringing (near 2 Hz) keeps its
    # frequency and decay, a move's current its peak, while what is faster
    # (a recovered gauge reading carries its filter's inverse, which lifts
    # noise near the Nyquist frequency; the rigs' currents carry a 35 Hz
    # oscillation of their loops) no longer makes the extrema.
    dt = float(np.mean(np.diff(time)))
    if RINGING_CUTOFF >= 0.5 / dt or len(y) < 64:
        return y
    return zero_phase(y, dt, (0.0, RINGING_CUTOFF))


def _modes(time, y, band, start, stop):
    # Each mode's frequency and damping, read in its band (None: too few
    # cycles, or too short a window).
    try:
        decays = modal_decays(time, y, band, start=start, stop=stop)
    except ValueError:
        decays = [None] * len(band)
    return [{"frequency": None if d is None else d.frequency,
             "damping": None if d is None else d.damping_ratio} for d in decays]


def hold_bands(model, modes=2):
    r"""The pass bands of the arm's ringing modes at each hold [Hz].

    For a hold at hub angles :math:`\theta`, mode :math:`k` rings between
    its frequency with the hubs clamped and with them free (a closed loop
    holds the hubs between the two; `tlfm.analysis.natural_frequencies` at
    the elbow angle :math:`\theta_2`); `tlfm.analysis.ringing.ringing_bands`
    parts those intervals.

    Parameters
    ----------
    model : TLFMModel
        The arm.
    modes : int, default 2
        How many of the lowest modes (link 1's, then link 2's).

    Returns
    -------
    callable
        ``bands(theta) -> ndarray, shape (modes, 2)``, or None where two
        modes' intervals overlap (no band then parts them).

    Examples
    --------
    >>> import tlfm
    >>> from tlfm.recordings.replays import hold_bands
    >>> model = tlfm.TLFMModel(tlfm.TLFMParameters.quanser_2dsfl(), n_modes=2)
    >>> bands = hold_bands(model)((0.0, 0.2))
    >>> bands.shape, bool(bands[0, 1] == bands[1, 0])
    ((2, 2), True)
    """
    modes = check_positive_int("modes", modes)

    def bands(theta):
        ends = [natural_frequencies(model, float(theta[1]), hubs=h)[:modes + 1]
                for h in ("clamped", "free")]
        try:
            return ringing_bands(np.minimum(*ends), np.maximum(*ends))[:modes]
        except ValueError:              # the modes' intervals overlap
            return None
    return bands


def _ringing(time, y, start, stop):
    window = (time >= start) & (time < stop)
    if window.sum() < 10:
        return {"frequency": None, "damping": None, "residual": math.nan}
    t, v = time[window], y[window]
    residual = _rms(v - v.mean())
    try:
        decay = free_decay(t, _smoothed(time, y)[window])
        return {"frequency": decay.frequency, "damping": decay.damping_ratio,
                "residual": residual}
    except ValueError:                      # too few cycles in the window
        return {"frequency": None, "damping": None, "residual": residual}


def replay_metrics(measured, simulated, i_max=QUANSER_CURRENT_LIMIT, bands=None):
    """The metrics of a simulated run against the measured one.

    Parameters
    ----------
    measured, simulated : Recording
        Of the same times; the channels both hold are compared.
    i_max : pair of float, default (0.94, 1.2)
        The drives' current limits [A] (for the time at the limit).
    bands : callable, optional
        ``bands(theta)``: the pass bands [Hz] of the arm's modes at a hold
        at hub angles ``theta`` (`hold_bands`); with it each gauge's
        ringing is also read mode by mode (``"modes"``).

    Returns
    -------
    ReplayMetrics

    Raises
    ------
    ValueError
        If the two recordings' times differ.

    Examples
    --------
    >>> import numpy as np
    >>> from tlfm.recordings import Recording, replay_metrics
    >>> t = np.arange(0, 1, 0.002)
    >>> a = Recording(t, {"theta[0]": np.sin(t)})
    >>> b = Recording(t, {"theta[0]": np.sin(t) + 0.01})
    >>> round(replay_metrics(a, b).errors["theta[0]"]["rms"], 6)
    0.01
    """
    if measured.time.shape != simulated.time.shape or not np.allclose(
            measured.time, simulated.time, rtol=0, atol=1e-9 * measured.dt):
        raise ValueError("measured and simulated recordings must have the same times")
    time = measured.time
    moves = measured.moves()
    in_moves = _move_mask(time, moves, SETTLE_AFTER)
    common = [c for c in CHANNELS if c in measured.channels and c in simulated.channels
              and not c.startswith("theta_ref")]
    errors = {}
    for c in common:
        e = simulated[c] - measured[c]
        errors[c] = {"rms": _rms(e), "rms_moves": _rms(e[in_moves])}
    starts = sorted({m.start for m in moves}) + [math.inf]
    steps = []
    for m in moves:
        name = f"theta[{m.stage}]"
        if name not in common:
            continue
        until = min(s for s in starts if s > m.start)
        steps.append({"stage": m.stage, "start": m.start, "stop": m.stop,
                      "target": m.target,
                      "simulated": _step_metrics(time, simulated[name], m, until),
                      "measured": _step_metrics(time, measured[name], m, until)})
    gauges = {}
    for c in (c for c in common if c.startswith("gauge[")):
        ringing = []
        for m in moves:
            until = min(s for s in starts if s > m.start)
            opens = m.stop + SETTLE_AFTER
            entry = {"after": m.stop,
                     "simulated": _ringing(time, simulated[c], opens, until),
                     "measured": _ringing(time, measured[c], opens, until)}
            band = None
            if bands is not None:
                k = min(int(np.searchsorted(time, m.stop)), time.size - 1)
                band = bands([measured[f"theta_ref[{i}]" if f"theta_ref[{i}]" in
                                       measured.channels else f"theta[{i}]"][k]
                              for i in (0, 1)])
            if band is not None:
                sides = {side: _modes(time, rec[c], band, opens, until)
                         for side, rec in (("simulated", simulated), ("measured", measured))}
                entry["modes"] = [{"band": [float(lo), float(hi)],
                                   "simulated": sides["simulated"][j],
                                   "measured": sides["measured"][j]}
                                  for j, (lo, hi) in enumerate(band)]
            ringing.append(entry)
        gauges[c] = {"peak": (float(np.abs(simulated[c]).max()),
                              float(np.abs(measured[c]).max())),
                     "ringing": ringing}
    currents = {}
    for c in (c for c in common if c.startswith("i_")):
        i = int(c[-2])
        limit = float(i_max[i])
        at_limit = tuple(float(np.sum(np.abs(rec[f"i_cmd[{i}]"]) >= limit * (1 - 1e-9))
                               * measured.dt)
                         if f"i_cmd[{i}]" in rec.channels else math.nan
                         for rec in (simulated, measured))
        currents[c] = {"peak": (float(np.abs(simulated[c]).max()),
                                float(np.abs(measured[c]).max())),
                       "peak_low_passed": tuple(
                           float(np.abs(_smoothed(time, rec[c])).max())
                           for rec in (simulated, measured)),
                       "at_limit": at_limit}
    return ReplayMetrics(errors, steps, gauges, currents)


@dataclass(frozen=True)
class Replay:
    """A replayed run: simulated and measured side by side (see `replay`).

    Parameters
    ----------
    measured : Recording
        The recording, its time from 0.
    simulated : Recording
        The same channels at the same times, simulated.
    metrics : ReplayMetrics
        Simulated against measured, channel by channel.
    response : control.TimeResponseData
        The loop's whole response (its states hold the arm's).
    loop : tlfm.RigLoop
        The loop that ran.

    Examples
    --------
    A recording made by the rig's loop itself replays to itself:

    >>> import numpy as np, control as ct, tlfm
    >>> from tlfm.recordings import Recording, replay
    >>> hold = ct.ss([], [], [], [[2.0, -2.0]], 0.002, name="hold",
    ...              inputs=["theta_ref[0]", "theta[0]"], outputs=["i_cmd[0]"])
    >>> t = np.arange(0, 0.2, 0.002)
    >>> loop = tlfm.rig_loop(hold)
    >>> made = loop.simulate(t, np.vstack([0.05 + 0 * t, 0 * t]), loop.initial_state())
    >>> rec = Recording(t, {name: made.outputs[k] for k, name in
    ...                     enumerate(loop.output_labels[:10])})
    >>> run = replay(rec, hold)
    >>> run.simulated.channels == run.measured.channels
    True
    """

    measured: Recording
    simulated: Recording
    metrics: ReplayMetrics
    response: object = field(repr=False)
    loop: object = field(repr=False)

    def plot(self, channels=None, fig=None):
        """The simulated channels over the measured ones, one axes each.

        Parameters
        ----------
        channels : sequence of str, optional
            Which channels; the hubs, gauges and measured currents present
            if None.
        fig : matplotlib.figure.Figure, optional
            Where to draw; a new figure if None.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from ..plotting.replay import plot_replay
        if channels is None:
            channels = [c for c in ("theta[0]", "theta[1]", "gauge[0]", "gauge[1]",
                                    "i_m[0]", "i_m[1]")
                        if c in self.measured.channels and c in self.simulated.channels]
        refs = {c: self.measured[f"theta_ref[{c[-2]}]"] for c in channels
                if c.startswith("theta[") and f"theta_ref[{c[-2]}]" in
                self.measured.channels}
        return plot_replay(self.measured.time,
                           {c: self.measured[c] for c in channels},
                           {c: self.simulated[c] for c in channels},
                           references=refs, title=self.measured.name, fig=fig)


def _replay_inputs(recording):
    """The measured run from time 0, its gauges' switch-on times, its references."""
    if not isinstance(recording, Recording):
        raise TypeError(f"recording must be a tlfm.recordings.Recording, got "
                        f"{type(recording).__name__}")
    missing = [c for c in ("theta_ref[0]", "theta_ref[1]", "theta[0]", "theta[1]")
               if c not in recording.channels]
    if missing:
        raise ValueError(f"recording {recording.source or ''} lacks {missing}: a "
                         f"replay needs each joint's reference and hub angle")
    if not recording.uniform:
        raise ValueError(f"recording {recording.source or ''} is not uniformly "
                         "sampled; a digital loop runs at one rate")
    dt = check_real("recording.dt", recording.dt, positive=True)
    t0 = float(recording.time[0])
    measured = Recording(recording.time - t0, {c: recording[c] for c in recording.channels},
                         locked=recording.locked, source=recording.source,
                         notes=recording.notes)
    gauge_on = tuple(None if on is None or on <= t0 + 1e-9 * dt else on - t0
                     for on in recording.gauge_on)
    U = np.vstack([measured["theta_ref[0]"], measured["theta_ref[1]"]])
    return measured, gauge_on, U


def replay(recording, controller, params=None, *, n_modes=2, mode_shapes="clamped-mass",
           i_max=QUANSER_CURRENT_LIMIT, gauge_quantum=0.0, substeps=None,
           controller_state="steady"):
    r"""Simulate the run a recording documents, through the rig's loop.

    Parameters
    ----------
    recording : Recording
        A run at one sample time, with the references ``theta_ref[i]`` and
        the hub angles ``theta[i]`` the controller read (e.g.
        `tlfm.recordings.quanser_2011_full_state`).
    controller : control.InputOutputSystem
        The controller the run used, a rig controller (`tlfm.rig_loop`):
        e.g. `tlfm.quanser_lqr_controller`.
    params : TLFMParameters or TLFMPlant, optional
        The rig; `TLFMParameters.quanser_2dsfl` if None.
    n_modes : int, default 2
        Assumed modes per link of the arm built from ``params``.
    mode_shapes : {"clamped-mass", "clamped-free"}, default "clamped-mass"
        Their shapes.
    i_max : pair of float, default (0.94, 1.2)
        The drives' current limits [A].
    gauge_quantum : float or pair, default 0
        The gauges' resolution [rad].
    substeps : int, optional
        RK4 substeps per sample (`tlfm.rig_loop`'s rule if None).
    controller_state : {"steady", "rest"}, default "steady"
        The controller's initial state: its steady state for the first
        sample's readings (a linear controller without integrators), or
        zero.

    Returns
    -------
    Replay
        ``.simulated`` and ``.measured`` (times from 0), ``.metrics``,
        ``.plot()``.

    Raises
    ------
    TypeError
        If ``recording`` is not a `Recording`.
    ValueError
        If the recording lacks the references or hub angles, is not
        uniformly sampled, or an argument is out of range.

    Examples
    --------
    Replaying a synthetic run made by the same loop returns it:

    >>> import numpy as np, control as ct, tlfm
    >>> from tlfm.recordings import Recording, replay
    >>> hold = ct.ss([], [], [], [[2.0, -2.0]], 0.002, name="hold",
    ...              inputs=["theta_ref[0]", "theta[0]"], outputs=["i_cmd[0]"])
    >>> t = np.arange(0, 0.4, 0.002)
    >>> ref = np.where(t > 0.1, 0.05, 0.0)
    >>> loop = tlfm.rig_loop(hold)
    >>> made = loop.simulate(t, np.vstack([ref, 0 * ref]), loop.initial_state())
    >>> rec = Recording(t, {name: made.outputs[k] for k, name in
    ...                     enumerate(loop.output_labels[:10])})
    >>> again = replay(rec, hold)
    >>> again.metrics.errors["theta[0]"]["rms"] == 0.0
    True
    """
    measured, gauge_on, U = _replay_inputs(recording)
    if controller_state not in ("steady", "rest"):
        raise ValueError(f"controller_state must be 'steady' or 'rest', got "
                         f"{controller_state!r}")
    if params is not None and not isinstance(params, (TLFMParameters, TLFMPlant)):
        raise TypeError(f"params must be TLFMParameters, a TLFMPlant or None, got "
                        f"{type(params).__name__}")
    check_positive_int("n_modes", n_modes)
    if substeps is not None:
        check_positive_int("substeps", substeps)
    dt = recording.dt
    time = measured.time
    loop = rig_loop(controller, params, dt=dt, n_modes=n_modes, mode_shapes=mode_shapes,
                    i_max=i_max, gauge_on=gauge_on, gauge_quantum=gauge_quantum,
                    substeps=substeps, name="replay")
    theta0 = np.array([recording["theta[0]"][0], recording["theta[1]"][0]])
    # A gauge on from the start reads its first measured value with the
    # links straight: its zero is that value less what the gauge reads at
    # the first hub angles (its slope).
    at_rest = gauge_rows(loop.plant.model, loop.params)[:, :2] @ theta0
    zero = [recording[f"gauge[{i}]"][0] - at_rest[i] if f"gauge[{i}]" in recording.channels
            and gauge_on[i] is None else 0.0 for i in (0, 1)]
    x0 = loop.initial_state(theta0, gauge_zero=zero)
    if controller_state == "steady":
        signals = np.r_[U[:, 0], theta0, zero]
        index = {name: k for k, name in enumerate(RIG_CHANNELS[:6])}
        u = signals[[index[s] for s in loop.controller.input_labels]]
        steady = _steady_controller_state(loop.controller, u)
        if steady is not None:
            x0 = loop.initial_state(theta0, steady, gauge_zero=zero)
    response = loop.simulate(time, U, x0)
    names = [c for c in response.output_labels if c in CHANNELS]
    simulated = Recording(time, {c: response.outputs[response.output_labels.index(c)]
                                 for c in names},
                          source=f"replay of {recording.name or 'a recording'}",
                          notes="simulated by tlfm.replay")
    metrics = replay_metrics(measured, simulated, i_max, bands=hold_bands(loop.plant.model))
    return Replay(measured, simulated, metrics, response, loop)


def replay_lumped(recording, controller, *, Ks=None, i_max=QUANSER_CURRENT_LIMIT):
    r"""Replay a run on Quanser's lumped model: the baseline a fit must beat.

    Each stage is Quanser's decoupled two-inertia model
    (`tlfm.drives.quanser_lumped_stage`, its published numbers), driven by
    the clipped command through an ideal current source, sampled exactly
    (zero-order hold at the recording's step), read by the encoders
    (:math:`2\pi / (4096 K_g)`, to the nearest count as in `replay`) and
    the gauges (the link's deflection; zero until the gauge is switched on,
    then less its reading at the switch), and closed by ``controller`` at
    the recording's rate, as `replay` closes the flexible model.

    Parameters
    ----------
    recording : Recording
        As `replay`.
    controller : control.StateSpace
        A discrete linear rig controller at the recording's step (e.g.
        `tlfm.quanser_lqr_controller`).
    Ks : pair of float, optional
        The stages' stiffness [N m/rad]; the model's own if None.
    i_max : pair of float, default (0.94, 1.2)
        The drives' current limits [A].

    Returns
    -------
    Replay
        With ``response`` and ``loop`` None (no `tlfm.RigLoop` ran); the
        simulated channels ``theta_ref[i]``, ``theta[i]``, ``gauge[i]``,
        ``i_cmd[i]``, ``i_m[i]`` (the ideal drive's current is the clipped
        command).

    Raises
    ------
    TypeError, ValueError
        As `replay`; and if ``controller`` is not a discrete
        `control.StateSpace` at the recording's step.

    Examples
    --------
    >>> import tlfm
    >>> rec = tlfm.recordings.quanser_2011_full_state().window(0, 2)
    >>> run = tlfm.recordings.replay_lumped(rec, tlfm.quanser_lqr_controller())
    >>> sorted(run.simulated.channels) == sorted(
    ...     ["theta_ref[0]", "theta_ref[1]", "theta[0]", "theta[1]", "gauge[0]",
    ...      "gauge[1]", "i_cmd[0]", "i_cmd[1]", "i_m[0]", "i_m[1]"])
    True
    """
    measured, gauge_on, U = _replay_inputs(recording)
    dt = recording.dt
    if not (isinstance(controller, ct.StateSpace) and controller.isdtime(strict=True)
            and math.isclose(controller.dt, dt, rel_tol=1e-9)):
        raise TypeError(f"controller must be a discrete control.StateSpace at the "
                        f"recording's step {dt}, got {controller!r:.60}")
    Ks = (None, None) if Ks is None else tuple(Ks)
    limits = np.broadcast_to(np.asarray(i_max, dtype=float), (2,))
    stages = [ct.c2d(quanser_lumped_stage(i + 1, Ks=Ks[i]), dt, "zoh") for i in (0, 1)]
    Ad = [np.asarray(stage.A) for stage in stages]
    Bd = [np.asarray(stage.B)[:, 0] for stage in stages]
    counts = quanser_encoder_counts(TLFMParameters.quanser_2dsfl())
    quantum = 2 * np.pi / np.array(counts, dtype=float)
    n = len(measured.time)
    x = [np.array([recording[f"theta[{i}]"][0], 0.0, 0.0, 0.0]) for i in (0, 1)]
    names = controller.input_labels
    i_cmd = [controller.output_labels.index(f"i_cmd[{i}]") for i in (0, 1)]
    Ac, Bc, Cc, Dc = (np.asarray(m) for m in (controller.A, controller.B, controller.C,
                                              controller.D))
    out = {c: np.zeros(n) for c in ("theta[0]", "theta[1]", "gauge[0]", "gauge[1]",
                                    "i_cmd[0]", "i_cmd[1]")}
    bias, count = np.zeros(2), [0, 0]
    xc = None
    for k in range(n):
        t = measured.time[k]
        signals = {f"theta_ref[{i}]": U[i, k] for i in (0, 1)}
        for i in (0, 1):
            signals[f"theta[{i}]"] = quantum[i] * np.round(x[i][0] / quantum[i])
            on = gauge_on[i]
            if on is not None and t < on:         # off: its bias averages
                bias[i] += x[i][1]
                count[i] += 1
                signals[f"gauge[{i}]"] = 0.0
            else:
                signals[f"gauge[{i}]"] = x[i][1] - bias[i] / max(count[i], 1)
        u = np.array([signals[s] for s in names])
        if xc is None:
            xc = _steady_controller_state(controller, u)
            xc = np.zeros(Ac.shape[0]) if xc is None else xc
        y = Cc @ xc + Dc @ u
        xc = Ac @ xc + Bc @ u
        for i in (0, 1):
            command = float(np.clip(y[i_cmd[i]], -limits[i], limits[i]))
            out[f"theta[{i}]"][k] = signals[f"theta[{i}]"]
            out[f"gauge[{i}]"][k] = signals[f"gauge[{i}]"]
            out[f"i_cmd[{i}]"][k] = command
            x[i] = Ad[i] @ x[i] + Bd[i] * command
    channels = {f"theta_ref[{i}]": U[i] for i in (0, 1)}
    channels.update(out)
    channels.update({f"i_m[{i}]": out[f"i_cmd[{i}]"] for i in (0, 1)})
    simulated = Recording(measured.time, channels,
                          source=f"lumped replay of {recording.name or 'a recording'}",
                          notes="simulated by tlfm.recordings.replay_lumped")
    return Replay(measured, simulated, replay_metrics(measured, simulated, i_max), None, None)
