r"""The arm's state in a model's coordinates: design model and truth apart.

A law and its filter are designed on a few assumed modes; the arm they run
on (the *truth*) has more, or others.  `modal_projection` is the one
definition of how the truth's state is read in the design model's
coordinates, link by link and mode by mode (never by position in the
state vector):

* the joint angles and rates pass through;
* each link's deflection :math:`w_i(\xi) = \sum_k \phi^{t}_{ik}(\xi)\,
  \delta^{t}_{ik}` is projected onto the design shapes
  :math:`\phi^{d}_{ij}` of the same link, by least squares in the
  kinetic-energy inner product in which the design shapes are orthogonal
  (`tlfm.modes`): that of the link's distributed mass for clamped-free
  shapes, and with the tip body they were computed for
  (``ModeShapes.tip_ratios``, from `tlfm.model.tip_bodies`: hub 2, link 2
  and the payload on link 1, the payload on link 2) for clamped-mass ones:

  .. math::

      \langle u, v\rangle_i = \int_0^1 u v\,d\xi + \mu_i u(1) v(1)
      + \sigma_i\,(u(1) v'(1) + u'(1) v(1)) + \iota_i u'(1) v'(1),

  with :math:`(\mu_i, \sigma_i, \iota_i) = (M_i/m_i,\ S_i/(m_i L_i),\
  J_i/(m_i L_i^2))` the design shapes' tip ratios (zero for clamped-free
  shapes; the constant factor :math:`m_i` of the kinetic energy does not
  change the projection), so that

  .. math::

      \delta^{d}_i = G_{dd,i}^{-1} G_{dt,i}\,\delta^{t}_i, \qquad
      (G_{ab,i})_{jk} = \langle \phi^{a}_{ij}, \phi^{b}_{ik}\rangle_i ;

* the modal rates are mapped by the same matrix (the map is linear and
  constant).

The projection reproduces any deflection the design shapes contain (exact
for shapes the model contains: a truth with the design's basis maps by the
identity), and, the design shapes being orthogonal in the inner product,
it maps a larger basis of the same family (clamped-free, or clamped-mass
with the same tip bodies) onto its first modes by :math:`[I\ 0]`: the
modes the design leaves out do not leak into the coordinates it keeps.
(In the inner product of the arm's tip bodies a clamped-free design would
read clamped-free modes 3 and 4 as large parts of modes 1 and 2, which
destabilises the paper's law, see ``docs/comparison.rst``.)

`state_projection` is the same matrix as a static python-control block
from the truth's state names to the design's, which the loops insert
between the arm and a controller of another model (`tlfm.closed_loop`).
"""

from __future__ import annotations

import control as ct
import numpy as np

from ._names import state_names
from .model import TLFMModel

__all__ = ["modal_projection", "state_projection"]


def _model(name, value):
    model = getattr(value, "model", value)
    if not isinstance(model, TLFMModel):
        raise TypeError(f"{name} must be a TLFMModel or a system with one "
                        f"(e.g. tlfm.plant), got {value!r}")
    return model


def _same_shapes(a, b):
    return a is b or (np.array_equal(a.beta, b.beta)
                      and np.array_equal(a.coefficients, b.coefficients))


def _link_projection(truth_shapes, design_shapes, ratios):
    """The (n_design, n_truth) least-squares map of one link's coordinates."""
    if _same_shapes(truth_shapes, design_shapes):
        return np.eye(design_shapes.n_modes)
    mu, sigma, iota = ratios
    n = max(truth_shapes.n_modes, design_shapes.n_modes)
    x, w = np.polynomial.legendre.leggauss(32 + 8 * n)
    xi, w = 0.5 * (x + 1.0), 0.5 * w
    one = np.ones(1)

    def gram(a, b):
        va, vb = a(one)[0], b(one)[0]
        sa, sb = a(one, 1)[0], b(one, 1)[0]
        return ((a(xi) * w[:, None]).T @ b(xi) + mu * np.outer(va, vb)
                + sigma * (np.outer(va, sb) + np.outer(sa, vb))
                + iota * np.outer(sa, sb))

    return np.linalg.solve(gram(design_shapes, design_shapes),
                           gram(design_shapes, truth_shapes))


