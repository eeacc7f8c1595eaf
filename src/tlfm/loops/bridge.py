r"""The bridge between the loops' blocks and the optional compiled core.

The compiled kernels (`tlfm._compiled`) take arrays: a float array ``F``
and an integer array ``I`` in which each component (a model, a law, a
reference, a disturbance, an event, a whole loop) has a *record*
(`tlfm._compiled.pack`, layouts in `tlfm._compiled.codes`).  This module
packs the package's objects into them, reading only their documented public
attributes:

* a `tlfm.TLFMModel` and each tracking law pack themselves
  (``pack_kernel(pack)``, see `tlfm.controllers.base`); `law_record`
  checks that the law's class may use the kernel it inherits;
* references (`pack_trajectory`), disturbances (`pack_disturbance`) and the
  divergence event (`event_record`) are packed here, by their exact class;
* `loop_kernel` packs a fused loop (`tlfm.loops.fused.FusedClosedLoop`),
  `arm_kernel` the arm of a sampled loop.

Each returns None for a block without a kernel, and its loop then runs on
the numpy path, whole.  A law that cannot be compiled says so, once per
class, with a `NumpyPathWarning`: a new law, or a subclass that overrides
what its parent's kernel computes, never falls back silently.

Kernels compile on their first call (or load from numba's cache), the
first loop or arm kernel of a process announcing a wait of more than a
second; `tlfm.loops.prepare_compiled` compiles them all ahead of use.
"""

from __future__ import annotations

import warnings

import numpy as np

from .. import _compiled
from .._compiled import codes
from ..signals import DisturbanceSignal
from ..trajectories import ExponentialTrajectory, QuinticTrajectory

# The packers (law_record, pack_trajectory, pack_disturbance, pack_loop,
# event_record, loop_kernel, arm_kernel) serve the loops; the names below
# are what a user meets.
__all__ = ["NumpyPathWarning", "law_kernel_refusal", "compiled_torque"]

# Methods a subclass may define without changing what its parent's kernel
# computes: they build the law, they do not evaluate it.
_CONSTRUCTION = frozenset({"__init__", "__repr__", "_with_gains", "with_gains"})
_warned = set()
_first_use = {"loop": True, "arm": True}


class NumpyPathWarning(RuntimeWarning):
    """A loop runs on the numpy path although the compiled core is enabled.

    Issued once per law class: the law has no ``pack_kernel`` method, or it
    overrides a method of the class whose kernel it would inherit (so that
    the kernel would compute another law's torque).  The run is correct,
    only slower.

    Examples
    --------
    A law of one's own, without a ``pack_kernel``, in a fused loop:

    >>> import warnings, tlfm
    >>> class Hold:
    ...     model = None
    ...     def __call__(self, x, reference, terms=None):
    ...         e = reference[..., :2] - x[..., :2]
    ...         return 20 * e - 2 * x[..., 6:8], e, e, 0 * e[..., 0]
    >>> loop = tlfm.closed_loop(tlfm.plant(), tlfm.tracking_controller(Hold()),
    ...                         tlfm.paper_trajectory())
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     kernel = loop.compiled_kernel()
    >>> kernel is None
    True
    >>> [str(w.message).split(":")[0] for w in caught
    ...  if issubclass(w.category, tlfm.NumpyPathWarning)] in (
    ...     [], ["Hold has no pack_kernel method"])  # [] without numba
    True
    """


def _defining_class(cls, name):
    # The class of cls's MRO whose own namespace defines name.
    return next((c for c in cls.__mro__ if name in vars(c)), None)


def law_kernel_refusal(law):
    """Why a law's class cannot use a compiled kernel, or None if it can.

    Parameters
    ----------
    law : object
        A tracking law (`tlfm.controllers.base`).

    Returns
    -------
    str or None
        The reason, naming the class; None when its ``pack_kernel`` is its
        own or inherited from a class none of whose methods it overrides.

    Examples
    --------
    >>> import tlfm
    >>> from tlfm.loops.bridge import law_kernel_refusal
    >>> law = tlfm.backstepping_controller().law
    >>> print(law_kernel_refusal(law))
    None
    >>> class Softer(type(law)):
    ...     def __call__(self, x, reference, terms=None):
    ...         tau, *rest = super().__call__(x, reference, terms)
    ...         return (0.5 * tau, *rest)
    >>> law_kernel_refusal(Softer(law.model, law.c1, law.c2))
    'Softer overrides __call__ of BacksteppingLaw, whose kernel it would inherit'
    """
    cls = type(law)
    owner = _defining_class(cls, "pack_kernel")
    if owner is None:
        return f"{cls.__name__} has no pack_kernel method"
    own = {name for name, value in vars(owner).items() if callable(value)}
    own |= {"__call__", "commanded_accelerations"}
    for sub in cls.__mro__[:cls.__mro__.index(owner)]:
        overridden = sorted((own & set(vars(sub))) - _CONSTRUCTION)
        if overridden:
            return (f"{cls.__name__} overrides {', '.join(overridden)} of "
                    f"{owner.__name__}, whose kernel it would inherit")
    return None


