"""The sampled loops' arm, compiled: RK4 substeps over one sample (`ArmKernel`).

What `tlfm.loops.sampled.SampledLoop` and `tlfm.loops.rig.RigLoop`
integrate between two samples: ``tlfm.sampling.rk4`` of eq (3) under the
held torque (or a drive's torque relaxing to it, `ArmKernel.__call__`), the
disturbance block (if any) evaluated at the stage times, and the joints'
friction impulse after each step (``tlfm.sampling.coulomb_projection``), in
one compiled call per sample.

An arm record (``tlfm.loops.bridge.arm_kernel`` writes it): the handles of
the model's record (of the arm without friction), of the disturbance's
record, of ``[coulomb1, coulomb2, F_s1, F_s2, v_S1, v_S2, s1, s2]`` (the
Coulomb and the breakaway levels, the Stribeck speeds, the asymmetries),
then 1 if a joint has friction.
"""

from __future__ import annotations

import math

import numpy as np

from . import jit
from .model import accelerations, cholesky_solve, scratch_size, terms
from .pack import contiguous, vec
from .signals import disturbance

__all__ = ["ArmKernel", "rk4", "coulomb_impulses"]


@jit
def _torque(t0, s, target, start, lag):
    # A drive's torque at time s: relaxing from `start` (at t0) to `target`
    # with time constant `lag` (0: the target at once).
    if lag <= 0.0:
        return target
    return target + (start - target) * math.exp(-(s - t0) / lag)


@jit
def _arm_rhs(F, I, rec, t, x, tau0, tau1, out, w):
    model, dist = I[rec], I[rec + 1]
    nq = I[model]
    N = w[:nq * nq].reshape((nq, nq))
    g = w[nq * nq:nq * nq + nq]
    rest = w[nq * nq + nq:]
    terms(F, I, model, x, N, g, rest)
    d0 = d1 = 0.0
    if I[dist] != 0:                        # a disturbance block, not held inputs
        d0, d1 = disturbance(F, I, dist, t, x)
    for i in range(nq):
        out[i] = x[nq + i]
    return accelerations(N, g, tau0 + d0, tau1 + d1, out[nq:], rest)


@jit
def coulomb_impulses(W00, W01, W11, v0, v1, c0, c1, s0_hold=-1.0, s1_hold=-1.0,
                     skew0=0.0, skew1=0.0):
    """`tlfm.sampling.coulomb_impulses` for the 2 x 2 block ``W`` (same
    patterns, same order, same rule); the holding limits ``s*_hold`` are
    the Coulomb limits ``c*`` where negative (the default), ``skew*`` the
    asymmetries.  Returns the impulses and, per joint, whether it ends the
    step stuck."""
    h0 = c0 if s0_hold < 0.0 else s0_hold
    h1 = c1 if s1_hold < 0.0 else s1_hold
    f0, b0, f1, b1 = 1.0 + skew0, 1.0 - skew0, 1.0 + skew1, 1.0 - skew1
    best0 = best1 = 0.0
    stuck0 = stuck1 = False
    best_violation = np.inf
    for a in range(3):
        s0 = 0 if a == 0 else (1 if a == 1 else -1)
        if s0 == 0 and h0 == 0.0:
            continue
        for b in range(3):
            s1 = 0 if b == 0 else (1 if b == 1 else -1)
            if s1 == 0 and h1 == 0.0:
                continue
            p0 = c0 * f0 if s0 == 1 else (-c0 * b0 if s0 == -1 else 0.0)
            p1 = c1 * f1 if s1 == 1 else (-c1 * b1 if s1 == -1 else 0.0)
            if s0 == 0 and s1 == 0:
                det = W00 * W11 - W01 * W01
                p0 = (W11 * v0 - W01 * v1) / det
                p1 = (W00 * v1 - W01 * v0) / det
            elif s0 == 0:
                p0 = (v0 - W01 * p1) / W00
            elif s1 == 0:
                p1 = (v1 - W01 * p0) / W11
            after0 = v0 - (W00 * p0 + W01 * p1)
            after1 = v1 - (W01 * p0 + W11 * p1)
            violation = 0.0
            if s0 == 0:
                violation = max(violation, p0 - h0 * f0, -p0 - h0 * b0)
            elif h0 > 0.0:
                violation = max(violation, -s0 * after0 / W00)
            if s1 == 0:
                violation = max(violation, p1 - h1 * f1, -p1 - h1 * b1)
            elif h1 > 0.0:
                violation = max(violation, -s1 * after1 / W11)
            if violation <= 0.0:
                return p0, p1, s0 == 0, s1 == 0
            if violation < best_violation:
                best0, best1, best_violation = p0, p1, violation
                stuck0, stuck1 = s0 == 0, s1 == 0
    return best0, best1, stuck0, stuck1


@jit
def _sliding(rate, coulomb, breakaway, speed):
    # tlfm._dynamics.ModelMatrices.sliding_friction of one joint.
    if speed > 0.0 and breakaway > coulomb:
        r = rate / speed
        return coulomb + (breakaway - coulomb) * math.exp(-r * r)
    return coulomb


