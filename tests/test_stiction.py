"""Breakaway (static) friction at the joints: stick below it, slip at Coulomb.

Against the closed-form motion of a rigid body under a constant torque and
stick-slip friction (a body at rest held by less than its breakaway level
stays at rest; beyond it, it accelerates at (tau - F_c) / J), against the
optimality conditions of the friction step solved by hand, and against the
Coulomb-only model (defaults: today's numbers).
"""

import numpy as np
import pytest

import tlfm
from tlfm import _compiled
from tlfm._dynamics import STRIBECK_RATIO, friction_torques

from conftest import EPS, assert_within, random_friction_steps, solve_rtol

#: Stiff, straight, undamped links: the rigid-body closed forms hold to
#: within the links' flexure (see `_run`).
STIFF = dict(Beq1=0.0, Beq2=0.0, zeta=0.0, EI1=400.0, EI2=100.0,
             coulomb1=0.2, stiction1=0.5, coulomb2=0.5, stiction2=1.0)


def _run(params, w0, torque, duration, dt=2e-3, substeps=40):
    """The sampled loops' arm stepped from straight, joint 1 at rate w0."""
    from tlfm.loops.stepping import ArmStepper
    arm = tlfm.plant(params, n_modes=1)
    nq = arm.model.nq
    step = ArmStepper(arm, None, dt / substeps, substeps)
    x = np.zeros(2 * nq)
    x[nq] = w0
    times = np.arange(0.0, duration, dt)
    states = [x]
    for t in times[:-1]:
        x = step(t, x, np.asarray(torque, dtype=float), arm.params)
        states.append(x)
    J = arm.model.mass_matrix(np.zeros(nq))[0, 0]    # the whole arm about joint 1
    return times, np.array(states), J, nq


def _creep(params, accel, samples, dt=2e-3, substeps=40):
    """Bound on a stuck joint's creep over ``samples``: O(h^4 omega^2 a) per
    step, omega the links' highest frequency (solved here, scipy)."""
    from scipy.linalg import eigh
    model = tlfm.TLFMModel(params, n_modes=1)
    N = model.mass_matrix(np.zeros(model.nq))
    K = model.stiffness_matrix()
    omega2 = eigh(K[2:, 2:], N[2:, 2:], eigvals_only=True).max()
    h = dt / substeps
    return samples * substeps * h ** 4 * omega2 * accel


def test_a_joint_held_below_its_breakaway_level_stays_at_rest(path):
    """Joint 1 at rest, pushed by 0.4 N m: more than its Coulomb level (0.2),
    less than its breakaway level (0.5).  It stays at rest: its rate exactly
    0 at every sample, its angle moved only by what the impulse's half-step
    correction leaves of the links' response within a step (the splitting
    of the frictionless step and the impulse), O(h^4 omega^2 a) per step
    with omega the links' highest frequency and a = tau / J the
    acceleration the friction holds back: about 1e-7 rad over the run,
    where the Coulomb level alone lets the joint turn by 0.1 rad.

    Defects: the breakaway level not applied to a joint at rest (it would
    accelerate at (0.4 - 0.2) / J), the stuck rate left at rounding level
    (then seen as moving at the next step)."""
    p = tlfm.TLFMParameters.paper().replace(**STIFF)
    times, X, J, nq = _run(p, 0.0, [0.4, 0.0], 0.5)
    assert np.all(X[:, nq:nq + 2] == 0.0)
    assert np.abs(X[:, :2]).max() < _creep(p, 0.4 / J, times.size)
    # The same push with the Coulomb level alone breaks it away.
    times, X, J, nq = _run(p.replace(stiction1=0.0), 0.0, [0.4, 0.0], 0.5)
    assert X[-1, nq] > 0.5 * (0.4 - 0.2) / J * times[-1]


