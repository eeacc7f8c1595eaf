import os

os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np
import pytest

import tlfm


@pytest.fixture(scope="session")
def paper_params():
    return tlfm.TLFMParameters.paper()


@pytest.fixture(scope="session")
def loaded_params(paper_params):
    """Table 2 with the bodies Table 2 omits made non-zero, so that every
    inertia term of the model is exercised."""
    return paper_params.replace(mh2=0.05, Jp=2e-4)


def random_states(model, rng, size, angle=np.pi, deflection=5e-3,
                  rate=2.0, deflection_rate=0.2):
    """Random (q, qd) batches with physically sized entries."""
    n = model.nq - 2
    q_scale = np.r_[angle, angle, np.full(n, deflection)]
    qd_scale = np.r_[rate, rate, np.full(n, deflection_rate)]
    q = rng.uniform(-1, 1, (size, model.nq)) * q_scale
    qd = rng.uniform(-1, 1, (size, model.nq)) * qd_scale
    return q, qd
