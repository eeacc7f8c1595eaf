"""The arm's state in a design model's coordinates (`tlfm.modal_projection`).

Checked against what a least-squares projection is, computed another way:
exactness for deflections the design shapes contain, the identity for one
basis, [I 0] for a larger basis of the design's family (its shapes are
orthogonal in the inner product, a property of their eigenproblem), and
the normal equations of the fit evaluated with adaptive quadrature
(`scipy.integrate.quad`) instead of the module's Gauss-Legendre rule.
"""

import numpy as np
import pytest
from conftest import EPS
from scipy.integrate import quad

import tlfm
from tlfm._dynamics import tip_bodies
from tlfm.projection import modal_projection, state_projection


def test_same_basis_is_the_identity():
    for kind in ("clamped-free", "clamped-mass"):
        a = tlfm.TLFMModel(n_modes=3, mode_shapes=kind)
        b = tlfm.TLFMModel(n_modes=3, mode_shapes=kind)
        assert np.array_equal(modal_projection(a, b), np.eye(2 * a.nq))


def test_joints_pass_through_and_rates_map_like_coordinates():
    truth = tlfm.TLFMModel(n_modes=4, mode_shapes="clamped-mass")
    design = tlfm.TLFMModel(n_modes=2)
    P = modal_projection(truth, design)
    assert P.shape == (2 * design.nq, 2 * truth.nq)
    for i, j in ((0, 0), (1, 1), (design.nq, truth.nq), (design.nq + 1, truth.nq + 1)):
        assert P[i, j] == 1.0 and np.count_nonzero(P[i]) == 1
    assert np.array_equal(P[:design.nq, :truth.nq], P[design.nq:, truth.nq:])
    # Link 1's modes never read link 2's and the reverse.
    assert not P[2:4, 6:10].any() and not P[4:6, 2:6].any()


def test_exact_for_deflections_the_design_contains():
    # Clamped-free shapes of 4 modes contain the 2-mode ones (the same
    # functions): a truth deflection in their span maps to its coordinates.
    truth, design = tlfm.TLFMModel(n_modes=4), tlfm.TLFMModel(n_modes=2)
    P = modal_projection(truth, design)
    rng = np.random.default_rng(3)
    x_design = rng.normal(size=2 * design.nq) * 1e-3
    x_truth = np.zeros(2 * truth.nq)
    for half in (0, 1):
        d, t = half * design.nq, half * truth.nq
        x_truth[t:t + 2] = x_design[d:d + 2]
        x_truth[t + 2:t + 4] = x_design[d + 2:d + 4]        # link 1, modes 1-2
        x_truth[t + 6:t + 8] = x_design[d + 4:d + 6]        # link 2, modes 1-2
    bound = 64 * EPS * np.linalg.cond(P @ P.T) * np.abs(x_design).max()
    assert np.abs(P @ x_truth - x_design).max() <= bound


@pytest.mark.parametrize("kind", ["clamped-free", "clamped-mass"])
def test_a_larger_basis_of_the_family_maps_onto_its_first_modes(kind):
    # The design's shapes are orthogonal in the inner product: [I 0].  The
    # shapes' eigenvalues are found to xtol = 1e-14, which bounds the
    # orthogonality defect far below 1e-12.
    truth = tlfm.TLFMModel(n_modes=4, mode_shapes=kind)
    design = tlfm.TLFMModel(n_modes=2, mode_shapes=kind)
    P = modal_projection(truth, design)
    expected = np.zeros_like(P)
    for half in (0, 1):
        d, t = half * design.nq, half * truth.nq
        expected[d, t] = expected[d + 1, t + 1] = 1.0
        expected[d + 2:d + 4, t + 2:t + 4] = np.eye(2)
        expected[d + 4:d + 6, t + 6:t + 8] = np.eye(2)
    assert np.abs(P - expected).max() < 1e-12


@pytest.mark.parametrize("link", [0, 1])
@pytest.mark.parametrize("truth_kind, design_kind",
                         [("clamped-mass", "clamped-free"),
                          ("clamped-free", "clamped-mass")])
def test_residual_is_orthogonal_to_the_design_shapes(link, truth_kind, design_kind):
    # The normal equations of the least-squares fit, with scipy's adaptive
    # quadrature: <phi_d_j, w_truth - w_design> = 0 in the kinetic-energy
    # inner product of the design's tip body (the arm's tip bodies of
    # `tip_bodies` for clamped-mass shapes, none for clamped-free ones).
    truth = tlfm.TLFMModel(n_modes=4, mode_shapes=truth_kind)
    design = tlfm.TLFMModel(n_modes=2, mode_shapes=design_kind)
    P = modal_projection(truth, design)
    p = design.params
    M, S, J = tip_bodies(p)[link] if design_kind == "clamped-mass" else (0, 0, 0)
    m, L = (p.m1, p.m2)[link], (p.L1, p.L2)[link]
    mu, sigma, iota = M / m, S / (m * L), J / (m * L ** 2)
    delta_t = np.array([1.0, -0.4, 0.2, 0.05]) * 1e-3
    rows = slice(2 + 2 * link, 4 + 2 * link)
    cols = slice(2 + 4 * link, 6 + 4 * link)
    delta_d = P[rows, cols] @ delta_t
    st, sd = truth.mode_shapes[link], design.mode_shapes[link]

    def residual(xi, derivative=0):
        return st(xi, derivative) @ delta_t - sd(xi, derivative) @ delta_d

    for j in range(2):
        inner = quad(lambda xi, j=j: sd(xi)[j] * residual(xi), 0.0, 1.0,
                     epsabs=1e-15, epsrel=1e-12, limit=200)[0]
        v, s = sd(1.0)[j], sd(1.0, 1)[j]
        r, rs = residual(1.0), residual(1.0, 1)
        inner += mu * v * r + sigma * (v * rs + s * r) + iota * s * rs
        scale = np.abs(delta_t).max() * (1 + mu + 2 * sigma + iota) * 20
        assert abs(inner) < 1e-10 * scale


def test_state_projection_block():
    truth = tlfm.plant(n_modes=3, mode_shapes="clamped-mass")
    block = state_projection(truth, tlfm.TLFMModel(), name="p")
    assert block.input_labels == truth.state_labels
    assert block.output_labels == tlfm.plant().state_labels
    assert block.nstates == 0 and block.dt is None
    assert np.array_equal(block.D, modal_projection(truth.model, tlfm.TLFMModel()))


def test_bad_arguments_are_refused_by_name():
    with pytest.raises(TypeError, match="truth must be a TLFMModel"):
        modal_projection("arm", tlfm.TLFMModel())
    with pytest.raises(TypeError, match="design must be a TLFMModel"):
        modal_projection(tlfm.TLFMModel(), None)
    with pytest.raises(TypeError, match="name must be a string"):
        state_projection(tlfm.TLFMModel(), tlfm.TLFMModel(), name=3)
    with pytest.raises(ValueError, match="mode_shapes must be one of"):
        tlfm.TLFMModel(mode_shapes="pinned")
