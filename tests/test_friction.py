"""Coulomb friction at the joints and modal damping per link.

Each against something the implementation does not share: the energy
theorem, the closed-form motion of a body under Coulomb friction (stick and
slip), an eigenvalue problem solved here, and the parameters' defaults
(today's numbers, bit for bit).
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import eigh

import tlfm
from tlfm import _compiled

from conftest import random_friction_steps


@pytest.fixture(scope="module")
def rig_friction():
    return tlfm.TLFMParameters.quanser_2dsfl().replace(coulomb1=0.3, coulomb2=0.05,
                                                       coulomb_speed=0.02)


def test_defaults_keep_todays_model_bit_for_bit(paper_params):
    plain = tlfm.TLFMModel(paper_params)
    same = tlfm.TLFMModel(paper_params.replace(zeta1=paper_params.zeta,
                                               zeta2=paper_params.zeta))
    assert not plain.matrices.has_friction
    np.testing.assert_array_equal(plain.damping_matrix(), same.damping_matrix())
    np.testing.assert_array_equal(plain.matrices.D_rest, plain.matrices.D)
    assert paper_params.damping_ratios() == (paper_params.zeta, paper_params.zeta)


def test_friction_torque_is_the_smooth_coulomb_law(rig_friction, path):
    model = tlfm.TLFMModel(rig_friction, n_modes=1)
    nq = model.nq
    rates = np.array([-1.0, -0.02, 0.0, 1e-4, 0.05, 2.0])
    x = np.zeros((rates.size, 2 * nq))
    x[:, nq] = rates
    x[:, nq + 1] = -rates
    frictionless = tlfm.TLFMModel(rig_friction.replace(coulomb1=0.0, coulomb2=0.0), n_modes=1,
                                  mode_shapes=model.mode_shapes)
    g = model.mass_and_forces(x)[1] - frictionless.mass_and_forces(x)[1]
    v = rig_friction.coulomb_speed
    np.testing.assert_allclose(g[:, 0], 0.3 * np.tanh(rates / v), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(g[:, 1], -0.05 * np.tanh(rates / v), rtol=1e-12,
                               atol=1e-15)
    np.testing.assert_array_equal(g[:, 2:], 0.0)
    # One state (the simulations' path) as the batch.
    for k in range(rates.size):
        np.testing.assert_allclose(model.mass_and_forces(x[k])[1],
                                   model.mass_and_forces(x[k:k + 1])[1][0],
                                   rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(
            model.accelerations(x[k], np.array([0.1, 0.0])),
            np.linalg.solve(*_rhs(model, x[k], [0.1, 0.0])), rtol=1e-11)


def _rhs(model, x, u):
    N, g = model.mass_and_forces(x[None])
    b = np.zeros(model.nq)
    b[:2] = u
    return N[0], b - g[0]


def test_energy_balance_with_friction(rig_friction, path):
    """E(t) - E(0) = int tau . dtheta - qd' D qd - f(dtheta) . dtheta dt.

    Defects: friction with the wrong sign (it would feed energy), on the
    wrong joint, or scaled by the wrong speed."""
    arm = tlfm.plant(rig_friction.replace(Beq1=0.2, Beq2=0.05), n_modes=1)
    model = arm.model
    nq = model.nq
    D = model.damping_matrix()
    Fc, v = np.array([0.3, 0.05]), rig_friction.coulomb_speed

    def torque(t):
        return np.array([1.2 * np.sin(4 * t), 0.08 * np.cos(6 * t)])

    def rhs(t, z):
        x = z[:-2]
        qd = x[nq:]
        tau = torque(t)
        friction = Fc * np.tanh(qd[:2] / v) @ qd[:2]
        return np.r_[x[nq:], model.accelerations(x, tau),
                     tau @ qd[:2] - qd @ D @ qd - friction, friction]

    x0 = arm.state_vector(theta=(0.1, 0.5), dtheta=(0.8, -1.5))
    sol = solve_ivp(rhs, (0, 1.5), np.r_[x0, 0.0, 0.0], method="LSODA",
                    rtol=1e-10, atol=1e-12, dense_output=True)
    assert sol.success
    T = np.linspace(0, 1.5, 151)
    z = sol.sol(T)
    x, work, lost = z[:-2].T, z[-2], z[-1]
    E = model.total_energy(x[:, :nq], x[:, nq:])
    assert lost[-1] > 0.1 * E[0]            # friction matters in this run
    np.testing.assert_allclose(E - E[0], work, rtol=0, atol=1e-6 * np.abs(work).max())


def test_stick_and_slip_against_the_closed_form(path):
    """The arm spun about joint 1 with straight, stiff links and no torque:
    joint 1 slips and decelerates at coulomb1 / J (J the inertia of the whole arm
    about joint 1), while joint 2, whose friction exceeds what the
    deceleration asks of it, sticks; the arm stops after turning
    J w0^2 / (2 coulomb1).

    Defects: friction on the wrong joint, a factor on Fc or v_s, friction
    that does not hold a joint below its level."""
    v = 1e-3
    p = tlfm.TLFMParameters.paper().replace(
        Beq1=0.0, Beq2=0.0, zeta=0.0, EI1=400.0, EI2=100.0, coulomb1=0.5, coulomb2=0.5,
        coulomb_speed=v)
    model = tlfm.TLFMModel(p, n_modes=1)
    nq = model.nq
    J = model.mass_matrix(np.zeros(nq))[0, 0]      # rigid, straight, about joint 1
    w0 = 1.0
    x0 = np.zeros(2 * nq)
    x0[nq] = w0
    t_stop = J * w0 / p.coulomb1
    T = np.linspace(0, 0.9 * t_stop, 50)
    sol = solve_ivp(lambda t, x: np.r_[x[nq:], model.accelerations(x, np.zeros(2))],
                    (0, 1.2 * t_stop), x0, method="LSODA", rtol=1e-10, atol=1e-12,
                    dense_output=True)
    assert sol.success
    theta1, dtheta1, theta2 = sol.sol(T)[0], sol.sol(T)[nq], sol.sol(T)[1]
    decel = p.coulomb1 / J
    # Slip: the rate falls linearly (tanh ~ 1 while the rate exceeds 2.65 v).
    np.testing.assert_allclose(dtheta1, w0 - decel * T, rtol=0, atol=2e-3 * w0)
    np.testing.assert_allclose(theta1, w0 * T - decel * T ** 2 / 2, rtol=0,
                               atol=2e-3 * w0 * t_stop)
    # Stick: joint 2 holds (it creeps by far less than joint 1 turns).
    assert np.abs(theta2).max() < 1e-3 * theta1[-1]
    # Stopped: the angle turned, J w0^2 / (2 coulomb1), up to the creep of the
    # regularisation after the stop (rate ~ v) and the links' flexure.
    end = sol.sol(1.2 * t_stop)
    assert abs(end[nq]) < 5 * v
    assert end[0] == pytest.approx(J * w0 ** 2 / (2 * p.coulomb1), rel=5e-3)


def test_rest_linearization_sees_the_friction_slope(rig_friction):
    model = tlfm.TLFMModel(rig_friction, n_modes=1)
    nq = model.nq
    A, _ = model.rest_linearization(np.zeros(nq))
    # The complex-step Jacobian of the nonlinear right-hand side at rest.
    x0 = np.zeros(2 * nq)
    h = 1e-30
    cols = []
    for e in np.eye(2 * nq):
        x = x0 + 1j * h * e
        cols.append(np.r_[x[nq:], model.accelerations(x, np.zeros(2))].imag / h)
    np.testing.assert_allclose(A, np.array(cols).T, rtol=1e-10, atol=1e-10)
    assert model.rest_spectral_radius() > tlfm.TLFMModel(
        rig_friction.replace(coulomb1=0.0, coulomb2=0.0), n_modes=1).rest_spectral_radius()


def test_modal_damping_per_link_is_each_links_ratio(paper_params):
    """With the joints and the other link held straight, each link's modes
    have the link's own damping ratio: V' D V = diag(2 zeta_i omega) for the
    modes K V = M V diag(omega^2) (solved here, with scipy)."""
    p = paper_params.replace(zeta1=0.02, zeta2=0.07)
    model = tlfm.TLFMModel(p, n_modes=2, mode_shapes="clamped-mass")
    N = model.mass_matrix(np.zeros(model.nq))
    K, D = model.stiffness_matrix(), model.damping_matrix()
    for zeta, block in ((0.02, slice(2, 4)), (0.07, slice(4, 6))):
        w2, V = eigh(K[block, block], N[block, block])
        modal = V.T @ D[block, block] @ V
        np.testing.assert_allclose(np.diag(modal), 2 * zeta * np.sqrt(w2), rtol=1e-9)
        np.testing.assert_allclose(modal - np.diag(np.diag(modal)), 0,
                                   atol=1e-9 * np.abs(modal).max())


@pytest.mark.parametrize("name, value", [("coulomb1", -0.1), ("coulomb_speed", 0.0),
                                         ("zeta2", 1.0), ("zeta1", -0.01)])
def test_bad_friction_and_damping_fields_are_refused(name, value):
    with pytest.raises(ValueError, match=name):
        tlfm.TLFMParameters().replace(**{name: value})


@pytest.mark.skipif(not _compiled.enabled(), reason="compiled core off")
def test_compiled_model_has_the_same_friction(rig_friction, monkeypatch):
    model = tlfm.TLFMModel(rig_friction, n_modes=2, mode_shapes="clamped-mass")
    rng = np.random.default_rng(3)
    x = rng.uniform(-1, 1, (50, 2 * model.nq)) * np.r_[1, 1, 1e-3, 1e-3, 1e-3, 1e-3,
                                                        0.05, 0.05, 0.1, 0.1, 0.1, 0.1]
    N_c, g_c = model.compiled_kernel().mass_and_forces(x)
    monkeypatch.setenv(_compiled.ENV_VAR, "0")
    N_n, g_n = model.mass_and_forces(x)
    # Both sum the same terms in different orders: bound by a few ulps of the
    # largest term of each g (the friction and the stiffness terms).
    scale = np.abs(g_n).max(axis=-1, keepdims=True)
    assert np.all(np.abs(g_c - g_n) <= 64 * np.finfo(float).eps * scale)
    np.testing.assert_allclose(N_c, N_n, rtol=0, atol=64 * np.finfo(float).eps
                               * np.abs(N_n).max())


def test_per_link_damping_fields_are_floats_and_none_means_zeta():
    p = tlfm.TLFMParameters().replace(zeta1=None, zeta2=0.03)
    assert p.zeta1 == tlfm.parameters.SAME_AS_ZETA and isinstance(p.zeta1, float)
    assert p.damping_ratios() == (p.zeta, 0.03)
    assert all(isinstance(v, float) for v in p.as_dict().values())


#: The arm the spun tests turn: straight, stiff links, no viscous damping.
SPUN = tlfm.TLFMParameters.paper().replace(Beq1=0.0, Beq2=0.0, zeta=0.0, EI1=400.0,
                                            EI2=100.0)


def _spun_inertia(p):
    # The number of coordinates and the whole arm's inertia about joint 1.
    model = tlfm.TLFMModel(p, n_modes=1)
    return model.nq, model.mass_matrix(np.zeros(model.nq))[0, 0]


def _spin(p, w0, duration, dt=2e-3, substeps=40):
    # The arm spun about joint 1 at w0 and left to itself, stepped as the
    # sampled loops step it (h = 50 us: the stiff links' modes); the sample
    # times and the states.
    from tlfm.loops.stepping import ArmStepper
    arm = tlfm.plant(p, n_modes=1)
    step = ArmStepper(arm, None, dt / substeps, substeps)
    x = np.zeros(2 * arm.model.nq)
    x[arm.model.nq] = w0
    times = np.arange(0, duration, dt)
    states = [x]
    for t in times[:-1]:
        x = step(t, x, np.zeros(2), arm.params)
        states.append(x)
    return times, np.array(states)


def test_sampled_arm_sticks_and_slips_as_the_closed_form(path):
    """The spun arm of the test above, stepped as the sampled loops step it:
    RK4 of the frictionless arm, then the exact Coulomb impulse each substep.
    Joint 1 decelerates at Fc1 / J and stops after J w0^2 / (2 Fc1); once
    stopped, the joints stay stuck exactly (no regularisation creep).

    Defects: the impulse on the wrong joint or with the wrong sign, the
    half-step position correction missing (a stuck joint would creep), the
    impulse limit not scaled by the step."""
    p = SPUN.replace(coulomb1=0.5, coulomb2=0.5)
    w0 = 1.0
    nq, J = _spun_inertia(p)
    t_stop = J * w0 / p.coulomb1
    times, X = _spin(p, w0, 1.3 * t_stop)
    slipping = times < 0.95 * t_stop
    decel = p.coulomb1 / J
    # The links ring a little as joint 1 decelerates: bound by a hundredth.
    np.testing.assert_allclose(X[slipping, nq], w0 - decel * times[slipping],
                               rtol=0, atol=1e-2 * w0)
    after = times > 1.05 * t_stop
    # Stuck: the rates are zero but for the rounding of the impulse's 2 x 2
    # solve (eps times the step's rate change, ~1e-20 rad/s), where the
    # regularised law would creep at ~1e-4 rad/s.  The angles move only by
    # what the half-step correction leaves of a torque that changes within a
    # step (the links still ring): O(h^3 |d tau/dt| / J) per step, about
    # 1e-11 rad here, a thousandth of an encoder count of the rig (1.5e-5).
    assert np.abs(X[after, nq:nq + 2]).max() < 1e-12 * w0
    assert np.ptp(X[after, 0]) < 1e-8 and np.ptp(X[after, 1]) < 1e-8
    assert X[-1, 0] == pytest.approx(J * w0 ** 2 / (2 * p.coulomb1), rel=1e-2)
    assert np.abs(X[:, 1]).max() < 1e-3 * X[-1, 0]       # joint 2 held throughout


@pytest.mark.parametrize("skewed", [False, True])
def test_coulomb_impulses_minimise_the_implicit_step(skewed):
    """The impulses are the minimiser of the implicit friction step's convex
    problem, min 1/2 (u - v)' W^-1 (u - v) + sum c_i (|u_i| + a_i u_i) (a = 0
    without asymmetry): compared with scipy's direct minimisation of it, and
    with the compiled version (same patterns).

    Defects: the asymmetry applied the wrong way round (forward level
    backward), to the wrong joint, or to the slip and not to the hold."""
    from scipy.optimize import minimize
    from tlfm.sampling import coulomb_impulses
    for W, v, c, rng in random_friction_steps(7, 100):
        a = rng.uniform(-0.9, 0.9, size=2) if skewed else np.zeros(2)
        p = coulomb_impulses(W, v, c, skew=a if skewed else None)
        Wi = np.linalg.inv(W)

        def objective(u):
            return 0.5 * (u - v) @ Wi @ (u - v) + c @ (np.abs(u) + a * u)
        u = v - W @ p
        best = minimize(objective, u + 1e-3, method="Nelder-Mead",
                        options=dict(xatol=1e-12, fatol=1e-15, maxiter=4000))
        assert objective(u) <= best.fun + 1e-12
        assert np.all(p <= c * (1 + a) * (1 + 1e-12) + 1e-300)
        assert np.all(-p <= c * (1 - a) * (1 + 1e-12) + 1e-300)
        if _compiled.enabled():
            from tlfm._compiled.sampled import coulomb_impulses as compiled
            q = compiled(W[0, 0], W[0, 1], W[1, 1], v[0], v[1], c[0], c[1], -1.0, -1.0,
                         a[0], a[1])[:2]
            np.testing.assert_allclose(q, p, rtol=1e-9, atol=1e-12 * (np.abs(c).max()
                                                                      + 1))


def test_a_torque_bias_is_a_torque_on_its_joint(rig_friction, path):
    """The arm with constant joint torques b and drive torques tau moves as the
    arm without them under tau + b, at any state: g differs by -b on the
    joint rows and nowhere else.

    Defects: the bias with the wrong sign, on the wrong joint, left out of
    one path (one state, a batch, the compiled kernel)."""
    bias = np.array([0.2, -0.05])
    plain = tlfm.TLFMModel(rig_friction, n_modes=2, mode_shapes="clamped-mass")
    biased = tlfm.TLFMModel(rig_friction.replace(torque_bias1=0.2, torque_bias2=-0.05),
                            n_modes=2, mode_shapes="clamped-mass")
    rng = np.random.default_rng(3)
    x = rng.normal(size=(6, 2 * plain.nq)) * 0.2
    tau = rng.normal(size=(6, 2))
    g = biased.mass_and_forces(x)[1] - plain.mass_and_forces(x)[1]
    np.testing.assert_allclose(g[:, :2], -np.broadcast_to(bias, (6, 2)), rtol=1e-12)
    np.testing.assert_allclose(g[:, 2:], 0.0, atol=1e-12)
    np.testing.assert_allclose(biased.accelerations(x, tau), plain.accelerations(x, tau + bias),
                               rtol=1e-11, atol=1e-12)
    for k in range(x.shape[0]):                 # the one-state path
        np.testing.assert_allclose(biased.accelerations(x[k], tau[k]),
                                   plain.accelerations(x[k], tau[k] + bias),
                                   rtol=1e-11, atol=1e-12)
        np.testing.assert_allclose(biased.mass_and_forces(x[k])[1][:2],
                                   plain.mass_and_forces(x[k])[1][:2] - bias, rtol=1e-12)


def _slides_to_a_stop(p, w0, resisted):
    # The arm spun about joint 1 at w0 (_spin) decelerates at resisted / J,
    # stops after J w0^2 / (2 resisted), then stays stuck exactly: the
    # closed form of a body slipping against a constant friction.
    nq, J = _spun_inertia(p)
    t_stop = J * abs(w0) / resisted
    times, X = _spin(p, w0, 1.3 * t_stop)
    slipping = times < 0.95 * t_stop
    np.testing.assert_allclose(X[slipping, nq], w0 - np.sign(w0) * resisted / J * times[slipping],
                               rtol=0, atol=1e-2 * abs(w0))
    after = times > 1.05 * t_stop
    assert np.abs(X[after, nq]).max() < 1e-12
    assert X[-1, 0] == pytest.approx(np.sign(w0) * J * w0 ** 2 / (2 * resisted), rel=1e-2)


@pytest.mark.parametrize("w0", [1.0, -1.0])
def test_a_torque_bias_makes_the_friction_differ_between_directions(path, w0):
    """The spun arm of `test_sampled_arm_sticks_and_slips_as_the_closed_form`
    with a constant torque b on joint 1: spun in the sense of b it slips
    against Fc - b, the other way against Fc + b (decelerating at
    (Fc -+ b) / J), and it stops after J w0^2 / (2 (Fc -+ b)); stopped, the
    friction holds b (b < Fc) and the joint stays stuck.

    Defects: the bias left out of the sampled loops' arm, or with the wrong
    sign (the two directions would swap), or beyond the friction's hold."""
    Fc, b = 1.0, 0.3
    p = SPUN.replace(coulomb1=Fc, coulomb2=1.0, torque_bias1=b)
    _slides_to_a_stop(p, w0, resisted=Fc - np.sign(w0) * b)


