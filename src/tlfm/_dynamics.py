r"""The assumed-modes model's constant arrays and its evaluation of N and h.

`assemble` builds, once per model, the constant matrices of the
decomposition :math:`N(q) = N_0 + \sum_m f_m(q) N_m` and of the Coriolis
vector derived in `tlfm.model`; `evaluate_one` and `evaluate_batch`
evaluate :math:`N` and :math:`h` from them for one state (Python floats:
fastest for an integrator calling with one state) and for a batch (arrays),
with the scalar algebra written once (`tlfm._algebra.weights_and_rates`, which
the compiled core compiles too).  `TLFMModel`
wraps them; `ModelMatrices` is what a compiled evaluator needs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._algebra import weights_and_rates
from ._linalg import generalized_eigh
from .modes import mode_shapes as _link_shapes

__all__ = ["ModelMatrices", "assemble", "evaluate_one", "evaluate_batch",
           "weights_and_rates", "tip_bodies", "default_shapes", "friction_torques"]


@dataclass(frozen=True, eq=False)
class ModelMatrices:
    r"""The constant arrays of one model (read-only).

    ``Nm_flat`` stacks the weighted mass matrices :math:`N_m` (flattened)
    and :math:`N_0` last; ``W`` maps a coordinate or velocity vector to the
    scalars of the algebra; ``RL`` the rows :math:`h` combines;
    ``H_rows``/``G_rows``/``rhs_rows`` give :math:`h`, :math:`g = h + Kq +
    D\dot q` and :math:`bu - g` as one product with the coefficients of
    `evaluate_one`; ``tip_rows`` map q to the tip deflections
    :math:`w_i(L_i)`, ``tip_angle_rows`` to the angles of eq (2);
    ``alpha2_row`` gives link 2's frame angle; ``delta1``/``delta2`` index
    each link's modal coordinates; ``friction`` holds the joints' Coulomb
    friction torques, ``static_friction`` their breakaway levels and
    ``coulomb_speed`` the regularisation (`friction_torques`), ``D_rest`` the damping of the arm at rest (``D``
    with the friction's slope at zero rate on the joints).

    Parameters
    ----------
    nq : int
        Number of coordinates.
    delta1, delta2 : tuple of int
        Indices of link 1's and link 2's modal coordinates in q.
    Nm_flat : ndarray, shape (7, nq * nq)
        The six weighted mass matrices and :math:`N_0`, flattened.
    W : ndarray, shape (nq, 7 + 2 nq)
        Maps q (or qd) to the scalars and products of the algebra.
    RL : ndarray, shape (7, nq)
        The rows that :math:`h` combines.
    K, D : ndarray, shape (nq, nq)
        Stiffness and damping of eq (3).
    KD : ndarray, shape (2 nq, nq)
        ``[K; D]``: ``x @ KD = K q + D qd``.
    b : ndarray, shape (nq, 2)
        Input matrix.
    H_rows, G_rows, rhs_rows : ndarray
        Rows giving :math:`h`, :math:`g` and :math:`bu - g` as one product.
    tip_rows, tip_angle_rows : ndarray, shape (2, nq)
        Map q to the tip deflections and to the angles of eq (2).
    alpha2_row : ndarray, shape (nq,)
        Map q to link 2's frame angle :math:`\alpha_2`.
    friction : ndarray, shape (2,)
        Coulomb friction torques :math:`F_{c,1}, F_{c,2}` [N m].
    coulomb_speed : float
        Their regularisation rate :math:`v_s` [rad/s].
    D_rest : ndarray, shape (nq, nq)
        ``D`` plus the friction's slope at zero rate on the joints
        (:math:`F_{c,i}/v_s` without stiction): the damping of the
        linearisation at rest.
    static_friction : ndarray, shape (2,)
        The breakaway (static) friction levels :math:`F_{s,i} =
        \max(\text{stiction}_i, F_{c,i})` [N m].
    stribeck_speeds : ndarray, shape (2,)
        The joints' Stribeck speeds :math:`v_{S,i}` [rad/s] (0: the sliding
        friction is at the Coulomb level as soon as the joint moves;
        `sliding_friction`).
    friction_skew : ndarray, shape (2,)
        The asymmetries :math:`s_i` of the joints' friction (``coulomb_skew1``,
        ``coulomb_skew2``): the friction is :math:`1 + s_i` times its law in
        the sense of the joint's angle, :math:`1 - s_i` times it the other way.
    torque_bias : ndarray, shape (2,)
        The constant torques on the joints :math:`\tau_{b,i}` [N m]
        (``torque_bias1``, ``torque_bias2``): :math:`g` of eq (3) carries
        :math:`-\tau_b` on the joint rows.

    Examples
    --------
    >>> from tlfm import TLFMModel
    >>> m = TLFMModel().matrices
    >>> m.nq, m.K.shape, m.delta1, m.delta2
    (6, (6, 6), (2, 3), (4, 5))
    """

    nq: int
    delta1: tuple
    delta2: tuple
    Nm_flat: np.ndarray
    W: np.ndarray
    RL: np.ndarray
    K: np.ndarray
    D: np.ndarray
    KD: np.ndarray
    b: np.ndarray
    H_rows: np.ndarray
    G_rows: np.ndarray
    rhs_rows: np.ndarray
    tip_rows: np.ndarray
    tip_angle_rows: np.ndarray
    alpha2_row: np.ndarray
    friction: np.ndarray
    coulomb_speed: float
    D_rest: np.ndarray
    static_friction: np.ndarray
    stribeck_speeds: np.ndarray
    friction_skew: np.ndarray
    torque_bias: np.ndarray

    @property
    def has_torque_bias(self):
        """Whether a joint carries a constant torque (else none is added)."""
        return bool(self.torque_bias.any())

    @property
    def has_friction(self):
        """Whether a joint has friction (else none is evaluated)."""
        return bool(self.static_friction.any())

    @property
    def stribeck_speed(self):
        """The rate of the Stribeck peak [rad/s] (`friction_torques`)."""
        return STRIBECK_RATIO * self.coulomb_speed

    @property
    def has_stiction(self):
        """Whether a joint's breakaway level exceeds its Coulomb level."""
        return bool((self.static_friction > self.friction).any())

    def sliding_friction(self, rate):
        r"""The friction level a joint slides against at ``rate`` [N m].

        .. math:: F_{k,i}(\dot\theta_i) = F_{c,i} + (F_{s,i} - F_{c,i})\,
                  e^{-(\dot\theta_i / v_{S,i})^2},

        the Stribeck curve from the breakaway level at rest to the Coulomb
        level, :math:`F_{c,i}` for a joint of Stribeck speed 0.

        Parameters
        ----------
        rate : ndarray, shape (..., 2)
            The joint rates [rad/s].

        Returns
        -------
        ndarray, shape (..., 2)

        Examples
        --------
        >>> import numpy as np, tlfm
        >>> p = tlfm.TLFMParameters.quanser_2dsfl().replace(
        ...     coulomb1=0.3, stiction1=0.8, stribeck_speed1=0.2)
        >>> m = tlfm.TLFMModel(p).matrices
        >>> m.sliding_friction(np.array([0.0, 0.0])).tolist()    # at rest
        [0.8, 0.0]
        >>> round(float(m.sliding_friction(np.array([0.2, 0.0]))[0]), 4)
        0.4839
        """
        wide = self.stribeck_speeds > 0
        if not (wide.any() and self.has_stiction):
            return np.broadcast_to(self.friction, np.shape(rate)).copy()
        speed = np.where(wide, self.stribeck_speeds, 1.0)
        fall = np.where(wide, np.exp(-(np.asarray(rate) / speed) ** 2), 0.0)
        return self.friction + (self.static_friction - self.friction) * fall


