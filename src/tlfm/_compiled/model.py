r"""Compiled evaluation of :math:`N(q)`, :math:`g(q, \dot q)` and eq (3).

The kernels read a model's constant arrays (`tlfm._dynamics.ModelMatrices`,
packed by `pack_model`) and evaluate what `tlfm._dynamics.evaluate_one`
evaluates, with the scalar algebra of `tlfm._algebra.weights_and_rates`
itself compiled (one definition for the numpy and the compiled paths).
`cholesky_solve` is the symmetric positive definite solve of
`tlfm._linalg.solve_spd`.  `ModelKernel` is what `tlfm.TLFMModel` calls
on the compiled path.
"""

from __future__ import annotations

import math

import numpy as np

from .._algebra import weights_and_rates
from . import jit
from .pack import Pack, contiguous, mat, vec

__all__ = ["pack_model", "terms", "cholesky_solve", "accelerations",
           "scratch_size", "ModelKernel", "MODEL_RECORD"]

#: Entries of a model record: nq, the two index ranges of the modal
#: coordinates, the handles of W, the stacked N_m, the rows of g and the
#: joints' friction ``[coulomb1, coulomb2, coulomb_speed, stribeck_speed,
#: F_s1 - coulomb1, F_s2 - coulomb2, v_S1, v_S2, s1, s2]`` (the Stribeck
#: peak's rate, the breakaway levels' excess, the Stribeck speeds and the
#: asymmetries, `tlfm._dynamics.friction_torques`), 1 if a
#: joint has friction, then the handle of the joints' constant torques
#: ``[torque_bias1, torque_bias2]``.
MODEL_RECORD = 11

_weights = jit(weights_and_rates)


def pack_model(pack, matrices):
    """Write a model's arrays and record into ``pack``; return the record."""
    m = matrices
    ranges = []
    for delta in (m.delta1, m.delta2):
        lo, hi = min(delta), max(delta) + 1
        if tuple(delta) != tuple(range(lo, hi)):
            raise ValueError("modal coordinates must be consecutive")
        ranges += [lo, hi]
    return pack.record([m.nq, *ranges, pack.array(m.W), pack.array(m.Nm_flat),
                        pack.array(m.G_rows),
                        pack.array([*m.friction, m.coulomb_speed,
                                    m.stribeck_speed,
                                    *(m.static_friction - m.friction),
                                    *m.stribeck_speeds, *m.friction_skew]),
                        int(m.has_friction), pack.array(m.torque_bias)])


@jit
def scratch_size(nq):
    """Length of the scratch array every kernel of a model of ``nq``
    coordinates may use (the kernels allocate nothing themselves)."""
    return 16 * (nq + 8) ** 2


@jit
def terms(F, I, rec, x, N, g, w):
    """N(q) into ``N`` and g = h + K q + D qd + b f - b tau_b into ``g`` at the state ``x``.

    ``w``: scratch, at least ``2 (7 + 2 nq)`` long.
    """
    nq = I[rec]
    d1lo, d1hi, d2lo, d2hi = I[rec + 1], I[rec + 2], I[rec + 3], I[rec + 4]
    W = mat(F, I, I[rec + 5])
    Nm = mat(F, I, I[rec + 6])
    G = mat(F, I, I[rec + 7])
    k = W.shape[1]
    yq = w[:k]
    yqd = w[k:2 * k]
    yq[:] = 0.0
    yqd[:] = 0.0
    for i in range(nq):
        a, b = x[i], x[nq + i]
        for j in range(k):
            v = W[i, j]
            yq[j] += a * v
            yqd[j] += b * v
    P1 = P2 = half_dP1 = half_dP2 = 0.0
    for j in range(d1lo, d1hi):
        P1 += x[j] * yq[7 + j]
        half_dP1 += x[j] * yqd[7 + j]
    for j in range(d2lo, d2hi):
        P2 += x[j] * yq[7 + nq + j]
        half_dP2 += x[j] * yqd[7 + nq + j]
    f, coeff = _weights(yq[0], yq[1], math.cos(yq[2]), math.sin(yq[2]),
                        yqd[0], yqd[1], yqd[2], (yqd[3], yqd[4], yqd[5], yqd[6]),
                        P1, P2, half_dP1, half_dP2, 1.0)
    for a in range(nq):
        for b in range(nq):
            s = 0.0
            for m in range(7):
                s += f[m] * Nm[m, a * nq + b]
            N[a, b] = s
    for j in range(nq):
        s = 0.0
        for i in range(7):
            s += coeff[i] * G[i, j]
        for i in range(d1lo, d1hi):
            s += (coeff[7] * yq[7 + i]) * G[7 + i, j]
        for i in range(d2lo, d2hi):
            s += (coeff[8] * yq[7 + nq + i]) * G[7 + i, j]
        for i in range(2 * nq):
            s += x[i] * G[7 + nq + i, j]
        g[j] = s
    if I[rec + 9]:
        # tlfm._dynamics.friction_torques on the joint rows.
        fc = vec(F, I, I[rec + 8])
        for i in range(2):
            v = x[nq + i]
            sign = math.tanh(v / fc[2])
            f = fc[i] * sign
            if fc[4 + i] != 0.0:
                if fc[6 + i] > 0.0:        # the Stribeck speed's curve
                    r = v / fc[6 + i]
                    f += fc[4 + i] * sign * math.exp(-r * r)
                else:
                    u = v / fc[3]
                    f += fc[4 + i] * u * math.exp(0.5 * (1.0 - u * u))
            g[i] += f * (1.0 + fc[8 + i] * sign)
    bias = vec(F, I, I[rec + 10])
    g[0] -= bias[0]
    g[1] -= bias[1]


