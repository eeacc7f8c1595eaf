"""The uncertainty R of eq (4) and the bound of eq (5)."""

import numpy as np
import pytest

import tlfm
from conftest import random_states


def test_no_uncertainty_for_the_true_model(paper_params):
    nominal = tlfm.TLFMModel(paper_params)
    q, qd = random_states(nominal, np.random.default_rng(0), 5)
    qdd = np.random.default_rng(1).normal(size=q.shape)
    np.testing.assert_array_equal(tlfm.model_uncertainty(nominal, paper_params, q, qd, qdd), 0)


def test_uncertainty_closes_the_nominal_equation(paper_params):
    # The true arm accelerates as its own eq (3) says; the nominal eq (4)
    # then needs exactly R to balance: N0 qdd + h0 + K0 q + D0 qd = b tau + R.
    nominal = tlfm.TLFMModel(paper_params)
    true = paper_params.replace(Mp=0.2175, EI2=0.8 * paper_params.EI2,
                                Beq1=1.3 * paper_params.Beq1)
    true_model = tlfm.TLFMModel(true)
    rng = np.random.default_rng(2)
    q, qd = random_states(nominal, rng, 8)
    tau = rng.normal(size=(8, 2))
    qdd = true_model.forward_dynamics(q, qd, tau)
    R = tlfm.model_uncertainty(nominal, true, q, qd, qdd)
    lhs = (np.einsum("kij,kj->ki", nominal.mass_matrix(q), qdd)
           + nominal.velocity_terms(q, qd) + q @ nominal.stiffness_matrix().T
           + qd @ nominal.damping_matrix().T)
    np.testing.assert_allclose(lhs, tau @ nominal.input_matrix().T + R, atol=1e-10)
    assert np.abs(R).max() > 1e-2


def test_bound_covers_and_touches_the_samples(paper_params):
    nominal = tlfm.TLFMModel(paper_params)
    true = paper_params.replace(Mp=0.2, EI1=0.9 * paper_params.EI1)
    rng = np.random.default_rng(4)
    q, qd = random_states(nominal, rng, 200)
    qdd = tlfm.TLFMModel(true).forward_dynamics(q, qd, rng.normal(size=(200, 2)))
    bound = tlfm.fit_uncertainty_bound(nominal, true, q, qd, qdd)
    r = np.linalg.norm(tlfm.model_uncertainty(nominal, true, q, qd, qdd), axis=-1)
    b = bound(q, qd)
    assert min(bound.alpha0, bound.alpha1, bound.alpha2) >= 0
    assert np.all(b >= r * (1 - 1e-9))
    assert np.min(b - r) < 1e-6 * r.max()      # tight: some sample is on it


def test_basis_mismatch_raises(paper_params):
    nominal = tlfm.TLFMModel(paper_params, mode_shapes="clamped-mass")
    other = tlfm.TLFMModel(paper_params.replace(Mp=0.3), mode_shapes="clamped-mass")
    z = np.zeros(6)
    with pytest.raises(ValueError, match="same assumed-mode basis|nominal model's"):
        tlfm.model_uncertainty(nominal, other, z, z, z)
    with pytest.raises(ValueError, match="qdd must have trailing shape"):
        tlfm.model_uncertainty(nominal, paper_params, z, z, np.zeros(3))