@pytest.mark.parametrize("w0", [0.0, 0.3])
def test_beyond_breakaway_or_moving_the_joint_slips_at_the_coulomb_level(path, w0):
    """From rest under 0.6 N m (beyond the breakaway level 0.5), or moving
    at 0.3 rad/s under 0.4 N m (between the Coulomb and the breakaway
    levels), joint 1 accelerates at (tau - F_c1) / J from the first step:
    the closed form w0 + (tau - F_c1) t / J of a rigid body.  Joint 2 sticks
    throughout (its breakaway level exceeds what the acceleration asks of it).

    The links flex under the acceleration and ring, by a few thousandths
    of the rate change: against the closed form the bound is a hundredth;
    against an independent fine integration of the same flexible arm
    (scipy's DOP853 at rtol 1e-11, tau - F_c1 on joint 1 and joint 2 held
    by the torque that keeps its acceleration 0, solved here) it is 1e-4
    of the rate change, the first-order splitting of the holding torque,
    which varies with the links' ringing within a step (h omega_1 ~ 0.015).
    Defects: the breakaway level acting on a moving joint (it would see 0.5
    and decelerate or not move), the breakaway step charged with F_s."""
    from scipy.integrate import solve_ivp
    p = tlfm.TLFMParameters.paper().replace(**STIFF)
    tau = 0.6 if w0 == 0.0 else 0.4
    times, X, J, nq = _run(p, w0, [tau, 0.0], 0.4)
    accel = (tau - p.coulomb1) / J
    change = accel * times[-1]
    assert_within(X[:, nq], w0 + accel * times, 1e-2 * change, "joint 1 rate")
    assert_within(X[:, 0], w0 * times + 0.5 * accel * times ** 2,
                  1e-2 * change * times[-1], "joint 1 angle")
    assert np.all(X[:, nq + 1] == 0.0)
    assert np.abs(X[:, 1]).max() < _creep(p, tau / J, times.size)
    free = tlfm.TLFMModel(p.replace(coulomb1=0.0, coulomb2=0.0, stiction1=0.0,
                                    stiction2=0.0), n_modes=1)
    push = np.zeros(nq)
    push[0] = tau - p.coulomb1

    def holding(x):
        N, g = free.mass_and_forces(x)
        Ninv = np.linalg.inv(N)
        a = Ninv @ (push - g)
        hold = -a[1] / Ninv[1, 1]            # joint 2's torque: no acceleration
        return a + Ninv[:, 1] * hold, hold

    sol = solve_ivp(lambda t, x: np.r_[x[nq:], holding(x)[0]], (0, times[-1]), X[0],
                    method="DOP853", rtol=1e-11, atol=1e-13, t_eval=times)
    assert sol.success
    hold = np.array([holding(x)[1] for x in sol.y.T])
    assert np.abs(hold).max() < p.stiction2          # joint 2 does stick
    assert_within(X[:, nq], sol.y[nq], 1e-4 * change, "joint 1 rate, fine")
    # Link 2's deflection follows joint 2's creep (above): bound both links'
    # by a hundredth of link 1's, the larger.
    assert_within(X[:, 2:nq], sol.y[2:nq].T, 1e-2 * np.abs(sol.y[2:nq]).max(),
                  "deflections, fine")


@pytest.mark.parametrize("level", ["zero", "coulomb", "below"])
def test_no_stiction_keeps_the_coulomb_model_bit_for_bit(path, level):
    """The breakaway level is max(stiction, coulomb): a stiction of 0, equal
    to or below the Coulomb level gives the Coulomb-only run exactly."""
    base = tlfm.TLFMParameters.paper().replace(**{**STIFF, "stiction1": 0.0,
                                                  "stiction2": 0.0})
    stiction = {"zero": 0.0, "coulomb": 1.0, "below": 0.5}[level]
    other = base.replace(stiction1=stiction * base.coulomb1,
                         stiction2=stiction * base.coulomb2)
    _, X0, _, _ = _run(base, 1.0, [0.1, 0.0], 0.3)
    _, X1, _, _ = _run(other, 1.0, [0.1, 0.0], 0.3)
    np.testing.assert_array_equal(X0, X1)
    m0, m1 = tlfm.TLFMModel(base).matrices, tlfm.TLFMModel(other).matrices
    np.testing.assert_array_equal(m0.D_rest, m1.D_rest)
    assert not m1.has_stiction