@jit
def cholesky_solve(A, b, out, w):
    """Solve A out = b for symmetric positive definite A (its upper triangle).

    Returns False, leaving ``out`` undefined, if A is not positive definite
    (a NaN pivot propagates instead, for the callers' finiteness checks).
    ``w``: scratch, at least n^2 long.
    """
    n = A.shape[0]
    L = w[:n * n].reshape((n, n))
    for j in range(n):
        d = A[j, j]
        for k in range(j):
            d -= L[j, k] * L[j, k]
        if d <= 0.0:               # NaN passes, as in LAPACK's dposv here
            return False
        d = math.sqrt(d)
        L[j, j] = d
        for i in range(j + 1, n):
            t = A[j, i]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / d
    for j in range(n):
        s = b[j]
        for k in range(j):
            s -= L[j, k] * out[k]
        out[j] = s / L[j, j]
    for j in range(n - 1, -1, -1):
        s = out[j]
        for k in range(j + 1, n):
            s -= L[k, j] * out[k]
        out[j] = s / L[j, j]
    return True


@jit
def accelerations(N, g, u0, u1, out, w):
    """qdd = N^-1 (b u - g) into ``out``; False if N is not positive definite.

    ``w``: scratch, at least nq + nq^2 long.
    """
    nq = g.size
    rhs = w[:nq]
    for i in range(nq):
        rhs[i] = -g[i]
    rhs[0] += u0
    rhs[1] += u1
    return cholesky_solve(N, rhs, out, w[nq:])


# Entry points called from Python: outputs preallocated by the caller and a
# status returned as a scalar (a tuple returned to Python costs microseconds).
@jit
def _terms_batch(F, I, rec, X, N, g):
    w = np.empty(scratch_size(I[rec]))
    for k in range(X.shape[0]):
        terms(F, I, rec, X[k], N[k], g[k], w)


@jit
def _solve_batch(N, g, U, out):
    w = np.empty(scratch_size(g.shape[1]))
    for k in range(g.shape[0]):
        if not accelerations(N[k], g[k], U[k, 0], U[k, 1], out[k], w):
            return False
    return True


@jit
def _accelerations_batch(F, I, rec, X, U, out):
    nq = I[rec]
    N = np.empty((nq, nq))
    g = np.empty(nq)
    w = np.empty(scratch_size(nq))
    for k in range(X.shape[0]):
        terms(F, I, rec, X[k], N, g, w)
        if not accelerations(N, g, U[k, 0], U[k, 1], out[k], w):
            return False
    return True


@jit
def _jacobian_terms(F, I, rec, x, step, points, steps, N, g):
    # tlfm.estimation.linearization.jacobian_points, then terms at each point.
    n = x.size
    for j in range(n):
        steps[j] = step * max(1.0, abs(x[j]))
    for k in range(2 * n + 1):
        points[k] = x
    for j in range(n):
        points[1 + j, j] += steps[j]
        points[1 + n + j, j] -= steps[j]
    _terms_batch(F, I, rec, points, N, g)


@jit
def _plant_outputs(x, tip_angle, tip, alpha2, L1, L2, out):
    # tlfm.TLFMPlant.outputs_at: the state, the tip deflection angles and the
    # end effector's position (tlfm._kinematics).
    nq = x.size // 2
    out[:2 * nq] = x
    w0 = w1 = a2 = 0.0
    for i in range(2):
        s = 0.0
        for j in range(nq):
            s += x[j] * tip_angle[i, j]
        out[2 * nq + i] = s
    for j in range(nq):
        w0 += x[j] * tip[0, j]
        w1 += x[j] * tip[1, j]
        a2 += x[j] * alpha2[j]
    c1, s1 = math.cos(x[0]), math.sin(x[0])
    c2, s2 = math.cos(a2), math.sin(a2)
    x1 = c1 * L1 - s1 * w0
    y1 = s1 * L1 + c1 * w0
    out[2 * nq + 2] = x1 + c2 * L2 - s2 * w1
    out[2 * nq + 3] = y1 + s2 * L2 + c2 * w1


