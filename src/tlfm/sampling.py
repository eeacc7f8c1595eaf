r"""Continuous systems seen by a digital controller: zero-order hold sampling.

python-control refuses to interconnect continuous-time and discrete-time
systems.  `sampled` turns a continuous `control.NonlinearIOSystem` into a
discrete-time one with the same signal names: the inputs are held constant
over each sample (zero-order hold) and the state is integrated accurately
across it, so the discrete system's states at :math:`t_k = k\,\Delta t` are
the continuous system's.  With it the continuous arm can be interconnected
with discrete-time estimators and controllers and simulated with
`control.input_output_response`, as a lab runs it.

Choosing ``substeps`` for ``method="rk4"``
------------------------------------------
The classical Runge-Kutta method is stable for a real eigenvalue
:math:`\lambda` of the Jacobian when :math:`h|\lambda| \le 2.785`, with
:math:`h = \Delta t / \text{substeps}`.  Table 2's joint damping makes the
arm stiff: with free joints its linearisation has a real eigenvalue near
:math:`-1.8\times10^4\ \mathrm{s^{-1}}` (an overdamped motion of joint 2
against link 1's tip slope, on a very small inertia), so at 1 kHz at least
7 substeps are needed; `rk4_substeps` picks the smallest count that keeps
:math:`h|\lambda|` under a margin (8 for the paper's arm at 1 kHz).  The
oscillatory modes (up to about 360 rad/s) are then integrated with a
local error of order :math:`(h\omega)^5 \approx 10^{-8}` per substep.

The joints' friction in a fixed-step integration
------------------------------------------------
A joint held by less than its friction level sticks; the regularised law
of `tlfm.TLFMModel` lets it creep instead, and a small regularisation
speed makes it too stiff for a fixed step.  The sampled loops therefore
integrate the stick-slip law exactly, as rigid-body simulators do: each
RK4 step integrates the arm without friction (`tlfm.TLFMModel.frictionless`),
then `coulomb_projection` applies the friction's impulse over the step,
implicitly (the friction of the step's end rate):

.. math::

    \dot q^{+} = \dot q^{*} - N^{-1} b\, p, \qquad
    q^{+} = q^{*} - \tfrac{h}{2} N^{-1} b\, p,

with :math:`p` the joint impulses of `coulomb_impulses`.  A joint that is
moving at the start of the step (:math:`\dot\theta_i \ne 0`) sees its
Coulomb level: it slips with :math:`p_i = h F_{c,i}
\operatorname{sign}(\dot\theta^{+}_i)`, or ends the step at rest if an
impulse :math:`|p_i| \le h F_{c,i}` can stop it.  A joint at rest at the
start of the step (:math:`\dot\theta_i = 0` exactly) sees its breakaway
level :math:`F_{s,i} = \max(\text{stiction}_i, F_{c,i})`: it stays at rest
while the impulse that holds it is within :math:`h F_{s,i}`, and else
breaks away and slips against :math:`h F_{c,i}` from that step on.  A
joint with a Stribeck speed (``stribeck_speed1``, ``stribeck_speed2``)
slides instead against the level of its rate at the step's start,
:math:`F_{k,i}(\dot\theta_i)` of
`tlfm.model.ModelMatrices.sliding_friction`, which falls from
:math:`F_{s,i}` at rest to :math:`F_{c,i}`.  A joint with an asymmetry
:math:`a_i` (``coulomb_skew1``, ``coulomb_skew2``) has each of these levels
:math:`1 + a_i` times itself forward and :math:`1 - a_i` times itself
backward.  A joint that ends a step
stuck gets its rate set to exactly 0, so that the next step sees it at rest.  With no stiction (:math:`F_{s,i} = F_{c,i}`)
the problem is the convex one of `coulomb_impulses` with one solution.
The half step on the positions treats the impulse as a constant force over
the step: a stuck joint then does not move at all (the RK4 step's creep is
undone exactly for a constant torque), and a slipping joint decelerates
by :math:`F_{c,i}` as the closed form has it.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import control as ct
from control import NonlinearIOSystem, StateSpace
from scipy.integrate import solve_ivp

from ._validation import check_choice, check_positive_int, check_real

__all__ = ["sampled", "SampledSystem", "rk4", "rk4_substeps", "SAMPLING_METHODS",
           "coulomb_impulses", "coulomb_projection"]

SAMPLING_METHODS = ("rk4", "solve_ivp")

#: Largest :math:`h|\lambda|` accepted by `rk4_substeps`; RK4's stability
#: interval on the negative real axis ends at 2.785.
RK4_STABILITY_MARGIN = 2.5


def rk4_substeps(dt, spectral_radius, margin=RK4_STABILITY_MARGIN):
    r"""Fewest RK4 substeps per sample that keep a fast mode stable.

    Parameters
    ----------
    dt : float
        Sample time [s].
    spectral_radius : float
        Largest :math:`|\lambda|` of the system's Jacobian [1/s].
    margin : float, default 2.5
        Largest accepted :math:`h|\lambda|` (RK4 is stable up to 2.785 on
        the negative real axis).

    Returns
    -------
    int
        :math:`\lceil \Delta t\,\rho / \text{margin} \rceil`, at least 1.

    Raises
    ------
    ValueError
        If an argument is not positive (``spectral_radius`` may be 0).

    Examples
    --------
    >>> from tlfm.sampling import rk4_substeps
    >>> rk4_substeps(1e-3, 1.76e4)
    8
    """
    dt = check_real("dt", dt, positive=True)
    rho = check_real("spectral_radius", spectral_radius, nonnegative=True)
    margin = check_real("margin", margin, positive=True, upper=2.785,
                        upper_inclusive=True)
    return max(1, math.ceil(dt * rho / margin))


_RK4_WEIGHTS = np.array([1.0, 2.0, 2.0, 1.0]) / 6.0


def rk4(f, t, x, u, params, h, steps, after_step=None):
    """``steps`` classical Runge-Kutta steps of size ``h`` with ``u`` held.

    Parameters
    ----------
    f : callable
        ``f(t, x, u, params)``, the right-hand side.
    t : float
        Start time [s].
    x : ndarray, shape (n,)
        Start state (not modified).
    u, params : object
        The held input and the parameters, passed to ``f`` unchanged.
    h : float
        Step [s].
    steps : int
        Number of steps (0 returns ``x``).
    after_step : callable, optional
        ``after_step(x, before) -> x`` applied after each step, with
        ``before`` the state at the step's start (the joints' friction
        impulse, `coulomb_projection`).

    Returns
    -------
    ndarray
        The state at ``t + steps * h``.

    Examples
    --------
    >>> import numpy as np
    >>> from tlfm.sampling import rk4
    >>> x = rk4(lambda t, x, u, p: -x, 0.0, np.array([1.0]), None, None, 0.1, 10)
    >>> bool(abs(x[0] - np.exp(-1.0)) < 1e-6)
    True
    """
    half = 0.5 * h
    weights = h * _RK4_WEIGHTS
    k = np.empty((4, x.size))
    for i in range(steps):
        ti = t + i * h
        k[0] = f(ti, x, u, params)
        k[1] = f(ti + half, x + half * k[0], u, params)
        k[2] = f(ti + half, x + half * k[1], u, params)
        k[3] = f(ti + h, x + h * k[2], u, params)
        before, x = x, x + weights @ k
        if after_step is not None:
            x = after_step(x, before)
    return x


#: The joint states a step may end in: stuck (0), slipping forward (1) or
#: backward (-1), for both joints.
_PATTERNS = tuple(itertools.product((0, 1, -1), repeat=2))


def coulomb_impulses(W, rate, limit, hold=None, skew=None):
    r"""The joints' friction impulses of one step: the implicit friction law.

    Finds :math:`p` with :math:`\dot\theta^{+} = \dot\theta^{*} - W p`
    and, per joint, :math:`p_i = c_i \operatorname{sign}(\dot\theta^{+}_i)`
    if :math:`\dot\theta^{+}_i \neq 0`, else :math:`|p_i| \le s_i`, with
    :math:`s_i` the holding limit (``hold``, the Coulomb limit :math:`c_i`
    by default).  With :math:`s = c` this is the optimality condition of

    .. math:: \min_v \tfrac12 (v - \dot\theta^{*})^\top W^{-1}
              (v - \dot\theta^{*}) + \sum_i c_i |v_i|,

    a strictly convex problem with one solution, found by trying the nine
    stick/slip patterns of the two joints (the consistent one; at a
    pattern's boundary, where rounding can make none exactly consistent,
    the least inconsistent).  With a holding limit above :math:`c_i` (a
    joint at rest, held by its breakaway friction) a joint may be
    consistent both stuck and slipping; the patterns are tried with the
    stuck ones first, so a joint sticks whenever the impulse that holds it
    is within :math:`s_i`.  A joint with an asymmetry :math:`a_i`
    (``skew``) has its limits :math:`1 + a_i` times themselves for a
    positive impulse (the joint moving, or pushed at rest, forward) and
    :math:`1 - a_i` times them for a negative one: :math:`p_i = c_i (1 +
    a_i)` slipping forward, :math:`-c_i (1 - a_i)` backward, and
    :math:`-s_i (1 - a_i) \le p_i \le s_i (1 + a_i)` stuck (the penalty
    :math:`c_i |v_i|` of the convex problem becomes :math:`c_i (|v_i| + a_i
    v_i)`, still convex).

    Parameters
    ----------
    W : ndarray, shape (2, 2)
        The joints' block of :math:`N^{-1}` (symmetric positive definite).
    rate : ndarray, shape (2,)
        The joint rates :math:`\dot\theta^{*}` before the impulse [rad/s].
    limit : ndarray, shape (2,)
        :math:`c_i = h F_{c,i}` [N m s], >= 0 (0: no friction on that joint):
        the level a sliding joint is braked by (its Stribeck curve's at the
        step's start rate, `coulomb_projection`).
    hold : ndarray, shape (2,), optional
        :math:`s_i \ge c_i` [N m s]: the largest impulse that holds a joint
        at rest (:math:`h F_{s,i}` for a joint at rest at the step's start);
        default ``limit``.
    skew : ndarray, shape (2,), optional
        The asymmetries :math:`a_i \in [-1, 1]` (``coulomb_skew1``,
        ``coulomb_skew2``); default 0.

    Returns
    -------
    ndarray, shape (2,)
        The impulses :math:`p` [N m s].

    Examples
    --------
    A joint whose impulse can stop it sticks; one that cannot slips:

    >>> import numpy as np
    >>> from tlfm.sampling import coulomb_impulses
    >>> W = np.diag([10.0, 100.0])
    >>> p = coulomb_impulses(W, np.array([0.5, 0.5]), np.array([0.1, 0.001]))
    >>> p.tolist()                  # joint 1 stopped, joint 2 slips on
    [0.05, 0.001]
    >>> (np.array([0.5, 0.5]) - W @ p).tolist()
    [0.0, 0.4]

    Joint 2 at rest, held by a breakaway level 10 times its Coulomb level:

    >>> coulomb_impulses(W, np.array([0.5, 0.5]), np.array([0.1, 0.001]),
    ...                  hold=np.array([0.1, 0.01])).tolist()
    [0.05, 0.005]

    Joint 2 slipping forward against 1.5 times its level:

    >>> coulomb_impulses(W, np.array([0.5, 0.5]), np.array([0.1, 0.001]),
    ...                  skew=np.array([0.0, 0.5])).tolist()
    [0.05, 0.0015]
    """
    hold = limit if hold is None else hold
    return _impulses(W, rate, limit, hold, np.zeros(2) if skew is None else skew)[0]


def _impulses(W, rate, limit, hold, skew):
    # coulomb_impulses, and the pattern found (0: the joint is stuck).
    best, best_pattern, best_violation = np.zeros(2), (1, 1), math.inf
    forward, backward = 1.0 + skew, 1.0 - skew
    for pattern in _PATTERNS:
        if any(s == 0 and c == 0.0 for s, c in zip(pattern, hold)):
            continue                       # a joint without friction cannot stick
        stuck = [i for i in range(2) if pattern[i] == 0]
        p = np.array([limit[i] * (forward[i] if pattern[i] > 0 else -backward[i])
                      if pattern[i] else 0.0 for i in range(2)])
        if stuck:
            free = [i for i in range(2) if pattern[i] != 0]
            rhs = rate[stuck] - W[np.ix_(stuck, free)] @ p[free]
            p[stuck] = np.linalg.solve(W[np.ix_(stuck, stuck)], rhs)
        after = rate - W @ p
        # How far the pattern is from consistent, as an impulse: a stuck
        # impulse beyond its limit, or a slipping joint ending against its
        # assumed direction (by the impulse that would stop it).
        violation = 0.0
        for i in range(2):
            if pattern[i] == 0:
                violation = max(violation, p[i] - hold[i] * forward[i],
                                -p[i] - hold[i] * backward[i])
            elif hold[i] > 0.0:
                violation = max(violation, -pattern[i] * after[i] / W[i, i])
        if violation <= 0.0:
            return p, pattern
        if violation < best_violation:
            best, best_pattern, best_violation = p, pattern, violation
    return best, best_pattern


def coulomb_projection(model, x, h, before=None):
    r"""The arm's state after the joints' friction impulse over a step ``h``.

    See the module notes: ``x`` is the state an RK4 step of the
    frictionless arm reached; the friction of ``model`` (``coulomb1``,
    ``coulomb2``, and ``stiction1``, ``stiction2`` for a joint at rest at the
    step's start, each times :math:`1 \pm` ``coulomb_skew1``, ``coulomb_skew2``
    by direction) acts on it as the impulse `coulomb_impulses` gives, and a
    joint that ends the step stuck is left with a rate of exactly 0.

    Parameters
    ----------
    model : TLFMModel
        The arm, with its friction.
    x : ndarray, shape (2 nq,)
        The state at the end of the step, before the impulse.
    h : float
        The step [s].
    before : ndarray, shape (2 nq,), optional
        The state at the step's start: a joint whose rate is exactly 0 there
        is held by its breakaway level, a moving one slides against the
        level of its rate there (`tlfm.model.ModelMatrices.sliding_friction`).
        Default: every joint moving (the Coulomb levels alone).

    Returns
    -------
    ndarray, shape (2 nq,)
        A new array; ``x`` itself if no joint has friction.

    Examples
    --------
    Joint 1 turning slowly, with friction enough to stop it within the step:

    >>> import numpy as np, tlfm
    >>> from tlfm.sampling import coulomb_projection
    >>> model = tlfm.TLFMModel(tlfm.TLFMParameters.quanser_2dsfl().replace(
    ...     coulomb1=1.0))
    >>> x = np.zeros(12); x[6] = 1e-4
    >>> after = coulomb_projection(model, x, 1e-3)
    >>> float(abs(after[6])) < 1e-15                    # stuck
    True
    """
    m = model.matrices
    if not m.has_friction:
        return x
    nq = model.nq
    if before is None:
        limit = h * m.friction
    else:
        # The level each joint slides against at the step's start rate.
        limit = h * m.sliding_friction(before[nq:nq + 2])
    hold = limit
    if before is not None and m.has_stiction:
        hold = np.where(before[nq:nq + 2] == 0.0, h * m.static_friction, limit)
    N = model.mass_matrix(x[:nq])
    Z = np.linalg.solve(N, model.input_matrix())      # N^-1 b, (nq, 2)
    p, pattern = _impulses(Z[:2], x[nq:nq + 2], limit, hold, m.friction_skew)
    dv = Z @ p
    out = x.copy()
    out[:nq] -= 0.5 * h * dv
    out[nq:] -= dv
    for i in range(2):
        if pattern[i] == 0:
            out[nq + i] = 0.0                          # stuck: at rest exactly
    return out


class SampledSystem(NonlinearIOSystem):
    """A continuous system under zero-order hold, as a discrete-time system.

    Create it with `sampled`, which checks the arguments and documents the
    update.

    Parameters
    ----------
    system : control.NonlinearIOSystem
        The continuous system.
    dt : float
        Sample time [s].
    substeps : int
        RK4 steps per sample (``method="rk4"``).
    method : {"rk4", "solve_ivp"}
        Fixed-step RK4 or `scipy.integrate.solve_ivp` over each sample.
    solve_ivp_method : str
        The `scipy.integrate.solve_ivp` method (``method="solve_ivp"``).
    rtol, atol : float
        Tolerances of ``method="solve_ivp"``.
    name : str
        System name.

    Attributes
    ----------
    system : control.NonlinearIOSystem
        The continuous system.
    substeps : int
        RK4 steps per sample (``method="rk4"``).
    method : str
        ``"rk4"`` or ``"solve_ivp"``.

    Examples
    --------
    >>> import tlfm
    >>> arm = tlfm.sampled(tlfm.plant(), 1e-3, substeps=8)
    >>> arm.system.dt, arm.dt, arm.substeps
    (0, 0.001, 8)
    """

    def __init__(self, system, dt, substeps, method, solve_ivp_method, rtol,
                 atol, name):
        self.system = system
        self.substeps, self.method = substeps, method
        self._solve_ivp_method, self._rtol, self._atol = solve_ivp_method, rtol, atol
        self._f = system.updfcn
        self._g = system.outfcn
        self._h = dt / substeps
        static = system.nstates == 0
        if static:
            update = None
        elif method == "rk4":
            update = self._rk4
        else:
            update = self._solve
        super().__init__(
            update, self._output, inputs=list(system.input_labels),
            outputs=list(system.output_labels),
            states=None if static else list(system.state_labels),
            params=dict(system.params), dt=dt, name=name)

    def _rk4(self, t, x, u, params):
        try:
            with np.errstate(over="ignore", invalid="ignore"):
                x = rk4(self._f, t, x, u, params, self._h, self.substeps)
            finite = np.isfinite(x).all()
        except (np.linalg.LinAlgError, FloatingPointError):
            # A diverging state ends up where the model cannot be evaluated.
            finite = False
        if not finite:
            raise RuntimeError(
                f"{self.name}: RK4 integration diverged over the sample "
                f"starting at t={t:g} (substeps={self.substeps}); the system "
                "is too stiff for this step, increase substeps")
        return x

    def _solve(self, t, x, u, params):
        f = self._f
        sol = solve_ivp(lambda s, xs: f(s, xs, u, params), (t, t + self.dt), x,
                        method=self._solve_ivp_method, rtol=self._rtol,
                        atol=self._atol)
        if not sol.success:
            raise RuntimeError(f"{self.name}: integration over the sample "
                               f"starting at t={t:g} failed: {sol.message}")
        return sol.y[:, -1]

    def _output(self, t, x, u, params):
        if self._g is None:
            return x
        return self._g(t, x, u, params)


def sampled(sys, dt, substeps=10, method="rk4", *, solve_ivp_method="RK45",
            rtol=1e-8, atol=1e-10, name=None):
    r"""A continuous system under zero-order hold, as a discrete-time system.

    The inputs are held over each sample and the state is integrated across
    it:

    .. math::

        x_{k+1} = x_k + \int_{t_k}^{t_k + \Delta t}
        f\big(t, x(t), u_k\big)\,dt, \qquad y_k = g(t_k, x_k, u_k).

    A static system (no states) keeps its output function and gets the
    timebase ``dt``, so that, e.g., a controller or a trajectory block can
    be interconnected with sampled blocks.

    Parameters
    ----------
    sys : control.NonlinearIOSystem or control.StateSpace
        A continuous-time (``dt=0``) or timebase-free (``dt=None``) system.
    dt : float
        Sample time [s].
    substeps : int, default 10
        Classical RK4 steps per sample (``method="rk4"``).  Stiff systems
        need enough of them for stability, see `rk4_substeps` and the module
        notes (the paper's arm at 1 kHz needs at least 7).
    method : {"rk4", "solve_ivp"}, default "rk4"
        Fixed-step RK4 (fast, deterministic cost) or
        `scipy.integrate.solve_ivp` restarted at every sample (adaptive,
        tolerance-controlled).
    solve_ivp_method : str, default "RK45"
        The `scipy.integrate.solve_ivp` method (``method="solve_ivp"``).
    rtol, atol : float, default 1e-8, 1e-10
        Tolerances of ``method="solve_ivp"``.
    name : str, optional
        Default: the system's name with python-control's sampled-system
        suffix (``"tlfm$sampled"``).

    Returns
    -------
    SampledSystem
        A discrete-time `control.NonlinearIOSystem` with ``dt`` set and the
        same inputs, outputs, states and parameters as ``sys``.  Its update
        raises RuntimeError if the integration fails or diverges.

    Raises
    ------
    ValueError
        If ``sys`` is already discrete-time, or an argument is invalid.
    TypeError
        If ``sys`` is not a python-control nonlinear or state-space system.

    See Also
    --------
    plant : The continuous arm.
    output_feedback_loop : A sampled-data loop of the arm, sensors, filter and law.

    Examples
    --------
    >>> import control as ct, numpy as np, tlfm
    >>> arm = tlfm.sampled(tlfm.plant(), dt=1e-3, substeps=8)
    >>> arm.dt, arm.input_labels[:2]
    (0.001, ['tau[0]', 'tau[1]'])
    >>> T = np.arange(0, 0.05, 1e-3)
    >>> U = np.zeros((4, T.size)); U[0] = 0.1
    >>> resp = ct.input_output_response(arm, T, U)
    >>> resp.states.shape
    (12, 50)
    """
    if isinstance(sys, StateSpace):
        sys = ct.nlsys(sys)
    if not isinstance(sys, NonlinearIOSystem):
        raise TypeError("sys must be a control.NonlinearIOSystem or "
                        f"control.StateSpace, got {type(sys).__name__}")
    if sys.isdtime(strict=True):
        raise ValueError(f"sys must be continuous-time (dt=0 or None), got "
                         f"dt={sys.dt!r}")
    dt = check_real("dt", dt, positive=True)
    substeps = check_positive_int("substeps", substeps)
    check_choice("method", method, SAMPLING_METHODS)
    rtol = check_real("rtol", rtol, positive=True)
    atol = check_real("atol", atol, positive=True)
    if not isinstance(solve_ivp_method, str):
        raise TypeError(f"solve_ivp_method must be a string, got {solve_ivp_method!r}")
    if name is None:
        name = (ct.config.defaults["iosys.sampled_system_name_prefix"] + sys.name
                + ct.config.defaults["iosys.sampled_system_name_suffix"])
    elif not isinstance(name, str):
        raise TypeError(f"name must be a string, got {name!r}")
    return SampledSystem(sys, dt, substeps, method, solve_ivp_method, rtol,
                         atol, name)