#: Joint 1's Stribeck speed for the tests of the sliding friction's curve
#: [rad/s]: its level at 0.3 rad/s is F_c + (F_s - F_c) e^-1.
STRIBECK = dict(stribeck_speed1=0.3, stribeck_speed2=0.5)


def test_a_sliding_joint_decelerates_along_the_stribeck_curve(path):
    """Joint 1 sliding at 0.6 rad/s with no torque: a rigid body braked by
    F_k(v) = F_c + (F_s - F_c) exp(-(v / v_S)^2), J dv/dt = -F_k(v), solved
    here as one scalar equation by scipy (independent of the arm's code),
    until it stops, and stays stopped (0 torque is within any breakaway
    level).  The links flex as the braking grows: bound a hundredth of the
    rate change.  Joint 2 sticks.  Defects: the Coulomb level alone (it
    would stop later, at 0.6 J / F_c), the level of the step's end rate
    misapplied, the curve's speed in the wrong units."""
    from scipy.integrate import solve_ivp
    p = tlfm.TLFMParameters.paper().replace(**STIFF, **STRIBECK)
    w0 = 0.6
    times, X, J, nq = _run(p, w0, [0.0, 0.0], 0.8)
    fc, fs, vs = p.coulomb1, p.stiction1, p.stribeck_speed1

    def brake(t, v):
        return [-(fc + (fs - fc) * np.exp(-(v[0] / vs) ** 2)) / J]

    def stopped(t, v):
        return v[0]
    stopped.terminal = True
    sol = solve_ivp(brake, (0, times[-1]), [w0], events=stopped, rtol=1e-10,
                    atol=1e-12, dense_output=True)
    t_stop = sol.t_events[0][0]
    assert t_stop < 0.9 * w0 * J / fc                    # sooner than Coulomb alone
    moving = times < t_stop
    assert_within(X[moving, nq], sol.sol(times[moving])[0], 1e-2 * w0, "joint 1 rate")
    assert np.all(X[times > t_stop + 2e-3, nq] == 0.0)
    assert np.all(X[:, nq + 1] == 0.0)


def test_the_stribeck_curve_on_both_paths_and_in_the_continuous_law():
    """ModelMatrices.sliding_friction is the curve F_c + (F_s - F_c)
    exp(-(v / v_S)^2) (closed form here); the continuous law approaches it
    beyond a few v_s (its tanh within 1e-9) and never exceeds F_s; a
    Stribeck speed of 0 leaves the narrow peak of the default law."""
    p = tlfm.TLFMParameters.quanser_2dsfl().replace(coulomb1=0.3, stiction1=0.8,
                                                    coulomb2=0.05, stiction2=0.2,
                                                    stribeck_speed1=0.2)
    m = tlfm.TLFMModel(p, n_modes=1).matrices
    rates = np.linspace(-1.0, 1.0, 401)
    v = np.stack([rates, rates], axis=-1)
    k = m.sliding_friction(v)
    np.testing.assert_allclose(k[:, 0], 0.3 + 0.5 * np.exp(-(rates / 0.2) ** 2),
                               rtol=1e-14)
    np.testing.assert_array_equal(k[:, 1], 0.05)          # joint 2: Coulomb alone
    f = friction_torques(m, v)
    fast = np.abs(rates) > 21 * p.coulomb_speed           # tanh within 1e-18
    np.testing.assert_allclose(f[fast, 0], np.sign(rates[fast]) * k[fast, 0],
                               rtol=1e-12)
    assert np.all(np.abs(f) <= m.static_friction * (1 + 4 * EPS))
    plain = tlfm.TLFMModel(p.replace(stribeck_speed1=0.0), n_modes=1).matrices
    np.testing.assert_array_equal(f[:, 1], friction_torques(plain, v)[:, 1])


