r"""Performance metrics of simulated responses.

The functions take sampled signals (a time vector ``t`` and arrays whose
last axis is time) so that they serve python-control responses, Monte Carlo
batches and hand-made arrays alike; `signal` pulls a named signal out of a
`control.TimeResponseData`.  Integrals use the trapezoidal rule on the
samples, so sample finely enough for the quantity of interest.
"""

from __future__ import annotations

import numpy as np

from ._validation import as_float_array, check_real

__all__ = [
    "signal",
    "iae",
    "ise",
    "max_abs_after",
    "rms_after",
    "settling_time",
    "control_energy",
]


def signal(response, base):
    """The outputs named ``base[0]``, ``base[1]``, ... (or ``base``) of a response.

    Parameters
    ----------
    response : control.TimeResponseData
        From `control.input_output_response` on a system with named outputs.
    base : str
        Signal base name, e.g. ``"theta"`` or ``"V"``.

    Returns
    -------
    ndarray, shape (k, T)
        One row per index (one row for a scalar signal).

    Raises
    ------
    ValueError
        If the response has no output of that name.
    """
    labels = list(response.output_labels)
    if base in labels:
        rows = [labels.index(base)]
    else:
        rows = []
        while f"{base}[{len(rows)}]" in labels:
            rows.append(labels.index(f"{base}[{len(rows)}]"))
    if not rows:
        raise ValueError(f"response has no output named {base!r} or "
                         f"{base + '[0]'!r}; outputs: {labels}")
    outputs = np.asarray(response.outputs).reshape(len(labels), -1)
    return outputs[rows]


def _time_and_values(t, y):
    t = as_float_array("t", t)
    y = as_float_array("y", y)
    if t.ndim != 1 or y.shape[-1] != t.size:
        raise ValueError(f"y must have time as its last axis of length {t.size} "
                         f"(t has shape {t.shape}), got shape {y.shape}")
    if t.size > 1 and np.any(np.diff(t) <= 0):
        raise ValueError("t must be strictly increasing")
    return t, y


def iae(t, e):
    r"""Integral of absolute error :math:`\int |e|\,dt` along the last axis."""
    t, e = _time_and_values(t, e)
    return np.trapezoid(np.abs(e), t, axis=-1)


def ise(t, e):
    r"""Integral of squared error :math:`\int e^2\,dt` along the last axis."""
    t, e = _time_and_values(t, e)
    return np.trapezoid(e * e, t, axis=-1)


def _after(t, y, t0):
    t, y = _time_and_values(t, y)
    t0 = check_real("t0", t0)
    keep = t >= t0
    if not keep.any():
        raise ValueError(f"no samples at or after t0={t0} (last sample {t[-1]})")
    return t[keep], y[..., keep]


def max_abs_after(t, y, t0):
    """Largest ``|y|`` over samples with ``t >= t0``, along the last axis."""
    _, y = _after(t, y, t0)
    return np.abs(y).max(axis=-1)


def rms_after(t, y, t0):
    r"""Root mean square of ``y`` over ``t >= t0``, :math:`\sqrt{\frac{1}{T}
    \int y^2 dt}` (trapezoidal)."""
    t, y = _after(t, y, t0)
    if t.size == 1:
        return np.abs(y[..., 0])
    return np.sqrt(np.trapezoid(y * y, t, axis=-1) / (t[-1] - t[0]))


def settling_time(t, y, final, initial, band=0.02):
    r"""Time after which ``y`` stays within ``band`` of its travel from its final value.

    The band is :math:`|y - y_f| \le \text{band}\cdot|y_f - y_0|`.

    Parameters
    ----------
    t : array_like, shape (T,)
    y : array_like, shape (k, T) or (T,)
    final, initial : array_like, shape (k,) or scalar
        Final value :math:`y_f` and initial value :math:`y_0` of each row.
    band : float, default 0.02

    Returns
    -------
    ndarray, shape (k,) or scalar
        The first sample time after the last sample outside the band (``t[0]``
        if never outside); NaN if the last sample is outside the band (not
        settled within the record).
    """
    t, y = _time_and_values(t, y)
    band = check_real("band", band, positive=True)
    y2 = np.atleast_2d(y)
    final = np.broadcast_to(np.asarray(final, float), y2.shape[:1])
    initial = np.broadcast_to(np.asarray(initial, float), y2.shape[:1])
    tol = band * np.abs(final - initial)
    out = np.empty(y2.shape[0])
    for i, (row, f, b) in enumerate(zip(y2, final, tol)):
        outside = np.nonzero(np.abs(row - f) > b)[0]
        if outside.size == 0:
            out[i] = t[0]
        elif outside[-1] == t.size - 1:
            out[i] = np.nan
        else:
            out[i] = t[outside[-1] + 1]
    return out if y.ndim > 1 else out[0]


def control_energy(t, tau):
    r"""Control energy :math:`\int \tau^\top \tau\,dt` (summed over the first axis)."""
    t, tau = _time_and_values(t, tau)
    return np.trapezoid(np.sum(np.atleast_2d(tau) ** 2, axis=0), t)
