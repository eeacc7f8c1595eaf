"""Checks and wiring shared by the continuous and the sampled tracking loops.

Both loops connect the same roles by signal name: a trajectory feeds the
reference to a controller, which reads plant signals (directly, through a
noise block or through an estimator) and drives the plant's ``tau[i]``; a
disturbance block, if any, drives ``tau_d[i]``, which are otherwise the
loop's inputs.  The loop's outputs are every block's outputs, block by
block, so that a fused loop and the `control.interconnect` of the same
blocks have the same ports.
"""

from __future__ import annotations

import control as ct

from .._names import REFERENCE_SIGNALS, indexed, state_names
from ..controllers.base import nominal_model
from ..model import TLFMModel
from ..projection import modal_projection, state_projection

__all__ = [
    "check_controller_states",
    "check_system",
    "check_tracking_ports",
    "design_of",
    "loop_output_names",
    "loop_projection",
    "model_of",
    "projection_block",
    "wire",
]


def check_system(role, sys, required=True):
    """TypeError unless ``sys`` is a python-control system (or None if allowed)."""
    if sys is None and not required:
        return
    if not isinstance(sys, ct.InputOutputSystem):
        raise TypeError(f"{role} must be a python-control system, got {sys!r}")


def check_tracking_ports(controller, trajectory, disturbance):
    """The ports every tracking loop needs: the reference out of the
    trajectory, tau out of the controller, tau_d out of the disturbance."""
    if any(s not in trajectory.output_labels for s in REFERENCE_SIGNALS):
        raise ValueError(f"trajectory must output {REFERENCE_SIGNALS}, got "
                         f"{trajectory.output_labels}")
    if any(s not in controller.output_labels for s in indexed("tau", 2)):
        raise ValueError("controller must output tau[0], tau[1]; got "
                         f"{controller.output_labels}")
    if disturbance is not None and list(disturbance.output_labels) != indexed("tau_d", 2):
        raise ValueError("disturbance must output tau_d[0], tau_d[1]; got "
                         f"{disturbance.output_labels}")


def design_of(plant, controller, design_model=None):
    """The model whose coordinates a state-feedback controller reads.

    ``design_model`` if given, else the law's nominal model
    (``controller.law.model``); None when that is absent or uses the
    plant's own basis (the controller then reads the plant's state by
    name, as it is).  A controller on another model reads the arm through
    `tlfm.modal_projection` (by link and mode).

    Raises
    ------
    TypeError
        If ``design_model`` is not a `TLFMModel`.
    ValueError
        If ``design_model`` is not the basis of the law's own model, the
        plant has no model to project, or a `tlfm.TrackingController`
        reads another number of modes than the plant without a model that
        says which.
    """
    law_model = nominal_model(controller)
    if design_model is not None:
        if not isinstance(design_model, TLFMModel):
            raise TypeError("design_model must be a TLFMModel or None, got "
                            f"{design_model!r}")
        if law_model is not None and not law_model.same_basis(design_model):
            raise ValueError(f"design_model={design_model!r} is not the basis of "
                             f"the controller's own model {law_model!r}")
    else:
        design_model = law_model
    plant_model = model_of(plant)
    n_read = getattr(controller, "n_modes", None)
    if plant_model is None and n_read is not None:
        # A plant of unknown model: its modal outputs say how many it has.
        n_plant = sum(s.startswith("delta[") for s in plant.output_labels) // 2
        if n_plant and n_plant != n_read:
            raise ValueError(f"the controller reads n_modes={n_read} per link but "
                             f"the plant outputs {n_plant} per link and carries no "
                             "TLFMModel to project them with")
    if design_model is None:
        if (plant_model is not None and n_read is not None
                and n_read != plant_model.n_modes):
            # Names alone would connect: delta[0..3] of a 2-mode controller
            # exist on a 4-mode plant, but mean other coordinates there.
            raise ValueError(
                f"the controller reads n_modes={n_read} per link but the plant "
                f"has n_modes={plant_model.n_modes}, and its law has no model "
                "to project the arm onto; give design_model=")
        return None
    if n_read is not None and n_read != design_model.n_modes:
        raise ValueError(f"the controller reads n_modes={n_read} per link, but "
                         f"its design model has n_modes={design_model.n_modes}")
    if plant_model is None:
        if design_model is not law_model:
            raise ValueError("design_model= needs a plant with a TLFMModel "
                             f"(a tlfm.plant) to project, got {plant!r}")
        return None
    if design_model.same_basis(plant_model):
        return None
    return design_model


