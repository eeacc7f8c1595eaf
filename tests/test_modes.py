"""Mode shapes against Euler-Bernoulli beam theory."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from tlfm.modes import mode_shapes

# Roots of 1 + cos(b) cosh(b) = 0 (clamped-free cantilever), textbook values.
CANTILEVER = [1.8751040687, 4.6940911330, 7.8547574382, 10.9955407349,
              14.1371683910]


def _gauss(n=200):
    x, w = np.polynomial.legendre.leggauss(n)
    return (x + 1) / 2, w / 2


def _tip_body_equation(b, mu, iota):
    # Frequency equation of a clamped beam with a tip mass mu = M/(rho L) and
    # rotary inertia iota = J/(rho L^3) (no offset), in the textbook form.
    c, s, ch, sh = np.cos(b), np.sin(b), np.cosh(b), np.sinh(b)
    return (1 + c * ch + mu * b * (c * sh - s * ch)
            - iota * b ** 3 * (ch * s + sh * c) + mu * iota * b ** 4 * (1 - c * ch))


def test_clamped_free_roots():
    shapes = mode_shapes(12)
    np.testing.assert_allclose(shapes.beta[:5], CANTILEVER, rtol=1e-10)
    # Asymptotics (2j - 1) pi / 2 for the higher modes.
    j = np.arange(6, 13)
    np.testing.assert_allclose(shapes.beta[5:], (2 * j - 1) * np.pi / 2, rtol=1e-7)
    assert shapes.kind == "clamped-free"


def test_clamped_free_shapes_are_orthonormal_eigenfunctions():
    shapes = mode_shapes(15)
    x, w = _gauss()
    phi, ddphi = shapes(x), shapes(x, 2)
    np.testing.assert_allclose((phi * w[:, None]).T @ phi, np.eye(15), atol=1e-10)
    # Eigenfunctions: int phi''^2 = beta^4 int phi^2, and clamped-free BCs.
    np.testing.assert_allclose(np.diag((ddphi * w[:, None]).T @ ddphi),
                               shapes.beta ** 4, rtol=1e-9)
    np.testing.assert_allclose(shapes(0.0), 0, atol=1e-12)
    np.testing.assert_allclose(shapes(0.0, 1), 0, atol=1e-10)
    np.testing.assert_allclose(shapes(1.0, 2) / shapes.beta ** 2, 0, atol=1e-10)
    np.testing.assert_allclose(shapes(1.0, 3) / shapes.beta ** 3, 0, atol=1e-9)
    # Normalisation int phi^2 = 1 gives |phi(L)| = 2 for a cantilever.
    np.testing.assert_allclose(shapes.integrals.tip_value, 2.0, rtol=1e-10)


def test_stored_integrals_match_fine_quadrature():
    shapes = mode_shapes(5, 1.3, 0.4, 0.5)
    x, w = _gauss(400)
    phi, ddphi = shapes(x), shapes(x, 2)
    I = shapes.integrals
    np.testing.assert_allclose(I.mass, (phi * w[:, None]).T @ phi, atol=1e-12)
    np.testing.assert_allclose(I.stiffness, (ddphi * w[:, None]).T @ ddphi,
                               rtol=1e-10, atol=1e-8)
    np.testing.assert_allclose(I.first_moment, (x * w) @ phi, atol=1e-12)
    np.testing.assert_allclose(I.mean, w @ phi, atol=1e-12)


@pytest.mark.parametrize("mu, iota", [(0.5, 0.0), (2.71, 0.0), (2.7, 0.35),
                                      (0.0, 1.0), (100.0, 0.0)])
def test_clamped_mass_roots_solve_the_textbook_equation(mu, iota):
    shapes = mode_shapes(4, mu, 0.0, iota)
    b = shapes.beta
    residual = _tip_body_equation(b, mu, iota) / np.cosh(b) / (1 + mu * iota * b ** 4)
    np.testing.assert_allclose(residual, 0, atol=1e-9)
    # And no root was skipped: the equation changes sign exactly len(b) times
    # below the last root.
    grid = np.linspace(1e-3, b[-1] + 1e-6, 20001)
    f = _tip_body_equation(grid, mu, iota)
    assert np.count_nonzero(np.diff(np.sign(f))) == len(b)


@settings(max_examples=25, deadline=None)
@given(mu=st.floats(0, 5), frac=st.floats(0, 1), iota=st.floats(0, 3))
def test_tip_body_modes_rayleigh_quotient_and_orthogonality(mu, frac, iota):
    # With an offset tip body (first moment sigma, |sigma| <= sqrt(mu iota)),
    # eigenfunctions make the Rayleigh quotient equal beta^4 and are
    # orthogonal in the inner product that includes the tip body.
    sigma = frac * np.sqrt(mu * iota)
    shapes = mode_shapes(3, mu, sigma, iota)
    x, w = _gauss()
    phi, ddphi = shapes(x), shapes(x, 2)
    p1, d1 = shapes(1.0), shapes(1.0, 1)
    mass = ((phi * w[:, None]).T @ phi + mu * np.outer(p1, p1)
            + sigma * (np.outer(p1, d1) + np.outer(d1, p1)) + iota * np.outer(d1, d1))
    stiff = (ddphi * w[:, None]).T @ ddphi
    np.testing.assert_allclose(np.diag(stiff) / np.diag(mass), shapes.beta ** 4,
                               rtol=1e-8)
    off = mass - np.diag(np.diag(mass))
    assert np.abs(off).max() < 1e-8 * np.abs(np.diag(mass)).max()


def test_bad_arguments():
    with pytest.raises(ValueError, match="n_modes must be >= 1"):
        mode_shapes(0)
    with pytest.raises(TypeError, match="n_modes must be an integer"):
        mode_shapes(2.0)
    with pytest.raises(ValueError, match="tip_mass_ratio must be >= 0"):
        mode_shapes(2, -1.0)
    with pytest.raises(ValueError, match="S\\^2 <= M J"):
        mode_shapes(2, 1.0, 2.0, 1.0)
    with pytest.raises(ValueError, match="derivative must be one of"):
        mode_shapes(2)(0.5, derivative=4)
