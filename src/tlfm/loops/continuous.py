r"""The continuous tracking loop.

`closed_loop` wires a plant, a tracking controller, a trajectory and
optional disturbance and measurement-noise blocks by signal name::

    trajectory ──theta_d, dtheta_d, ddtheta_d──┐
                                               ▼
    disturbance ──tau_d──► plant ──state──► [noise] ──► controller ──tau──► plant

For blocks that provide the fast path (`tlfm.loops.fused`) it returns a
`FusedClosedLoop`; ``fused=False`` returns the `control.interconnect`
itself, with the same ports.

The arm is stiff: Table 2's joint damping on the small reduced inertia of
joint 2 gives a real pole near :math:`-10^4` 1/s whenever the controller
does not cancel it.  Simulate such loops with a stiff-capable solver
(``solve_ivp_method="LSODA"`` or ``"BDF"`` in
`control.input_output_response`).
"""

from __future__ import annotations

from .._names import REFERENCE_SIGNALS
from ._assembly import (
    check_controller_states,
    check_system,
    check_tracking_ports,
    design_of,
    projection_block,
    wire,
)
from .fused import FusedClosedLoop, unfusable_reason

__all__ = ["closed_loop"]


def _check_blocks(plant, controller, trajectory, disturbance, noise, design_model):
    for role, sys, required in (("plant", plant, True),
                                ("controller", controller, True),
                                ("trajectory", trajectory, True),
                                ("disturbance", disturbance, False),
                                ("noise", noise, False)):
        check_system(role, sys, required)
    design = design_of(plant, controller, design_model)
    outputs = set(plant.output_labels)
    if design is not None:
        check_controller_states(controller, design, plant.state_labels)
    else:
        missing = [s for s in controller.input_labels
                   if s not in REFERENCE_SIGNALS and s not in outputs]
        if missing:
            raise ValueError(f"controller inputs {missing} are not plant outputs "
                             f"(plant outputs: {plant.output_labels})")
    check_tracking_ports(controller, trajectory, disturbance)
    if noise is not None:
        unknown = [s for s in noise.input_labels if s not in outputs]
        if unknown:
            raise ValueError(f"noise inputs {unknown} are not plant outputs")
    return design


def _interconnect(plant, controller, trajectory, disturbance, noise, name, design):
    measured = {}
    if noise is not None:
        measured = dict(zip(noise.input_labels, noise.output_labels))

    def source(signal):
        if signal in measured:
            return f"{noise.name}.{measured[signal]}"
        return f"{plant.name}.{signal}"

    projection = projection_block(plant, design, f"{controller.name}_projection")
    connections = []
    for signal in controller.input_labels:
        if signal in REFERENCE_SIGNALS:
            origin = f"{trajectory.name}.{signal}"
        elif projection is not None:
            origin = f"{projection.name}.{signal}"
        else:
            origin = source(signal)
        connections.append([f"{controller.name}.{signal}", origin])
    if projection is not None:
        # The arm's (measured) state, read in the controller's model.
        connections += [[f"{projection.name}.{s}", source(s)]
                        for s in projection.input_labels]
    if noise is not None:
        connections += [[f"{noise.name}.{s}", f"{plant.name}.{s}"]
                        for s in noise.input_labels]
    blocks = [sys for sys in (plant, controller, trajectory, disturbance, noise)
              if sys is not None]
    # The plant's states keep their own names (as in the fused loop); states
    # of other dynamic blocks get python-control's "<system>_" prefix.
    states = list(plant.state_labels) + [
        f"{sys.name}_{s}" for sys in blocks[1:] for s in sys.state_labels]
    return wire(blocks, connections, plant.name, controller,
                "inputs" if disturbance is None else disturbance, name, states,
                hidden=() if projection is None else (projection,))