def model_of(plant):
    """The `TLFMModel` of a plant: its ``model``, or that of the TLFM plant
    inside an interconnection (e.g. `tlfm.drives.driven_plant`) whose state
    signals it outputs; None if it has none."""
    model = getattr(plant, "model", None)
    if isinstance(model, TLFMModel):
        return model
    outputs = set(getattr(plant, "output_labels", ()))
    for sub in getattr(plant, "syslist", ()):
        model = getattr(sub, "model", None)
        if isinstance(model, TLFMModel) and set(state_names(model.n_modes)) <= outputs:
            return model
    return None


def projection_block(plant, design, name):
    """The static block from the plant's state to the design's, or None."""
    if design is None:
        return None
    return state_projection(model_of(plant), design, name=name)


def check_controller_states(controller, design, plant_states, what="plant state"):
    """ValueError unless the controller reads the reference and a full state.

    The state is the design model's when ``design`` is given, else
    ``plant_states``.
    """
    states = plant_states if design is None else state_names(design.n_modes)
    wanted = REFERENCE_SIGNALS + list(states)
    if list(controller.input_labels) != wanted:
        source = what if design is None else f"state of its design model {design!r}"
        raise ValueError(f"controller inputs must be the reference and the {source}: "
                         f"{wanted}, got {controller.input_labels}")


def loop_projection(plant, design):
    """`tlfm.modal_projection` of the plant's model onto ``design``, or None."""
    return None if design is None else modal_projection(model_of(plant), design)


def loop_output_names(blocks):
    """Every block's output names, block by block (None entries skipped)."""
    return [s for sys in blocks if sys is not None for s in sys.output_labels]


def wire(blocks, connections, plant_name, controller, tau_d, name, states,
         dt=None, hidden=()):
    """`control.interconnect` of a tracking loop.

    Parameters
    ----------
    blocks : list of control.InputOutputSystem
        The systems, in the order of the loop's outputs.
    connections : list of [str, str]
        The role-specific connections (``[destination, source]``); the
        torque connections are added here: ``plant.tau[i]`` from the
        controller, and ``plant.tau_d[i]`` as ``tau_d`` says.
    plant_name : str
        Name of the block that takes ``tau[i]`` (and ``tau_d[i]``).
    controller : control.InputOutputSystem
        The block that outputs ``tau[i]``.
    tau_d : control.InputOutputSystem, "inputs" or None
        The disturbance block driving ``plant.tau_d[i]``; ``"inputs"``: the
        loop's inputs ``tau_d[i]`` drive them; None: the plant has no such
        inputs (a sampled arm with its disturbance inside).
    name : str
    states : list of str
        State names of the interconnection.
    dt : float, optional
        Timebase of a sampled loop.
    hidden : sequence of control.InputOutputSystem, optional
        Static blocks wired in but not among the loop's outputs (the
        projection of the arm's state onto a controller's model).
    """
    connections = list(connections)
    for i in range(2):
        connections.append([f"{plant_name}.tau[{i}]", f"{controller.name}.tau[{i}]"])
        if isinstance(tau_d, ct.InputOutputSystem):
            connections.append([f"{plant_name}.tau_d[{i}]", f"{tau_d.name}.tau_d[{i}]"])
    inplist, inputs = [], []
    if isinstance(tau_d, str):
        inplist = [f"{plant_name}.tau_d[{i}]" for i in range(2)]
        inputs = indexed("tau_d", 2)
    outlist = [f"{sys.name}.{s}" for sys in blocks for s in sys.output_labels]
    kwargs = {} if dt is None else {"dt": dt}
    return ct.interconnect(list(blocks) + list(hidden), connections=connections, inplist=inplist,
                           inputs=inputs, outlist=outlist,
                           outputs=loop_output_names(blocks), states=states,
                           name=name, **kwargs)
