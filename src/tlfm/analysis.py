r"""Linear analysis of the arm about its equilibria.

Without gravity every configuration with :math:`\delta = 0` and no torque is
an equilibrium; the linearised dynamics there are
:math:`N(q_0)\,\ddot x + D\,\dot x + K x = b\,u`, and :math:`N` depends on
the elbow angle :math:`\theta_2` only.
"""

from __future__ import annotations

import numpy as np

from ._validation import as_float_array, check_choice
from .model import TLFMModel

__all__ = ["natural_frequencies", "equilibrium_coordinates"]

HUBS = ("free", "clamped")


def equilibrium_coordinates(model, theta2):
    """Coordinates q0 = (0, theta2, 0...) for each elbow angle.

    Parameters
    ----------
    model : TLFMModel
    theta2 : array_like
        Elbow angles [rad], any shape.

    Returns
    -------
    ndarray, shape ``np.shape(theta2) + (nq,)``
    """
    theta2 = as_float_array("theta2", theta2)
    q0 = np.zeros(theta2.shape + (model.nq,))
    q0[..., 1] = theta2
    return q0


def _generalized_eigh(K, M):
    """Eigenvalues and M-orthonormal vectors of K v = w M v (batched)."""
    L = np.linalg.cholesky(M)
    Linv = np.linalg.inv(L)
    w, u = np.linalg.eigh(Linv @ K @ np.swapaxes(Linv, -1, -2))
    return w, np.swapaxes(Linv, -1, -2) @ u


def natural_frequencies(model, theta2, hubs="free"):
    r"""Undamped natural frequencies of the flexible modes [Hz].

    Parameters
    ----------
    model : TLFMModel
    theta2 : array_like
        Elbow angles [rad]; any shape, evaluated at once.
    hubs : {"free", "clamped"}, default "free"
        ``"free"``: the joints move (no torque), so the two rigid-body
        modes are dropped; ``"clamped"``: the joints are held.

    Returns
    -------
    ndarray, shape ``np.shape(theta2) + (2 * n_modes,)``
        Ascending, from :math:`K v = \omega^2 N(q_0) v`.
    """
    if not isinstance(model, TLFMModel):
        raise TypeError(f"model must be a TLFMModel, got {model!r}")
    check_choice("hubs", hubs, HUBS)
    N = model.mass_matrix(equilibrium_coordinates(model, theta2))
    K = model.stiffness_matrix()
    if hubs == "clamped":
        N, K = N[..., 2:, 2:], K[2:, 2:]
    w2, _ = _generalized_eigh(K, N)
    if hubs == "free":
        w2 = w2[..., 2:]
    return np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi)