def tip_bodies(params):
    r"""Rigid bodies carried at each link's tip, for clamped-mass shapes.

    Link 1 carries hub 2 (with the body ``Jt1`` fixed to link 1's tip), link 2
    and the payload with joint 2 locked straight (so drive 2's rotor ``Jr2``,
    which turns at the joint rate, does not move); link 2 carries the payload.

    Parameters
    ----------
    params : TLFMParameters
        The arm.

    Returns
    -------
    tuple of two (mass, first_moment, inertia) tuples
        Mass [kg], first moment about the tip along the link axis [kg m] and
        rotary inertia about the tip [kg m^2].

    Examples
    --------
    >>> from tlfm import TLFMParameters
    >>> from tlfm.model import tip_bodies
    >>> link1, link2 = tip_bodies(TLFMParameters.paper())
    >>> link2                     # the payload: 0.145 kg, no rotary inertia
    (0.145, 0.0, 0.0)
    >>> round(link1[0], 4)        # link 2 and payload (hub 2 is massless)
    0.1985
    """
    p = params
    mass1 = p.mh2 + p.m2 + p.Mp
    moment1 = p.m2 * p.L2 / 2 + p.Mp * p.L2
    inertia1 = (p.Jh2 + p.Jt1 + p.m2 * p.L2 ** 2 / 3 + p.Mp * p.L2 ** 2
                + p.Jp)
    return (mass1, moment1, inertia1), (p.Mp, 0.0, p.Jp)


