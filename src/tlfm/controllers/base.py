r"""Tracking controllers as python-control systems, and the law protocol.

Every controller of `tlfm.controllers` is a `TrackingController`: a static
`control.NonlinearIOSystem` that evaluates a *tracking law* on the reference
and the plant state.  A tracking law is any object with

``law(x, reference, terms=None) -> (tau, e1, e2, V)``
    the torque [N m], the law's first and second errors and its Lyapunov
    (or energy) function at plant states ``x`` of shape (..., 2 nq) and
    references ``(theta_d, dtheta_d, ddtheta_d)`` of shape (..., 6),
    batched over leading dimensions; ``terms`` is ``(N, g)`` of the law's
    nominal model at ``x`` (`tlfm.TLFMModel.mass_and_forces`) when the
    caller has them;
``law.model``
    the `tlfm.TLFMModel` the law evaluates, or None if it uses none;

and optionally

``law.commanded_accelerations(x, reference, terms) -> (errors, qdd)``
    for exact computed-torque laws, the accelerations a plant equal to the
    nominal model has under the law's torque (the fused loop then skips a
    solve);
``law.gains`` and ``law.with_gains(**gains)``
    the law's tunable gains, as a dict, and a copy with some changed: the
    controller then lists them in its ``params``, so that
    ``params={"c1": ...}`` of `control.input_output_response` sweeps them;
``law.pack_kernel(pack) -> record``
    the law's entry into the optional compiled core: it writes the law's
    constants into the core's pack and returns the record its kernel reads
    (`tlfm._compiled.laws` says how a law gets a kernel).  A law without it,
    or a subclass that overrides a method of the class whose
    ``pack_kernel`` it inherits, runs its loops on the numpy path and says so
    (`tlfm.NumpyPathWarning`).

`tracking_controller` wraps any such law, a user's included; `closed_loop`
and the sampled loops fuse a `TrackingController` with the default ports
(see `tlfm.scenarios.FusedClosedLoop`) and interconnect anything else.
"""

from __future__ import annotations

import numpy as np
from control import NonlinearIOSystem

from .._names import REFERENCE_SIGNALS, indexed, state_names
from .._validation import check_positive_int

__all__ = ["TrackingController", "tracking_controller", "nominal_model",
           "CONTROLLER_OUTPUTS"]

#: The outputs of every tracking controller, in order.
CONTROLLER_OUTPUTS = tuple(indexed("tau", 2) + indexed("e1", 2) + indexed("e2", 2)
                           + ["V"])


def _same(a, b):
    return a is b or np.array_equal(a, b)


class TrackingController(NonlinearIOSystem):
    """A static controller evaluating a tracking law (see the module notes).

    Create it with `tracking_controller` or one of the controller
    factories.

    Parameters
    ----------
    law : object
        A tracking law.
    n_modes : int
        Modes per link of the plant state the law reads.
    inputs, outputs : list of str
        Port names (the reference then the plant state; the outputs of
        `CONTROLLER_OUTPUTS`, renamed if asked).
    name : str
        System name.

    Attributes
    ----------
    law : object
        The law with the construction gains.
    n_modes : int

    Examples
    --------
    >>> import numpy as np, tlfm
    >>> ctrl = tlfm.backstepping_controller()
    >>> sorted(ctrl.params)                     # the gains, for sweeps
    ['c1', 'c2']
    >>> faster = ctrl.law_for({"c1": [4.0, 40.0]})
    >>> faster.c1.diagonal(), ctrl.law.c1.diagonal()
    (array([ 4., 40.]), array([ 2., 40.]))
    """

    def __init__(self, law, n_modes, inputs, outputs, name):
        self.law = law
        self.n_modes = n_modes
        self._nx = 2 * (2 + 2 * n_modes)
        gains = dict(getattr(law, "gains", {}) or {})
        self._gain_names = tuple(gains)
        self._last = (tuple(gains.values()), law)
        super().__init__(None, self._output, inputs=inputs, outputs=outputs,
                         params=gains, name=name)

    def law_for(self, params=None):
        """The law with the gains of a ``params`` dict (cached).

        Parameters
        ----------
        params : mapping, optional
            Gains by name (other keys are ignored); the construction gains
            if None.

        Returns
        -------
        object
            The law, rebuilt through ``law.with_gains`` when a gain differs.
        """
        if not self._gain_names or params is None:
            return self.law
        values = tuple(params.get(k, self.params[k]) for k in self._gain_names)
        last_values, last_law = self._last
        if all(_same(a, b) for a, b in zip(values, last_values)):
            return last_law
        law = self.law.with_gains(**dict(zip(self._gain_names, values)))
        self._last = (values, law)
        return law

    def _output(self, t, x, u, params):
        tau, e1, e2, V = self.law_for(params)(u[6:6 + self._nx], u[:6])
        return np.concatenate((tau, e1, e2, [V]))

    @property
    def default_ports(self):
        """Whether the ports are the defaults, which the fused loops require.

        The defaults: the reference and the plant state in,
        `CONTROLLER_OUTPUTS` out.
        """
        return (list(self.input_labels) == REFERENCE_SIGNALS + state_names(self.n_modes)
                and tuple(self.output_labels) == CONTROLLER_OUTPUTS)


