r"""Assumed-modes dynamics of the planar two-link flexible manipulator.

Kinematics
----------
Link :math:`i` is a uniform Euler-Bernoulli beam clamped to its hub.  In its
root frame a point at :math:`x` sits at :math:`(x,\ w_i(x, t))` with
:math:`w_i = \sum_j \phi_{ij}(x)\,\delta_{ij}(t)` (eq 1): small deflection,
no foreshortening.  Frame 1 turns by :math:`\theta_1`; frame 2 sits at link
1's tip and turns by :math:`\alpha_2 = \theta_1 + \theta_2 + w_1'(L_1)`.
Hub 1 (inertia ``Jh1``) turns with :math:`\theta_1`; hub 2 (mass ``mh2``,
inertia ``Jh2``) sits at link 1's tip and turns with :math:`\alpha_2`; the
payload (``Mp``, ``Jp``) sits at link 2's tip and turns with
:math:`\alpha_2 + w_2'(L_2)`.  The plane is horizontal (no gravity).

Two more rotary inertias describe a drive mounted at link 1's tip (both 0
in the paper's reading).  A body fixed to link 1's tip (``Jt1``, drive 2's
housing) turns with link 1's tip frame, :math:`\beta_1 = \theta_1 +
w_1'(L_1)`; its mass is part of ``mh2``.  Drive 2's rotor, reflected to the
output (``Jr2`` :math:`= K_{g2}^2 J_{m2}`), turns at :math:`K_{g2}` times the
joint rate relative to the housing; its kinetic energy
:math:`\tfrac12 J_{m2}(\dot\beta_1 \pm K_{g2}\dot\theta_2)^2` is taken as
:math:`\tfrac12 J_{r2}\dot\theta_2^2`, which drops terms smaller by the
factor :math:`1/K_{g2}` (and the sign of the gear, which the sources do not
give).

Kinetic energy
--------------
With :math:`q = (\theta_1, \theta_2, \delta_{11..1n}, \delta_{21..2n})`, the
kinetic energy is exactly (no linearisation in :math:`\delta`)

.. math::

    T = \tfrac12 \dot q^\top N(q)\,\dot q, \qquad
    N(q) = N_0 + \sum_{m} f_m(q)\, N_m ,

with constant matrices :math:`N_0, N_m` built once from the modal integrals
and six configuration functions :math:`f_m`: the two deflection inertias
:math:`\delta_i^\top \bar M_i \delta_i` (which multiply
:math:`\dot\theta_1^2` and :math:`\dot\alpha_2^2`) and the four products
:math:`\cos\gamma\, S_y e_1,\ \cos\gamma,\ -\sin\gamma\, S_y,\
\sin\gamma\, e_1` of the coupling between the links, where
:math:`\gamma = \theta_2 + w_1'(L_1)`, :math:`e_1 = w_1(L_1)` and
:math:`S_y` is link 2's (and payload's) first moment of deflection.
The drive terms add :math:`\tfrac12 J_{t1}\dot\beta_1^2 +
\tfrac12 J_{r2}\dot\theta_2^2`, squares of constant rows of :math:`\dot q`
(:math:`\dot\beta_1 = \dot\theta_1 + \phi_1'(L_1)^\top\dot\delta_1`),
so they enter :math:`N_0` only.  The
Coriolis and centrifugal vector of eq (3) then follows exactly:

.. math::

    h(q, \dot q) = \dot N \dot q - \tfrac12 \frac{\partial}{\partial q}
    \big(\dot q^\top N \dot q\big)
    = \sum_m \Big[(\nabla f_m\!\cdot\dot q)\, N_m \dot q
      - \tfrac12 (\dot q^\top N_m \dot q)\,\nabla f_m\Big].

Equations of motion
-------------------
.. math::

    N(q)\,\ddot q + h(q, \dot q) + K q + D \dot q + b\, f(\dot\theta)
    = b\,(\tau + \tau_d)

with :math:`K = \mathrm{diag}(0, 0, K_1, K_2)`,
:math:`K_i = \int EI_i\,\phi_i''\phi_i''^\top dx`, :math:`b = [I_2;\ 0]` and
:math:`D` = joint damping ``Beq`` on :math:`\dot\theta` plus modal damping:
each link's block is the damping that gives every mode of that link, with
the joints and the other link held at the straight configuration, the ratio
``zeta`` (or the link's own ``zeta1``, ``zeta2``).

The joints' Coulomb friction :math:`f_i(\dot\theta_i) = F_{c,i}
\tanh(\dot\theta_i / v_s)` (``coulomb1``, ``coulomb2``, ``coulomb_speed``; none by
default) is a smooth Coulomb law: a stiff solver integrates it, and at rest
it acts as a viscous damping :math:`F_{c,i}/v_s`, which the linearisation
at rest includes (`rest_linearization`).  It is a regularisation: a joint
held by less than :math:`F_{c,i}` creeps at about
:math:`v_s\,\operatorname{artanh}(\tau_i/F_{c,i})` instead of sticking, so
``coulomb_speed`` is chosen well below the rates of interest.  A breakaway
level above the Coulomb one (``stiction1``, ``stiction2``) adds a Stribeck
peak (`tlfm._dynamics.friction_torques`): the friction rises to
:math:`F_{s,i}` at :math:`3 v_s` and falls back to :math:`F_{c,i}` within
a few :math:`v_s` more, so that a joint held below :math:`F_{s,i}` creeps
at less than :math:`3 v_s` and one driven beyond it breaks away, as the
sampled loops' exact law has it (`tlfm.sampling.coulomb_impulses`).  With a
Stribeck speed :math:`v_{S,i}` (``stribeck_speed1``, ``stribeck_speed2``)
the friction instead falls from :math:`F_{s,i}` to :math:`F_{c,i}` over
rates of a few :math:`v_{S,i}` (`ModelMatrices.sliding_friction`): a joint
slides slowly against nearly its breakaway level, as geared drives do.  A
constant torque on a joint (``torque_bias1``, ``torque_bias2``, none by
default) adds to the drive's, :math:`b(\tau + \tau_d + \tau_b)`: with
the friction, a joint that slides one way against more than the other, and
held at rest within a band shifted by :math:`\tau_b`.  An asymmetry of a
joint's friction (``coulomb_skew1``, ``coulomb_skew2``, none by default)
scales its whole law by :math:`1 + s_i \tanh(\dot\theta_i / v_s)`: about
:math:`1 \pm s_i` times itself by direction, the same slope at rest.  The
functions below return :math:`g = h + Kq + D\dot q + b f - b\tau_b`,
everything but :math:`N\ddot q` and the torques.
"""