def default_shapes(params, n_modes, kind):
    """The assumed-mode basis of a kind: clamped-free, or clamped with tip bodies."""
    if kind == "clamped-free":
        return (_link_shapes(n_modes), _link_shapes(n_modes))
    shapes = []
    for (mass, moment, inertia), m, L in zip(
            tip_bodies(params), (params.m1, params.m2), (params.L1, params.L2)):
        shapes.append(_link_shapes(n_modes, mass / m, moment / (m * L),
                                   inertia / (m * L ** 2)))
    return tuple(shapes)


def _sym(u, v):
    # The mass-matrix contribution of a kinetic-energy term (u.qd)(v.qd).
    return np.outer(u, v) + np.outer(v, u)


def _modal_damping(mass, stiffness, zeta):
    # D with V^T D V = diag(2 zeta omega) for the modes K V = M V diag(omega^2),
    # V^T M V = I:  D = M V diag(2 zeta omega) V^T M.
    w2, v = generalized_eigh(stiffness, mass)
    mv = mass @ v
    return (mv * (2.0 * zeta * np.sqrt(np.clip(w2, 0.0, None)))) @ mv.T


# Rows of R paired by each weighted matrix N_m = R^T Pi_m R, in the order of
# the weights f = (P1, P2, c S_y e1, c, -s S_y, s e1).  A pair (i, i) is the
# energy term f r_i^2 / 2, a pair (i, k) the term f r_i r_k, with
# r = R qd = (th1d, alpha2d, a_y . qd, g_y . qd).
_PAIRS = ((0, 0), (1, 1), (0, 1), (3, 2), (1, 2), (0, 3))