@pytest.mark.parametrize("rate", [1.2, 0.8, -0.8, -1.2])
def test_an_asymmetric_hold_holds_more_one_way(rate):
    """One joint (W diagonal) whose stopping impulse |v| / W is 0.8 or 1.2
    times its limit: with an asymmetry of 0.5 it holds within 1.5 times the
    limit forward and 0.5 times it backward, so it sticks when moving
    forward and slips backward against half its level.  Closed form, both
    the numpy and the compiled solver.

    Defects: the asymmetry's sign swapped, or the hold kept symmetric."""
    from tlfm.sampling import coulomb_impulses
    W = np.diag([2.0, 5.0])
    c = np.array([0.5, 0.0])
    v = np.array([rate * c[0] * W[0, 0], 0.3])
    a = np.array([0.5, 0.0])
    if rate > 0:
        expect = [v[0] / W[0, 0], 0.0]                    # stuck: the whole impulse
    else:
        expect = [-(1 - a[0]) * c[0], 0.0]                # slips at half the level
    np.testing.assert_allclose(coulomb_impulses(W, v, c, skew=a), expect, rtol=1e-12)
    if _compiled.enabled():
        from tlfm._compiled.sampled import coulomb_impulses as compiled
        p0, p1, stuck0, _ = compiled(W[0, 0], 0.0, W[1, 1], v[0], v[1], c[0], c[1], -1.0,
                                     -1.0, a[0], a[1])
        np.testing.assert_allclose([p0, p1], expect, rtol=1e-12)
        assert stuck0 == (rate > 0)