class ModelKernel:
    """The compiled evaluator of one model (what `tlfm.TLFMModel` calls).

    Parameters
    ----------
    matrices : tlfm._dynamics.ModelMatrices
        The model's constant arrays (``TLFMModel.matrices``).
    lengths : tuple of float, optional
        The link lengths (L1, L2) [m], for `plant_outputs`.

    Examples
    --------
    >>> import numpy as np, tlfm
    >>> from tlfm._compiled.model import ModelKernel
    >>> model = tlfm.TLFMModel()
    >>> kernel = ModelKernel(model.matrices)
    >>> x = np.r_[0.3, 0.2, 1e-3, 0, 0, 2e-4, 1.0, -1.0, 0, 0.1, 0, 0]
    >>> N, g = kernel.mass_and_forces(x)
    >>> bool(np.allclose(g, model.mass_and_forces(x)[1], rtol=1e-12, atol=0))
    True
    """

    def __init__(self, matrices, lengths=(np.nan, np.nan)):
        pack = Pack()
        self.record = pack_model(pack, matrices)
        self.F, self.I = pack.finish()
        self.nq = matrices.nq
        self._tips = (np.ascontiguousarray(matrices.tip_angle_rows),
                      np.ascontiguousarray(matrices.tip_rows),
                      np.ascontiguousarray(matrices.alpha2_row),
                      float(lengths[0]), float(lengths[1]))

    def warm_up(self):
        """Call every entry point once (numba compiles them, or loads them
        from its cache, on their first call)."""
        x = np.zeros(2 * self.nq)
        N, g = self.mass_and_forces(x)
        self.mass_and_forces(np.stack([x, x]))
        self.accelerations(x, np.zeros(2))
        self.accelerations_from(N, g, np.zeros(2))
        self.jacobian_terms(x, 1e-6)
        self.plant_outputs(x)

    def jacobian_terms(self, x, step):
        """`tlfm.estimation.linearization.jacobian_terms` at one real state."""
        n = x.size
        points, steps = np.empty((2 * n + 1, n)), np.empty(n)
        N, g = np.empty((2 * n + 1, self.nq, self.nq)), np.empty((2 * n + 1, self.nq))
        _jacobian_terms(self.F, self.I, self.record, contiguous(x), float(step),
                        points, steps, N, g)
        return points, steps, N, g

    def plant_outputs(self, x):
        """`tlfm.TLFMPlant.outputs_at` at one real state."""
        out = np.empty(x.size + 4)
        _plant_outputs(contiguous(x), *self._tips, out)
        return out

    def mass_and_forces(self, x):
        """N and g at states ``x`` of shape (..., 2 nq), real."""
        lead, nq = x.shape[:-1], self.nq
        X = contiguous(x.reshape(-1, 2 * nq))
        N, g = np.empty((X.shape[0], nq, nq)), np.empty((X.shape[0], nq))
        _terms_batch(self.F, self.I, self.record, X, N, g)
        return N.reshape(lead + (nq, nq)), g.reshape(lead + (nq,))

    def accelerations_from(self, N, g, u):
        """N^-1 (b u - g) for one real N (nq, nq), g (nq,) and u (2,)."""
        out = np.empty((1, self.nq))
        ok = _solve_batch(contiguous(N).reshape(1, self.nq, self.nq),
                          contiguous(g).reshape(1, self.nq),
                          contiguous(np.asarray(u, dtype=float)).reshape(1, 2), out)
        if not ok:
            raise np.linalg.LinAlgError("mass matrix is not positive definite")
        return out[0]

    def accelerations(self, x, u):
        """Eq (3)'s accelerations at real states ``x`` under torques ``u``."""
        lead = x.shape[:-1]
        X = contiguous(x.reshape(-1, 2 * self.nq))
        U = contiguous(np.broadcast_to(u, lead + (2,)).reshape(-1, 2))
        out = np.empty((X.shape[0], self.nq))
        if not _accelerations_batch(self.F, self.I, self.record, X, U, out):
            raise np.linalg.LinAlgError("mass matrix is not positive definite")
        return out.reshape(lead + (self.nq,))