from __future__ import annotations

import numpy as np

from . import _compiled
from ._dynamics import (ModelMatrices, assemble, default_shapes, evaluate_batch,
                        evaluate_one, friction_torques, tip_bodies)
from ._energy import ArmEnergy
from ._kinematics import TipKinematics
from ._rest import RestLinearization
from ._linalg import solve_spd
from ._validation import as_float_array, check_choice, check_positive_int
from .modes import MODE_SHAPE_KINDS, ModeShapes
from .parameters import TLFMParameters

__all__ = ["TLFMModel", "tip_bodies", "ModelMatrices"]


class TLFMModel(TipKinematics, RestLinearization, ArmEnergy):
    r"""Assumed-modes model of the two-link flexible manipulator, eq (3).

    Parameters
    ----------
    params : TLFMParameters, optional
        Physical parameters; `TLFMParameters.paper` if None.
    n_modes : int, default 2
        Assumed modes per link (the paper uses 2).
    mode_shapes : {"clamped-free", "clamped-mass"} or tuple of ModeShapes
        The assumed-mode basis.  ``"clamped-mass"`` uses the eigenfunctions
        of each link carrying the tip bodies of `tip_bodies`.  A pair of
        `ModeShapes` (as in ``other.mode_shapes``) reuses a basis, so that two
        models share coordinates.

    Attributes
    ----------
    params : TLFMParameters
    n_modes : int
    nq : int
        Number of generalised coordinates, ``2 + 2 * n_modes``.
    mode_shapes : tuple of ModeShapes
        The basis of link 1 and of link 2.
    mode_shape_kind : str

    See Also
    --------
    plant : The model as a python-control system.
    mode_shapes : The assumed-mode bases of the links.
    TLFMParameters : The physical parameters of the arm.

    Notes
    -----
    Every state-dependent method accepts batches: ``q`` and ``qd`` of shape
    ``(..., nq)`` broadcast against each other, and results carry the
    leading dimensions.  See the module documentation for the derivation.

    References
    ----------
    .. [1] A. De Luca and B. Siciliano, "Closed-form dynamic model of planar
       multilink lightweight robots", *IEEE Transactions on Systems, Man,
       and Cybernetics*, vol. 21, no. 4, pp. 826-839, 1991.
    .. [2] K. Lochan and B. K. Roy, "Trajectory tracking control of an AMM
       modelled TLFM using backstepping method", *International Journal of
       Control Theory and Applications*.

    Examples
    --------
    >>> import numpy as np
    >>> from tlfm import TLFMModel
    >>> model = TLFMModel()
    >>> q = np.zeros(model.nq)
    >>> model.forward_dynamics(q, q, tau=[0.1, 0.0]).shape
    (6,)
    """

    def __init__(self, params=None, n_modes=2, mode_shapes="clamped-free"):
        if params is None:
            params = TLFMParameters.paper()
        if not isinstance(params, TLFMParameters):
            raise TypeError("params must be a TLFMParameters instance or None, "
                            f"got {type(params).__name__}")
        self.params = params
        self.n_modes = check_positive_int("n_modes", n_modes)
        self.nq = 2 + 2 * self.n_modes
        if isinstance(mode_shapes, str):
            check_choice("mode_shapes", mode_shapes, MODE_SHAPE_KINDS)
            self.mode_shape_kind = mode_shapes
            self.mode_shapes = default_shapes(params, self.n_modes, mode_shapes)
        else:
            shapes = tuple(mode_shapes)
            if (len(shapes) != 2
                    or not all(isinstance(s, ModeShapes) for s in shapes)
                    or any(s.n_modes != self.n_modes for s in shapes)):
                raise ValueError(
                    "mode_shapes must be 'clamped-free', 'clamped-mass' or a "
                    f"pair of ModeShapes with n_modes={self.n_modes} each; got "
                    f"{mode_shapes!r}")
            self.mode_shapes = shapes
            kinds = {s.kind for s in shapes}
            self.mode_shape_kind = kinds.pop() if len(kinds) == 1 else "mixed"
        self._m = assemble(params, self.mode_shapes)
        self._rates = None
        self._kernel = None
        self._frictionless = None

    @classmethod
    def from_source(cls, source, n_modes=None, mode_shapes="clamped-free"):
        """A model from parameters, a model, or a system that carries one.

        Parameters
        ----------
        source : TLFMParameters, TLFMModel, object with a ``model`` or None
            Parameters build a model (the paper's if None); a model is
            returned as it is; a system such as a `tlfm.TLFMPlant` gives
            its ``model``.
        n_modes : int, optional
            Modes per link of a model built from parameters (2 if None); a
            given model must have this many.
        mode_shapes : {"clamped-free", "clamped-mass"}, default "clamped-free"
            Basis of a model built from parameters.

        Returns
        -------
        TLFMModel

        Raises
        ------
        TypeError
            If ``source`` is none of the above.
        ValueError
            If a given model has another number of modes than ``n_modes``.

        Examples
        --------
        >>> import tlfm
        >>> arm = tlfm.plant(n_modes=3)
        >>> tlfm.TLFMModel.from_source(arm) is arm.model
        True
        >>> tlfm.TLFMModel.from_source(None).n_modes
        2
        """
        model = getattr(source, "model", source)
        if isinstance(model, TLFMModel):
            if n_modes is not None and model.n_modes != n_modes:
                raise ValueError(f"the model has n_modes={model.n_modes}, but "
                                 f"n_modes={n_modes}")
            return model
        if source is None or isinstance(source, TLFMParameters):
            return cls(source, n_modes=2 if n_modes is None else n_modes,
                       mode_shapes=mode_shapes)
        raise TypeError("params must be a TLFMParameters, a TLFMModel, a "
                        f"system with a TLFMModel or None, got {source!r}")

    def __repr__(self):
        return (f"TLFMModel(n_modes={self.n_modes}, "
                f"mode_shapes={self.mode_shape_kind!r})")

    @property
    def matrices(self):
        """The model's constant arrays (a `tlfm.model.ModelMatrices`, read-only).

        What an evaluator of :math:`N` and :math:`h` needs besides the
        state (for a compiled evaluator); `mass_and_forces` is the numpy
        evaluation of the same arrays.
        """
        return self._m

    def compiled_kernel(self):
        """The model's compiled evaluator, or None on the numpy path.

        The optional compiled core (``pip install "tlfm-control[fast]"``)
        evaluates the same arrays (`matrices`) as `mass_and_forces`; its
        kernels compile on their first use on a machine (announced if it
        takes more than a second) and load from numba's cache afterwards.

        Returns
        -------
        tlfm._compiled.model.ModelKernel or None
            Built once per model; None when the compiled core is disabled
            (numba missing, or ``TLFM_COMPILED=0``).
        """
        if not _compiled.enabled():
            return None
        if self._kernel is None:
            from ._compiled.model import ModelKernel
            kernel = ModelKernel(self._m, (self.params.L1, self.params.L2))
            with _compiled.announced("the model's compiled kernels"):
                kernel.warm_up()                # compile, or load from the cache
            self._kernel = kernel
        return self._kernel

    def frictionless(self):
        """The same arm without its joints' friction (same basis).

        What the sampled loops integrate between the friction's impulses
        (`tlfm.sampling.coulomb_projection`): there the Coulomb law is
        applied exactly, not through its regularisation.

        Returns
        -------
        TLFMModel
            ``self`` if no joint has friction; else a model with ``coulomb1 =
            coulomb2 = stiction1 = stiction2 = 0``, built once.

        Examples
        --------
        >>> import tlfm
        >>> model = tlfm.TLFMModel(tlfm.TLFMParameters.paper().replace(coulomb1=0.2))
        >>> model.frictionless().params.coulomb1, model.frictionless() is model
        (0.0, False)
        """
        if not self._m.has_friction:
            return self
        if self._frictionless is None:
            self._frictionless = TLFMModel(self.params.replace(coulomb1=0.0, coulomb2=0.0,
                                                               stiction1=0.0, stiction2=0.0),
                                           self.n_modes, self.mode_shapes)
        return self._frictionless

    def pack_kernel(self, pack):
        """Write the model's arrays into a compiled-core pack; its record.

        How a model enters a compiled loop or law (`tlfm._compiled.pack`):
        the record that `tlfm._compiled.model.terms` reads.

        Parameters
        ----------
        pack : tlfm._compiled.pack.Pack
            The pack being built (of a loop, or of the law alone).

        Returns
        -------
        int
            The model's record in ``pack``.
        """
        from ._compiled.model import pack_model
        return pack_model(pack, self._m)

    # ------------------------------------------------------------------
    # Argument handling
    # ------------------------------------------------------------------
    # Shapes are checked on the way in; finiteness is checked once, on the
    # way out (`_checked`), which costs one pass instead of one per argument.
    def _q(self, name, value):
        arr = np.asarray(value)
        if not np.iscomplexobj(arr):          # complex: complex-step input
            arr = arr.astype(float, copy=False)
        if arr.shape[-1:] != (self.nq,):
            raise ValueError(f"{name} must have trailing shape ({self.nq},) "
                             f"(nq = 2 + 2 n_modes), got shape {arr.shape}")
        return arr

    def _state(self, q, qd):
        """Checked, broadcast (q, qd) as one state array (..., 2 nq)."""
        q, qd = self._q("q", q), self._q("qd", qd)
        if q.shape != qd.shape:
            q, qd = np.broadcast_arrays(q, qd)
        return np.concatenate((q, qd), axis=-1)

    @staticmethod
    def _tau(name, value):
        arr = np.asarray(value, dtype=float)
        if arr.ndim and arr.shape[-1] != 2:
            raise ValueError(f"{name} must have trailing shape (2,) (one torque "
                             f"per joint) or be a scalar, got shape {arr.shape}")
        return arr

    @staticmethod
    def _checked(result, **inputs):
        """Return ``result`` if finite, else raise naming a non-finite input."""
        if np.isfinite(result).all():
            return result
        for name, value in inputs.items():
            as_float_array(name, value)          # raises for NaN or inf
        raise FloatingPointError("model evaluation overflowed for finite "
                                 "inputs (state far outside the model's range)")

    # ------------------------------------------------------------------
    # Core evaluation (no argument checks: the hot path of simulations)
    #
    # The scalar algebra is written once for both one state (Python floats,
    # fast for an integrator calling with one state) and a batch (arrays of
    # the batch): `tlfm._dynamics.weights_and_rates` serves both.
    # ------------------------------------------------------------------
    def _one(self, x):
        return evaluate_one(self._m, x)

    def _evaluate(self, x):
        """N(q) and h(q, qd) at real or complex states (..., 2 nq)."""
        if x.ndim == 1 and x.dtype == float:
            N, coeff, _ = self._one(x)
            return N, np.array(coeff) @ self._m.H_rows
        return self._evaluate_batch(x)

    def _evaluate_batch(self, x):
        return evaluate_batch(self._m, x)

    def _accelerations_one(self, x, u):
        # One product gives b u - g: coefficients of h, the state and the
        # torques against the stacked rows (H; K, D; -b^T), negated.
        N, coeff, xl = self._one(x)
        rhs = np.array(coeff + xl + u.tolist()) @ self._m.rhs_rows
        if self._m.has_friction:
            rhs[:2] -= friction_torques(self._m, x[self.nq:self.nq + 2])
        if self._m.has_torque_bias:
            rhs[:2] += self._m.torque_bias
        return solve_spd(N, rhs, "mass matrix")

    # ------------------------------------------------------------------
    # Evaluation API for simulations (the hot path: trailing shapes are
    # checked, finiteness is not; `forward_dynamics` checks everything)
    # ------------------------------------------------------------------
    def _x(self, x):
        # Complex states pass (complex-step derivatives); they take the
        # batch path, whose algebra is numpy operations only.
        x = np.asarray(x)
        if not np.iscomplexobj(x):
            x = x.astype(float, copy=False)
        if x.shape[-1:] != (2 * self.nq,):
            raise ValueError(f"x must have trailing shape ({2 * self.nq},) "
                             f"(the state (q, qd)), got shape {x.shape}")
        return x

    def mass_and_forces(self, x):
        r"""Mass matrix and all other terms of eq (3) at states ``x``, in one call.

        .. math:: N(q), \qquad g(q, \dot q) = h(q, \dot q) + K q + D \dot q
                  + b f(\dot\theta) - b \tau_b,

        so that eq (3) reads :math:`N\ddot q + g = b(\tau + \tau_d)`.  This
        is the evaluation a simulation or a controller needs once per
        right-hand side; it checks the trailing shape but not finiteness
        (see `forward_dynamics` for a fully checked call).

        Parameters
        ----------
        x : array_like, shape (..., 2 nq)
            States :math:`(q, \dot q)`.

        Returns
        -------
        N : ndarray, shape (..., nq, nq)
        g : ndarray, shape (..., nq)

        Examples
        --------
        >>> import numpy as np
        >>> from tlfm import TLFMModel
        >>> model = TLFMModel()
        >>> x = np.zeros(12); x[2] = 1e-3           # link 1 bent, at rest
        >>> N, g = model.mass_and_forces(x)
        >>> bool(np.allclose(g, model.stiffness_matrix() @ x[:6]))
        True
        """
        x = self._x(x)
        if x.dtype == float and (kernel := self.compiled_kernel()) is not None:
            return kernel.mass_and_forces(x)
        if x.ndim == 1 and x.dtype == float:
            N, coeff, xl = self._one(x)
            g = np.array(coeff + xl) @ self._m.G_rows
        else:
            N, h = self._evaluate_batch(x)
            g = h + x @ self._m.KD
        if self._m.has_friction:
            g[..., :2] += friction_torques(self._m, x[..., self.nq:self.nq + 2])
        if self._m.has_torque_bias:
            g[..., :2] -= self._m.torque_bias
        return N, g

    def accelerations_from(self, N, g, u):
        r"""Accelerations :math:`\ddot q = N^{-1}(b u - g)` from evaluated terms.

        Parameters
        ----------
        N : ndarray, shape (..., nq, nq)
            Mass matrices, e.g. from `mass_and_forces`.
        g : ndarray, shape (..., nq)
            The other terms of eq (3), from `mass_and_forces`.
        u : array_like, shape (..., 2) or scalar
            Total joint torques :math:`\tau + \tau_d` [N m].

        Returns
        -------
        ndarray, shape (..., nq)

        Raises
        ------
        numpy.linalg.LinAlgError
            If a mass matrix is not positive definite (a state far outside
            the model's range).
        """
        g = np.asarray(g)
        if (g.shape == (self.nq,) and g.dtype == float and np.shape(u) == (2,)
                and N.dtype == float and (kernel := self.compiled_kernel()) is not None):
            return kernel.accelerations_from(N, g, u)
        rhs = -g                   # a new array (complex kept)
        rhs[..., :2] += u
        return solve_spd(N, rhs, "mass matrix")

    def accelerations(self, x, u):
        r"""Accelerations of eq (3) at states ``x`` under joint torques ``u``.

        The right-hand side a simulation integrates,
        :math:`\ddot q = N(q)^{-1}(b u - h - K q - D\dot q)`, evaluated
        without argument checks beyond the trailing shapes (see
        `forward_dynamics` for a fully checked call with separate ``q``,
        ``qd``, ``tau`` and ``tau_d``).  Complex states are accepted (for
        complex-step derivatives).

        Parameters
        ----------
        x : array_like, shape (..., 2 nq)
            States :math:`(q, \dot q)`.
        u : array_like, shape (..., 2)
            Total joint torques :math:`\tau + \tau_d` [N m], with the leading
            dimensions of ``x``.

        Returns
        -------
        ndarray, shape (..., nq)

        Examples
        --------
        >>> import numpy as np
        >>> from tlfm import TLFMModel
        >>> model = TLFMModel()
        >>> x, u = np.zeros(12), np.array([0.1, 0.0])
        >>> bool(np.allclose(model.accelerations(x, u),
        ...                  model.forward_dynamics(x[:6], x[6:], u)))
        True
        """
        x = self._x(x)
        u = np.asarray(u)
        if (x.dtype == float and u.shape[:-1] == x.shape[:-1]
                and (kernel := self.compiled_kernel()) is not None):
            return kernel.accelerations(x, u)
        if x.ndim == 1 and u.ndim == 1 and x.dtype == float:
            return self._accelerations_one(x, u.astype(float, copy=False))
        return self.accelerations_from(*self.mass_and_forces(x), u)

    # ------------------------------------------------------------------
    # Public, checked API
    # ------------------------------------------------------------------
    def mass_matrix(self, q):
        """Mass (inertia) matrix N(q) of eq (3).

        Parameters
        ----------
        q : array_like, shape (..., nq)
            Generalised coordinates.

        Returns
        -------
        ndarray, shape (..., nq, nq)
            Symmetric positive definite.
        """
        q = self._q("q", q)
        x = np.concatenate((q, np.zeros_like(q)), axis=-1)
        return self._checked(self._evaluate(x)[0], q=q)

    def velocity_terms(self, q, qd):
        r"""Coriolis and centrifugal vector h(q, q̇) of eq (3).

        Parameters
        ----------
        q, qd : array_like, shape (..., nq)
            Coordinates and velocities.

        Returns
        -------
        ndarray, shape (..., nq)
            :math:`h = \dot N \dot q - \tfrac12 \partial_q(\dot q^\top N
            \dot q)`.
        """
        x = self._state(q, qd)
        return self._checked(self._evaluate(x)[1], q=q, qd=qd)

    def stiffness_matrix(self):
        """Stiffness matrix K of eq (3), ``diag(0, 0, K1, K2)``.

        Returns
        -------
        ndarray, shape (nq, nq)
        """
        return self._m.K.copy()

    def damping_matrix(self):
        """Damping matrix D of eq (3): ``Beq`` on the joints, modal damping.

        The joints' Coulomb friction, a nonlinear term, is not in it (see
        the module notes).

        Returns
        -------
        ndarray, shape (nq, nq)
        """
        return self._m.D.copy()

    def input_matrix(self):
        """Input matrix b of eq (4): joint torques act on the joint angles.

        Returns
        -------
        ndarray, shape (nq, 2)
        """
        return self._m.b.copy()

    def forward_dynamics(self, q, qd, tau, tau_d=0.0):
        r"""Accelerations from eq (3).

        .. math:: \ddot q = N(q)^{-1}\big(b(\tau + \tau_d - f(\dot\theta))
                  - h(q, \dot q) - K q - D \dot q\big)

        Parameters
        ----------
        q, qd : array_like, shape (..., nq)
            Coordinates and velocities.
        tau : array_like, shape (..., 2) or scalar
            Joint torques [N m].
        tau_d : array_like, shape (..., 2) or scalar, default 0
            Disturbance torques [N m].

        Returns
        -------
        ndarray, shape (..., nq)
            :math:`\ddot q`, with the leading dimensions of the broadcast
            arguments.

        Raises
        ------
        ValueError
            If an argument has the wrong trailing shape or is not finite.
        """
        u = self._tau("tau", tau) + self._tau("tau_d", tau_d)
        x = self._state(q, qd)
        if u.shape[:-1] != x.shape[:-1]:
            lead = np.broadcast_shapes(x.shape[:-1], u.shape[:-1])
            x = np.broadcast_to(x, lead + x.shape[-1:])
            u = np.broadcast_to(u, lead + (2,))
        return self._checked(self.accelerations(x, u), q=q, qd=qd, tau=tau,
                             tau_d=tau_d)

    def equivalent(self, other):
        """Whether ``other`` has the same parameters in the same basis.

        Two equivalent models evaluate identically, so that a controller's
        nominal model equivalent to the plant's may share its evaluations.

        Parameters
        ----------
        other : TLFMModel
            The model to compare with.

        Returns
        -------
        bool

        Examples
        --------
        >>> from tlfm import TLFMModel
        >>> a, b = TLFMModel(), TLFMModel()
        >>> a.equivalent(b), a.equivalent(TLFMModel(a.params.replace(Mp=0.3)))
        (True, False)
        """
        return other is self or (isinstance(other, TLFMModel)
                                 and other.params == self.params
                                 and self.same_basis(other))

    def same_basis(self, other):
        """Whether ``other`` uses the same assumed-mode basis (coordinates).

        Parameters
        ----------
        other : TLFMModel
            The model to compare with.

        Returns
        -------
        bool
        """
        return (self.n_modes == other.n_modes and all(
            a is b or (np.array_equal(a.beta, b.beta)
                       and np.array_equal(a.coefficients, b.coefficients))
            for a, b in zip(self.mode_shapes, other.mode_shapes)))
