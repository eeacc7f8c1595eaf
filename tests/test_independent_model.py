"""The model's tip bodies, kinematics and the plant's right-hand side,
against hand computations, finite elements and an energy balance."""

import numpy as np
import pytest
import scipy.linalg as sla
from scipy.integrate import solve_ivp

import tlfm
from tlfm.model import tip_bodies

# On the numpy path and, where numba is installed, the compiled one.
pytestmark = pytest.mark.usefixtures("path")


def _rod_and_points(p):
    """Link 2 as a uniform rod from link 1's tip, by quadrature, plus the
    point bodies: hub 2 at the tip, the payload at link 2's end.  Mass,
    first moment and inertia about link 1's tip, joint 2 locked straight."""
    x, w = np.polynomial.legendre.leggauss(20)
    x, dm = (x + 1) / 2 * p.L2, w / 2 * p.m2         # dm = (m2 / L2) dx
    mass = dm.sum() + p.mh2 + p.Mp
    moment = dm @ x + p.Mp * p.L2
    inertia = dm @ x ** 2 + p.Mp * p.L2 ** 2 + p.Jh2 + p.Jp
    return mass, moment, inertia


@pytest.mark.parametrize("changes", [{}, {"L2": 0.3, "m2": 0.08}])
def test_tip_bodies_are_link_2_and_payload_about_link_1s_tip(loaded_params, changes):
    """Defects: the first moment with m2 L2 for m2 L2 / 2, without the
    payload, or about the wrong point; a rotary inertia left out."""
    p = loaded_params.replace(**changes)
    link1, link2 = tip_bodies(p)
    np.testing.assert_allclose(link1, _rod_and_points(p), rtol=1e-13)
    np.testing.assert_allclose(link2, (p.Mp, 0.0, p.Jp), rtol=1e-13)
    # A rigid body about a point: S^2 <= M J (Cauchy-Schwarz).
    assert link1[1] ** 2 <= link1[0] * link1[2]