def modal_projection(truth, design):
    r"""The matrix mapping the truth arm's state to a design model's.

    .. math::

        x_d = P\,x_t, \qquad P = \operatorname{diag}(Q, Q), \qquad
        Q = \operatorname{diag}(I_2,\ G_{dd,1}^{-1} G_{dt,1},\
        G_{dd,2}^{-1} G_{dt,2})

    on :math:`x = (\theta, \delta, \dot\theta, \dot\delta)`: joints pass
    through, each link's deflection is projected onto the design shapes of
    that link in the inner product in which they are orthogonal (module
    notes).

    Parameters
    ----------
    truth : TLFMModel or system with a ``model`` (e.g. `tlfm.plant`)
        The arm whose state is read.
    design : TLFMModel or system with a ``model``
        The model the controller or filter is built on.

    Returns
    -------
    ndarray, shape (2 design.nq, 2 truth.nq)
        The identity when both use the same basis.

    Raises
    ------
    TypeError
        If ``truth`` or ``design`` is neither a `TLFMModel` nor carries one.

    See Also
    --------
    state_projection : The same map as a python-control block.

    Examples
    --------
    A 4-mode clamped-mass arm read by a law on 2 clamped-mass modes, or a
    4-mode clamped-free arm by one on 2 clamped-free modes: the design's
    shapes are orthogonal in the inner product, so the law sees the arm's
    first two modes of each link:

    >>> import numpy as np, tlfm
    >>> truth = tlfm.TLFMModel(n_modes=4, mode_shapes="clamped-mass")
    >>> design = tlfm.TLFMModel(n_modes=2, mode_shapes="clamped-mass")
    >>> P = tlfm.modal_projection(truth, design)
    >>> P.shape
    (12, 20)
    >>> bool(np.allclose(P[2:4, 2:6], [[1, 0, 0, 0], [0, 1, 0, 0]], atol=1e-9))
    True
    >>> P = tlfm.modal_projection(tlfm.TLFMModel(n_modes=4), tlfm.TLFMModel())
    >>> bool(np.allclose(P[2:4, 2:6], [[1, 0, 0, 0], [0, 1, 0, 0]], atol=1e-9))
    True
    """
    truth, design = _model("truth", truth), _model("design", design)
    Q = np.zeros((design.nq, truth.nq))
    Q[0, 0] = Q[1, 1] = 1.0
    nd, nt = design.n_modes, truth.n_modes
    for link in range(2):
        shapes = design.mode_shapes[link]
        block = _link_projection(truth.mode_shapes[link], shapes, shapes.tip_ratios)
        Q[2 + link * nd:2 + (link + 1) * nd, 2 + link * nt:2 + (link + 1) * nt] = block
    P = np.zeros((2 * design.nq, 2 * truth.nq))
    P[:design.nq, :truth.nq] = Q
    P[design.nq:, truth.nq:] = Q
    return P


def state_projection(truth, design, name="projection"):
    r"""`modal_projection` as a static python-control block.

    .. math::

        y = P\,u, \qquad u = x_t,\ y = x_d

    Parameters
    ----------
    truth, design : TLFMModel or system with a ``model``
        See `modal_projection`.
    name : str, default "projection"
        System name.

    Returns
    -------
    control.StateSpace
        Static (no states), with inputs the truth's state names
        (``theta[i]``, ``delta[j]``, ...) and outputs the design's; its
        timebase is unspecified (``dt=None``), so that it joins continuous
        and sampled loops alike.

    Raises
    ------
    TypeError
        If a model is missing (see `modal_projection`) or ``name`` is not a
        string.

    Examples
    --------
    >>> import tlfm
    >>> block = tlfm.state_projection(tlfm.TLFMModel(n_modes=4), tlfm.TLFMModel())
    >>> block.ninputs, block.noutputs, block.input_labels[2], block.output_labels[6]
    (20, 12, 'delta[0]', 'dtheta[0]')
    """
    if not isinstance(name, str):
        raise TypeError(f"name must be a string, got {name!r}")
    P = modal_projection(truth, design)
    truth, design = _model("truth", truth), _model("design", design)
    return ct.ss(np.zeros((0, 0)), np.zeros((0, P.shape[1])),
                 np.zeros((P.shape[0], 0)), P, dt=None, name=name,
                 inputs=state_names(truth.n_modes),
                 outputs=state_names(design.n_modes))
