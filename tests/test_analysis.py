"""Linear analysis against independent computations: python-control's own
functions, finite elements of the arm written here, constrained (zero)
dynamics, Lyapunov identities and the nonlinear simulation."""

import numpy as np
import pytest
import scipy.linalg as sla
import control as ct

import tlfm
from tlfm.analysis import natural_frequencies


@pytest.fixture(scope="module")
def arm():
    return tlfm.plant()


def _rel(a, b):
    return np.linalg.norm(a - b) / np.linalg.norm(b)


def assert_same_roots(actual, expected, rtol, atol=0.0):
    """The two sets of (complex) roots agree, matched nearest first."""
    actual, expected = list(np.asarray(actual)), np.asarray(expected)
    assert len(actual) == len(expected)
    for root in expected[np.argsort(-np.abs(expected))]:
        k = int(np.argmin(np.abs(np.asarray(actual) - root)))
        assert abs(actual[k] - root) <= atol + rtol * abs(root), (actual[k], root)
        actual.pop(k)


# ----------------------------------------------------------------------
# Finite elements of the straight arm (Hermite cubic beam elements), an
# independent model of the links: no assumed modes, no modal integrals.
# ----------------------------------------------------------------------
def _beam_element(EI, rho, h):
    k = EI / h ** 3 * np.array([[12, 6 * h, -12, 6 * h],
                                [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                                [-12, -6 * h, 12, -6 * h],
                                [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    m = rho * h / 420 * np.array([[156, 22 * h, 54, -13 * h],
                                  [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                                  [54, 13 * h, 156, -22 * h],
                                  [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
    return k, m


def _assemble(K, M, elements, dofs, EI, rho, h):
    k, m = _beam_element(EI, rho, h)
    for e in range(elements):
        idx = [*dofs[e], *dofs[e + 1]]
        K[np.ix_(idx, idx)] += k
        M[np.ix_(idx, idx)] += m


def straight_arm_fem(p, hubs, elements=30):
    """(K, M, D) of the arm lying straight, DOFs (w, w') per node.

    Joint 1 is a pin (free: hub inertia Jh1 on the root slope, damper Beq1)
    or a clamp.  Joint 2 is a hinge with its own slope on link 2's side
    (hub 2 inertia Jh2 on it, damper Beq2 on the relative slope) or rigid.
    """
    nodes = elements + 1
    link1 = [(2 * i, 2 * i + 1) for i in range(nodes)]
    joint_w, left = link1[-1]
    n = 2 * nodes
    right = left
    if hubs == "free":
        right, n = n, n + 1
    link2 = [(joint_w, right)] + [(n + 2 * j, n + 2 * j + 1) for j in range(elements)]
    n += 2 * elements
    K, M, D = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    _assemble(K, M, elements, link1, p.EI1, p.m1 / p.L1, p.L1 / elements)
    _assemble(K, M, elements, link2, p.EI2, p.m2 / p.L2, p.L2 / elements)
    M[joint_w, joint_w] += p.mh2
    M[right, right] += p.Jh2
    tip_w, tip_slope = link2[-1]
    M[tip_w, tip_w] += p.Mp
    M[tip_slope, tip_slope] += p.Jp
    if hubs == "free":
        M[1, 1] += p.Jh1
        D[1, 1] += p.Beq1
        D[np.ix_([left, right], [left, right])] += p.Beq2 * np.array([[1, -1], [-1, 1]])
        keep = np.arange(1, n)
    else:
        keep = np.arange(2, n)
    sub = np.ix_(keep, keep)
    return K[sub], M[sub], D[sub]


def fem_frequencies(p, hubs):
    K, M, _ = straight_arm_fem(p, hubs)
    w2 = sla.eigh(K, M, eigvals_only=True)
    if hubs == "free":
        w2 = w2[2:]                       # the two rigid-body modes
    return np.sqrt(w2) / (2 * np.pi)


# ----------------------------------------------------------------------
# Operating points
# ----------------------------------------------------------------------
# At the origin with no disturbance the operating point is the zero vector,
# where MINPACK's hybrid method (python-control's default) cannot meet its
# step test, relative to the root's norm: it steps to NaN with scipy >= 1.17.
# So the search is held against a disturbed origin; the undisturbed one is
# closed-form (`test_operating_point_at_rest_is_the_origin`).
@pytest.mark.parametrize("theta, tau_d", [((0.0, 0.0), (0.2, -0.1)),
                                          ((0.3, 0.5), (0.1, -0.05)),
                                          ((-2.0, 2.5), (-0.4, 0.3))])
def test_operating_point_matches_find_operating_point(arm, theta, tau_d):
    op = tlfm.operating_point(arm, theta=theta, tau_d=tau_d)
    # python-control's search: theta held through the outputs, velocities
    # at zero, disturbance fixed; deflections and torques free, accelerations
    # required to vanish.
    guess = arm.state_vector(theta=np.add(theta, 0.1), delta=[1e-3] * 4)
    y0 = np.zeros(arm.noutputs)
    y0[:2] = theta
    found = ct.find_operating_point(
        arm, guess, np.r_[0.3, -0.2, tau_d], y0, input_indices=[2, 3],
        output_indices=[0, 1], state_indices=list(range(6, 12)),
        deriv_indices=list(range(6, 12)), return_result=True)
    assert found.result.success
    np.testing.assert_allclose(op.states, found.states, atol=1e-10)
    np.testing.assert_allclose(op.inputs, found.inputs, atol=1e-10)
    # Holding torque cancels the disturbance; the links stay straight.
    np.testing.assert_array_equal(op.inputs[:2], -np.asarray(tau_d))
    np.testing.assert_array_equal(op.states[2:], 0.0)
    np.testing.assert_allclose(arm.dynamics(0.0, op.states, op.inputs), 0.0, atol=1e-12)
    np.testing.assert_allclose(op.outputs, arm.output(0.0, op.states, op.inputs))


def test_operating_point_at_rest_is_the_origin(arm):
    # A planar arm without gravity, straight links, no torque: every state
    # and input 0, and the dynamics vanish there exactly.
    op = tlfm.operating_point(arm)
    np.testing.assert_array_equal(op.states, 0.0)
    np.testing.assert_array_equal(op.inputs, 0.0)
    np.testing.assert_array_equal(arm.dynamics(0.0, op.states, op.inputs), 0.0)


def test_operating_point_rejects_bad_arguments(arm):
    with pytest.raises(ValueError, match="theta"):
        tlfm.operating_point(arm, theta=(0.0, np.nan))
    with pytest.raises(ValueError, match="tau_d"):
        tlfm.operating_point(arm, tau_d=(1.0, 2.0, 3.0))
    with pytest.raises(TypeError, match="plant"):
        tlfm.operating_point(tlfm.TLFMModel())


# ----------------------------------------------------------------------
# Linearisation
# ----------------------------------------------------------------------
def test_equilibrium_jacobian_is_exact(arm):
    op = tlfm.operating_point(arm, theta=(0.3, 0.5), tau_d=(0.1, -0.05))
    exact = tlfm.linearize(arm, op)
    complex_step = tlfm.linearize(arm, op, method="complex-step")
    model = arm.model
    N = model.mass_matrix(op.states[:6])
    np.testing.assert_allclose(exact.A[6:, :6], -np.linalg.solve(N, model.stiffness_matrix()))
    np.testing.assert_allclose(exact.A[6:, 6:], -np.linalg.solve(N, model.damping_matrix()))
    np.testing.assert_array_equal(exact.A[:6], np.hstack([np.zeros((6, 6)), np.eye(6)]))
    np.testing.assert_allclose(exact.B[6:, :2], np.linalg.solve(N, model.input_matrix()))
    np.testing.assert_array_equal(exact.B[:, :2], exact.B[:, 2:])
    # The complex step through the full nonlinear right-hand side agrees to
    # rounding.
    assert _rel(complex_step.A, exact.A) < 1e-12
    assert _rel(complex_step.B, exact.B) < 1e-12


@pytest.mark.parametrize("at_rest", [True, False])
def test_linearize_equals_control_linearize(arm, at_rest):
    if at_rest:
        x, u = tlfm.operating_point(arm, theta=(0.3, 0.5), tau_d=(0.1, -0.05))
    else:
        x = arm.state_vector(theta=(0.3, 0.5), delta=[1e-3, -2e-4, 5e-4, 1e-4],
                             dtheta=(1.0, -2.0), ddelta=[0.01, 0.02, -0.01, 0.03])
        u = np.array([0.2, -0.1, 0.0, 0.05])
    ours = tlfm.linearize(arm, (x, u))
    # control.linearize takes one-sided differences: its error is its own
    # truncation error, proportional to eps (3e-5 relative at its default
    # eps = 1e-6).  At eps = 1e-8 it agrees with the exact Jacobian within
    # 1e-6, and its error keeps shrinking tenfold per decade of eps.
    errors = []
    for eps in (1e-6, 1e-7, 1e-8):
        ref = ct.linearize(arm, x, u, eps=eps)
        errors.append([_rel(ref.A, ours.A), _rel(ref.C, ours.C)])
        assert _rel(ref.B, ours.B) < 1e-6
    errors = np.array(errors)
    assert np.all(errors[-1] < 1e-6)
    np.testing.assert_allclose(errors[0] / errors[1], 10, rtol=0.05)
    assert ours.A.shape == (12, 12) and np.all(ours.D == 0)


def test_off_equilibrium_jacobian_matches_central_differences(arm):
    rng = np.random.default_rng(1)
    model = arm.model
    x = np.r_[rng.uniform(-2, 2, 2), rng.uniform(-2e-3, 2e-3, 4),
              rng.uniform(-3, 3, 2), rng.uniform(-0.05, 0.05, 4)]
    u = np.array([0.3, -0.2, 0.05, 0.0])
    lin = tlfm.linearize(arm, (x, u))
    scale = np.r_[np.ones(2), np.full(4, 1e-3), np.ones(2), np.full(4, 1e-2)]
    h = 1e-5 * scale
    columns = []
    for j in range(12):
        e = np.zeros(12)
        e[j] = h[j]
        qdd = [model.forward_dynamics((x + s * e)[:6], (x + s * e)[6:], u[:2], u[2:])
               for s in (1, -1)]
        columns.append((qdd[0] - qdd[1]) / (2 * h[j]))
    central = np.column_stack(columns)
    assert _rel(lin.A[6:], central) < 1e-7
    # The end-effector rows of C against a complex step of the kinematics.
    step = 1e-20
    C_tip = np.column_stack([
        model.tip_position(x[:6] + 1j * step * np.eye(6)[j])[1].imag / step
        for j in range(6)])
    np.testing.assert_allclose(lin.C[-2:, :6], C_tip, rtol=1e-12, atol=1e-15)
    with pytest.raises(ValueError, match="equilibrium"):
        tlfm.linearize(arm, (x, u), method="equilibrium")


def test_linearize_names_and_selection(arm):
    op = tlfm.operating_point(arm, theta=(0.1, 0.2))
    lin = tlfm.linearize(arm, op, outputs=["theta", "y_tip[1]"], inputs="tau")
    assert lin.state_labels == arm.state_labels
    assert lin.input_labels == ["tau[0]", "tau[1]"]
    assert lin.output_labels == ["theta[0]", "theta[1]", "y_tip[1]"]
    full = tlfm.linearize(arm, op)
    np.testing.assert_array_equal(lin.C, full.C[[0, 1, 13]])
    np.testing.assert_array_equal(lin.B, full.B[:, :2])
    assert full.name == "tlfm$linearized"
    # Parameter overrides as in control.linearize: a heavier payload.
    heavy = tlfm.linearize(arm, op, params={"Mp": 0.3})
    other = tlfm.linearize(tlfm.plant(arm.model.params.replace(Mp=0.3)), op)
    np.testing.assert_allclose(heavy.A, other.A, rtol=1e-12, atol=1e-9)
    assert _rel(heavy.A, full.A) > 0.01
    with pytest.raises(ValueError, match="output 'y_tipp'"):
        tlfm.linearize(arm, op, outputs="y_tipp")
    with pytest.raises(ValueError, match="method"):
        tlfm.linearize(arm, op, method="forward")
    with pytest.raises(ValueError, match="op.states"):
        tlfm.linearize(arm, (np.zeros(5), np.zeros(4)))
    with pytest.raises(TypeError, match="op"):
        tlfm.linearize(arm, 3.0)


def test_linearize_along_a_trajectory(arm):
    T = np.linspace(0, 0.2, 41)
    U = np.zeros((4, T.size))
    U[0], U[1], U[3] = 0.5, -0.2 * np.sin(20 * T), 0.05
    resp = ct.input_output_response(arm, T, U, solve_ivp_method="LSODA")
    ltv = tlfm.linearize_along(arm, resp)
    assert ltv.A.shape == (41, 12, 12) and ltv.B.shape == (41, 12, 4)
    assert ltv.C.shape == (41, 16, 12)
    for k in (0, 17, 40):
        ref = tlfm.linearize(arm, (resp.states[:, k], resp.inputs[:, k]))
        assert _rel(ltv.A[k], ref.A) < 1e-12
        np.testing.assert_allclose(ltv.B[k], ref.B, rtol=1e-10)
        np.testing.assert_allclose(ltv.C[k], ref.C, rtol=1e-10, atol=1e-15)
        np.testing.assert_array_equal(ltv.system(k).A, ltv.A[k])
    # Moving, the arm's Jacobian is not the equilibrium one.
    rest = tlfm.linearize(arm, tlfm.operating_point(arm, resp.states[:2, -1]))
    assert _rel(ltv.A[-1], rest.A) > 1e-4


def test_linearize_along_a_closed_loop(arm):
    # The fused loop names the plant states as the plant does; python-control's
    # interconnect prefixes them with the plant's name.  Both are found, and
    # tau comes from the controller's outputs.
    scenario = tlfm.paper_scenario()
    T = np.linspace(0, 0.02, 5)
    k = 3
    for fused in (True, False):
        loop = scenario.closed_loop(fused=fused)
        resp = ct.input_output_response(loop, T, 0.0, scenario.initial_state,
                                        solve_ivp_method="LSODA")
        ltv = tlfm.linearize_along(arm, resp)
        labels = list(resp.output_labels)
        u = np.r_[resp.outputs[labels.index("tau[0]"), k],
                  resp.outputs[labels.index("tau[1]"), k], 0, 0]
        ref = tlfm.linearize(arm, (resp.states[:12, k], u))
        assert _rel(ltv.A[k], ref.A) < 1e-12
    with pytest.raises(ValueError, match="tau"):
        tlfm.linearize_along(arm, ct.input_output_response(
            ct.ss(-np.eye(12), np.zeros((12, 1)), np.eye(12), 0,
                  states=arm.state_labels), T, 0.0))


# ----------------------------------------------------------------------
# Modal analysis
# ----------------------------------------------------------------------
@pytest.mark.parametrize("hubs", ["clamped", "free"])
def test_theta2_zero_frequencies_match_finite_elements(loaded_params, hubs):
    expected = fem_frequencies(loaded_params, hubs)[:4]
    # With link bases that carry the tip bodies, the assumed-modes model
    # converges to the finite elements; 4 modes per link agree within 1e-4.
    modes = tlfm.modal_analysis(loaded_params, 0.0, n_modes=4, hubs=hubs,
                                mode_shapes="clamped-mass")
    np.testing.assert_allclose(modes.undamped_frequency[:4], expected, rtol=1e-4)
    # Clamped-free bases (the paper's) are admissible but miss the joint
    # loads: Rayleigh-Ritz bounds them from above, decreasing with n_modes.
    previous = np.inf
    for n_modes in (2, 4, 8):
        f = natural_frequencies(tlfm.TLFMModel(loaded_params, n_modes=n_modes), 0.0, hubs)
        assert np.all(f[:4] >= expected * (1 - 1e-7))
        assert np.all(f[:4] <= previous)
        previous = f[:4]
    np.testing.assert_allclose(previous[:2], expected[:2], rtol=0.02)


def test_damped_free_modes_match_finite_elements_with_joint_dampers(paper_params):
    # Without structural damping the model's damping is the joint dampers
    # only, which the finite elements carry the same way.
    p = paper_params.replace(zeta=0.0)
    K, M, D = straight_arm_fem(p, "free", elements=20)
    n = K.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    poles = np.linalg.eigvals(A)
    oscillatory = poles[(poles.imag > 0) & (np.abs(poles) < 2 * np.pi * 80)]
    oscillatory = oscillatory[np.argsort(np.abs(oscillatory))]
    real = np.sort(poles[(poles.imag == 0) & (np.abs(poles) < 1e3)].real)
    modes = tlfm.modal_analysis(p, 0.0, n_modes=4, mode_shapes="clamped-mass")
    assert len(oscillatory) == 4
    np.testing.assert_allclose(modes.poles[:4], oscillatory, rtol=2e-4)
    # Two rigid poles at 0 and the overdamped joint-1 rate.
    np.testing.assert_allclose(modes.real_poles[:3], real[::-1][:3], atol=1e-5, rtol=1e-6)


def test_modal_analysis_is_the_spectrum_of_the_linearisation(arm):
    theta2 = np.array([0.0, 0.7, -2.0])
    model = arm.model
    for hubs in ("free", "clamped"):
        modes = tlfm.modal_analysis(arm, theta2, hubs=hubs)
        for k, t2 in enumerate(theta2):
            op = tlfm.operating_point(arm, theta=(0.4, t2))
            if hubs == "free":
                sys = tlfm.linearize(arm, op)
            else:
                # Joints held: N_dd delta'' + D_dd delta' + K_dd delta = 0.
                d = slice(2, 6)
                N = model.mass_matrix(op.states[:6])[d, d]
                K, D = model.stiffness_matrix()[d, d], model.damping_matrix()[d, d]
                A = np.block([[np.zeros((4, 4)), np.eye(4)],
                              [-np.linalg.solve(N, K), -np.linalg.solve(N, D)]])
                sys = ct.ss(A, np.zeros((8, 1)), np.zeros((1, 8)), 0)
            mine = np.r_[modes.poles[k], modes.poles[k].conj(), modes.real_poles[k]]
            assert_same_roots(mine, sys.poles(), rtol=1e-9, atol=1e-9)
            # Frequency and damping ratio are python-control's wn and zeta.
            with np.errstate(invalid="ignore", divide="ignore"):
                wn, zeta, poles = ct.damp(sys, doprint=False)
            upper = poles.imag > 0
            order = np.argsort(wn[upper])
            np.testing.assert_allclose(modes.frequency[k] * 2 * np.pi, wn[upper][order],
                                       rtol=1e-9)
            np.testing.assert_allclose(modes.damping[k], zeta[upper][order], rtol=1e-9)
        assert np.all((modes.damping > 0) & (modes.damping < 1))
    assert modes.real_poles.shape == (3, 0)


def test_mode_vectors_solve_the_quadratic_eigenproblem(arm):
    model = arm.model
    modes = tlfm.modal_analysis(model, [0.3, 1.2], hubs="free")
    N = model.mass_matrix(tlfm.analysis.equilibrium_coordinates(model, [0.3, 1.2]))
    K, D = model.stiffness_matrix(), model.damping_matrix()
    for k in range(2):
        for lam, v in zip(modes.poles[k], modes.vectors[k]):
            residual = (lam ** 2 * N[k] + lam * D + K) @ v
            assert np.linalg.norm(residual) < 1e-9 * np.linalg.norm(K) * np.linalg.norm(v)
        # Shapes: the deflection of each link from its modal coordinates.
        sh1, sh2 = model.mode_shapes
        w1 = sh1(modes.xi) @ modes.vectors[k, :, 2:4].T
        w2 = sh2(modes.xi) @ modes.vectors[k, :, 4:].T
        np.testing.assert_allclose(modes.deflection[k, :, 0], w1.T.real, atol=1e-12)
        np.testing.assert_allclose(modes.deflection[k, :, 1], w2.T.real, atol=1e-12)
        np.testing.assert_allclose(np.abs(modes.deflection[k]).max(axis=(1, 2)), 1.0)


def test_frequencies_follow_the_inertia_link_2_presents_to_link_1(loaded_params):
    # Link 2 made rigid and joint 2 held: link 1 is a cantilever carrying a
    # rigid body whose first moment about link 1's tip, along link 1, is
    # S cos(theta2).  Finite elements of that cantilever give the frequency.
    p = loaded_params
    stiff = p.replace(EI2=p.EI2 * 1e4)
    theta2 = np.array([0.0, np.pi / 4, np.pi / 2, 3 * np.pi / 4, np.pi])
    mass = p.mh2 + p.m2 + p.Mp
    moment = p.m2 * p.L2 / 2 + p.Mp * p.L2
    inertia = p.Jh2 + p.m2 * p.L2 ** 2 / 3 + p.Mp * p.L2 ** 2 + p.Jp
    expected = []
    for t in theta2:
        elements = 30
        n = 2 * (elements + 1)
        K, M = np.zeros((n, n)), np.zeros((n, n))
        _assemble(K, M, elements, [(2 * i, 2 * i + 1) for i in range(elements + 1)],
                  p.EI1, p.m1 / p.L1, p.L1 / elements)
        M[-2:, -2:] += [[mass, moment * np.cos(t)], [moment * np.cos(t), inertia]]
        expected.append(np.sqrt(sla.eigh(K[2:, 2:], M[2:, 2:], eigvals_only=True)[0]) / (2 * np.pi))
    modes = tlfm.modal_analysis(stiff, theta2, n_modes=4, hubs="clamped",
                                mode_shapes="clamped-mass")
    np.testing.assert_allclose(modes.undamped_frequency[:, 0], expected, rtol=2e-4)
    assert np.all(np.diff(modes.undamped_frequency[:, 0]) > 0)    # 2.8 -> 4.5 Hz


def test_modes_are_symmetric_in_theta2(arm):
    theta2 = np.linspace(0.05, 3.0, 7)
    for hubs in ("free", "clamped"):
        plus = tlfm.modal_analysis(arm, theta2, hubs=hubs)
        minus = tlfm.modal_analysis(arm, -theta2, hubs=hubs)
        for name in ("frequency", "damping", "real_poles", "undamped_frequency"):
            np.testing.assert_allclose(getattr(plus, name), getattr(minus, name),
                                       rtol=1e-9, atol=1e-9)
        # And they do change with theta2.
        assert np.ptp(plus.frequency[:, 1]) > 0.1 * plus.frequency[0, 1]


def test_modal_analysis_is_vectorised(arm):
    theta2 = np.linspace(-3, 3, 12).reshape(3, 4)
    batch = tlfm.modal_analysis(arm, theta2)
    assert batch.frequency.shape == (3, 4, 4)
    assert batch.deflection.shape == (3, 4, 4, 2, 41)
    one = tlfm.modal_analysis(arm, theta2[1, 2])
    np.testing.assert_allclose(batch.frequency[1, 2], one.frequency, rtol=1e-12)
    np.testing.assert_allclose(batch.deflection[1, 2], one.deflection, atol=1e-9)
    fmap = tlfm.frequency_map(arm, theta2=[0.0, 1.0])
    np.testing.assert_allclose(fmap["clamped"].frequency,
                               tlfm.modal_analysis(arm, [0.0, 1.0], hubs="clamped").frequency)
    with pytest.raises(ValueError, match="hubs"):
        tlfm.modal_analysis(arm, 0.0, hubs="pinned")
    with pytest.raises(ValueError, match="theta2"):
        tlfm.modal_analysis(arm, [0.0, np.inf])
    with pytest.raises(TypeError, match="params"):
        tlfm.modal_analysis("paper")


# ----------------------------------------------------------------------
# Collocated and tip transfer functions
# ----------------------------------------------------------------------
def _zero_dynamics(model, theta2, joint, output_row):
    """Poles of the arm with output_row . q held at zero by torque `joint`.

    q = P r with P spanning the null space of the output row; the torque is
    eliminated by projecting the equations on Q, the null space of b_joint.
    """
    N = model.mass_matrix(tlfm.analysis.equilibrium_coordinates(model, theta2))
    K, D = model.stiffness_matrix(), model.damping_matrix()
    P = sla.null_space(output_row[None, :])
    Q = sla.null_space(model.input_matrix()[:, joint][None, :])
    n = P.shape[1]
    M2, M1, M0 = Q.T @ N @ P, Q.T @ D @ P, Q.T @ K @ P
    A = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-np.linalg.solve(M2, M0), -np.linalg.solve(M2, M1)]])
    zeros = np.linalg.eigvals(A)
    # The other joint's angle does not enter: drop one of its poles at 0.
    return np.delete(zeros, np.argmin(np.abs(zeros)))


@pytest.mark.parametrize("theta2", [0.0, np.pi / 6, np.pi / 2, 2.5])
@pytest.mark.parametrize("joint", [0, 1])
def test_tip_is_non_minimum_phase_and_joint_is_not(arm, theta2, joint):
    model = arm.model
    pair = tlfm.transfer_pair(arm, tlfm.operating_point(arm, theta=(0.7, theta2)), joint)
    joint_row = np.eye(model.nq)[joint]
    tip_row = joint_row + model.tip_deflection_matrix[joint]
    for zeros, row in ((pair.collocated_zeros, joint_row), (pair.tip_zeros, tip_row)):
        expected = _zero_dynamics(model, theta2, joint, row)
        assert len(zeros) == len(expected) == 9
        assert_same_roots(zeros, expected, rtol=1e-6)
    assert np.all(pair.collocated_zeros.real < 0)
    assert len(pair.nonminimum_phase_zeros) >= 1
    assert np.all(pair.nonminimum_phase_zeros.real > 1.0)
    # Poles: the arm's, less the other joint's unseen pole at 0.
    poles = np.linalg.eigvals(tlfm.linearize(arm, tlfm.operating_point(arm, (0.7, theta2))).A)
    assert_same_roots(pair.poles, np.delete(poles, np.argmin(np.abs(poles))),
                      rtol=1e-8, atol=1e-8)
    # The realisations are the linearisation's: same frequency response.
    lin = tlfm.linearize(arm, tlfm.operating_point(arm, (0.7, theta2)),
                         outputs=[f"theta[{joint}]", f"y_tip[{joint}]"], inputs=f"tau[{joint}]")
    s = 2j * np.pi * 3.0
    G = lin(s)
    np.testing.assert_allclose(pair.collocated(s), G[0, 0], rtol=1e-9)
    np.testing.assert_allclose(pair.tip(s), G[0, 0] + G[1, 0], rtol=1e-9)


def test_transfer_pair_needs_an_equilibrium(arm):
    x = arm.state_vector(dtheta=(0.1, 0.0))
    with pytest.raises(ValueError, match="equilibrium"):
        tlfm.transfer_pair(arm, (x, np.zeros(4)))
    with pytest.raises(ValueError, match="joint"):
        tlfm.transfer_pair(arm, joint=2)


# ----------------------------------------------------------------------
# Gramians, controllability and observability
# ----------------------------------------------------------------------
def test_finite_horizon_gramian_solves_its_lyapunov_identity(arm):
    # d/dT W(T) = e^{AT} Q e^{A^T T} integrates to
    # A W + W A^T + Q = e^{AT} Q e^{A^T T}, for the stiff, marginally
    # stable arm (poles 0 ... -1.8e4).
    lin = tlfm.linearize(arm, tlfm.operating_point(arm, (0.0, 0.5)), outputs="theta",
                         inputs="tau")
    for kind, A, Q in (("c", lin.A, lin.B @ lin.B.T), ("o", lin.A.T, lin.C.T @ lin.C)):
        for horizon in (0.01, 1.0):
            W, used = tlfm.gramian(lin, kind, horizon=horizon)
            assert used == horizon
            E = sla.expm(A * horizon)
            residual = A @ W + W @ A.T + Q - E @ Q @ E.T
            assert np.abs(residual).max() < 1e-9 * np.abs(A @ W).max()
            assert np.linalg.eigvalsh(W).min() > 0


def test_gramian_of_a_stable_system(arm):
    # Clamped hubs: a joint-position loop makes the arm stable, so the
    # infinite-horizon Gramian applies; the finite one converges to it.
    lin = tlfm.linearize(arm, tlfm.operating_point(arm, (0.0, 0.5)), outputs="y_tip",
                         inputs="tau")
    K = np.zeros((2, 12))
    K[0, 0], K[1, 1], K[0, 6], K[1, 7] = 50.0, 20.0, 2.0, 0.5
    stable = ct.ss(lin.A - lin.B @ K, lin.B, lin.C, 0)
    W, horizon = tlfm.gramian(stable, "o")
    assert horizon == np.inf
    expected = sla.solve_continuous_lyapunov(stable.A.T, -stable.C.T @ stable.C)
    np.testing.assert_allclose(W, expected, rtol=1e-8, atol=1e-12 * np.abs(expected).max())
    W_long, _ = tlfm.gramian(stable, "o", horizon=200.0)
    np.testing.assert_allclose(W_long, expected, rtol=1e-6, atol=1e-9 * np.abs(expected).max())
    with pytest.raises(ValueError, match="stable"):
        tlfm.gramian(lin, "o", horizon=np.inf)
    with pytest.raises(ValueError, match="kind"):
        tlfm.gramian(lin, "x")
    with pytest.raises(ValueError, match="horizon"):
        tlfm.gramian(lin, "c", horizon=-1.0)


def test_end_effector_sensor_loses_a_mode_at_the_straight_arm(arm):
    p = arm.model.params
    for theta1 in (0.0, np.pi / 4):
        straight = tlfm.observability(arm, op=tlfm.operating_point(arm, (theta1, 0.0)))
        bent = tlfm.observability(arm, op=tlfm.operating_point(arm, (theta1, np.pi / 6)))
        for name in ("joint encoders", "encoders + tip deflection"):
            assert straight[name].full_rank and bent[name].full_rank
        assert bent["end-effector position"].full_rank
        # Straight, the rigid rotation (L2, -(L1 + L2)) of the joints leaves
        # the tip where it is to first order: a pole at 0 nobody sees.
        report = straight["end-effector position"]
        assert report.rank == 11
        np.testing.assert_allclose(report.weak_modes, [0.0], atol=1e-9)
        lin = tlfm.linearize(arm, tlfm.operating_point(arm, (theta1, 0.0)), outputs="p_tip")
        direction = np.zeros(12)
        direction[:2] = p.L2, -(p.L1 + p.L2)
        np.testing.assert_allclose(lin.C @ direction, 0.0, atol=1e-15)
        np.testing.assert_allclose(lin.A @ direction, 0.0, atol=1e-15)
    assert tlfm.controllability(arm).full_rank


def test_tip_sensors_raise_the_observability_of_the_flexible_modes(arm):
    op = tlfm.operating_point(arm, tlfm.trajectories.PAPER_FINAL_THETA)
    reports = tlfm.observability(arm, op=op)
    encoders = reports["joint encoders"]
    with_tips = reports["encoders + tip deflection"]
    # The Gramian in modal coordinates equals the output energy of each mode
    # computed by quadrature of its free response.
    lin = tlfm.linearize(arm, op, outputs=encoders.signals)
    t = np.linspace(0, encoders.horizon, 20001)
    lam, V = np.linalg.eig(lin.A)
    k = np.argmin(np.abs(lam - encoders.poles[5]))
    v = V[:, k] / np.sqrt((V[:6, k].conj() @ arm.model.mass_matrix(op.states[:6]) @ V[:6, k]).real)
    y = np.outer(lin.C @ v, np.exp(lam[k] * t))
    energy = np.trapezoid(np.sum(np.abs(y) ** 2, axis=0), t)
    assert encoders.modal[5] == pytest.approx(energy, rel=1e-4)
    flexible = np.abs(encoders.poles.imag) > 0
    assert np.all(with_tips.modal[flexible] > 5 * encoders.modal[flexible])


# ----------------------------------------------------------------------
# The linearised model against the nonlinear one
# ----------------------------------------------------------------------
def _linear_and_nonlinear(arm, amplitude):
    op = tlfm.operating_point(arm, tlfm.trajectories.PAPER_FINAL_THETA)
    lin = tlfm.linearize(arm, op, outputs=["theta", "y_tip", "p_tip"])
    T = np.linspace(0, 1.0, 501)
    U = np.zeros((4, T.size))
    U[0], U[1] = 2 * amplitude * (T < 0.3), amplitude * (T < 0.3)
    nonlinear = ct.input_output_response(
        arm, T, U + op.inputs[:, None], op.states, solve_ivp_method="LSODA",
        solve_ivp_kwargs=dict(rtol=1e-9, atol=1e-12))
    rows = [arm.output_labels.index(n) for n in lin.output_labels]
    deviation = nonlinear.outputs[rows] - op.outputs[rows, None]
    linear = ct.forced_response(lin, T, U).outputs
    return np.abs(linear - deviation).max(axis=1) / np.abs(deviation).max(axis=1), deviation


def test_linear_model_tracks_a_small_motion_and_departs_from_a_large_one(arm):
    # A 0.3 s torque pulse (2a, a) N m from the paper's final configuration.
    # a = 1 mN m moves the elbow by 2e-4 rad: every output of the linear model
    # is within 0.1 % of the nonlinear deviation's peak.
    error, deviation = _linear_and_nonlinear(arm, 1e-3)
    assert np.abs(deviation[1]).max() < 1e-3
    assert np.all(error < 1e-3)
    # a = 3 N m swings the elbow by 0.6 rad: the tip deflections (through
    # the changing inertia) and the end effector (through the kinematics)
    # differ by more than 20 %.
    error, deviation = _linear_and_nonlinear(arm, 3.0)
    assert np.abs(deviation[1]).max() > 0.5
    assert np.all(error[2:4] > 0.2) and error[5] > 1.0


# ----------------------------------------------------------------------
# What the command line and the figures show
# ----------------------------------------------------------------------
def test_info_reports_modes_and_zeros_at_the_final_configuration(paper_params, arm):
    from tlfm.studies import info_text
    text = info_text(paper_params)
    section = text[text.index("paper's final configuration"):]
    modes = tlfm.modal_analysis(arm, np.pi / 6, hubs="free")
    for f, zeta in zip(modes.frequency, modes.damping):
        assert f"{f:.3f}" in section and f"{zeta:.4f}" in section
    op = tlfm.operating_point(arm, (np.pi / 4, np.pi / 6))
    lines = section.splitlines()
    for joint in (0, 1):
        line = next(s for s in lines if s.strip().startswith(f"joint {joint + 1}:"))
        slowest = tlfm.transfer_pair(arm, op, joint).nonminimum_phase_zeros[0]
        assert f"tip {slowest.real:.4g}" in line
        assert line.endswith("joint angle none")


def test_figures_draw_the_computed_numbers(arm):
    import matplotlib.pyplot as plt
    from tlfm.plotting import (plot_bode_collocated_vs_tip, plot_frequency_map,
                               plot_mode_shapes, plot_pole_zero)
    op = tlfm.operating_point(arm, (np.pi / 4, np.pi / 6))
    pairs = [tlfm.transfer_pair(arm, op, j) for j in (0, 1)]
    omega = np.logspace(0, 3, 50)
    fig = plot_bode_collocated_vs_tip(pairs, omega)
    magnitude = fig.axes[0].lines[1].get_ydata()
    np.testing.assert_allclose(magnitude, np.abs(pairs[0].tip(1j * omega)).ravel(), rtol=1e-12)
    np.testing.assert_allclose(fig.axes[0].lines[1].get_xdata(), omega / (2 * np.pi))
    fig = plot_pole_zero(pairs)
    tip_zeros = fig.axes[1].lines[2]
    np.testing.assert_allclose(tip_zeros.get_xdata(), pairs[1].tip_zeros.real)
    fmap = tlfm.frequency_map(arm, theta2=np.linspace(-1, 1, 5))
    fig = plot_frequency_map(fmap)
    drawn = [line.get_ydata() for line in fig.axes[0].lines if len(line.get_ydata()) == 5]
    np.testing.assert_allclose(drawn[0], fmap["free"].frequency[:, 0])
    modes = tlfm.modal_analysis(arm, [0.0, np.pi / 6])
    fig = plot_mode_shapes(modes, index=1)
    assert len([ax for ax in fig.axes if ax.get_visible()]) == 4
    plt.close("all")
    with pytest.raises(TypeError, match="pairs"):
        plot_pole_zero([modes])
    with pytest.raises(TypeError, match="fmap"):
        plot_frequency_map(modes)


def test_sensor_reports_for_a_given_linear_system(arm):
    lin = tlfm.linearize(arm, tlfm.operating_point(arm, (0.0, 0.4)))
    reports = tlfm.observability(lin, sensors=["theta", "y_tip[1]"])
    report = reports["sensors"]
    assert report.signals == ("theta[0]", "theta[1]", "y_tip[1]")
    assert report.full_rank and report.horizon == tlfm.analysis.DEFAULT_HORIZON
    # Without the joint-2 encoder nothing sees joint 2's angle (its column
    # of A vanishes): a pole at 0 is lost, whatever the tips show.
    for sensors in (["theta[0]"], ["theta[0]", "y_tip"]):
        report = tlfm.observability(lin, sensors={"s": sensors})["s"]
        assert report.rank == 11
        np.testing.assert_allclose(report.weak_modes, [0.0], atol=1e-9)
    one_torque = tlfm.controllability(lin, inputs="tau[1]")
    assert one_torque.signals == ("tau[1]",)
    with pytest.raises(ValueError, match="op"):
        tlfm.observability(lin, op=tlfm.operating_point(arm))
    with pytest.raises(ValueError, match="sensor 'camera'"):
        tlfm.observability(arm, sensors=["camera"])
    with pytest.raises(TypeError, match="system"):
        tlfm.controllability("arm")