@pytest.mark.skipif(not _compiled.enabled(), reason="compiled core off")
def test_compiled_continuous_law_has_the_stribeck_curve(monkeypatch):
    p = tlfm.TLFMParameters.quanser_2dsfl().replace(coulomb1=0.3, stiction1=0.8,
                                                    coulomb2=0.05, stiction2=0.2,
                                                    stribeck_speed1=0.2,
                                                    coulomb_speed=0.02)
    model = tlfm.TLFMModel(p, n_modes=1)
    rng = np.random.default_rng(5)
    x = np.zeros((60, 2 * model.nq))
    x[:, model.nq:model.nq + 2] = rng.uniform(-0.8, 0.8, (60, 2))
    _, g_c = model.compiled_kernel().mass_and_forces(x)
    monkeypatch.setenv(_compiled.ENV_VAR, "0")
    _, g_n = model.mass_and_forces(x)
    scale = np.abs(g_n).max(axis=-1, keepdims=True)
    assert np.all(np.abs(g_c - g_n) <= 64 * EPS * scale)


@pytest.mark.skipif(not _compiled.enabled(), reason="compiled core off")
@pytest.mark.parametrize("curve", [{}, STRIBECK], ids=["two levels", "stribeck"])
def test_compiled_and_numpy_steps_agree_with_stiction(monkeypatch, curve):
    """Both paths through a stick, a breakaway and a slip (joint 1 pushed by
    a ramp through its breakaway level): the same stick/slip decisions and
    states within the rounding of the impulse's solves, bounded as in
    conftest.solve_rtol, accumulated over the steps."""
    from tlfm.loops.stepping import ArmStepper
    p = tlfm.TLFMParameters.paper().replace(**STIFF, **curve)
    arm = tlfm.plant(p, n_modes=1)
    nq = arm.model.nq
    dt, substeps = 2e-3, 40
    results = {}
    for flag in ("1", "0"):
        monkeypatch.setenv(_compiled.ENV_VAR, flag)
        step = ArmStepper(arm, None, dt / substeps, substeps)
        x = np.zeros(2 * nq)
        states = [x]
        for k in range(150):
            x = step(k * dt, x, np.array([0.01 * k, -0.002 * k]), arm.params)
            states.append(x)
        results[flag] = np.array(states)
    C, Np = results["1"], results["0"]
    np.testing.assert_array_equal(C[:, nq:nq + 2] == 0.0, Np[:, nq:nq + 2] == 0.0)
    assert (C[:, nq] == 0.0).any() and (C[:, nq] != 0.0).any()   # both regimes
    N = arm.model.mass_matrix(np.zeros(nq))
    steps = 150 * substeps
    scale = np.abs(Np).max(axis=0) + EPS
    assert_within(C, Np, 8 * steps * solve_rtol(N)[0] * scale, "compiled - numpy")


def test_impulses_with_a_holding_limit_stick_within_it():
    """Single joints (diagonal W), solved by hand: stuck while the impulse
    that stops them, v / W_ii, is within the holding limit; else slipping at
    the Coulomb limit.  Random coupled W: the returned impulses satisfy the
    law's conditions, and the all-stuck pattern wins whenever it is
    consistent."""
    from tlfm.sampling import coulomb_impulses
    W = np.diag([10.0, 100.0])
    c, s = np.array([0.01, 0.002]), np.array([0.05, 0.01])
    for v in ([0.3, 0.5], [0.6, 1.2], [-0.3, -1.2]):
        v = np.array(v)
        need = v / np.diag(W)
        expect = np.where(np.abs(need) <= s, need, c * np.sign(v))
        np.testing.assert_allclose(coulomb_impulses(W, v, c, hold=s), expect,
                                   rtol=4 * EPS)
    for W, v, c, rng in random_friction_steps(11, 200):
        s = c * rng.choice([1.0, 2.0, 5.0], size=2)
        p = coulomb_impulses(W, v, c, hold=s)
        after = v - W @ p
        stuck = np.abs(after) <= 1e-12 * (np.abs(v).max() + 1)
        tol = 1e-12 * (np.abs(s).max() + 1)
        assert np.all(np.abs(p[stuck]) <= s[stuck] + tol)
        np.testing.assert_allclose(p[~stuck], c[~stuck] * np.sign(after[~stuck]),
                                   rtol=1e-12, atol=tol)
        hold_all = np.linalg.solve(W, v)
        if np.all(np.abs(hold_all) <= s) and np.all(s > 0):
            np.testing.assert_allclose(p, hold_all, rtol=1e-10, atol=tol)
        if _compiled.enabled():
            from tlfm._compiled.sampled import coulomb_impulses as compiled
            q = compiled(W[0, 0], W[0, 1], W[1, 1], v[0], v[1], c[0], c[1], s[0], s[1])
            np.testing.assert_allclose(q[:2], p, rtol=1e-9, atol=tol)
            np.testing.assert_array_equal(q[2:], stuck)


