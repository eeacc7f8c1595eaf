"""Quanser's own lumped model of each stage of the 2DSFL (for comparison)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import control as ct

from .._validation import check_choice, check_real
from ..parameters import QUANSER_2DSFL

__all__ = ["quanser_lumped_stage", "LumpedModes", "quanser_lumped_modes"]


def _lumped_constants(stage, Ks, J1=None):
    """J1, J2, B1, B2, Ks and Ktg of a stage of Quanser's lumped model."""
    check_choice("stage", stage, (1, 2))
    q = QUANSER_2DSFL
    s = str(stage)
    if stage == 1:
        drive = q["Kg1"] ** 2 * q["Jm1"] + q["J1fix"]
        J2, B1, B2 = q["J12"], q["B11"], q["B12"]
    else:
        drive = q["Kg2"] ** 2 * q["Jm2"] + q["J2fix"]
        J2, B1, B2 = q["J22"], q["B21"], q["B22"]
    J1 = drive if J1 is None else check_real("J1", J1, positive=True)
    if Ks is None:
        Ks = q["E"] * q["w" + s] * q["t" + s] ** 3 / (4 * q["Lb" + s])
    Ks = check_real("Ks", Ks, positive=True)
    return J1, J2, B1, B2, Ks, q["eta"] * q["Km" + s] * q["Kg" + s]


def quanser_lumped_stage(stage=1, Ks=None, name=None, *, J1=None):
    r"""Quanser's decoupled lumped model of one stage of the 2DSFL.

    The 2DSFL Reference Manual models each stage as two inertias, the drive
    :math:`J_1` and the link's end effector :math:`J_2`, joined by a
    torsional spring :math:`K_s`, with viscous damping :math:`B_1` at the
    drive and :math:`B_2` on the link, driven by the motor current:

    .. math::

        J_1\ddot\theta_1 + B_1\dot\theta_1 - B_2\dot\alpha - K_s\alpha =
        K_{tg} i, \qquad
        J_2(\ddot\theta_1 + \ddot\alpha) + B_2\dot\alpha + K_s\alpha = 0,

    with :math:`\theta_1` the drive's angle and :math:`\alpha` the link's
    deflection (the manual's :math:`\theta_{11}, \theta_{12}`), numbers from
    `QUANSER_2DSFL`.

    Parameters
    ----------
    stage : {1, 2}, default 1
        The stage.
    Ks : float, optional
        Link stiffness [N m/rad]; the strips' :math:`E w t^3 / (4 L)` (40.0
        and 6.86) if None.
    name : str, optional
        System name; ``"quanser_stage<stage>"`` if None.
    J1 : float, optional
        The drive's inertia [kg m^2]; Quanser's :math:`K_g^2 J_m` plus the
        fixture's (0.0635 and 0.0030) if None.

    Returns
    -------
    control.StateSpace
        States ``theta``, ``alpha``, ``dtheta``, ``dalpha``; input
        ``i_cmd[stage - 1]`` (A); outputs the states.

    Raises
    ------
    ValueError
        If ``stage`` is not 1 or 2, or ``Ks`` or ``J1`` is not positive.

    Examples
    --------
    >>> import numpy as np
    >>> from tlfm.drives import quanser_lumped_stage
    >>> sys = quanser_lumped_stage(1, Ks=22.0)
    >>> # the link's mode with the drive clamped: sqrt(Ks / J12) / (2 pi)
    >>> round(float(np.sqrt(22.0 / 0.17043) / (2 * np.pi)), 2)
    1.81
    >>> sys.input_labels
    ['i_cmd[0]']
    """
    J1, J2, B1, B2, Ks, ktg = _lumped_constants(stage, Ks, J1)
    A = np.array([
        [0, 0, 1, 0],
        [0, 0, 0, 1],
        [0, Ks / J1, -B1 / J1, B2 / J1],
        [0, -(J1 + J2) / (J1 * J2) * Ks, B1 / J1, -B2 * (J1 + J2) / (J1 * J2)],
    ])
    B = np.array([[0.0], [0.0], [ktg / J1], [-ktg / J1]])
    return ct.ss(A, B, np.eye(4), np.zeros((4, 1)),
                 states=["theta", "alpha", "dtheta", "dalpha"],
                 inputs=[f"i_cmd[{stage - 1}]"],
                 outputs=["theta", "alpha", "dtheta", "dalpha"],
                 name=name or f"quanser_stage{stage}")


@dataclass(frozen=True)
class LumpedModes:
    """The link mode of a stage of Quanser's lumped model.

    Create it with `quanser_lumped_modes`.

    Parameters
    ----------
    Ks : float
        The link stiffness used [N m/rad].
    clamped : float
        Natural frequency with the drive held [Hz].
    free : float
        Undamped natural frequency with the drive free [Hz].
    damped : float
        Natural frequency of the complex poles with the drive free and the
        model's damping (nan if they are real) [Hz].
    damping : float
        Their damping ratio (nan if they are real).

    Examples
    --------
    >>> from tlfm.drives import quanser_lumped_modes
    >>> round(quanser_lumped_modes(1, Ks=22.0).clamped, 2)
    1.81
    """

    Ks: float
    clamped: float
    free: float
    damped: float
    damping: float


def quanser_lumped_modes(stage=1, Ks=None):
    r"""Natural frequencies of a stage of Quanser's lumped model.

    .. math::

        f_{clamped} = \frac{1}{2\pi}\sqrt{\frac{K_s}{J_2}}, \qquad
        f_{free} = \frac{1}{2\pi}\sqrt{K_s\,\frac{J_1 + J_2}{J_1 J_2}},

    and the complex poles of `quanser_lumped_stage` with its damping.

    Parameters
    ----------
    stage : {1, 2}, default 1
        The stage.
    Ks : float, optional
        Link stiffness [N m/rad]; the strips' :math:`E w t^3 / (4 L)` if None.

    Returns
    -------
    LumpedModes

    Raises
    ------
    ValueError
        If ``stage`` is not 1 or 2 or ``Ks`` is not positive.

    Examples
    --------
    >>> from tlfm.drives import quanser_lumped_modes
    >>> modes = quanser_lumped_modes(1)            # Ks1 = 40.0 N m/rad
    >>> round(modes.clamped, 2), round(modes.damped, 2), round(modes.damping, 2)
    (2.44, 2.69, 0.33)
    """
    J1, J2, _, _, Ks, _ = _lumped_constants(stage, Ks)
    poles = np.linalg.eigvals(quanser_lumped_stage(stage, Ks).A)
    pair = poles[poles.imag > 0]
    damped = abs(pair[0]) if pair.size else math.nan
    damping = -pair[0].real / abs(pair[0]) if pair.size else math.nan
    return LumpedModes(
        Ks=Ks, clamped=math.sqrt(Ks / J2) / (2 * math.pi),
        free=math.sqrt(Ks * (J1 + J2) / (J1 * J2)) / (2 * math.pi),
        damped=float(damped) / (2 * math.pi), damping=float(damping))
