"""Argument checks shared by the public functions.

Every check raises ``ValueError`` or ``TypeError`` with a message that names
the argument and shows the offending value, so that a user sees at once what
to fix.  Checks never use ``assert`` (stripped under ``python -O``).
"""

from __future__ import annotations

import difflib
import numbers

import numpy as np

__all__ = [
    "as_float_array",
    "check_choice",
    "check_parameter_names",
    "check_positive_int",
    "check_real",
    "check_square_spd",
]


def _short(value, limit=80):
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def check_real(name, value, *, positive=False, nonnegative=False,
               upper=None, upper_inclusive=False, lower=None, lower_inclusive=False):
    """Return ``value`` as a finite float, or raise naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {_short(value)}")
    value = float(value)
    if not np.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    if positive and not value > 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    if nonnegative and not value >= 0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    if upper is not None:
        ok = value <= upper if upper_inclusive else value < upper
        if not ok:
            op = "<=" if upper_inclusive else "<"
            raise ValueError(f"{name} must be {op} {upper}, got {value!r}")
    if lower is not None:
        ok = value >= lower if lower_inclusive else value > lower
        if not ok:
            op = ">=" if lower_inclusive else ">"
            raise ValueError(f"{name} must be {op} {lower}, got {value!r}")
    return value


def check_positive_int(name, value, *, minimum=1):
    """Return ``value`` as an int >= ``minimum``, or raise naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {_short(value)}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value!r}")
    return int(value)


def check_choice(name, value, choices):
    """Return ``value`` if it is one of ``choices``, or raise naming ``name``."""
    if value not in choices:
        options = ", ".join(repr(c) for c in choices)
        raise ValueError(f"{name} must be one of {options}; got {_short(value)}")
    return value


def as_float_array(name, value, *, trailing=None, finite=True):
    """Convert ``value`` to a float array, checking its trailing shape.

    Parameters
    ----------
    name : str
        Argument name used in error messages.
    value : array_like
        The value to convert.
    trailing : tuple of int, optional
        Required trailing dimensions (leading dimensions are free, so that
        batches broadcast).
    finite : bool, default True
        Reject NaN and infinity.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be an array of real numbers, "
                        f"got {_short(value)}") from exc
    if trailing is not None:
        k = len(trailing)
        if arr.ndim < k or arr.shape[arr.ndim - k:] != tuple(trailing):
            raise ValueError(
                f"{name} must have trailing shape {tuple(trailing)}, "
                f"got shape {arr.shape}")
    if finite and not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {_short(value)}")
    return arr


def check_positive_pair(name, value):
    """Return one positive value per joint (a scalar means both), or raise
    ValueError naming ``name``."""
    arr = as_float_array(name, value)
    if arr.ndim == 0:
        arr = np.full(2, float(arr))
    if arr.shape != (2,) or not np.all(arr > 0):
        raise ValueError(f"{name} must be a positive scalar or 2 positive "
                         f"entries (one per joint), got {value!r}")
    return arr


def check_square_spd(name, value, size, *, semidefinite=False):
    """Return a symmetric (semi)definite ``size`` x ``size`` matrix.

    A vector of length ``size`` is read as the diagonal.  Raise ValueError
    naming ``name`` if the shape is wrong or the matrix is not symmetric
    positive definite (semidefinite if ``semidefinite``).
    """
    arr = as_float_array(name, value)
    if arr.ndim == 0 and size == 1:
        arr = arr.reshape(1, 1)
    elif arr.ndim == 1:
        if arr.shape != (size,):
            raise ValueError(f"{name} must have {size} diagonal entries or be "
                             f"a {size}x{size} matrix, got shape {arr.shape}")
        arr = np.diag(arr)
    if arr.shape != (size, size):
        raise ValueError(f"{name} must be a {size}x{size} matrix or a vector "
                         f"of {size} diagonal entries, got shape {arr.shape}")
    scale = max(1.0, float(np.max(np.abs(arr))))
    if not np.allclose(arr, arr.T, rtol=0, atol=1e-12 * scale):
        raise ValueError(f"{name} must be symmetric, got {_short(arr.tolist())}")
    arr = 0.5 * (arr + arr.T)
    eig_min = float(np.linalg.eigvalsh(arr).min())
    tol = 1e-12 * scale
    if semidefinite:
        if eig_min < -tol:
            raise ValueError(f"{name} must be positive semidefinite (smallest "
                             f"eigenvalue {eig_min:.3g}), got "
                             f"{_short(arr.tolist())}")
    elif eig_min <= 0:
        raise ValueError(f"{name} must be positive definite (smallest "
                         f"eigenvalue {eig_min:.3g}), got {_short(arr.tolist())}")
    return arr


def check_parameter_names(names, known, what="params"):
    """ValueError naming the first of ``names`` not in ``known``, with a hint.

    Parameters
    ----------
    names : iterable of str
        The names given (keys of a ``params`` dict).
    known : collection of str
        The valid names.
    what : str, default "params"
        The argument the names come from, for the message.

    Raises
    ------
    ValueError
        For an unknown name: the message names it and suggests the closest
        valid name (a case-insensitive match first, then `difflib`'s).

    Examples
    --------
    >>> from tlfm.parameters import check_parameter_names, MODEL_FIELDS
    >>> check_parameter_names(["Mp", "EI1"], MODEL_FIELDS)      # all valid
    >>> check_parameter_names(["MP"], MODEL_FIELDS)
    Traceback (most recent call last):
        ...
    ValueError: params: unknown parameter 'MP'; did you mean 'Mp'?
    """
    known = list(known)
    for name in names:
        if name in known:
            continue
        folded = [k for k in known if isinstance(name, str) and k.lower() == name.lower()]
        close = folded or difflib.get_close_matches(str(name), known, n=1, cutoff=0.6)
        hint = f"; did you mean {close[0]!r}?" if close else (
            f"; the parameters are {', '.join(sorted(known))}")
        raise ValueError(f"{what}: unknown parameter {name!r}{hint}")
