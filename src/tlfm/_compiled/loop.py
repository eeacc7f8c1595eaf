"""The fused closed loop's right-hand side, compiled (`LoopKernel`).

What `tlfm.loops.fused.FusedClosedLoop` evaluates per right-hand side, in
one compiled call: the plant's :math:`N, g`, the reference, the disturbance
(or the held inputs), the law's torque (on the plant's terms when its
nominal model is the plant's, through its commanded accelerations for the
backstepping law) and eq (3)'s accelerations.  `loop_kernel` builds it for
a loop whose every block has a kernel (``tlfm.loops.bridge.loop_kernel``).
"""

from __future__ import annotations

import numpy as np

from . import jit
from .laws import commanded, torque
from .model import accelerations, scratch_size, terms
from .pack import contiguous, mat
from .signals import disturbance, reference

__all__ = ["LoopKernel", "rhs", "LOOP_RECORD"]

#: A loop record: the handles of the plant's model record, the law's, the
#: reference's and the disturbance's records, then 1 if the law's nominal
#: model is the plant's (``shared``), 1 if the loop uses the law's
#: commanded accelerations, and the handle of the projection of the plant's
#: state onto the law's model (``tlfm.modal_projection``; -1: the law reads
#: the plant's state as it is) (``tlfm.loops.bridge.pack_loop`` writes it).
LOOP_RECORD = ("plant", "law", "reference", "disturbance", "shared", "commanded",
               "projection")


@jit
def rhs(F, I, rec, t, x, u, out, w):
    """The loop's state derivative into ``out``; False if a mass matrix is
    not positive definite.  ``w``: scratch of `scratch_size` (nq)."""
    plant, law, traj, dist = I[rec], I[rec + 1], I[rec + 2], I[rec + 3]
    shared, use_commanded = I[rec + 4] != 0, I[rec + 5] != 0
    proj = I[rec + 6]
    nq = I[plant]
    nn = nq * nq
    N = w[:nn].reshape((nq, nq))
    g = w[nn:nn + nq]
    ref = w[nn + nq:nn + nq + 6]
    tau = w[nn + nq + 6:nn + nq + 8]
    rest = w[nn + nq + 8:]
    terms(F, I, plant, x, N, g, rest)
    reference(F, I, traj, t, ref)
    d0, d1 = disturbance(F, I, dist, t, u)
    qdd = out[nq:]
    for i in range(nq):
        out[i] = x[nq + i]
    if use_commanded:
        if not commanded(F, I, law, x, ref, N, g, qdd, rest):
            return False
        if d0 != 0.0 or d1 != 0.0:
            extra = rest[:nq]
            zero = rest[nq:2 * nq]
            for i in range(nq):
                zero[i] = 0.0 * g[i]
            if not accelerations(N, zero, d0, d1, extra, rest[2 * nq:]):
                return False
            for i in range(nq):
                qdd[i] += extra[i]
        return True
    if shared:
        ok = torque(F, I, law, x, ref, N, g, True, tau, rest)
    elif proj >= 0:
        # The law reads the arm's state in its own model: xd = P x.
        P = mat(F, I, proj)
        nd = P.shape[0] // 2
        xd = rest[:2 * nd]
        for i in range(2 * nd):
            s = 0.0
            for j in range(x.size):
                s += P[i, j] * x[j]
            xd[i] = s
        tail = rest[2 * nd:]
        N2 = tail[:nd * nd].reshape((nd, nd))
        g2 = tail[nd * nd:nd * nd + nd]
        ok = torque(F, I, law, xd, ref, N2, g2, False, tau, tail[nd * nd + nd:])
    else:
        N2 = rest[:nn].reshape((nq, nq))
        g2 = rest[nn:nn + nq]
        ok = torque(F, I, law, x, ref, N2, g2, False, tau, rest[nn + nq:])
    if not ok:
        return False
    return accelerations(N, g, tau[0] + d0, tau[1] + d1, qdd, rest)


@jit
def _rhs_into(F, I, rec, t, x, u, out):
    return rhs(F, I, rec, t, x, u, out, np.empty(scratch_size(x.size // 2)))


class LoopKernel:
    """A fused loop's compiled right-hand side, with its packed data.

    Attributes
    ----------
    F, I : ndarray
        The packed constants (`tlfm._compiled.pack`).
    record : int
        The loop's record in ``I``.
    event_record : int or None
        The record of the event packed with it (`tlfm._compiled.solvers`),
        None if there is none or it has no kernel.
    held : ndarray
        Zero inputs, of the loop's input count (what `integrate` holds).
    """

    def __init__(self, F, I, record, event_record, ninputs):
        self.F, self.I, self.record = F, I, record
        self.event_record = event_record
        self.held = np.zeros(ninputs)

    def __call__(self, t, x, u):
        """The state derivative at ``(t, x)`` with held inputs ``u``."""
        out = np.empty(x.size)
        if not _rhs_into(self.F, self.I, self.record, float(t), contiguous(x),
                         contiguous(u), out):
            raise np.linalg.LinAlgError("mass matrix is not positive definite")
        return out