@jit
def _coulomb(F, I, model, x, h, c0, c1, hold0, hold1, skew0, skew1, w):
    # tlfm.sampling.coulomb_projection, in place, with the breakaway levels
    # hold0, hold1 for joints at rest at the step's start (the caller
    # chooses); False if N is not positive definite.
    nq = I[model]
    N = w[:nq * nq].reshape((nq, nq))
    g = w[nq * nq:nq * nq + nq]
    z0 = w[nq * nq + nq:nq * nq + 2 * nq]
    z1 = w[nq * nq + 2 * nq:nq * nq + 3 * nq]
    e = w[nq * nq + 3 * nq:nq * nq + 4 * nq]
    rest = w[nq * nq + 4 * nq:]
    terms(F, I, model, x, N, g, rest)
    e[:] = 0.0
    e[0] = 1.0
    if not cholesky_solve(N, e, z0, rest):
        return False
    e[0] = 0.0
    e[1] = 1.0
    if not cholesky_solve(N, e, z1, rest):
        return False
    # W = (N^-1 b) rows of the joints; symmetric, its (0, 1) entry from z1.
    p0, p1, stuck0, stuck1 = coulomb_impulses(z0[0], z1[0], z1[1], x[nq], x[nq + 1],
                                              h * c0, h * c1, h * hold0, h * hold1,
                                              skew0, skew1)
    half = 0.5 * h
    for i in range(nq):
        dv = z0[i] * p0 + z1[i] * p1
        x[i] -= half * dv
        x[nq + i] -= dv
    if stuck0:
        x[nq] = 0.0                     # stuck: at rest exactly
    if stuck1:
        x[nq + 1] = 0.0
    return True


@jit
def rk4(F, I, rec, t, x, target0, target1, start0, start1, lag0, lag1, h, steps,
        out):
    """``steps`` RK4 steps of size ``h`` of the arm from ``x`` into ``out``.

    The arithmetic of `tlfm.sampling.rk4`; the joint torques at each stage
    time relax from ``start`` to ``target`` with the time constants ``lag``
    (0: ``target`` held), and the friction impulse follows each step when a
    joint has friction (the breakaway level for a joint at rest at the
    step's start, the Coulomb level for a moving one).  False if a mass matrix is not positive definite.
    """
    n = x.size
    w = np.empty(scratch_size(n // 2))
    k = np.empty((4, n))
    stage = np.empty(n)
    half = 0.5 * h
    w0, w1 = h * (1.0 / 6.0), h * (2.0 / 6.0)
    friction = I[rec + 3] != 0
    fc0 = fc1 = fs0 = fs1 = vs0 = vs1 = skew0 = skew1 = 0.0
    if friction:
        fc = vec(F, I, I[rec + 2])
        fc0, fc1, fs0, fs1, vs0, vs1 = fc[0], fc[1], fc[2], fc[3], fc[4], fc[5]
        skew0, skew1 = fc[6], fc[7]
    nq = n // 2
    out[:] = x
    for i in range(steps):
        ti = t + i * h
        # The level a joint slides against at the step's start rate
        # (ModelMatrices.sliding_friction); the breakaway level holds a
        # joint at rest there.
        c0 = _sliding(out[nq], fc0, fs0, vs0)
        c1 = _sliding(out[nq + 1], fc1, fs1, vs1)
        hold0 = fs0 if out[nq] == 0.0 else c0
        hold1 = fs1 if out[nq + 1] == 0.0 else c1
        a0 = _torque(t, ti, target0, start0, lag0)
        a1 = _torque(t, ti, target1, start1, lag1)
        if not _arm_rhs(F, I, rec, ti, out, a0, a1, k[0], w):
            return False
        b0 = _torque(t, ti + half, target0, start0, lag0)
        b1 = _torque(t, ti + half, target1, start1, lag1)
        for j in range(n):
            stage[j] = out[j] + half * k[0, j]
        if not _arm_rhs(F, I, rec, ti + half, stage, b0, b1, k[1], w):
            return False
        for j in range(n):
            stage[j] = out[j] + half * k[1, j]
        if not _arm_rhs(F, I, rec, ti + half, stage, b0, b1, k[2], w):
            return False
        e0 = _torque(t, ti + h, target0, start0, lag0)
        e1 = _torque(t, ti + h, target1, start1, lag1)
        for j in range(n):
            stage[j] = out[j] + h * k[2, j]
        if not _arm_rhs(F, I, rec, ti + h, stage, e0, e1, k[3], w):
            return False
        for j in range(n):
            out[j] = out[j] + (((w0 * k[0, j] + w1 * k[1, j]) + w1 * k[2, j])
                               + w0 * k[3, j])
        if friction and not _coulomb(F, I, I[rec], out, h, c0, c1, hold0, hold1,
                                     skew0, skew1, w):
            return False
    return True


class ArmKernel:
    """The compiled arm of a sampled loop: one sample of RK4 substeps.

    Built by ``tlfm.loops.bridge.arm_kernel``.

    Parameters
    ----------
    F, I : ndarray
        The packed constants (`tlfm._compiled.pack`).
    record : int
        The arm's record in ``I`` (see the module notes).
    """

    def __init__(self, F, I, record):
        self.F, self.I, self.record = F, I, record

    def __call__(self, t, x, tau, h, steps, start=None, lag=None):
        """The arm's state after ``steps`` RK4 steps of ``h`` from ``(t, x)``.

        ``tau`` is the held torque, or with ``start`` and ``lag`` (per joint)
        the torque a drive relaxes to from ``start`` at ``t``.
        """
        out = np.empty(x.size)
        s0, s1 = (tau[0], tau[1]) if start is None else (start[0], start[1])
        l0, l1 = (0.0, 0.0) if lag is None else (lag[0], lag[1])
        if not rk4(self.F, self.I, self.record, float(t), contiguous(x),
                   float(tau[0]), float(tau[1]), float(s0), float(s1), float(l0),
                   float(l1), float(h), int(steps), out):
            raise np.linalg.LinAlgError("mass matrix is not positive definite")
        return out