def law_record(pack, law):
    """The record of a law, or None (with a `NumpyPathWarning` once per class).

    Parameters
    ----------
    pack : tlfm._compiled.pack.Pack
    law : object
        A tracking law.

    Returns
    -------
    int or None
    """
    reason = law_kernel_refusal(law)
    if reason is None:
        return law.pack_kernel(pack)
    if type(law) not in _warned:
        _warned.add(type(law))
        warnings.warn(f"{reason}: its loops run on the numpy path (correct, "
                      "several times slower)", NumpyPathWarning, stacklevel=3)
    return None


def pack_trajectory(pack, trajectory):
    """The record of a reference, or None if its class has no kernel.

    Parameters
    ----------
    pack : tlfm._compiled.pack.Pack
    trajectory : tlfm.trajectories.Trajectory

    Returns
    -------
    int or None
    """
    if type(trajectory) is ExponentialTrajectory:
        return pack.record([codes.EXPONENTIAL, pack.array(trajectory.constants),
                            pack.array(trajectory.amplitudes),
                            pack.array(trajectory.rates)])
    if type(trajectory) is QuinticTrajectory:
        return pack.record([codes.QUINTIC, pack.array(trajectory.start),
                            pack.array(trajectory.stop),
                            pack.array([trajectory.duration, trajectory.t0])])
    return None


def pack_disturbance(pack, signal):
    """The record of a disturbance signal, or None if it has no kernel.

    Parameters
    ----------
    pack : tlfm._compiled.pack.Pack
    signal : tlfm.signals.DisturbanceSignal or None
        None: the loop's held inputs (a `~tlfm._compiled.codes.HELD` record).

    Returns
    -------
    int or None
        None for a callable or random signal.
    """
    if signal is None:
        return pack.record([codes.HELD, 0, 0])
    kind = codes.DISTURBANCE_KINDS.get(signal.kind)
    if type(signal) is not DisturbanceSignal or kind is None:
        return None
    return pack.record([kind, pack.array(signal.amplitude), pack.array(
        [signal.start, signal.frequency, signal.phase, signal.duration])])


def pack_loop(pack, loop, model, law, shared):
    """Write a fused loop's blocks into ``pack``; its record, or None.

    Parameters
    ----------
    pack : tlfm._compiled.pack.Pack
    loop : FusedClosedLoop
    model : TLFMModel
        The plant's model for the simulation's parameters.
    law : object
        The law for the simulation's parameters.
    shared : bool
        Whether the law's nominal model is the plant's (the loop's rule).

    Returns
    -------
    int or None
        The record of `tlfm._compiled.loop.LOOP_RECORD` (with the loop's
        ``projection`` onto the law's model, if any); None if a block has
        no kernel, or the law's model has more coordinates than the arm
        (said by a `NumpyPathWarning`): the loop then runs on the numpy
        path.
    """
    if loop.noise is not None:
        return None
    projection = getattr(loop, "projection", None)
    if projection is not None and projection.shape[0] > projection.shape[1]:
        # The kernels' scratch is sized by the plant's coordinates.
        warnings.warn("a controller on more modes than the arm: its loop runs on "
                      "the numpy path (correct, several times slower)",
                      NumpyPathWarning, stacklevel=3)
        return None
    law_rec = law_record(pack, law)
    if law_rec is None:
        return None
    use_commanded = shared and getattr(law, "commanded_accelerations", None) is not None
    if use_commanded and pack.ints[law_rec] != codes.BACKSTEPPING:
        return None
    traj_rec = pack_trajectory(pack, loop.trajectory.trajectory)
    signal = None if loop.disturbance is None else loop.disturbance.signal
    dist_rec = pack_disturbance(pack, signal)
    if traj_rec is None or dist_rec is None:
        return None
    proj_rec = -1 if projection is None else pack.array(projection)
    return pack.record([model.pack_kernel(pack), law_rec, traj_rec, dist_rec,
                        int(shared), int(use_commanded), proj_rec])


def event_record(pack, event):
    """The record of a `tlfm.loops.divergence_event`, or None.

    Reads the event's documented attributes (``plant``, ``trajectory``,
    ``tip_angle``, ``max_steps``); None for any other event or a reference
    without a kernel.

    Parameters
    ----------
    pack : tlfm._compiled.pack.Pack
    event : callable

    Returns
    -------
    int or None
        The record of `tlfm._compiled.solvers.EVENT_RECORD`.
    """
    needed = ("plant", "trajectory", "tip_angle", "max_steps")
    if not all(hasattr(event, a) for a in needed):
        return None
    traj = pack_trajectory(pack, event.trajectory.trajectory)
    if traj is None:
        return None
    tip = -1
    if event.tip_angle is not None:
        tip = pack.array(event.plant.model.tip_deflection_matrix / event.tip_angle)
    budget = -1 if event.max_steps is None else event.max_steps
    return pack.record([traj, tip, budget, event.plant.model.nq])