def tracking_controller(law, n_modes=2, *, inputs=None, outputs=None,
                        name="controller"):
    r"""A tracking law as a static `control.NonlinearIOSystem`.

    .. math:: (\tau, e_1, e_2, V) = \mathrm{law}(x, r), \qquad
              r = (\theta_d, \dot\theta_d, \ddot\theta_d)

    Parameters
    ----------
    law : object
        A tracking law (see `tlfm.controllers.base`): callable as
        ``law(x, reference, terms=None)`` with a ``model`` attribute.
    n_modes : int, default 2
        Modes per link of the plant state the law reads.
    inputs : list of str, optional
        Input names; the reference then the plant state signals
        (``theta_d[i]``, ``dtheta_d[i]``, ``ddtheta_d[i]``, ``theta[i]``,
        ``delta[j]``, ``dtheta[i]``, ``ddelta[j]``) if None.  Renamed ports
        connect by their new names (e.g. an estimate ``theta_hat[i]``) and
        are not fused.
    outputs : list of str, optional
        Output names; ``tau[i]``, ``e1[i]``, ``e2[i]``, ``V`` if None.
    name : str, default "controller"
        System name.

    Returns
    -------
    TrackingController
        Static, with the ports above; ``params`` holds the law's gains
        (``law.gains``), which ``params=`` at simulation time overrides.

    Raises
    ------
    TypeError
        If ``law`` is not callable or has no ``model`` attribute.
    ValueError
        If a port list has the wrong length.

    Examples
    --------
    A law of one's own runs in the fused loop like the package's laws:

    >>> import numpy as np, tlfm
    >>> class Stiff:
    ...     model = None                         # uses no model
    ...     def __call__(self, x, reference, terms=None):
    ...         e = reference[..., :2] - x[..., :2]
    ...         de = reference[..., 2:4] - x[..., 6:8]
    ...         return 50 * e + 5 * de, e, de, 0.5 * (e * e).sum(-1)
    >>> ctrl = tlfm.tracking_controller(Stiff())
    >>> loop = tlfm.closed_loop(tlfm.plant(), ctrl, tlfm.paper_trajectory())
    >>> type(loop).__name__
    'FusedClosedLoop'
    """
    if not callable(law) or not hasattr(law, "model"):
        raise TypeError("law must be callable as law(x, reference, terms=None) "
                        f"and have a 'model' attribute, got {law!r}")
    n_modes = check_positive_int("n_modes", n_modes)
    default_in = REFERENCE_SIGNALS + state_names(n_modes)
    inputs = default_in if inputs is None else list(inputs)
    outputs = list(CONTROLLER_OUTPUTS) if outputs is None else list(outputs)
    if len(inputs) != len(default_in):
        raise ValueError(f"inputs must name {len(default_in)} signals (the "
                         f"reference, then the plant state), got {len(inputs)}")
    if len(outputs) != len(CONTROLLER_OUTPUTS):
        raise ValueError(f"outputs must name {len(CONTROLLER_OUTPUTS)} signals "
                         f"(tau, e1, e2, V), got {len(outputs)}")
    if not isinstance(name, str):
        raise TypeError(f"name must be a string, got {name!r}")
    return TrackingController(law, n_modes, inputs, outputs, name)


def nominal_model(controller):
    """The model a controller's law is built on, or None.

    A `TrackingController`'s law carries its nominal `tlfm.TLFMModel`
    (``controller.law.model``); LQR, PD and any other system carry none.

    Parameters
    ----------
    controller : control.InputOutputSystem
        Any controller.

    Returns
    -------
    TLFMModel or None

    Examples
    --------
    >>> import tlfm
    >>> from tlfm.controllers.base import nominal_model
    >>> nominal_model(tlfm.backstepping_controller())
    TLFMModel(n_modes=2, mode_shapes='clamped-free')
    >>> print(nominal_model(tlfm.lqr_controller()))
    None
    """
    return getattr(getattr(controller, "law", None), "model", None)
