r"""Identifying the rig's parameters from recorded runs: an output-error fit.

`identify` fits chosen fields of `tlfm.TLFMParameters` so that the replays
of one or more recorded runs (`tlfm.replay`: the model in the loop the rig
ran, with its controller) match the measured channels:

.. math::

    \min_p \sum_{\text{runs}} \sum_{c} \sum_k
    \Big(\frac{y^{sim}_{c,k}(p) - y^{meas}_{c,k}}{s_c}\Big)^2 \Big/ n_{c},

each channel ``c`` (hubs, gauges, currents by default) scaled by its
measured RMS variation :math:`s_c` and weighted by its number of samples
:math:`n_c`, so that every channel of every run counts alike whatever its
unit and length.  The fit is scipy's `~scipy.optimize.least_squares`
(trust-region reflective, within the bounds of `DEFAULT_BOUNDS`), on the
parameters scaled by their starting values (`SCALES` for those that start
at 0), with the Jacobian by forward differences (steps of ``jacobian_step``,
`JACOBIAN_STEP` by default, of each parameter's scale: the replays are
piecewise smooth, the friction sticking and slipping) of one replay per free
parameter and run, run in parallel on ``workers`` processes (forked, so that
any controller serves).

Uncertainty
-----------
The standard errors are those of the linearised least-squares problem,
:math:`\sigma^2 (J^\top J)^{-1}` with :math:`\sigma^2` the residual variance,
inflated for the residuals' correlation in time: a replay's errors are
smooth, not independent from sample to sample, so the variance is scaled by
:math:`1 + 2\sum_k \rho_k` (the residuals' autocorrelation summed while it
exceeds 0.05), the number of samples per independent one.  They measure how
well the data pin each parameter given the model, not how wrong the model
is: what the model lacks shows in the residuals and in the validation on
runs not used for the fit.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import time as _time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from .._validation import check_positive_int, check_real
from ..parameters import FIELD_INFO, TLFMParameters, check_parameter_names
from .recording import Recording
from .replays import replay

__all__ = ["identify", "Identification", "DEFAULT_FREE", "DEFAULT_BOUNDS", "SCALES",
           "FIT_CHANNELS"]

#: What `identify` fits when ``free`` is None: the joints' viscous and
#: Coulomb friction and the links' rigidities.  On both recorded units this
#: set brings link 1's closed-loop ringing within 3 % of the measured (a
#: fit of drive 1's inertia and link 1's damping instead of the rigidities
#: leaves it 7-13 % low) and every current closer than Quanser's lumped
#: model (``benchmarks/fit_rig_readings.py --free``; the readings of
#: `tlfm.TLFMParameters.quanser_2dsfl` also fit the breakaway friction,
#: the links' damping, the gauges' gains and slopes, drive 1's inertia and
#: the rotary inertia at link 1's tip).
DEFAULT_FREE = ("Beq1", "Beq2", "coulomb1", "coulomb2", "EI1", "EI2")

#: The forward-difference step of the Jacobian, relative to each free
#: parameter's scale.
JACOBIAN_STEP = 1e-2

#: The channels fitted when present in a run.
FIT_CHANNELS = ("theta[0]", "theta[1]", "gauge[0]", "gauge[1]", "i_m[0]", "i_m[1]")

#: Physical bounds of the fields a fit may free.
DEFAULT_BOUNDS = {
    "Beq1": (0.0, 20.0), "Beq2": (0.0, 5.0), "coulomb1": (0.0, 5.0),
    "coulomb2": (0.0, 1.0), "Jh1": (1e-3, 1.0), "Jh2": (0.0, 0.05),
    "Jr2": (0.0, 0.05), "Jt1": (0.0, 0.5), "zeta": (0.0, 0.5), "zeta1": (0.0, 0.5),
    "zeta2": (0.0, 0.5), "EI1": (0.5, 10.0), "EI2": (0.05, 2.0), "Mp": (0.0, 1.0),
    "Jp": (0.0, 0.01), "gauge_gain1": (0.2, 5.0), "gauge_gain2": (0.2, 5.0),
    "current_lag1": (0.0, 0.02), "current_lag2": (0.0, 0.02),
    "stiction1": (0.0, 5.0), "stiction2": (0.0, 1.0),
    "gauge_slope1": (-0.05, 0.05), "gauge_slope2": (-0.05, 0.05),
    "stribeck_speed1": (0.0, 5.0), "stribeck_speed2": (0.0, 5.0),
    "eta_g1": (0.2, 1.0), "eta_g2": (0.2, 1.0), "eta_m1": (0.2, 1.0), "eta_m2": (0.2, 1.0),
    "torque_bias1": (-2.0, 2.0), "torque_bias2": (-0.5, 0.5),
    "coulomb_skew1": (-0.9, 0.9), "coulomb_skew2": (-0.9, 0.9),
}

#: The scale of a free field whose starting value is 0 (its unit's typical
#: size on the rig).
SCALES = {"coulomb1": 1.0, "coulomb2": 0.1, "Jt1": 0.1, "Jh2": 1e-3, "Jr2": 1e-3,
          "zeta1": 0.01, "zeta2": 0.01, "zeta": 0.01, "Mp": 0.1, "Jp": 1e-4,
          "current_lag1": 1e-3, "current_lag2": 1e-3, "Beq1": 1.0, "Beq2": 0.1,
          "stiction1": 1.0, "stiction2": 0.1, "gauge_slope1": 1e-3, "gauge_slope2": 1e-3,
          "stribeck_speed1": 0.1, "stribeck_speed2": 0.1, "torque_bias1": 0.1,
          "torque_bias2": 0.01, "coulomb_skew1": 0.1, "coulomb_skew2": 0.1}


@dataclass(frozen=True)
class _Run:
    recording: Recording
    controller: object
    channels: tuple
    scale: dict
    weight: dict


def _residuals(run, params, options):
    """One run's scaled residuals for parameters ``params``."""
    try:
        result = replay(run.recording, run.controller, params, **options)
    except (RuntimeError, np.linalg.LinAlgError):
        # A diverged replay: the worst fit, so the step is rejected.
        return np.concatenate([np.full(run.recording.time.size, 1e3 * run.weight[c])
                               for c in run.channels])
    return np.concatenate([(result.simulated[c] - result.measured[c])
                           / run.scale[c] * run.weight[c] for c in run.channels])