def closed_loop(plant, controller, trajectory, disturbance=None, noise=None,
                name="closed_loop", fused=None, design_model=None):
    """The tracking loop of a plant, a controller and a trajectory.

    Parameters
    ----------
    plant : control.InputOutputSystem
        Usually `plant`; must output the state signals the controller reads.
    controller : control.InputOutputSystem
        Inputs ``theta_d[i]``, ``dtheta_d[i]``, ``ddtheta_d[i]`` and plant
        signals; outputs ``tau[i]`` (and, for this package's controllers,
        ``e1[i]``, ``e2[i]``, ``V``).
    trajectory : control.InputOutputSystem
        Outputs the reference, e.g. `paper_trajectory`.
    disturbance : control.InputOutputSystem, optional
        Drives ``tau_d[i]`` (`disturbance`).  Without it ``tau_d[i]`` are the
        closed loop's inputs.
    noise : control.InputOutputSystem, optional
        A `measurement_noise` block: the controller reads ``<signal>_meas``
        for the signals it corrupts.
    name : str, default "closed_loop"
        System name.
    fused : bool, optional
        Return a `FusedClosedLoop` (True), the `control.interconnect`
        (False), or decide (None: fused when every block provides the fast
        path, see `unfusable_reason`).
    design_model : TLFMModel, optional
        The model whose coordinates the controller reads, when it is not
        the plant's: default the law's nominal model
        (``controller.law.model``), needed for a law without one (LQR, PD)
        designed on another basis or number of modes.  A controller on
        another basis than the plant's reads the arm's state through
        `tlfm.modal_projection` (joints as they are, each link's deflection
        projected onto the model's shapes of that link): design model and
        truth apart.

    Returns
    -------
    control.NonlinearIOSystem
        States: the plant's first (then any dynamic block's).  Inputs:
        ``tau_d[i]`` when there is no disturbance block, else none.
        Outputs, by name: the plant outputs, the controller outputs
        (``tau[i]``, ``e1[i]``, ``e2[i]``, ``V``), the reference, and the
        disturbance and noisy-measurement signals when present.  Parameters:
        the plant's and the controller's gains (``params=`` at simulation
        time changes the plant, not the controller's nominal model).

    Raises
    ------
    TypeError
        If a block is not a python-control system.
    ValueError
        If the blocks' signals do not match, or ``fused=True`` for blocks
        that cannot be fused (the message says why), or the controller
        reads another number of modes than the plant with no model to
        project onto.

    See Also
    --------
    unfusable_reason : Why a loop is not fused.
    output_feedback_loop : The sampled-data loop with a Kalman filter.

    Examples
    --------
    >>> import tlfm
    >>> loop = tlfm.closed_loop(tlfm.plant(), tlfm.backstepping_controller(),
    ...                         tlfm.paper_trajectory())
    >>> loop.state_labels[:2], loop.input_labels
    (['theta[0]', 'theta[1]'], ['tau_d[0]', 'tau_d[1]'])

    The law on 2 clamped-free modes per link, the arm on 4 clamped-mass
    modes:

    >>> truth = tlfm.plant(n_modes=4, mode_shapes="clamped-mass")
    >>> loop = tlfm.closed_loop(truth, tlfm.backstepping_controller(),
    ...                         tlfm.paper_trajectory())
    >>> loop.nstates, loop.projection.shape
    (20, (12, 20))
    """
    design = _check_blocks(plant, controller, trajectory, disturbance, noise,
                           design_model)
    if not isinstance(name, str):
        raise TypeError(f"name must be a string, got {name!r}")
    reason = unfusable_reason(plant, controller, trajectory, disturbance, noise,
                              design_model=design)
    if fused is None:
        fused = reason is None
    elif fused and reason is not None:
        raise ValueError(f"fused=True, but {reason}; use fused=False")
    if fused:
        return FusedClosedLoop(plant, controller, trajectory, disturbance,
                               noise, name, design_model=design)
    return _interconnect(plant, controller, trajectory, disturbance, noise, name,
                         design)