def test_friction_skew_scales_the_smooth_law_by_direction(rig_friction, path):
    """The continuous model's friction with asymmetries s: f (1 + s tanh(v /
    v_s)), so 1 + s times the Coulomb level well forward, 1 - s times it well
    backward, and the symmetric law's slope at rest (the linearisation's
    D_rest unchanged).

    Defects: the asymmetry on the wrong joint or direction, left out of the
    compiled kernel, or changing the law at rest."""
    skewed = rig_friction.replace(coulomb_skew1=0.4, coulomb_skew2=-0.25)
    model = tlfm.TLFMModel(skewed, n_modes=1)
    plain = tlfm.TLFMModel(rig_friction, n_modes=1, mode_shapes=model.mode_shapes)
    frictionless = tlfm.TLFMModel(rig_friction.replace(coulomb1=0.0, coulomb2=0.0), n_modes=1,
                                  mode_shapes=model.mode_shapes)
    nq = model.nq
    rates = np.array([-2.0, -0.02, 0.0, 1e-4, 0.05, 2.0])
    x = np.zeros((rates.size, 2 * nq))
    x[:, nq] = rates
    x[:, nq + 1] = rates
    f = model.mass_and_forces(x)[1] - frictionless.mass_and_forces(x)[1]
    sign = np.tanh(rates / skewed.coulomb_speed)
    np.testing.assert_allclose(f[:, 0], 0.3 * sign * (1 + 0.4 * sign), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(f[:, 1], 0.05 * sign * (1 - 0.25 * sign), rtol=1e-12,
                               atol=1e-15)
    # Well beyond v_s, the directions' levels.
    np.testing.assert_allclose(f[[0, -1], 0], [-0.3 * 0.6, 0.3 * 1.4], rtol=1e-12)
    np.testing.assert_allclose(f[[0, -1], 1], [-0.05 * 1.25, 0.05 * 0.75], rtol=1e-12)
    np.testing.assert_array_equal(model.matrices.D_rest, plain.matrices.D_rest)
    for k in range(rates.size):                   # the one-state path as the batch
        np.testing.assert_allclose(model.mass_and_forces(x[k])[1],
                                   model.mass_and_forces(x[k:k + 1])[1][0],
                                   rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("w0", [1.0, -1.0])
def test_a_skewed_friction_slides_against_its_direction_s_level(path, w0):
    """The spun arm with an asymmetry s on joint 1: spun forward it slips
    against Fc (1 + s), backward against Fc (1 - s), and it stops after
    J w0^2 / (2 Fc (1 +- s)), then stays stuck (no torque left to hold).

    Defects: the asymmetry left out of the sampled loops' arm (numpy or
    compiled), or applied the wrong way round."""
    Fc, s = 1.0, 0.3
    p = SPUN.replace(coulomb1=Fc, coulomb2=1.0, coulomb_skew1=s)
    _slides_to_a_stop(p, w0, resisted=Fc * (1 + np.sign(w0) * s))