# The runs of a fit, in each worker process (set by `_share`: a fork
# inherits them, so that controllers, which may not pickle, are not sent).
_RUNS = []


def _share(runs):
    _RUNS[:] = runs


def _evaluate(job):
    index, params, options = job
    return _residuals(_RUNS[index], params, options)


def _covariance(J):
    """:math:`(J^T J)^{-1}` over the parameters the replays move.

    A parameter whose Jacobian column is all zeros (its step moved no
    sample: a breakaway level below the Coulomb one, a joint that never
    reached it) is not identified by the runs: its variance is infinite
    and its covariances NaN, and the others' come from their own columns.
    If those are still singular, every variance is infinite.
    """
    n = J.shape[1]
    cov = np.full((n, n), np.nan)
    moved = np.any(J != 0, axis=0)
    cov[~moved, ~moved] = np.inf
    try:
        cov[np.ix_(moved, moved)] = np.linalg.inv(J[:, moved].T @ J[:, moved])
    except np.linalg.LinAlgError:
        cov[np.ix_(moved, moved)] = np.nan
        cov[np.diag_indices(n)] = np.inf
    return cov


def _inflation(residual):
    """1 + 2 sum of the residual's autocorrelation while it exceeds 0.05."""
    r = residual - residual.mean()
    var = float(r @ r)
    if var == 0.0:
        return 1.0
    total = 0.0
    for lag in range(1, min(2000, r.size // 4)):
        rho = float(r[:-lag] @ r[lag:]) / var
        if rho < 0.05:
            break
        total += rho
    return 1.0 + 2.0 * total


@dataclass(frozen=True)
class Identification:
    """The result of `identify`.

    Parameters
    ----------
    params : TLFMParameters
        The fitted parameters (the others as given).
    free : tuple of str
        The fitted fields.
    start : dict
        Their starting values.
    stderr : dict
        Their standard errors (see the module notes); infinite for a field
        the runs do not identify (its step moved no sample).
    correlation : ndarray, shape (n, n)
        Their correlation matrix, in the order of ``free`` (NaN in the row
        and column of a field not identified).
    residuals : dict
        ``{"start": ..., "fit": ...}``: per run and channel, the RMS error
        of the replay with the starting and the fitted parameters, in the
        channel's unit.
    validation : list of ReplayMetrics
        The fitted model replayed on the validation runs (empty without).
    report : str
        The fit in words and numbers.
    optimizer : scipy.optimize.OptimizeResult
        The least-squares result (``nfev``, ``status``, ``message``).
    seconds : float
        Wall time of the fit.

    Examples
    --------
    The fitted numbers and what they cost (the fit is that of `identify`'s
    example):

    >>> import numpy as np, control as ct, tlfm
    >>> from tlfm.recordings import Recording, identify
    >>> pd = ct.ss([], [], [], [[3.0, -3.0]], 0.002, name="pd",
    ...            inputs=["theta_ref[0]", "theta[0]"], outputs=["i_cmd[0]"])
    >>> truth = tlfm.TLFMParameters.quanser_2dsfl().replace(Beq1=2.0)
    >>> loop = tlfm.rig_loop(pd, truth, n_modes=1)
    >>> t = np.arange(0, 0.6, 0.002)
    >>> made = loop.simulate(t, np.vstack([0.2 * np.sin(6 * t), 0 * t]),
    ...                      loop.initial_state())
    >>> rec = Recording(t, {n: made.outputs[k]
    ...                     for k, n in enumerate(loop.output_labels[:10])})
    >>> fit = identify([(rec, pd)], free=["Beq1"], n_modes=1, workers=1)
    >>> fit.free, round(fit.params.Beq1, 3)
    (('Beq1',), 2.0)
    >>> print(fit.report.splitlines()[3])   # doctest: +NORMALIZE_WHITESPACE +ELLIPSIS
    Beq1 4 2 ... N m s/rad
    """

    params: TLFMParameters
    free: tuple
    start: dict
    stderr: dict
    correlation: np.ndarray
    residuals: dict
    validation: list
    report: str
    optimizer: object = field(repr=False)
    seconds: float = 0.0


def _check_runs(name, runs):
    if isinstance(runs, tuple) and len(runs) == 2 and isinstance(runs[0], Recording):
        runs = [runs]
    out = []
    for k, item in enumerate(runs):
        try:
            if not isinstance(item, (tuple, list)):
                raise TypeError
            rec, ctrl = item
        except (TypeError, ValueError):
            raise TypeError(f"{name}[{k}] must be a (recording, controller) pair, got "
                            f"{item!r}") from None
        if not isinstance(rec, Recording):
            raise TypeError(f"{name}[{k}]: the recording must be a Recording, got "
                            f"{type(rec).__name__}")
        out.append((rec, ctrl))
    if name == "runs" and not out:
        raise ValueError("runs must hold one (recording, controller) pair at the least")
    return out


def _rms_table(runs, params, options):
    table = []
    for run in runs:
        result = replay(run.recording, run.controller, params, **options)
        table.append({c: result.metrics.errors[c]["rms"] for c in run.channels})
    return table


def identify(runs, free=None, params=None, *, bounds=None, channels=FIT_CHANNELS,
             validation=(), workers=None, progress=None, max_nfev=60,
             jacobian_step=JACOBIAN_STEP, **options):
    r"""Fit parameters of the model to recorded runs (see the module notes).

    Parameters
    ----------
    runs : sequence of (Recording, controller) pairs
        The runs to fit, each with the controller it ran
        (`tlfm.quanser_lqr_controller`, ...).
    free : sequence of str, optional
        The `TLFMParameters` fields to fit; `DEFAULT_FREE` if None.
    params : TLFMParameters, optional
        The starting values and the fixed fields;
        `TLFMParameters.quanser_2dsfl` if None.
    bounds : dict, optional
        ``{field: (low, high)}`` overriding `DEFAULT_BOUNDS`.
    channels : sequence of str, default `FIT_CHANNELS`
        The channels fitted (those a run holds).
    validation : sequence of (Recording, controller) pairs, default ()
        Runs not used for the fit, replayed with the fitted parameters.
    workers : int, optional
        Processes for the replays of each Jacobian; ``os.cpu_count()`` if
        None, 1 for none.
    progress : callable, optional
        ``progress(evaluations, cost)`` after each evaluation of the fit.
    max_nfev : int, default 60
        At most this many evaluations of the residuals (each one replay
        per run, plus one per free parameter and run for each Jacobian).
    jacobian_step : float, default `JACOBIAN_STEP`
        The Jacobian's forward-difference step, relative to each free
        parameter's scale, in (0, 0.5].  A stick-slip run's cost is kinked
        on the scale of a small step: a larger one reads a slope across the
        kinks, and the fit may end elsewhere (``benchmarks/
        fit_rig_readings.py --jacobian-step`` compares).
    **options
        Passed to `tlfm.replay` (``n_modes``, ``mode_shapes``,
        ``substeps``, ...).

    Returns
    -------
    Identification

    Raises
    ------
    TypeError, ValueError
        For a malformed run, an unknown or unbounded field, a starting
        value outside its bounds, or a run without any of ``channels`` —
        all before any replay.

    Examples
    --------
    Recovering a Coulomb friction level from a synthetic run:

    >>> import numpy as np, control as ct, tlfm
    >>> from tlfm.recordings import Recording, identify
    >>> pd = ct.ss([], [], [], [[3.0, -3.0]], 0.002, name="pd",
    ...            inputs=["theta_ref[0]", "theta[0]"], outputs=["i_cmd[0]"])
    >>> truth = tlfm.TLFMParameters.quanser_2dsfl().replace(coulomb1=0.6)
    >>> loop = tlfm.rig_loop(pd, truth, n_modes=1)
    >>> t = np.arange(0, 1.5, 0.002)
    >>> ref = np.vstack([0.2 * np.sin(4 * t), 0 * t])
    >>> made = loop.simulate(t, ref, loop.initial_state())
    >>> rec = Recording(t, {n: made.outputs[k]
    ...                     for k, n in enumerate(loop.output_labels[:10])})
    >>> fit = identify([(rec, pd)], free=["coulomb1"], n_modes=1, workers=1,
    ...                params=truth.replace(coulomb1=0.3))
    >>> round(fit.params.coulomb1, 3)
    0.6
    """
    pairs = _check_runs("runs", runs)
    checks = _check_runs("validation", validation)
    params = TLFMParameters.quanser_2dsfl() if params is None else params
    if not isinstance(params, TLFMParameters):
        raise TypeError(f"params must be TLFMParameters or None, got "
                        f"{type(params).__name__}")
    free = tuple(DEFAULT_FREE if free is None else free)
    if not free or len(set(free)) != len(free):
        raise ValueError(f"free must name distinct fields, got {free!r}")
    check_parameter_names(free, FIELD_INFO, what="free")
    limits = dict(DEFAULT_BOUNDS)
    if bounds is not None:
        check_parameter_names(bounds, FIELD_INFO, what="bounds")
        limits.update({k: tuple(map(float, v)) for k, v in bounds.items()})
    missing = [f for f in free if f not in limits]
    if missing:
        raise ValueError(f"free fields {missing} have no bounds: give them in bounds=")
    start_params = params
    ratios = params.damping_ratios()
    start = {}
    for f in free:
        value = getattr(params, f)
        if f in ("zeta1", "zeta2") and value < 0:          # the sentinel: zeta
            value = ratios[int(f[-1]) - 1]
        low, high = limits[f]
        if not low <= value <= high:
            raise ValueError(f"free field {f}={value} is outside its bounds "
                             f"({low}, {high})")
        start[f] = value
    start_params = params.replace(**start)
    channels = tuple(channels)
    workers = os.cpu_count() if workers is None else check_positive_int("workers",
                                                                         workers)
    max_nfev = check_positive_int("max_nfev", max_nfev)
    jacobian_step = check_real("jacobian_step", jacobian_step, positive=True, upper=0.5,
                               upper_inclusive=True)
    prepared = []
    for rec, ctrl in pairs:
        present = tuple(c for c in channels if c in rec.channels)
        if not present:
            raise ValueError(f"run {rec.source or ''} holds none of {channels}")
        scale = {c: max(float(np.std(rec[c])), 1e-12) for c in present}
        weight = {c: 1.0 / math.sqrt(rec.time.size) for c in present}
        prepared.append(_Run(rec, ctrl, present, scale, weight))

    scales = np.array([abs(start[f]) or SCALES.get(f, 1.0) for f in free])
    lower = np.array([limits[f][0] for f in free]) / scales
    upper = np.array([limits[f][1] for f in free]) / scales
    x0 = np.clip(np.array([start[f] for f in free]) / scales, lower, upper)
    count = [0]
    began = _time.perf_counter()
    _share(prepared)
    pool = None
    if workers > 1 and "fork" in multiprocessing.get_all_start_methods():
        pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"),
                                   initializer=_share, initargs=(prepared,))

    def at(x):
        return start_params.replace(**{f: float(v * s) for f, v, s in
                                       zip(free, x, scales)})

    def evaluate(points):
        jobs = [(k, at(x), options) for x in points for k in range(len(prepared))]
        results = list(pool.map(_evaluate, jobs) if pool else map(_evaluate, jobs))
        per = len(prepared)
        return [np.concatenate(results[i * per:(i + 1) * per]) for i in range(len(points))]

    def fun(x):
        r = evaluate([x])[0]
        count[0] += 1
        if progress is not None:
            progress(count[0], 0.5 * float(r @ r))
        return r

    def jac(x, f0=None):
        # Steps of a fraction of each parameter's scale: the replays are
        # piecewise smooth (the friction sticks and slips, the drives
        # saturate), and a smaller step measures their kinks, not the slope.
        steps = jacobian_step * np.maximum(1.0, np.abs(x))
        points = []
        for j in range(x.size):
            xj = x.copy()
            # Step inward at an upper bound, so the point stays feasible.
            xj[j] += steps[j] if x[j] + steps[j] <= upper[j] else -steps[j]
            points.append(xj)
        base = fun(x) if f0 is None else f0
        columns = evaluate(points)
        return np.column_stack([(c - base) / (p[j] - x[j])
                                for j, (c, p) in enumerate(zip(columns, points))])

    try:
        last = {}

        def fun_cached(x):
            r = fun(x)
            last["x"], last["r"] = x.copy(), r
            return r

        def jac_cached(x):
            f0 = last["r"] if "x" in last and np.array_equal(last["x"], x) else None
            return jac(x, f0)

        result = least_squares(fun_cached, x0, jac=jac_cached, bounds=(lower, upper),
                               method="trf", x_scale=1.0, max_nfev=max_nfev)
        J = jac_cached(result.x)
    finally:
        if pool is not None:
            pool.shutdown()
    fitted = at(result.x)
    m, n = result.fun.size, result.x.size
    sigma2 = float(result.fun @ result.fun) / max(m - n, 1)
    inflation = _inflation(result.fun)
    cov = _covariance(J) * sigma2 * inflation
    std = np.sqrt(np.abs(np.diag(cov))) * scales
    with np.errstate(invalid="ignore", divide="ignore"):
        d = np.sqrt(np.abs(np.diag(cov)))
        corr = cov / np.outer(d, d)
    stderr = dict(zip(free, map(float, std)))
    residuals = {"start": _rms_table(prepared, start_params, options),
                 "fit": _rms_table(prepared, fitted, options)}
    checked = [replay(rec, ctrl, fitted, **options).metrics for rec, ctrl in checks]
    seconds = _time.perf_counter() - began
    lines = [f"identified {len(free)} parameters on {len(prepared)} run(s) in "
             f"{seconds:.1f} s ({result.nfev} evaluations, {result.message})", "",
             f"{'field':<14} {'start':>12} {'fitted':>12} {'std. error':>12}  unit"]
    for f, s0 in start.items():
        lines.append(f"{f:<14} {s0:>12.5g} {getattr(fitted, f):>12.5g} "
                     f"{stderr[f]:>12.3g}  {FIELD_INFO[f][0]}")
    lines += ["", "RMS error per run and channel, start -> fit:"]
    for k, run in enumerate(prepared):
        lines.append(f"  {run.recording.name or f'run {k}'}")
        for c in run.channels:
            lines.append(f"    {c:<10} {residuals['start'][k][c]:.4g} -> "
                         f"{residuals['fit'][k][c]:.4g}")
    return Identification(fitted, free, start, stderr, corr, residuals, checked,
                          "\n".join(lines), result, seconds)
