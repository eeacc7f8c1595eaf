r"""The rig's scenario: the paper's run on a rig, as the rig runs it.

`rig_scenario` is the run that the rig comparison (`tlfm.studies.rig`,
``tlfm compare --rig quanser``) flies with each law: the rig's preset of
`RIGS` (`TLFMParameters.quanser_2dsfl`), the paper's trajectory, gains and
initial state (`PaperScenario`), a digital loop that reads the rig's
encoders and strain gauges (`tlfm.estimation.quanser_sensors`) through a
Kalman filter, and the joints driven through the rig's amplifiers within
their limits (`tlfm.drives.joint_drives`).  It is an
`OutputFeedbackScenario` (`quanser_output_feedback`), and runs through the
`tlfm.scenarios.Scenario` protocol.
"""

from __future__ import annotations

from types import MappingProxyType

from .._validation import check_choice
from ..drives import QUANSER_CURRENT_LIMIT, QUANSER_VOLTAGE_LIMIT, joint_drives
from ..parameters import TLFMParameters
from .output_feedback import quanser_output_feedback
from .paper import paper_scenario

__all__ = ["RIGS", "rig_scenario"]

#: The rigs of `rig_scenario`, by name: their parameter presets.
RIGS = MappingProxyType({"quanser": TLFMParameters.quanser_2dsfl})


def rig_scenario(rig="quanser", drive="current", *, i_max=QUANSER_CURRENT_LIMIT,
                 v_max=QUANSER_VOLTAGE_LIMIT, t_final=10.0, kind="ekf", dt=1e-3,
                 seed=0, controller=None, reference="paper", shaper=None,
                 truth_modes=None, truth_shapes=None):
    """The paper's scenario on a rig, in output feedback through its drives.

    Parameters
    ----------
    rig : {"quanser"}, default "quanser"
        One of `RIGS`: the arm, and the rig's sensors (``sensor_preset``).
    drive : {"current", "voltage"}, default "current"
        How the joints are driven (Quanser drives the 2DSFL in current).
    i_max : float or pair of floats, default (0.94, 1.2)
        Current limits of the drives [A] (current drives), Quanser's.
    v_max : float, default 28
        The amplifiers' voltage rail [V], Quanser's.
    t_final : float, default 10
        Horizon [s].
    kind : {"ekf", "kf"}, default "ekf"
        The Kalman filter feeding the law.
    dt : float, default 1e-3
        Sample time [s] of sensors, filter and law, in `DT_RANGE`.
    seed : int, default 0
        Seed of the strain gauges' noise.
    controller : control.NonlinearIOSystem, optional
        The law, built on the rig's nominal model; the paper's
        backstepping law if None (``simulate(controller=...)`` takes
        another one per run).
    reference : {"paper", "quanser"}, default "paper"
        The paper's trajectory from its initial state, or Quanser's
        set-point from rest (`tlfm.scenarios.REFERENCES`).
    shaper : {"zv", "zvd", "ei", "two-hump-ei"}, optional
        With ``reference="quanser"``, its moves shaped for the rig's lowest
        mode (see `PaperScenario`).
    truth_modes : int, optional
        Modes per link of the arm the laws run on, when it has more (or
        fewer) than their model's 2; see `PaperScenario`.
    truth_shapes : {"clamped-free", "clamped-mass"}, optional
        Its assumed-mode basis; the laws' (clamped-free) if None.

    Returns
    -------
    OutputFeedbackScenario
        From `quanser_output_feedback`, with the drives of
        `tlfm.drives.joint_drives` on the rig's arm.

    Raises
    ------
    TypeError, ValueError
        If a setting has the wrong type or value.

    See Also
    --------
    tlfm.studies.rig.RigStudy : Every law of the comparison in this scenario.

    Examples
    --------
    >>> import tlfm
    >>> from tlfm.scenarios import rig_scenario
    >>> run = rig_scenario(t_final=0.05)
    >>> run.sensor_preset, run.joint_drives().kind, run.t_final
    ('quanser', 'current', 0.05)
    >>> from tlfm.metrics import signal
    >>> r = run.simulate(controller=tlfm.pd_controller(run.scenario.params))
    >>> i_cmd = signal(r, "i_cmd")               # within the drives' limits
    >>> float(r.time[-1]), bool((abs(i_cmd).max(axis=1) <= [0.94, 1.2]).all())
    (0.05, True)
    """
    check_choice("rig", rig, tuple(RIGS))
    params = RIGS[rig]()
    drives = joint_drives(params, drive, i_max=i_max, v_max=v_max)
    return quanser_output_feedback(
        drives, scenario=paper_scenario(params=params, t_final=t_final,
                                        reference=reference, shaper=shaper,
                                        truth_modes=truth_modes,
                                        truth_shapes=truth_shapes),
        kind=kind, dt=dt, seed=seed, controller=controller)