def test_continuous_law_peaks_at_the_breakaway_level(path):
    """The regularised law of TLFMModel: 0 at rest, the breakaway level at
    the Stribeck rate 3 v_s (to within the tanh's 0.5 % of the Coulomb part),
    never above it, and the Coulomb level at high rates; the same on both
    paths (a few ulps of the friction's terms)."""
    p = tlfm.TLFMParameters.quanser_2dsfl().replace(coulomb1=0.3, stiction1=0.8,
                                                    coulomb2=0.05, stiction2=0.2)
    model = tlfm.TLFMModel(p, n_modes=1)
    m = model.matrices
    v_s = p.coulomb_speed
    rates = np.linspace(-40 * v_s, 40 * v_s, 801)
    f = friction_torques(m, np.stack([rates, rates], axis=-1))
    assert np.all(np.abs(f) <= m.static_friction * (1 + 4 * EPS))
    peak = friction_torques(m, np.array([STRIBECK_RATIO * v_s] * 2))
    np.testing.assert_allclose(peak, m.static_friction, rtol=0,
                               atol=(1 - np.tanh(STRIBECK_RATIO)) * m.friction.max()
                               + 8 * EPS)
    fast = friction_torques(m, np.array([-40 * v_s] * 2))
    np.testing.assert_allclose(fast, -m.friction, rtol=1e-12)
    nq = model.nq
    x = np.zeros((rates.size, 2 * nq))
    x[:, nq], x[:, nq + 1] = rates, -rates
    plain = tlfm.TLFMModel(p.replace(coulomb1=0.0, coulomb2=0.0, stiction1=0.0,
                                     stiction2=0.0), n_modes=1,
                           mode_shapes=model.mode_shapes)
    g = model.mass_and_forces(x)[1] - plain.mass_and_forces(x)[1]
    np.testing.assert_allclose(g[:, 0], f[:, 0], rtol=0, atol=16 * EPS * 0.8)
    np.testing.assert_allclose(g[:, 1], -f[:, 1], rtol=0, atol=16 * EPS * 0.8)


@pytest.mark.parametrize("curve", [{}, STRIBECK], ids=["peak", "stribeck speed"])
def test_rest_linearization_sees_the_stribeck_slope(curve):
    p = tlfm.TLFMParameters.quanser_2dsfl().replace(coulomb1=0.3, stiction1=0.8,
                                                    coulomb2=0.05, stiction2=0.2,
                                                    **curve)
    model = tlfm.TLFMModel(p, n_modes=1)
    nq = model.nq
    A, _ = model.rest_linearization(np.zeros(nq))
    x0, h = np.zeros(2 * nq), 1e-30
    cols = []
    for e in np.eye(2 * nq):
        x = x0 + 1j * h * e
        cols.append(np.r_[x[nq:], model.accelerations(x, np.zeros(2))].imag / h)
    np.testing.assert_allclose(A, np.array(cols).T, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("name, value", [("stiction1", -0.1), ("stiction2", np.nan),
                                         ("stiction1", np.inf)])
def test_bad_stiction_is_refused_naming_the_field(name, value):
    with pytest.raises(ValueError, match=name):
        tlfm.TLFMParameters().replace(**{name: value})