def loop_kernel(loop, model, law, shared, event=None):
    """The compiled right-hand side of a fused loop, or None (numpy path).

    Parameters
    ----------
    loop : FusedClosedLoop
    model : TLFMModel
        The plant's model for the simulation's parameters.
    law : object
        The law for them.
    shared : bool
        Whether the law's nominal model is the plant's.
    event : callable, optional
        A `tlfm.loops.divergence_event` to pack with it, for the compiled
        integrators.

    Returns
    -------
    tlfm._compiled.loop.LoopKernel or None
        None if a block has no kernel or the compiled core is disabled.
    """
    if not _compiled.enabled():
        return None
    from .._compiled.loop import LoopKernel
    from .._compiled.pack import Pack
    pack = Pack()
    record = pack_loop(pack, loop, model, law, shared)
    if record is None:
        return None
    event_rec = None if event is None else event_record(pack, event)
    kernel = LoopKernel(*pack.finish(), record, event_rec, loop.ninputs)
    if _first_use["loop"]:
        # The first loop of a process compiles (or loads) the loop's
        # kernels: announced when slow, as nothing else would say why.
        with _compiled.announced("the compiled loop"):
            kernel(0.0, np.zeros(2 * model.nq), kernel.held)
        _first_use["loop"] = False
    return kernel


def arm_kernel(model, signal):
    """The compiled arm of a sampled loop, or None (numpy path).

    Parameters
    ----------
    model : TLFMModel
        The arm; its joints' friction, if any, is applied by the
        kernel's impulses (``tlfm.sampling.coulomb_projection``) on the arm
        without it (`tlfm.TLFMModel.frictionless`).
    signal : tlfm.signals.DisturbanceSignal or None
        The disturbance block's signal, evaluated at the stage times; None
        when the held torque already includes the disturbance inputs.

    Returns
    -------
    tlfm._compiled.sampled.ArmKernel or None
        None if the disturbance has no kernel or the core is disabled.
    """
    if not _compiled.enabled():
        return None
    from .._compiled.pack import Pack
    from .._compiled.sampled import ArmKernel
    pack = Pack()
    dist = pack_disturbance(pack, signal)
    if dist is None:
        return None
    m = model.matrices
    # Coulomb, breakaway, Stribeck speeds, asymmetries.
    friction = np.r_[m.friction, m.static_friction, m.stribeck_speeds, m.friction_skew]
    record = pack.record([model.frictionless().pack_kernel(pack), dist,
                          pack.array(friction), int(m.has_friction)])
    kernel = ArmKernel(*pack.finish(), record)
    if _first_use["arm"]:
        with _compiled.announced("the compiled arm step"):
            kernel(0.0, np.zeros(2 * model.nq), np.zeros(2), 1e-4, 1)
        _first_use["arm"] = False
    return kernel


def compiled_torque(law, x, reference):
    """A law's torque evaluated by its compiled kernel (for checks).

    Parameters
    ----------
    law : object
        A tracking law with a kernel.
    x : array_like, shape (k, 2 nq)
        Plant states.
    reference : array_like, shape (k, 6)
        References.

    Returns
    -------
    ndarray, shape (k, 2)

    Raises
    ------
    TypeError
        If the law cannot be compiled (`law_kernel_refusal`) or the
        compiled core is disabled.
    numpy.linalg.LinAlgError
        If a mass matrix is not positive definite.

    Examples
    --------
    >>> import numpy as np, tlfm
    >>> from tlfm import _compiled
    >>> from tlfm.loops.bridge import compiled_torque
    >>> law = tlfm.backstepping_controller().law
    >>> x = np.zeros((1, 12)); x[0, :2] = 0.1
    >>> reference = np.array([[0.2, 0.1, 0.0, 0.0, 0.0, 0.0]])
    >>> not _compiled.enabled() or bool(np.allclose(
    ...     compiled_torque(law, x, reference), law(x, reference)[0],
    ...     rtol=1e-12, atol=1e-12))
    True
    """
    reason = law_kernel_refusal(law)
    if reason is None and not _compiled.enabled():
        reason = f"the compiled core is disabled ({_compiled.disabled_reason()})"
    if reason is not None:
        raise TypeError(f"no compiled kernel: {reason}")
    from .._compiled.laws import torque_batch
    from .._compiled.pack import Pack, contiguous
    pack = Pack()
    rec = law.pack_kernel(pack)
    F, I = pack.finish()
    X = contiguous(np.asarray(x, dtype=float))
    out = np.empty((X.shape[0], 2))
    if not torque_batch(F, I, rec, X, contiguous(np.asarray(reference, dtype=float)),
                        out):
        raise np.linalg.LinAlgError("mass matrix is not positive definite")
    return out