def assemble(params, shapes):
    """The constant arrays of a model of ``params`` in the basis ``shapes``."""
    p = params
    n = shapes[0].n_modes
    nq = 2 + 2 * n
    s1, s2 = (s.integrals for s in shapes)
    d1, d2 = slice(2, 2 + n), slice(2 + n, nq)

    # Dimensional link integrals (rho uniform): M = m int phi phi,
    # v = m L int xi phi, c = m int phi, K = EI/L^3 int phi'' phi''.
    M1 = p.m1 * s1.mass
    v1 = p.m1 * p.L1 * s1.first_moment
    K1 = p.EI1 / p.L1 ** 3 * s1.stiffness
    M2 = p.m2 * s2.mass
    v2 = p.m2 * p.L2 * s2.first_moment
    c2 = p.m2 * s2.mean
    K2 = p.EI2 / p.L2 ** 3 * s2.stiffness
    phi1_tip, slope1_tip = s1.tip_value, s1.tip_slope / p.L1
    phi2_tip, slope2_tip = s2.tip_value, s2.tip_slope / p.L2

    # Everything beyond link 1 moves, as a point at link 1's tip, with the
    # tip velocity a: fold hub 2, link 2 and payload masses into link 1.
    m_tip1 = p.mh2 + p.m2 + p.Mp
    inertia1 = p.Jh1 + p.m1 * p.L1 ** 2 / 3 + m_tip1 * p.L1 ** 2
    Mbar1 = M1 + m_tip1 * np.outer(phi1_tip, phi1_tip)
    vbar1 = v1 + m_tip1 * p.L1 * phi1_tip
    # Link 2 and payload as one flexible body in frame 2.
    inertia2 = p.m2 * p.L2 ** 2 / 3 + p.Mp * p.L2 ** 2
    Mbar2 = M2 + p.Mp * np.outer(phi2_tip, phi2_tip)
    vbar2 = v2 + p.Mp * p.L2 * phi2_tip
    cbar2 = c2 + p.Mp * phi2_tip
    moment_x2 = p.m2 * p.L2 / 2 + p.Mp * p.L2

    def row(theta=(0.0, 0.0), delta1=None, delta2=None):
        r = np.zeros(nq)
        r[:2] = theta
        if delta1 is not None:
            r[d1] = delta1
        if delta2 is not None:
            r[d2] = delta2
        return r

    e0 = row(theta=(1.0, 0.0))
    j_alpha = row(theta=(1.0, 1.0), delta1=slope1_tip)   # d(alpha2)/dq
    tip1 = row(delta1=phi1_tip)                           # d(e1)/dq
    moment_y = row(delta2=cbar2)                          # d(S_y)/dq
    gamma = row(theta=(0.0, 1.0), delta1=slope1_tip)      # d(gamma)/dq
    slope2 = row(delta2=slope2_tip)
    a_y = p.L1 * e0 + tip1         # y-velocity of link 1's tip, frame 1
    g_y = moment_x2 * j_alpha + moment_y

    E1 = np.zeros((n, nq))
    E1[:, d1] = np.eye(n)
    E2 = np.zeros((n, nq))
    E2[:, d2] = np.eye(n)
    Q1, Q2 = E1.T @ Mbar1 @ E1, E2.T @ Mbar2 @ E2

    rot2 = p.Jh2 + p.Jp + inertia2
    N0 = (inertia1 * np.outer(e0, e0) + Q1 + _sym(e0, E1.T @ vbar1)
          + rot2 * np.outer(j_alpha, j_alpha) + Q2
          + _sym(j_alpha, E2.T @ vbar2)
          + p.Jp * (_sym(j_alpha, slope2) + np.outer(slope2, slope2)))
    # A drive at link 1's tip: the housing Jt1 turns with link 1's tip
    # frame, beta1 = theta1 + w1'(L1); the rotor Jr2 at the joint rate.
    j_beta = row(theta=(1.0, 0.0), delta1=slope1_tip)
    e_theta2 = row(theta=(0.0, 1.0))
    N0 = (N0 + p.Jt1 * np.outer(j_beta, j_beta)
          + p.Jr2 * np.outer(e_theta2, e_theta2))

    # Weighted matrices N_m = R^T Pi_m R on the rows R = (e0, j_alpha,
    # a_y, g_y): Pi_m pairs two rows, see _PAIRS.  N0 is appended with
    # weight 1.
    R = np.array([e0, j_alpha, a_y, g_y])
    Pi = np.zeros((len(_PAIRS), 4, 4))
    for m, (i, k) in enumerate(_PAIRS):
        Pi[m, i, k] = Pi[m, k, i] = 1.0
    Nm = np.einsum("ai,mab,bj->mij", R, Pi, R)
    Nm_flat = np.vstack([Nm.reshape(-1, nq * nq), N0.reshape(1, -1)])
    # x L^T = (e1, S_y, gamma) and their rates, x R^T = r, x Q = Q x.
    L = np.array([tip1, moment_y, gamma])
    W = np.hstack([L.T, R.T, Q1, Q2])
    # Rows that h is a combination of: R, then the L rows.
    RL = np.vstack([R, L])

    K = np.zeros((nq, nq))
    K[d1, d1], K[d2, d2] = K1, K2
    # Modal damping on the inertia each link's modes see with everything
    # else held at the straight configuration, N(0).
    f_straight, _ = weights_and_rates(0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0,
                                      (0.0,) * 4, 0.0, 0.0, 0.0, 0.0, 1.0)
    N_straight = (np.array(f_straight) @ Nm_flat).reshape(nq, nq)
    D = np.zeros((nq, nq))
    D[0, 0], D[1, 1] = p.Beq1, p.Beq2
    zeta1, zeta2 = p.damping_ratios()
    D[d1, d1] = _modal_damping(N_straight[d1, d1], K1, zeta1)
    D[d2, d2] = _modal_damping(N_straight[d2, d2], K2, zeta2)
    friction = np.array([p.coulomb1, p.coulomb2])
    static = np.maximum(np.array([p.stiction1, p.stiction2]), friction)
    D_rest = D.copy()
    D_rest[0, 0] += p.coulomb1 / p.coulomb_speed
    D_rest[1, 1] += p.coulomb2 / p.coulomb_speed
    stribeck = np.array([p.stribeck_speed1, p.stribeck_speed2])
    if (static > friction).any():      # the Stribeck term's slope at rest
        slope = (static - friction) * np.where(
            stribeck > 0, 1.0, _STRIBECK_SLOPE / STRIBECK_RATIO) / p.coulomb_speed
        D_rest[0, 0] += slope[0]
        D_rest[1, 1] += slope[1]
    KD = np.vstack([K, D])         # x @ KD = K q + D qd
    b = np.zeros((nq, 2))
    b[0, 0] = b[1, 1] = 1.0
    # One-state products (see `evaluate_one`): h = c @ H, g = [c, x] @ G and
    # b u - g = [c, x, u] @ (-G; b^T).
    H_rows = np.vstack([RL, np.eye(nq)])
    G_rows = np.vstack([H_rows, KD])
    tip_rows = np.array([tip1, row(delta2=phi2_tip)])
    matrices = ModelMatrices(
        nq=nq, delta1=tuple(range(2, 2 + n)), delta2=tuple(range(2 + n, nq)),
        Nm_flat=Nm_flat, W=W, RL=RL, K=K, D=D, KD=KD, b=b, H_rows=H_rows,
        G_rows=G_rows, rhs_rows=np.vstack([-G_rows, b.T]), tip_rows=tip_rows,
        tip_angle_rows=tip_rows / np.array([[p.L1], [p.L2]]),
        alpha2_row=j_alpha,                 # alpha2 = j_alpha . q
        friction=friction, coulomb_speed=float(p.coulomb_speed), D_rest=D_rest,
        static_friction=static, stribeck_speeds=stribeck,
        friction_skew=np.array([p.coulomb_skew1, p.coulomb_skew2]),
        torque_bias=np.array([p.torque_bias1, p.torque_bias2]))
    for value in vars(matrices).values():
        if isinstance(value, np.ndarray):
            value.setflags(write=False)
    return matrices