def _beam(EI, m, L, elements=40):
    """Stiffness and mass of a uniform Euler-Bernoulli beam in Hermite cubic
    elements, over its nodes' (deflection, slope), root node first."""
    h, rho = L / elements, m / L
    k = EI / h ** 3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                                [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    me = rho * h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                                   [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
    n = 2 * (elements + 1)
    K, M = np.zeros((n, n)), np.zeros((n, n))
    for e in range(elements):
        idx = slice(2 * e, 2 * e + 4)
        K[idx, idx] += k
        M[idx, idx] += me
    return K, M


def _clamped_beam_with_body(EI, m, L, body, elements=40):
    """Natural frequencies [rad/s] of a clamped Euler-Bernoulli beam (Hermite
    cubic elements) carrying a rigid body at its tip: mass M, first moment S
    and inertia J about the tip, kinetic energy 1/2 (M w'^2 + 2 S w' s' + J s'^2)
    in the tip's velocity w' and slope rate s'."""
    K, M = _beam(EI, m, L, elements)
    mass, moment, inertia = body
    M[-2:, -2:] += [[mass, moment], [moment, inertia]]
    w2 = sla.eigh(K[2:, 2:], M[2:, 2:], eigvals_only=True)     # clamped root
    return np.sqrt(w2)


@pytest.mark.parametrize("changes", [{}, {"L2": 0.3, "m2": 0.08, "L1": 0.25}])
def test_clamped_mass_shapes_are_the_modes_of_each_link_with_its_body(loaded_params,
                                                                     changes):
    """The clamped-mass basis of each link: eigenfunctions of the link
    carrying its tip body, so its eigenvalues beta give the frequencies
    beta^2 sqrt(EI / (rho L^4)) of finite elements of that link with the
    body computed by hand (link 1: link 2, hubs and payload, joint 2
    locked; link 2: the payload).

    Defects: `tip_bodies`' first moment or inertia wrong (the doctest checks
    only the mass), a sign or factor in the tip conditions with an offset
    body, the ratios passed to the wrong link."""
    p = loaded_params.replace(**changes)
    model = tlfm.TLFMModel(p, n_modes=3, mode_shapes="clamped-mass")
    for shapes, EI, m, L, body in (
            (model.mode_shapes[0], p.EI1, p.m1, p.L1, _rod_and_points(p)),
            (model.mode_shapes[1], p.EI2, p.m2, p.L2, (p.Mp, 0.0, p.Jp))):
        fem = _clamped_beam_with_body(EI, m, L, body)[:3]
        omega = shapes.beta ** 2 * np.sqrt(EI / (m / L * L ** 4))
        np.testing.assert_allclose(omega, fem, rtol=1e-6)
    # The offset body matters: the shapes of a body without its first
    # moment give other frequencies.
    no_offset = tlfm.mode_shapes(3, model.mode_shapes[0].tip_ratios[0], 0.0,
                                 model.mode_shapes[0].tip_ratios[2])
    assert abs(no_offset.beta[0] / model.mode_shapes[0].beta[0] - 1) > 1e-2


def test_one_clamped_mass_mode_gives_link_1s_frequency_exactly(loaded_params):
    """With the joints held, link 2 made rigid and one clamped-mass mode per
    link, the model's link-1 mode is the exact eigenfunction of link 1
    carrying link 2: the model's mass and stiffness for it give the finite
    element frequency (Rayleigh's quotient of an eigenfunction), while one
    clamped-free mode is above it.

    Defects: the model's folding of link 2, hub 2 and payload into link 1
    (tip mass, the coupling of tip velocity and slope rate, the rotary
    inertia) inconsistent with the bodies its basis is built for."""
    p = loaded_params.replace(EI2=loaded_params.EI2 * 1e8)
    fem = _clamped_beam_with_body(p.EI1, p.m1, p.L1, _rod_and_points(p))[0]

    def link1(kind):
        model = tlfm.TLFMModel(p, n_modes=1, mode_shapes=kind)
        N = model.mass_matrix(np.zeros(4))[2:, 2:]      # joints held
        K = model.stiffness_matrix()[2:, 2:]
        return np.sqrt(sla.eigh(K, N, eigvals_only=True)[0])

    assert link1("clamped-mass") == pytest.approx(fem, rel=1e-6)
    assert link1("clamped-free") > fem * (1 + 1e-3)


def _straight_arm_with_joints_held(p, elements=40):
    """Natural frequencies [Hz] of both links as one structure: finite
    elements of link 1, clamped at joint 1, and of link 2 in line with it,
    whose root node is link 1's tip node (joint 2 held: link 2's root turns
    with link 1's tip).  Hub 2 (``mh2``) and the rotary inertias that turn
    with link 1's tip (``Jh2``, ``Jt1``) sit at that node, the payload at
    link 2's end.  Drive 2's rotor turns with its housing here: its inertia
    about the housing's rate (``Jr2 / Kg2^2``, 1e-6 kg m^2 on the rig) is
    left out, as the model leaves it out."""
    K1, M1 = _beam(p.EI1, p.m1, p.L1, elements)
    K2, M2 = _beam(p.EI2, p.m2, p.L2, elements)
    n1, n = K1.shape[0], K1.shape[0] + K2.shape[0] - 2
    K, M = np.zeros((n, n)), np.zeros((n, n))
    K[:n1, :n1] += K1
    M[:n1, :n1] += M1
    K[n1 - 2:, n1 - 2:] += K2
    M[n1 - 2:, n1 - 2:] += M2
    M[n1 - 2, n1 - 2] += p.mh2
    M[n1 - 1, n1 - 1] += p.Jh2 + p.Jt1
    M[-2, -2] += p.Mp
    M[-1, -1] += p.Jp
    w2 = sla.eigh(K[2:, 2:], M[2:, 2:], eigvals_only=True)     # joint 1 held
    return np.sqrt(w2) / (2 * np.pi)


@pytest.mark.parametrize("changes", [{}, {"Jt1": 0.05, "Jh2": 0.002}, "quanser"])
def test_joints_held_the_arm_rings_at_the_modes_of_both_links_joined(loaded_params,
                                                                    changes):
    """With both joints held and stage 2 straight, the model's four lowest
    modes are those of the two links joined as one structure in finite
    elements, the modes where link 1's tip carries link 2's root (the
    Quanser rig's third, link 1's second mode against link 2's first, near
    10 Hz, is one).  The assumed modes are a Ritz basis, so they bound each
    frequency from above; four clamped-mass modes per link are within 1e-4
    of the elements (5e-5 here), whose own error at 40 elements is below
    1e-6.

    Defects: link 2's deflection not riding on link 1's tip slope in the
    mass matrix, a body at link 1's tip left out or turning with the wrong
    frame, a coupling term's sign or factor."""
    p = (tlfm.TLFMParameters.quanser_2dsfl() if changes == "quanser"
         else loaded_params.replace(**changes))
    model = tlfm.TLFMModel(p, n_modes=4, mode_shapes="clamped-mass")
    modes = tlfm.analysis.natural_frequencies(model, 0.0, hubs="clamped")[:4]
    fem = _straight_arm_with_joints_held(p)[:4]
    assert np.all(modes >= fem * (1 - 1e-6)), modes / fem - 1
    assert np.all(modes <= fem * (1 + 1e-4)), modes / fem - 1
    # Link 2's coupling matters: link 1 alone, carrying link 2 rigid, has
    # other frequencies.
    rigid = _clamped_beam_with_body(p.EI1, p.m1, p.L1, _rod_and_points(p))[:2] / (2 * np.pi)
    assert abs(rigid[1] / modes[2] - 1) > 1e-2


# ----------------------------------------------------------------------
# The plant's right-hand side: an energy balance over a simulation
# ----------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["clamped-free", "clamped-mass"])
def test_plant_energy_balance_over_a_driven_simulation(loaded_params, kind):
    """Integrating the plant's right-hand side (`TLFMPlant.dynamics`, what
    python-control integrates) with the work done alongside: the energy
    T + V changes by the work of the torques tau + tau_d on the joint rates
    minus the dissipation qd' D qd,

        E(t) - E(0) = int (tau + tau_d) . dtheta - qd' D qd dt.

    Defects: a sign or a factor in the Coriolis terms, in the stiffness or
    damping terms of the right-hand side, the disturbance subtracted from the
    torque or entering on the other joint, inputs read from the wrong ports."""
    # Joint damping a tenth of Table 2's keeps the arm non-stiff (DOP853).
    arm = tlfm.plant(loaded_params.replace(Beq1=0.4, Beq2=0.15), mode_shapes=kind)
    model = arm.model
    nq = model.nq
    D = model.damping_matrix()

    def inputs(t):
        return np.array([0.6 * np.sin(5 * t), -0.2 * np.cos(3 * t),
                         0.15 * np.cos(7 * t), 0.1 * np.sin(11 * t) + 0.05])

    def rhs(t, z):
        x, u = z[:-1], inputs(t)
        qd = x[nq:]
        power = (u[:2] + u[2:]) @ qd[:2] - qd @ D @ qd
        return np.r_[arm.dynamics(t, x, u), power]

    x0 = arm.state_vector(theta=(0.2, -0.4), delta=[2e-3, -1e-4, 3e-3, 2e-4],
                          dtheta=(1.0, -2.0), ddelta=[0.05, 0.0, -0.05, 0.01])
    T = np.linspace(0.0, 0.6, 61)
    sol = solve_ivp(rhs, (0, T[-1]), np.r_[x0, 0.0], method="DOP853", t_eval=T,
                    rtol=1e-10, atol=1e-13)
    assert sol.success
    x, work = sol.y[:-1].T, sol.y[-1]
    E = model.total_energy(x[:, :nq], x[:, nq:])
    # Terms of the balance are large against their residual.
    dissipated = np.cumsum(np.r_[0, np.diff(T)] * np.einsum(
        "ti,ij,tj->t", x[:, nq:], D, x[:, nq:]))
    assert dissipated[-1] > 0.1 * E[0] and np.ptp(E) > 0.1 * E[0]
    np.testing.assert_allclose(E - E[0], work, rtol=0, atol=1e-7 * np.abs(work).max())


# ----------------------------------------------------------------------
# Kinematics with links of different lengths
# ----------------------------------------------------------------------
def _tip_positions(p, shapes, q):
    n = shapes[0].n_modes
    w1, w2 = shapes[0](1.0) @ q[2:2 + n], shapes[1](1.0) @ q[2 + n:]
    slope1 = shapes[0](1.0, 1) @ q[2:2 + n] / p.L1      # d/dx = d/dxi / L
    th1, alpha2 = q[0], q[0] + q[1] + slope1
    rot = lambda a: np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    tip1 = rot(th1) @ [p.L1, w1]
    return np.array([w1 / p.L1, w2 / p.L2]), tip1, tip1 + rot(alpha2) @ [p.L2, w2]


def test_tip_kinematics_and_plant_outputs_with_unequal_links(loaded_params):
    """Tip deflection angles w_i(L_i)/L_i (eq 2), tip positions, the
    end-effector Jacobian and the plant's outputs, for L1 != L2 (Table 2 has
    L1 = L2, under which a swapped length goes unseen).

    Defects: a deflection divided by the other link's length, link 1's tip
    slope scaled by L2, a sign in the rotation, the plant outputting link 1's
    tip as the end effector."""
    p = loaded_params.replace(L1=0.26, L2=0.17)
    arm = tlfm.plant(p, n_modes=2)
    model = arm.model
    rng = np.random.default_rng(6)
    for _ in range(4):
        q = np.r_[rng.uniform(-3, 3, 2), rng.uniform(-1, 1, 4) * 2e-2]
        y_tip, tip1, tip2 = _tip_positions(p, model.mode_shapes, q)
        np.testing.assert_allclose(model.tip_deflection(q), y_tip, rtol=1e-12)
        np.testing.assert_allclose(model.tip_deflection_matrix @ q, y_tip, rtol=1e-12)
        np.testing.assert_allclose(model.tip_position(q), [tip1, tip2], atol=1e-14)
        J = np.column_stack([(_tip_positions(p, model.mode_shapes, q + e)[2]
                              - _tip_positions(p, model.mode_shapes, q - e)[2]) / 2e-7
                             for e in 1e-7 * np.eye(6)])
        np.testing.assert_allclose(model.end_effector_jacobian(q), J, atol=1e-8)
        x = np.r_[q, rng.normal(size=6)]
        y = arm.output(0.0, x, np.zeros(4))
        np.testing.assert_allclose(y[:12], x, rtol=0)
        np.testing.assert_allclose(y[12:14], y_tip, rtol=1e-12)
        np.testing.assert_allclose(y[14:], tip2, atol=1e-14)
