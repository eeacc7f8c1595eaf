"""Fixtures and the rounding bounds the suite's comparisons use.

Both paths
----------
The `path` fixture runs a test twice: on the numpy path (``TLFM_COMPILED=0``)
and on the compiled core (numba), the second skipped when the core is not
available when the session starts (numba missing, or the session run with
``TLFM_COMPILED=0``).  Request it in a test (or ``pytestmark =
pytest.mark.usefixtures("path")`` for a whole module), and build the objects
that decide at construction inside the test: a model decides at each
evaluation, a fused loop once per simulation, a sampled loop once per run,
a Kalman filter at each step, so objects built in the test (or in a
module-scoped fixture that only builds, never simulates) follow the path.
A module-scoped fixture that simulates keeps one result per path with
`per_path`.

Rounding bounds
---------------
A bound between two computations of the same quantity (two paths, a batch
and one state, two algorithms) comes from the computation, never from the
bits one processor produced.  The rules the tests state their bounds with:

* A sum of m terms computed in any order is within (m - 1) u of the sum of
  the terms' magnitudes (u = eps / 2, Higham, *Accuracy and Stability of
  Numerical Algorithms*, sec. 3.1); a product of p factors carries p
  roundings, an elementary function (sin, cos, exp) at most 4 ulps (glibc,
  numpy's SIMD loops).  Two such evaluations differ by at most
  ``k * EPS * S``: k the roundings along the longest chain (terms summed
  plus roundings per term), S the magnitude of the largest term (or of
  their sum, when stated).
* A solve with a matrix N moves the relative rounding of its data by at
  most the condition number: ``k * EPS * cond(N) * |x|``, with
  ``np.linalg.cond`` computed in the test.
* A difference quotient with step h divides the rounding of what it
  differences by h.
* An integration to a tolerance rtol, atol is compared at a multiple of
  it that the test states (the global error accumulates the local ones).
"""

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np
import pytest

import tlfm
from tlfm import _compiled

#: The float64 machine epsilon, 2^-52: the unit of every rounding bound.
EPS = np.finfo(float).eps

# Whether the compiled path can run in this session (decided once, before
# any test changes the variable).
_COMPILED_REASON = _compiled.disabled_reason()
PATHS = ("numpy", "compiled")


@pytest.fixture(params=PATHS)
def path(request, monkeypatch):
    """The test's path: ``"numpy"`` (TLFM_COMPILED=0) or ``"compiled"``.

    The compiled case is skipped when numba is missing or the session runs
    with ``TLFM_COMPILED=0``.  The variable is restored after the test.
    """
    if request.param == "compiled":
        if _COMPILED_REASON is not None:
            pytest.skip(f"compiled core off: {_COMPILED_REASON}")
        monkeypatch.setenv(_compiled.ENV_VAR, "1")
    else:
        monkeypatch.setenv(_compiled.ENV_VAR, "0")
    assert _compiled.enabled() is (request.param == "compiled")
    return request.param


def per_path(cache, path, compute):
    """``compute()`` once per path, kept in ``cache`` (a module-scoped dict).

    For a module-scoped fixture that simulates: the fixture returns the
    dict, the test (which requests `path`) calls this, so the simulation
    runs under the test's path and once per path for the module.
    """
    if path not in cache:
        cache[path] = compute()
    return cache[path]


def assert_within(actual, expected, bound, what="difference"):
    """``|actual - expected| <= bound`` elementwise (``bound`` broadcasts).

    The message gives the worst ratio of the difference to its bound.
    """
    actual, expected = np.asarray(actual), np.asarray(expected)
    bound = np.broadcast_to(np.asarray(bound, dtype=float), np.broadcast(
        actual, expected).shape)
    diff = np.abs(actual - expected)
    ok = diff <= bound
    if not np.all(ok):
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(bound > 0, diff / bound, np.inf)
        worst = np.unravel_index(np.nanargmax(ratio), ratio.shape)
        raise AssertionError(
            f"{what}: {np.count_nonzero(~ok)} of {ok.size} entries beyond their "
            f"bound; worst at {worst}: {diff[worst]:.3g} against {bound[worst]:.3g} "
            f"({ratio[worst]:.3g} times the bound)")


@pytest.fixture(scope="session")
def paper_params():
    return tlfm.TLFMParameters.paper()


@pytest.fixture(scope="session")
def loaded_params(paper_params):
    """Table 2 with the bodies Table 2 omits made non-zero, so that every
    inertia term of the model is exercised."""
    return paper_params.replace(mh2=0.05, Jp=2e-4)


def random_friction_steps(seed, count):
    """``count`` random friction steps ``(W, v, c)``: a symmetric positive
    definite 2 x 2 block, joint rates, and Coulomb limits (some 0)."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        A = rng.normal(size=(2, 2))
        W = A @ A.T + 0.1 * np.eye(2)
        v = rng.normal(size=2)
        c = np.abs(rng.normal(size=2)) * rng.choice([0.0, 0.3, 3.0], size=2)
        yield W, v, c, rng


def smooth_steps(t, starts, levels, duration):
    """A reference that steps from each of ``levels`` to the next, one
    smooth step (3 s^2 - 2 s^3, s from 0 to 1 over ``duration``) at each of
    ``starts``: a run's moves, for the tests that read them."""
    ref = np.full(np.shape(t), float(levels[0]))
    for t0, a, b in zip(starts, levels, levels[1:]):
        s = np.clip((t - t0) / duration, 0, 1)
        ref = np.where(t >= t0, a + (b - a) * (3 * s ** 2 - 2 * s ** 3), ref)
    return ref


def random_states(model, rng, size, angle=np.pi, deflection=5e-3,
                  rate=2.0, deflection_rate=0.2):
    """Random (q, qd) batches with physically sized entries."""
    n = model.nq - 2
    q_scale = np.r_[angle, angle, np.full(n, deflection)]
    qd_scale = np.r_[rate, rate, np.full(n, deflection_rate)]
    q = rng.uniform(-1, 1, (size, model.nq)) * q_scale
    qd = rng.uniform(-1, 1, (size, model.nq)) * qd_scale
    return q, qd


def solve_rtol(N):
    """Two computations through N (a solve or products) differ by at most this much.

    Each path solves N a = r by a backward-stable method (Cholesky in the
    core, LAPACK on the numpy path), exact for N + E with |E| <= 2 nq u |N|:
    the solutions differ by at most 2 nq EPS cond(N) |a| (conftest: rounding
    bounds), ~1e-9 for the arm's cond(N) ~ 5e5.  A wrong sign or a missing
    term of g or of N moves the accelerations by ~1e-3 of |a| or more.
    Shape (..., 1), one per state of the batch N.
    """
    N = np.asarray(N)
    return (2 * N.shape[-1] * EPS * np.linalg.cond(N))[..., None]
