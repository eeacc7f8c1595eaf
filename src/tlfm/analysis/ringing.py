r"""Ringing frequency and damping of a free decay, as a lab reads them.

A lightly damped mode left to itself (a link after a move) rings as

.. math::

    y(t) = c + B\, e^{-\sigma t} \cos(\omega_d t + \varphi), \qquad
    \sigma = \zeta \omega_n, \quad \omega_d = \omega_n \sqrt{1 - \zeta^2}.

Its extrema are exactly half a period :math:`T_d/2 = \pi/\omega_d` apart
(where :math:`\tan(\omega_d t + \varphi) = -\sigma/\omega_d`), and their
distances from the offset shrink by :math:`r = e^{-\delta/2}` from one to
the next, where :math:`\delta = \sigma T_d` is the logarithmic decrement.
The extremum values are therefore

.. math::

    e_k = c + s\,(-1)^k\, e^{a - k\delta/2}, \qquad
    t_k = t_0 + k\,\frac{T_d}{2}, \qquad
    \zeta = \frac{\delta}{\sqrt{4\pi^2 + \delta^2}},

with :math:`s = \pm 1`.  `free_decay` fits :math:`(c, a, \delta)` to the
extrema it finds by least squares (each extremum's error independent and
of one size), starting from the exact answer of the swings between
neighbours, :math:`h_k = |e_{k+1} - e_k| = e^{a}(1 + r) r^k` with
:math:`r = e^{-\delta/2}` (no offset in them: :math:`\ln h_k` is a line of
slope :math:`-\delta/2`).  The line through the times :math:`t_k`, weighted
by the squared amplitude (a vertex's time error grows as the amplitude
shrinks), gives the ringing frequency :math:`f_d = 1/T_d`.  Both fits are
exact for a damped sinusoid; their standard errors measure the noise; the
per-cycle values :math:`\ln(h_k/h_{k+2})` and :math:`1/(t_{k+2} - t_k)`
(successive peaks) give the spread.

Finding the extrema
-------------------
The extrema are the local maxima and minima of :math:`y` whose prominence
(`scipy.signal.find_peaks`) is at least a fraction of the signal's range,
so that noise does not make extra ones, taken alternately (of two maxima
in a row the higher is kept).  The decay is the longest run of extrema spaced
alike (within 25 % of one of their spacings), so that a forced swing
before it or noise after it does not count.  Each
extremum is then located between samples by a least-squares parabola over
:math:`\pm T_d/16` around its sample (three samples at the least), which
averages noise; as every extremum of a damped sinusoid has the same shape
up to scale, that parabola's small bias is the same for all and cancels in
the ratios.  A sequence the fitted decay misses by more than half the
smallest swing (RMS) is not one damped mode, and is refused.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import find_peaks

from .._validation import as_float_array, check_positive_int, check_real

__all__ = ["free_decay", "FreeDecay", "ringing_bands", "modal_decays", "zero_phase",
           "BAND_ORDER"]

#: Relative deviation of a half period from the median that ends the decay.
_SPACING_TOLERANCE = 0.25
#: RMS miss of the fitted decay, as a fraction of the smallest swing, above
#: which the extrema are not read as one exponential decay: beyond half a
#: swing the fit no longer puts that swing's two extrema on their sides.
_MISFIT = 0.5


@dataclass(frozen=True, eq=False)
class FreeDecay:
    r"""Ringing frequency and logarithmic-decrement damping of a free decay.

    Create it with `free_decay`.

    Parameters
    ----------
    frequency : float
        Damped ringing frequency :math:`f_d` [Hz].
    damping_ratio : float
        :math:`\zeta = \delta / \sqrt{4\pi^2 + \delta^2}` (negative if the
        oscillation grows).
    log_decrement : float
        :math:`\delta = \ln(x_k / x_{k+1})` for peaks one period apart.
    natural_frequency : float
        :math:`f_n = f_d / \sqrt{1 - \zeta^2}` [Hz].
    offset : float
        The level :math:`c` the signal decays to [units of ``y``].
    cycles : float
        Periods spanned by the extrema used (half the number of half
        periods).
    frequency_stderr, log_decrement_stderr, damping_ratio_stderr : float
        Standard errors of the two least-squares lines (and of
        :math:`\zeta` through :math:`d\zeta/d\delta`): zero for an exact
        damped sinusoid, about the noise's share otherwise.
    frequency_spread, log_decrement_spread : float
        Standard deviation of the per-cycle values, :math:`1/(t_{k+2} -
        t_k)` and :math:`\ln(h_k / h_{k+2})`, between successive peaks.
    misfit : float
        RMS distance of the extrema from the fitted decay, as a fraction of
        the smallest swing between neighbours: about zero for one damped
        mode, larger where other modes, friction or the excitation show.
    times, values : ndarray
        The extrema used: their times [s] and values, alternately maxima
        and minima.

    Examples
    --------
    >>> import numpy as np
    >>> import tlfm
    >>> t = np.arange(0, 5, 0.002)
    >>> zeta, wn = 0.02, 2 * np.pi * 1.8
    >>> wd = wn * np.sqrt(1 - zeta**2)
    >>> decay = tlfm.free_decay(t, np.exp(-zeta * wn * t) * np.cos(wd * t))
    >>> round(decay.frequency, 4), round(float(wd) / (2 * np.pi), 4)
    (1.7996, 1.7996)
    >>> round(decay.damping_ratio, 5)
    0.02
    """

    frequency: float
    damping_ratio: float
    log_decrement: float
    natural_frequency: float
    offset: float
    cycles: float
    frequency_stderr: float
    log_decrement_stderr: float
    damping_ratio_stderr: float
    frequency_spread: float
    log_decrement_spread: float
    misfit: float
    times: np.ndarray
    values: np.ndarray


def _line(x, y, weights=None):
    """Slope of the (weighted) least-squares line through (x, y), its
    standard error, and the intercept at ``x = 0``."""
    w = np.ones_like(x) if weights is None else weights / weights.mean()
    xm, ym = (w @ x) / w.sum(), (w @ y) / w.sum()
    sxx = float(w @ (x - xm) ** 2)
    slope = float(w @ ((x - xm) * (y - ym))) / sxx
    residual = y - ym - slope * (x - xm)
    dof = len(x) - 2
    stderr = float(np.sqrt((w @ residual**2) / dof / sxx)) if dof > 0 else 0.0
    return slope, stderr, float(ym - slope * xm)


def _alternate(maxima, minima, y):
    """Indices of alternating extrema: of two of a kind in a row, the outer."""
    marks = sorted([(i, 1) for i in maxima] + [(i, -1) for i in minima])
    kept = []
    for i, kind in marks:
        if kept and kept[-1][1] == kind:
            if kind * y[i] > kind * y[kept[-1][0]]:
                kept[-1] = (i, kind)
            continue
        kept.append((i, kind))
    return np.array([i for i, _ in kept], dtype=int)


def _regular_run(index):
    """The longest run of extrema spaced alike.

    Every spacing is tried as the half period of reference; a spacing off
    it by more than `_SPACING_TOLERANCE` breaks a run, and the longest run
    of all (the first of equals) is the decay.  A forced swing at the start
    or extrema of noise in the tail therefore do not set the period.
    """
    if len(index) < 3:
        return index
    spacing = np.diff(index)
    best = (0, 0)
    for reference in np.unique(spacing):
        good = np.append(np.abs(spacing - reference) <= _SPACING_TOLERANCE * reference,
                         False)
        start = None
        for k, ok in enumerate(good):
            if ok and start is None:
                start = k
            elif not ok and start is not None:
                if k - start > best[1] - best[0]:
                    best = (start, k)
                start = None
    return index[best[0]: best[1] + 1]


def _refine(t, y, index, half):
    """Vertex (time, value) of a least-squares parabola over index +- half."""
    times, values = np.empty(len(index)), np.empty(len(index))
    for j, i in enumerate(index):
        ts = t[i - half: i + half + 1] - t[i]
        c2, c1, c0 = np.polyfit(ts, y[i - half: i + half + 1], 2)
        # The sample extremum bounds the vertex to its window; a parabola
        # flattened by noise may put it outside, then the sample stands.
        tau = -c1 / (2 * c2) if c2 != 0 else 0.0
        if not ts[0] <= tau <= ts[-1]:
            tau, c0, c1, c2 = 0.0, y[i], 0.0, 0.0
        times[j] = t[i] + tau
        values[j] = c0 + c1 * tau + c2 * tau * tau
    return times, values


def _fit_extrema(values):
    """Offset, amplitude and decrement from the extremum values.

    Least squares of :math:`e_k = c + s(-1)^k e^{a - k\\delta/2}` (each
    extremum's error independent, of one variance), started from the
    exact solution of the swings; returns ``(c, a, delta)``, the standard
    error of ``delta`` and the per-cycle decrements.
    """
    k = np.arange(len(values), dtype=float)
    swings = np.abs(np.diff(values))
    slope, _, _ = _line(k[:-1], np.log(swings))
    delta0 = -2 * slope
    r = np.exp(-delta0 / 2)
    c0 = float(np.mean((values[1:] + r * values[:-1]) / (1 + r)))
    sign = np.where(k % 2 == 0, 1.0, -1.0) * np.sign(values[0] - c0)
    a0 = float(np.mean(np.log(np.abs(values - c0) + 1e-300) + k * delta0 / 2))

    def residual(p):
        return values - p[0] - sign * np.exp(p[1] - k * p[2] / 2)

    fit = least_squares(residual, [c0, a0, delta0], method="lm",
                        x_scale=[max(np.ptp(values), 1e-300), 1.0, 1.0])
    dof = len(values) - 3
    cost = float(fit.fun @ fit.fun) / dof
    jtj = fit.jac.T @ fit.jac
    delta_se = float(np.sqrt(cost * np.linalg.pinv(jtj)[2, 2]))
    per_cycle = np.log(swings[:-2] / swings[2:])
    misfit = float(np.sqrt(np.mean(fit.fun**2))) / swings.min()
    return fit.x, delta_se, per_cycle, misfit


def free_decay(t, y, *, prominence=0.05, window=None, min_cycles=2, name="y"):
    r"""Ringing frequency and damping ratio of a decaying oscillation.

    The logarithmic decrement from successive extrema, as in a lab's
    quick look at a strain gauge after a move (see the module notes for
    the method and its exactness on a damped sinusoid).

    Parameters
    ----------
    t : array_like, shape (n,)
        Times [s], strictly increasing (uniform sampling is not required).
    y : array_like, shape (n,)
        The signal: one free decay, from after the excitation on; a
        constant offset is allowed (it cancels), a drift is not.
    prominence : float, default 0.05
        Smallest prominence of an extremum, as a fraction of the range
        of ``y`` (``max - min``): extrema of noise, and the tail where the
        ringing sinks into it, are left out.
    window : int, optional
        Half-width, in samples, of the parabola that locates each
        extremum; by default a sixteenth of the ringing period (at least
        one sample, i.e. a three-point parabola).
    min_cycles : int, default 2
        Fewest whole periods the extrema must span.
    name : str, default "y"
        What to call the signal in error messages (e.g. ``"gauge[1]"``).

    Returns
    -------
    FreeDecay
        Frequency, damping ratio, log decrement, offset, the cycles used,
        standard errors and per-cycle spreads, and the extrema.

    Raises
    ------
    TypeError, ValueError
        If ``t`` or ``y`` is not a finite 1-D array of the same length,
        ``t`` is not strictly increasing, an option is out of range, the
        signal rings for fewer than ``min_cycles`` periods above the
        prominence threshold, or its extrema do not follow one exponential
        decay (``misfit`` above one half).

    Examples
    --------
    An exactly known decay with an offset:

    >>> import numpy as np
    >>> import tlfm
    >>> t = np.arange(0, 6, 0.002)
    >>> zeta, wn = 0.03, 2 * np.pi * 1.8
    >>> wd = wn * np.sqrt(1 - zeta**2)
    >>> y = 0.4 + np.exp(-zeta * wn * t) * np.cos(wd * t + 0.3)
    >>> decay = tlfm.free_decay(t, y)
    >>> round(decay.damping_ratio, 4), round(decay.offset, 4)
    (0.03, 0.4)
    >>> decay.cycles
    10.0
    """
    name = str(name)
    t = as_float_array("t", t)
    y = as_float_array(name, y)
    if t.ndim != 1 or y.shape != t.shape:
        raise ValueError(f"t and {name} must be 1-D arrays of one length, got "
                         f"shapes {t.shape} and {y.shape}")
    if len(t) < 7:
        raise ValueError(f"{name} has {len(t)} samples: too few for a decay")
    if not np.all(np.diff(t) > 0):
        k = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise ValueError(f"t must be strictly increasing; t[{k + 1}] = "
                         f"{t[k + 1]!r} follows t[{k}] = {t[k]!r}")
    prominence = check_real("prominence", prominence, positive=True, upper=1)
    min_cycles = check_positive_int("min_cycles", min_cycles)
    if window is not None:
        window = check_positive_int("window", window)

    level = prominence * float(np.ptp(y))
    if level == 0:
        raise ValueError(f"{name} is constant: no free decay to read")
    maxima, _ = find_peaks(y, prominence=level)
    minima, _ = find_peaks(-y, prominence=level)
    index = _regular_run(_alternate(maxima, minima, y))
    half = 1
    if len(index) >= 2:
        half = window or max(1, int(round(np.median(np.diff(index)) / 8)))
        # (Dropping the ends of a regular run leaves it regular.)
        index = index[(index >= half) & (index < len(t) - half)]
    needed = 2 * min_cycles + 1
    if len(index) < needed:
        raise ValueError(
            f"{name} rings for {max(len(index) - 1, 0) / 2:g} cycle(s) above "
            f"the prominence threshold ({prominence:g} of its range): at least "
            f"min_cycles={min_cycles} ({needed} alternating extrema) needed")
    times, values = _refine(t, y, index, half)

    (offset, a, delta), delta_se, per_cycle_delta, misfit = _fit_extrema(values)
    if misfit > _MISFIT:
        raise ValueError(
            f"{name} is not a free decay: its extrema miss the exponential "
            f"decay by {misfit:.2g} of the smallest swing (more than "
            f"{_MISFIT:g}); start the window after the excitation")
    # A vertex's time error scales as the noise over the curvature, i.e.
    # as 1/amplitude: weights amplitude**2.
    k = np.arange(len(times), dtype=float)
    half_period, half_period_se, _ = _line(k, times, np.exp(2 * a - k * delta))
    frequency = 1 / (2 * half_period)
    zeta = delta / np.hypot(2 * np.pi, delta)
    dzeta = 4 * np.pi**2 / np.hypot(2 * np.pi, delta) ** 3
    per_cycle_f = 1 / (times[2:] - times[:-2])
    times.flags.writeable = values.flags.writeable = False
    return FreeDecay(
        frequency=float(frequency), damping_ratio=float(zeta),
        log_decrement=float(delta),
        natural_frequency=float(frequency / np.sqrt(1 - zeta**2)),
        offset=float(offset), cycles=(len(times) - 1) / 2,
        frequency_stderr=float(frequency * half_period_se / half_period),
        log_decrement_stderr=delta_se,
        damping_ratio_stderr=float(dzeta * delta_se),
        frequency_spread=float(np.std(per_cycle_f, ddof=1)),
        log_decrement_spread=float(np.std(per_cycle_delta, ddof=1)),
        misfit=misfit, times=times, values=values)


def ringing_bands(low, high):
    r"""Pass bands that part the modes of a ringing signal [Hz].

    Each mode :math:`k` is known to ring within :math:`[l_k, h_k]`, e.g.
    between its frequency with the hubs clamped and with them free (a
    closed loop holds the hubs between the two; `tlfm.analysis.
    natural_frequencies`).  The bands meet at the geometric mean of
    neighbouring intervals, :math:`\sqrt{h_k l_{k+1}}`, and reach an octave
    beyond the outer intervals (:math:`l_0/2`, :math:`2 h_{m-1}`): a mode
    that rings a little outside its interval stays inside its band.  Give
    one mode more than the bands wanted (the next one up) and drop the last
    band, so that the top band ends below that mode.

    Parameters
    ----------
    low, high : array_like, shape (m,)
        The modes' intervals [Hz], ascending and apart: ``0 < low[k] <=
        high[k] < low[k + 1]``.

    Returns
    -------
    ndarray, shape (m, 2)
        The bands' lower and upper edges [Hz].

    Raises
    ------
    ValueError
        If the intervals are not positive, ascending and apart.

    Examples
    --------
    >>> from tlfm.analysis.ringing import ringing_bands
    >>> ringing_bands([1.8, 4.1], [3.3, 6.9]).round(2)
    array([[ 0.9 ,  3.68],
           [ 3.68, 13.8 ]])
    """
    low = as_float_array("low", low)
    high = as_float_array("high", high)
    if low.ndim != 1 or high.shape != low.shape or low.size == 0:
        raise ValueError(f"low and high must be 1-D of one length, got shapes "
                         f"{low.shape} and {high.shape}")
    if not (low > 0).all() or not (high >= low).all() or not (low[1:] > high[:-1]).all():
        raise ValueError(f"the modes' intervals must be positive, ascending and apart, "
                         f"got low={low.tolist()}, high={high.tolist()}")
    edges = np.sqrt(high[:-1] * low[1:])
    return np.column_stack([np.r_[low[0] / 2, edges], np.r_[edges, 2 * high[-1]]])


#: Order of the Butterworth filter of `zero_phase` (each direction): a
#: mode at twice the nearest edge is attenuated 2^-8 by the two passes.
BAND_ORDER = 4


def zero_phase(y, dt, band, *, order=BAND_ORDER):
    r"""A signal through a Butterworth filter run forward and backward.

    The two passes (`scipy.signal.sosfiltfilt`) leave no phase shift, so
    that a mode keeps its timing and decay; the gain is the filter's
    squared: a low-pass of order :math:`n` and edge :math:`f_c` passes
    :math:`1 / (1 + (\tan(\pi f\,dt) / \tan(\pi f_c\,dt))^{2n})`, half
    at its edge.

    Parameters
    ----------
    y : array_like
        The signal, 1-D, uniformly sampled.
    dt : float
        Its sample time [s], > 0.
    band : pair of float
        The pass band ``(low, high)`` [Hz], ``0 <= low < high`` below the
        Nyquist frequency; ``low = 0`` is a low-pass.
    order : int, default `BAND_ORDER`
        The filter's order in each direction.

    Returns
    -------
    numpy.ndarray
        The filtered signal, of ``y``'s length.

    Raises
    ------
    ValueError
        If ``y`` is not 1-D or has fewer than 64 samples, ``dt`` is not
        positive, or ``band`` is not inside ``[0, Nyquist)``, low < high.

    Examples
    --------
    A 2 Hz ringing passes a 10 Hz low-pass whole, and a 35 Hz line beside it
    does not (half a second from either end, where the filter has settled):

    >>> import numpy as np
    >>> from tlfm.analysis.ringing import zero_phase
    >>> t = np.arange(0, 4, 0.002)
    >>> slow, fast = np.sin(2 * np.pi * 2 * t), 0.1 * np.sin(2 * np.pi * 35 * t)
    >>> out = zero_phase(slow + fast, 0.002, (0.0, 10.0))
    >>> bool(np.abs(out - slow)[250:-250].max() < 1e-4)
    True
    """
    from scipy.signal import butter, sosfiltfilt

    y = as_float_array("y", y)
    if y.ndim != 1 or y.size < 64:
        raise ValueError(f"y must be a 1-D array of at least 64 samples, got shape "
                         f"{y.shape}")
    dt = check_real("dt", dt)
    if not dt > 0:
        raise ValueError(f"dt must be positive, got {dt!r}")
    order = check_positive_int("order", order)
    nyquist = 0.5 / dt
    band = as_float_array("band", band, trailing=(2,))
    if band.ndim != 1:
        raise ValueError(f"band must be one pair (low, high), got shape {band.shape}")
    lo, hi = float(band[0]), float(band[1])
    if not 0 <= lo < hi < nyquist:
        raise ValueError(f"band must lie within [0, {nyquist:g}) Hz, low < high, "
                         f"got {[lo, hi]}")
    sos = (butter(order, hi / nyquist, output="sos") if lo == 0 else
           butter(order, [lo / nyquist, hi / nyquist], btype="bandpass", output="sos"))
    return sosfiltfilt(sos, y)


def modal_decays(t, y, bands, *, start=None, stop=None, **options):
    r"""The free decay of each mode of a ringing signal, read band by band.

    A signal in which several modes ring (link 2's gauge sees link 1's
    mode beside its own) has extrema that no single decay fits.  Each mode
    is isolated by a zero-phase Butterworth band-pass (`BAND_ORDER`,
    forward and backward, `scipy.signal.sosfiltfilt`) over the whole of
    ``y``, and `free_decay` reads it in ``[start, stop)``.  A linear filter
    maps a damped sinusoid :math:`e^{st}` to :math:`H(s) e^{st}`, once its
    own transient has died out: the frequency and the decay are kept, only
    the amplitude and phase change (and the zero-phase pass undoes the
    phase), so the readings keep `free_decay`'s exactness, up to what the
    stop band leaves of the other modes.

    Parameters
    ----------
    t : array_like, shape (n,)
        Uniformly sampled times [s].
    y : array_like, shape (n,)
        The signal.
    bands : array_like, shape (m, 2)
        The pass bands [Hz] (`ringing_bands`), below the Nyquist frequency.
    start, stop : float, optional
        The window of the free decay [s] (default: the whole signal).
    **options
        Passed to `free_decay` (``prominence``, ``min_cycles``, ...).

    Returns
    -------
    list of FreeDecay or None
        One per band; None where the band's signal does not read as a free
        decay of enough cycles in the window, or rings outside the band
        (the stop band's leakage of a neighbouring mode, where the band's
        own mode does not ring).

    Raises
    ------
    ValueError
        If ``t`` is not uniform, ``y`` not of its length, a band not within
        (0, Nyquist) or the window holds fewer than 64 samples.

    Examples
    --------
    Two modes, 1.9 Hz and 5.6 Hz, read apart:

    >>> import numpy as np
    >>> from tlfm.analysis.ringing import modal_decays
    >>> t = np.arange(0, 8, 0.002)
    >>> y = (np.exp(-0.25 * t) * np.cos(2 * np.pi * 1.9 * t)
    ...      + 0.5 * np.exp(-1.0 * t) * np.cos(2 * np.pi * 5.6 * t))
    >>> one, two = modal_decays(t, y, [[1.0, 3.5], [3.5, 9.0]], start=1.0)
    >>> round(one.frequency, 3), round(two.frequency, 3)
    (1.9, 5.6)
    """
    t = as_float_array("t", t)
    y = as_float_array("y", y)
    if t.ndim != 1 or y.shape != t.shape:
        raise ValueError(f"t and y must be 1-D arrays of one length, got shapes "
                         f"{t.shape} and {y.shape}")
    bands = as_float_array("bands", bands, trailing=(2,))
    dt = np.diff(t)
    if t.size < 64 or not np.allclose(dt, dt.mean(), rtol=1e-6, atol=0):
        raise ValueError("t must be uniformly sampled, at least 64 samples")
    nyquist = 0.5 / float(dt.mean())
    if not ((bands[:, 0] > 0) & (bands[:, 1] > bands[:, 0])
            & (bands[:, 1] < nyquist)).all():
        raise ValueError(f"bands must lie within (0, {nyquist:g}) Hz, low < high, "
                         f"got {bands.tolist()}")
    window = np.ones(t.size, dtype=bool)
    if start is not None:
        window &= t >= check_real("start", start)
    if stop is not None:
        window &= t < check_real("stop", stop)
    if window.sum() < 64:
        raise ValueError(f"the window [{start}, {stop}) holds {int(window.sum())} "
                         "samples, fewer than 64")
    found = []
    for lo, hi in bands:
        part = zero_phase(y, float(dt.mean()), (lo, hi))[window]
        try:
            decay = free_decay(t[window], part, **options)
        except ValueError:
            decay = None
        # Outside its band the reading is another mode's leakage.
        found.append(decay if decay is not None and lo <= decay.frequency <= hi
                     else None)
    return found