#: The Stribeck peak's rate of `friction_torques`, in units of
#: ``coulomb_speed``: the friction reaches its breakaway level at
#: :math:`3 v_s`, where the tanh is within 0.5 % of 1.
STRIBECK_RATIO = 3.0

#: The slope at zero of :math:`u\,e^{(1 - u^2)/2}`: :math:`e^{1/2}`.
_STRIBECK_SLOPE = math.exp(0.5)


def friction_torques(m, dtheta):
    r"""The joints' friction torques at joint rates ``dtheta``.

    .. math:: f_i = F_{c,i} \tanh(\dot\theta_i / v_s)
              + (F_{s,i} - F_{c,i})\, u_i\, e^{(1 - u_i^2)/2}, \qquad
              u_i = \frac{\dot\theta_i}{3 v_s},

    a smooth Coulomb law (it passes zero with slope :math:`F_{c,i}/v_s` and
    is within 1 % of :math:`\pm F_{c,i}` beyond :math:`2.65\,v_s`) with a
    Stribeck peak: the second term, present only where the breakaway level
    :math:`F_{s,i}` (``static_friction``) exceeds :math:`F_{c,i}`, peaks at
    :math:`F_{s,i} - F_{c,i}` at :math:`|\dot\theta_i| = 3 v_s`
    (`STRIBECK_RATIO`) and fades within a few :math:`v_s` beyond it.  A
    joint held below :math:`F_{s,i}` creeps at less than :math:`3 v_s`; one
    driven beyond it breaks away and slips against :math:`F_{c,i}`: the
    regularised image of the sampled loops' exact stick-slip law
    (`tlfm.sampling.coulomb_impulses`).  A joint with a Stribeck speed
    :math:`v_{S,i} > 0` (``stribeck_speeds``) has instead the second term

    .. math:: (F_{s,i} - F_{c,i}) \tanh(\dot\theta_i / v_s)\,
              e^{-(\dot\theta_i / v_{S,i})^2},

    the Stribeck curve of `ModelMatrices.sliding_friction` beyond a few
    :math:`v_s`.  A joint with an asymmetry :math:`s_i` (``friction_skew``)
    has :math:`f_i\,(1 + s_i \tanh(\dot\theta_i / v_s))`: its levels
    :math:`1 \pm s_i` times themselves in the two directions, and the same
    slope at rest.  It adds to :math:`g` of eq (3) on the joint rows.  Real or
    complex rates (complex-step derivatives), any leading dimensions.

    Parameters
    ----------
    m : ModelMatrices
    dtheta : ndarray, shape (..., 2)

    Returns
    -------
    ndarray, shape (..., 2)
    """
    smooth_sign = np.tanh(dtheta / m.coulomb_speed)
    f = m.friction * smooth_sign
    if m.has_stiction:
        u = dtheta / m.stribeck_speed
        f = f + (m.static_friction - m.friction) * u * np.exp(0.5 * (1.0 - u * u))
        wide = m.stribeck_speeds > 0
        if wide.any():
            f = np.where(wide, smooth_sign * m.sliding_friction(dtheta), f)
    if m.friction_skew.any():
        f = f * (1.0 + m.friction_skew * smooth_sign)
    return f


def evaluate_one(m, x):
    """One state: N, and the coefficients c of h = c @ H_rows, as Python
    floats (with ``x`` as a list), so that g and the right-hand side of
    eq (3) follow in one product each."""
    nq = m.nq
    yq, yqd = (x.reshape(2, nq) @ m.W).tolist()      # rows q, qd
    xl = x.tolist()
    e1, s_y, gamma = yq[0], yq[1], yq[2]
    de1, ds_y, dgamma = yqd[0], yqd[1], yqd[2]
    # P_i = delta_i^T Mbar_i delta_i and half its rate, from the Q x columns
    # (Q1 and Q2 act on the delta_1 and delta_2 entries only).
    P1 = P2 = half_dP1 = half_dP2 = 0.0
    for j in m.delta1:
        P1 += xl[j] * yq[7 + j]
        half_dP1 += xl[j] * yqd[7 + j]
    for j in m.delta2:
        P2 += xl[j] * yq[7 + nq + j]
        half_dP2 += xl[j] * yqd[7 + nq + j]
    f, coeff = weights_and_rates(
        e1, s_y, math.cos(gamma), math.sin(gamma), de1, ds_y, dgamma,
        yqd[3:7], P1, P2, half_dP1, half_dP2, 1.0)
    N = (np.array(f) @ m.Nm_flat).reshape(nq, nq)
    # The Q-part of h, -r0^2 Q1 q - r1^2 Q2 q, entry by entry.
    hq = [0.0] * nq
    for j in m.delta1:
        hq[j] = coeff[7] * yq[7 + j]
    for j in m.delta2:
        hq[j] = coeff[8] * yq[7 + nq + j]
    return N, [*coeff[:7], *hq], xl

def evaluate_batch(m, x):
    """N(q) and h(q, qd) at a batch of states ``x`` (..., 2 nq)."""
    # Work with the batch as the last axis ("columns"), so that every
    # scalar of the algebra is a contiguous row and the mass matrices
    # come out laid out for `_linalg.solve_spd`.
    nq, lead = m.nq, x.shape[:-1]
    xT = np.ascontiguousarray(x.reshape(-1, 2 * nq).T)    # (2 nq, B)
    qT = xT[:nq]
    Yq, Yqd = m.W.T @ qT, m.W.T @ xT[nq:]         # (k, B)
    Q1q, Q2q = Yq[7:7 + nq], Yq[7 + nq:]
    r = Yqd[3:7]
    f, coeff = weights_and_rates(
        Yq[0], Yq[1], np.cos(Yq[2]), np.sin(Yq[2]), Yqd[0], Yqd[1], Yqd[2],
        r, (Q1q * qT).sum(0), (Q2q * qT).sum(0), (Yqd[7:7 + nq] * qT).sum(0),
        (Yqd[7 + nq:] * qT).sum(0), np.ones(xT.shape[1]))
    N_T = m.Nm_flat.T @ np.array(f)                   # (nq nq, B)
    h_T = m.RL.T @ np.array(coeff[:7]) + coeff[7] * Q1q + coeff[8] * Q2q
    N = np.moveaxis(N_T.reshape(nq, nq, -1), -1, 0).reshape(lead + (nq, nq))
    return N, h_T.T.reshape(lead + (nq,))
