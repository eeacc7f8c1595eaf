"""Physical parameters of the two-link flexible manipulator.

`TLFMParameters` is a frozen dataclass with flat fields in SI units.  Its
defaults are Table 2 of Lochan & Roy read as documented in
`TLFMParameters.paper`; `TABLE2` keeps the table's raw entries so that the
reading can be checked.  `TLFMParameters.quanser_2dsfl` reads the real rig
(Quanser's 2-DOF Serial Flexible Link) from the numbers in `QUANSER_2DSFL`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from types import MappingProxyType

from ._files import read_json, write_json
from ._validation import check_choice, check_parameter_names, check_real
from .readings import READINGS, quanser_reading

__all__ = ["TLFMParameters", "TABLE2", "QUANSER_2DSFL", "QUANSER_STIFFNESS",
           "FIELD_INFO", "MODEL_FIELDS", "DRIVE_FIELDS", "RIG_FIELDS", "JOINT_FRICTION_FIELDS",
           "PERTURBATION_RANGES",
           "DEFAULT_COULOMB_SPEED", "SAME_AS_ZETA", "check_parameter_names"]

#: Table 2 of the paper, entry by entry, in SI units (kg, m, kg m^2, N m/rad,
#: N m s/rad, V s/rad, N m/A, ohm).  ``Jarm`` and ``Ks`` are not fields of
#: `TLFMParameters`: ``Jarm_i`` is implied by ``m_i`` and ``L_i``, and ``Ks_i``
#: is converted to a flexural rigidity, see `TLFMParameters.paper`.
TABLE2 = MappingProxyType({
    "m1": 0.15268, "m2": 0.0535,
    "L1": 0.201, "L2": 0.201,
    "Jarm1": 0.002035, "Jarm2": 0.0007204,
    "Jeq1": 0.17043, "Jeq2": 0.0064387,
    "Ks1": 22.0, "Ks2": 2.5,
    "Beq1": 4.0, "Beq2": 1.5,
    "eta_g1": 0.85, "eta_g2": 0.9,
    "eta_m1": 0.85, "eta_m2": 0.85,
    "Km1": 0.119, "Km2": 0.0234,
    "Kt1": 0.119, "Kt2": 0.0234,
    "Kg1": 100.0, "Kg2": 50.0,
    "Rm1": 11.5, "Rm2": 2.32,
    "payload": 0.145,
})

#: The published numbers of Quanser's 2-DOF Serial Flexible Link (SI units),
#: entry by entry, as `TLFMParameters.quanser_2dsfl`, the drive blocks
#: (`tlfm.drives`) and the rig's sensors read them.  Sources: Quanser's
#: configuration scripts ``config_2dslf.m`` (c), ``config_2dslf_sensors.m``
#: (s) and ``setup_2dsfl.m`` (u), its controller model
#: ``q_2dsfl_pos_cntrl.mdl`` (q), and the 2DSFL Reference Manual, document
#: 763 rev. 1.1 (m), Quanser 2011; ``rho`` is derived from the paper's
#: Table 2 (t).
QUANSER_2DSFL = MappingProxyType({
    "E": 2.068427e11,         # (c) Young's modulus of the spring steel [Pa]
    "w1": 3.0 * 0.0254,       # (c) link 1 strip width, 3.0 in [m]
    "t1": 0.050 * 0.0254,     # (c) link 1 strip thickness, 0.050 in [m]
    "Lb1": 0.202,             # (c) link 1, base strain gauge to tip load [m]
    "w2": 1.5 * 0.0254,       # (c) link 2 strip width, 1.5 in [m]
    "t2": 0.035 * 0.0254,     # (c) link 2 strip thickness, 0.035 in [m]
    "Lb2": 0.20185,           # (c) link 2, base strain gauge to tip load [m]
    "rho": 7850.0,            # (t) strip density: Table 2's m1, m2 are
                              #     rho w t 0.201 m to 0.01 % and 0.1 %
    "Ks1_exp": 27.0,          # (c) link 1 stiffness, old torque impulse test
    "Ks2_exp": 2.5,           # (c) link 2 stiffness, experimental [N m/rad]
    "B11": 4.0,               # (c) damping at drive 1's output [N m s/rad]
    "B12": 0.0,               # (c) link 1 about its axis: neglected
    "B21": 1.5,               # (c) damping at drive 2's output [N m s/rad]
    "B22": 0.085608,          # (c) link 2 about its axis [N m s/rad]
    "Kg1": 100.0, "Kg2": 50.0,            # (c) harmonic drive gear ratios
    "Km1": 0.119, "Km2": 0.0232,          # (c) back-EMF = torque constants
    "eta": 0.75,              # (c) Ktg = 0.75 Kt Kg: the drives' efficiency
    "Jm1": 6.28e-6, "Jm2": 1.03e-6,       # (c) rotor inertias [kg m^2]
    "J1fix": 7.3616e-4,       # (c) drive 1 motor fixture (CAD) [kg m^2]
    "J2fix": 4.4455e-4,       # (c) drive 2 motor fixture (CAD) [kg m^2]
    "M12": 1.578,             # (c) link 1 end effector, carrying stage 2 [kg]
    "J12": 0.17043,           # (c) its inertia about joint 1 [kg m^2]
    "M22": 0.157,             # (c) link 2 end effector [kg]
    "a22": 44.5e-3,           # (c) its height [m]
    "b22": 22.4e-3,           # (c) its thickness [m]
    "L22": 0.202,             # (c) its distance from joint 2 [m]
    "J22": 0.0064387,         # (c) its inertia about joint 2 [kg m^2]
    "V_MAX": 28.0,            # (c) amplifier's maximum output voltage [V]
    "I_MAX1": 0.94,           # (q) current command limit, drive 1 [A]
    "I_MAX2": 1.2,            # (q) current command limit, drive 2 [A]
    "DTHETA_MAX": 0.034906585039886591,   # (c) 2 deg of link deflection,
                              #     the rule of the torque limits Ks x 2 deg
    "DTH1_MAX": 0.087266462599716477,     # (u) watchdog, link 1: 5 deg
    "DTH2_MAX": 0.13089969389957471,      # (u) watchdog, link 2: 7.5 deg
    "K_strain": 1.35e-4,      # (c) strain gauge amplifier [strain/V]
    "K1_strain_b": 1.286e-4,  # (s) estimated calibration, gauge 1 [strain/V]
    "K2_strain_b": 1.235e-4,  # (s) estimated calibration, gauge 2 [strain/V]
    "encoder_counts": 4096,   # (s) counts per motor revolution, 4 x 1024
    "sample_rate": 500.0,     # (q) the supplied controllers' rate (fixed
                              #     step 0.002 s) [Hz]
})

#: Link stiffness readings of `TLFMParameters.quanser_2dsfl`: the strips'
#: geometry (E w t^3 / 12), or Quanser's experimental Ks1 = 27, Ks2 = 2.5.
QUANSER_STIFFNESS = ("geometry", "experimental")

#: Unit and meaning of each field of `TLFMParameters`.
FIELD_INFO = MappingProxyType({
    "L1": ("m", "length of link 1"),
    "L2": ("m", "length of link 2"),
    "m1": ("kg", "mass of link 1"),
    "m2": ("kg", "mass of link 2"),
    "EI1": ("N m^2", "flexural rigidity of link 1 (Ks1 L1 / 3)"),
    "EI2": ("N m^2", "flexural rigidity of link 2 (Ks2 L2 / 3)"),
    "Jh1": ("kg m^2", "hub 1 inertia (Jeq1)"),
    "Jh2": ("kg m^2", "hub 2 inertia (Jeq2), turns with link 2's root"),
    "mh2": ("kg", "hub 2 mass at link 1's tip"),
    "Mp": ("kg", "payload mass at link 2's tip"),
    "Jp": ("kg m^2", "payload inertia"),
    "Beq1": ("N m s/rad", "joint 1 viscous damping"),
    "Beq2": ("N m s/rad", "joint 2 viscous damping"),
    "zeta": ("-", "modal damping ratio of the flexible modes"),
    "zeta1": ("-", "modal damping ratio of link 1's modes (zeta if negative)"),
    "zeta2": ("-", "modal damping ratio of link 2's modes (zeta if negative)"),
    "coulomb1": ("N m", "joint 1 Coulomb friction torque"),
    "coulomb2": ("N m", "joint 2 Coulomb friction torque"),
    "stiction1": ("N m", "joint 1 breakaway friction, max(stiction1, coulomb1)"),
    "stiction2": ("N m", "joint 2 breakaway friction, max(stiction2, coulomb2)"),
    "coulomb_skew1": ("-", "joint 1 friction's asymmetry s: its friction is 1 + s "
                      "times its level forward, 1 - s backward"),
    "coulomb_skew2": ("-", "joint 2 friction's asymmetry s: its friction is 1 + s "
                      "times its level forward, 1 - s backward"),
    "stribeck_speed1": ("rad/s", "joint 1 rate over which its sliding friction falls "
                        "from the breakaway to the Coulomb level (0: at once)"),
    "stribeck_speed2": ("rad/s", "joint 2 rate over which its sliding friction falls "
                        "from the breakaway to the Coulomb level (0: at once)"),
    "current_lag1": ("s", "time constant of drive 1's current loop (0: ideal "
                     "current source)"),
    "current_lag2": ("s", "time constant of drive 2's current loop (0: ideal "
                     "current source)"),
    "gauge_gain1": ("-", "gain of link 1's root strain gauge reading"),
    "gauge_gain2": ("-", "gain of link 2's root strain gauge reading"),
    "gauge_slope1": ("rad/rad", "link 1's gauge reading per radian of joint 1's "
                     "angle, the arm at rest"),
    "gauge_slope2": ("rad/rad", "link 2's gauge reading per radian of joint 2's "
                     "angle, the arm at rest"),
    "torque_bias1": ("N m", "constant torque on joint 1, in the sense of its angle "
                     "(a friction that differs by twice it between the directions)"),
    "torque_bias2": ("N m", "constant torque on joint 2, in the sense of its angle "
                     "(a friction that differs by twice it between the directions)"),
    "coulomb_speed": ("rad/s", "joint rate over which the Coulomb friction "
                       "reaches 76 % of its level (tanh regularisation)"),
    "Km1": ("V s/rad", "motor 1 back-EMF constant"),
    "Km2": ("V s/rad", "motor 2 back-EMF constant"),
    "Kt1": ("N m/A", "motor 1 torque constant"),
    "Kt2": ("N m/A", "motor 2 torque constant"),
    "Kg1": ("-", "gear ratio 1"),
    "Kg2": ("-", "gear ratio 2"),
    "Rm1": ("ohm", "armature resistance 1"),
    "Rm2": ("ohm", "armature resistance 2"),
    "eta_g1": ("-", "gearbox efficiency 1"),
    "eta_g2": ("-", "gearbox efficiency 2"),
    "eta_m1": ("-", "motor efficiency 1"),
    "eta_m2": ("-", "motor efficiency 2"),
    "Jt1": ("kg m^2", "rotary inertia of the body fixed at link 1's tip (drive "
            "2's housing), turns with link 1's tip frame"),
    "Jr2": ("kg m^2", "drive 2's rotor inertia at its output (Kg2^2 Jm2), turns "
            "at the joint rate dtheta2"),
})

#: The fields of the drives (motors and gearboxes), which the model of eq (3)
#: does not use: it takes joint torques.
DRIVE_FIELDS = ("Km1", "Km2", "Kt1", "Kt2", "Kg1", "Kg2", "Rm1", "Rm2",
                "eta_g1", "eta_g2", "eta_m1", "eta_m2")

#: The fields of the rig's instruments, which the arm's dynamics do not use:
#: its current loops' lag and its strain gauges' gains and slopes
#: (`tlfm.rig_loop`).
RIG_FIELDS = ("current_lag1", "current_lag2", "gauge_gain1", "gauge_gain2",
              "gauge_slope1", "gauge_slope2")

#: The joints' friction and steady torques: each joint's viscous friction,
#: Coulomb and breakaway levels, Stribeck speed, direction asymmetry and
#: steady torque (what a rig's reading fits of its joints, beside the arm).
JOINT_FRICTION_FIELDS = ("Beq1", "Beq2", "coulomb1", "coulomb2", "stiction1", "stiction2",
                         "stribeck_speed1", "stribeck_speed2", "coulomb_skew1",
                         "coulomb_skew2", "torque_bias1", "torque_bias2")

#: The fields that define the arm's dynamics (every field but the drives' and
#: the rig instruments').
MODEL_FIELDS = tuple(name for name in FIELD_INFO
                     if name not in DRIVE_FIELDS and name not in RIG_FIELDS)

#: Relative half-widths of the uniform perturbations of the true arm in the
#: comparison study and the robustness margins (`tlfm.perturbed_arms`,
#: `tlfm.robustness_margins`): a
#: field ``f`` is drawn in ``[(1 - r) f, (1 + r) f]``.  The payload is the
#: least known (what the arm carries), then the modal damping ratio (the
#: paper gives none, 1 % is an assumption), then rigidities, friction and
#: hub inertias, identified to about 10 %.
PERTURBATION_RANGES = MappingProxyType({
    "Mp": 0.3,
    "EI1": 0.1,
    "EI2": 0.1,
    "Beq1": 0.1,
    "Beq2": 0.1,
    "zeta": 0.5,
    "Jh1": 0.1,
    "Jh2": 0.1,
})

#: The ``format`` entry of the JSON files of `TLFMParameters.save`.
PARAMETERS_FORMAT = "tlfm-parameters 1"

#: The value of `TLFMParameters.zeta1` and ``zeta2`` that takes ``zeta``
#: (their default): a float, so that every field of a ``params`` dict is one.
SAME_AS_ZETA = -1.0

#: The default `TLFMParameters.coulomb_speed` [rad/s].  A joint held by 90 %
#: of its friction level creeps at about 1.5 times this rate under the
#: regularised law: 1e-4 rad/s keeps the creep of a two-second hold below
#: 0.02 degree (the rig's holds are stuck to within an encoder count), at
#: the price of a stiff joint (a solver suited to stiff systems integrates
#: it; the sampled loops integrate the exact Coulomb law instead).
DEFAULT_COULOMB_SPEED = 1e-4

#: Modal damping ratio used by `TLFMParameters.paper`.  Table 2 gives none;
#: 1 % is a typical structural damping ratio for thin aluminium links and makes
#: the damping matrix D of eq (3) positive definite as the paper requires.
PAPER_ZETA = 0.01


def _rigidity_from_tip_stiffness(Ks, L):
    # A cantilever of rigidity EI has tip stiffness 3 EI / L^3.  Seen as a
    # rotation y = w(L)/L at the root driven by a root torque F L, the
    # stiffness is Ks = F L / (w(L) / L) = 3 EI / L, hence EI = Ks L / 3.
    return Ks * L / 3.0


_POSITIVE = ("L1", "L2", "m1", "m2", "EI1", "EI2", "Kg1", "Kg2", "Rm1", "Rm2",
             "coulomb_speed", "gauge_gain1", "gauge_gain2")
_NONNEGATIVE = ("Jh1", "Jh2", "mh2", "Mp", "Jp", "Beq1", "Beq2",
                "Km1", "Km2", "Kt1", "Kt2", "Jt1", "Jr2", "coulomb1", "coulomb2",
                "current_lag1", "current_lag2", "stiction1", "stiction2",
                "stribeck_speed1", "stribeck_speed2")
_EFFICIENCIES = ("eta_g1", "eta_g2", "eta_m1", "eta_m2")
_SKEWS = ("coulomb_skew1", "coulomb_skew2")
_SIGNED = ("gauge_slope1", "gauge_slope2", "torque_bias1", "torque_bias2")


@dataclass(frozen=True)
class TLFMParameters:
    r"""Parameters of a planar two-link flexible manipulator (SI units).

    The defaults are the paper's Table 2 as read by `paper`.  Every field is
    validated at construction; use `dataclasses.replace` (or `replace`) to
    derive a perturbed arm.

    Parameters
    ----------
    L1, L2 : float
        Link lengths [m].
    m1, m2 : float
        Link masses [kg]; links are uniform, with linear density
        :math:`\rho_i = m_i / L_i`.
    EI1, EI2 : float
        Flexural rigidities [N m^2].
    Jh1, Jh2 : float
        Hub inertias [kg m^2].  ``Jh1`` turns with :math:`\theta_1`; ``Jh2``
        turns with link 2's root frame, :math:`\theta_1 + \theta_2 + w_1'(L_1)`.
    mh2 : float
        Mass of hub 2, carried at link 1's tip [kg].
    Mp : float
        Payload point mass at link 2's tip [kg].
    Jp : float
        Payload inertia about its centre [kg m^2].
    Beq1, Beq2 : float
        Joint viscous damping [N m s/rad].
    zeta : float
        Modal damping ratio of the flexible coordinates, ``0 <= zeta < 1``.
    Km1, Km2 : float
        Motor back-EMF constants [V s/rad].
    Kt1, Kt2 : float
        Motor torque constants [N m/A].
    Kg1, Kg2 : float
        Gear ratios [-].
    Rm1, Rm2 : float
        Armature resistances [ohm].
    eta_g1, eta_g2, eta_m1, eta_m2 : float
        Gearbox and motor efficiencies, in (0, 1].
    Jt1 : float
        Rotary inertia, about link 1's tip, of a body fixed to that tip
        (drive 2's housing) [kg m^2]; it turns with link 1's tip frame,
        :math:`\theta_1 + w_1'(L_1)`.  0 in the paper's reading.
    Jr2 : float
        Drive 2's rotor inertia reflected to its output, :math:`K_{g2}^2
        J_{m2}` [kg m^2]; it turns at the joint rate :math:`\dot\theta_2`
        (relative to link 1's tip).  0 in the paper's reading.
    zeta1, zeta2 : float
        The modal damping ratio of one link's modes, ``0 <= zeta_i < 1``;
        ``-1`` (the default; None is stored as -1) takes ``zeta``
        (`damping_ratios`).
    coulomb1, coulomb2 : float
        Coulomb friction torque of each joint [N m], >= 0 (0 by default):
        :math:`F_{c,i} \tanh(\dot\theta_i / v_s)` opposes the joint rate.
    coulomb_speed : float
        :math:`v_s` [rad/s], > 0: the joint rate below which the Coulomb
        friction fades out linearly (a smooth law that stiff solvers and
        the compiled core integrate; see `tlfm.TLFMModel`).  The sampled
        loops apply the Coulomb law exactly and do not use it.
    current_lag1, current_lag2 : float
        Time constant of each drive's current loop [s], >= 0: the delivered
        current follows the command through a first-order lag (0, the
        default: an ideal current source).  Used by `tlfm.rig_loop`.
    gauge_gain1, gauge_gain2 : float
        Gain of each link's root strain-gauge reading [-], > 0 (1 by
        default): the rig's calibration of the strain as a deflection angle,
        relative to the model's :math:`\tfrac{L}{3} w''(0)`.  Used by
        `tlfm.rig_loop`.
    gauge_slope1, gauge_slope2 : float
        What each root gauge reads per radian of its own joint's angle with
        the arm at rest [rad/rad], any sign (0 by default).  The rigs'
        gauges read a static deflection that grows with that angle, the
        same in every hold at the same angle, which the model's level, free
        arm cannot have (its links are straight in every equilibrium): the
        load of the cables that cross the joints, or the gauges' own
        pick-up.  `tlfm.rig_loop` adds it to the reading, not to the arm.
    stiction1, stiction2 : float
        Breakaway friction torque of each joint [N m], >= 0 (0 by default):
        a joint at rest sticks while it is held by less than
        :math:`F_{s,i} = \max(\text{stiction}_i, F_{c,i})` and slips against
        :math:`F_{c,i}` once moving (`tlfm.sampling.coulomb_impulses`; the continuous model's
        Stribeck peak, `tlfm.TLFMModel`).
    stribeck_speed1, stribeck_speed2 : float
        The Stribeck speed :math:`v_{S,i}` of each joint [rad/s], >= 0 (0 by
        default): a sliding joint's friction falls from the breakaway level
        to the Coulomb one as :math:`F_{c,i} + (F_{s,i} - F_{c,i})
        e^{-(\dot\theta_i / v_{S,i})^2}`; with 0 it is at the Coulomb level
        as soon as the joint moves.
    coulomb_skew1, coulomb_skew2 : float
        The asymmetry :math:`s_i` of each joint's friction [-], in [-1, 1]
        (0 by default): the joint's whole friction law (Coulomb, breakaway
        and Stribeck levels) is :math:`1 + s_i` times itself for a joint
        sliding, or pushed at rest, in the sense of its angle, and
        :math:`1 - s_i` times itself the other way.  Unlike a constant
        torque (``torque_bias1``, ``torque_bias2``), which acts on the arm
        whether the friction holds the joint or not, it acts only through
        the friction; both make a drive need more current in its moves one
        way than the other.  The continuous model's friction is the smooth
        :math:`f_i(\dot\theta_i)\,(1 + s_i \tanh(\dot\theta_i / v_s))`.
    torque_bias1, torque_bias2 : float
        A constant torque on each joint [N m], in the sense of its angle,
        any sign (0 by default): it adds to the drive's torque in eq (3),
        :math:`N\ddot q + g = b(\tau + \tau_d + \tau_b)`.  The same as a
        friction whose levels differ by :math:`2\tau_{b,i}` between the two
        directions (sliding in the sense of :math:`\tau_{b,i}`, the joint
        feels :math:`F - \tau_{b,i}`; against it, :math:`F + \tau_{b,i}`;
        at rest it holds within :math:`[-F_s - \tau_{b,i}, F_s -
        \tau_{b,i}]` of drive torque), or a steady load (a cable's pull, a
        tilted table).  The rigs' drives need more current in the moves one
        way than the other (`tlfm.recordings.repeats`).

    Raises
    ------
    ValueError
        If a field is not finite or out of its range (lengths, link masses
        and rigidities > 0; inertias, masses and damping >= 0;
        ``0 <= zeta < 1``; gear ratios and resistances > 0; efficiencies in
        (0, 1]).  The message names the field and its value.
    TypeError
        If a field is not a real number.

    Notes
    -----
    The drive constants (``Km``, ``Kt``, ``Kg``, ``Rm``, ``eta``) are carried
    because Table 2 lists them; the model of eq (3) takes joint torques and
    does not use them.

    Examples
    --------
    >>> import dataclasses
    >>> from tlfm import TLFMParameters
    >>> p = TLFMParameters.paper()
    >>> heavier = dataclasses.replace(p, Mp=0.3)
    >>> heavier.Mp
    0.3
    """

    L1: float = TABLE2["L1"]
    L2: float = TABLE2["L2"]
    m1: float = TABLE2["m1"]
    m2: float = TABLE2["m2"]
    EI1: float = _rigidity_from_tip_stiffness(TABLE2["Ks1"], TABLE2["L1"])
    EI2: float = _rigidity_from_tip_stiffness(TABLE2["Ks2"], TABLE2["L2"])
    Jh1: float = TABLE2["Jeq1"]
    Jh2: float = TABLE2["Jeq2"]
    mh2: float = 0.0
    Mp: float = TABLE2["payload"]
    Jp: float = 0.0
    Beq1: float = TABLE2["Beq1"]
    Beq2: float = TABLE2["Beq2"]
    zeta: float = PAPER_ZETA
    Km1: float = TABLE2["Km1"]
    Km2: float = TABLE2["Km2"]
    Kt1: float = TABLE2["Kt1"]
    Kt2: float = TABLE2["Kt2"]
    Kg1: float = TABLE2["Kg1"]
    Kg2: float = TABLE2["Kg2"]
    Rm1: float = TABLE2["Rm1"]
    Rm2: float = TABLE2["Rm2"]
    eta_g1: float = TABLE2["eta_g1"]
    eta_g2: float = TABLE2["eta_g2"]
    eta_m1: float = TABLE2["eta_m1"]
    eta_m2: float = TABLE2["eta_m2"]
    Jt1: float = 0.0
    Jr2: float = 0.0
    zeta1: float = SAME_AS_ZETA
    zeta2: float = SAME_AS_ZETA
    coulomb1: float = 0.0
    coulomb2: float = 0.0
    coulomb_speed: float = DEFAULT_COULOMB_SPEED
    current_lag1: float = 0.0
    current_lag2: float = 0.0
    gauge_gain1: float = 1.0
    gauge_gain2: float = 1.0
    gauge_slope1: float = 0.0
    gauge_slope2: float = 0.0
    stiction1: float = 0.0
    stiction2: float = 0.0
    stribeck_speed1: float = 0.0
    stribeck_speed2: float = 0.0
    coulomb_skew1: float = 0.0
    coulomb_skew2: float = 0.0
    torque_bias1: float = 0.0
    torque_bias2: float = 0.0

    def __post_init__(self):
        for name in _POSITIVE:
            self._set(name, check_real(name, getattr(self, name), positive=True))
        for name in _NONNEGATIVE:
            self._set(name, check_real(name, getattr(self, name),
                                       nonnegative=True))
        for name in _SIGNED:
            self._set(name, check_real(name, getattr(self, name)))
        for name in _EFFICIENCIES:
            value = check_real(name, getattr(self, name), positive=True,
                               upper=1.0, upper_inclusive=True)
            self._set(name, value)
        for name in _SKEWS:
            value = check_real(name, getattr(self, name), lower=-1.0, upper=1.0,
                               lower_inclusive=True, upper_inclusive=True)
            self._set(name, value)
        self._set("zeta", check_real("zeta", self.zeta, nonnegative=True,
                                     upper=1.0))
        for name in ("zeta1", "zeta2"):
            value = getattr(self, name)
            if value is None or (not isinstance(value, bool)
                                 and value == SAME_AS_ZETA):
                self._set(name, SAME_AS_ZETA)
            else:
                self._set(name, check_real(name, value, nonnegative=True, upper=1.0))

    def damping_ratios(self):
        """The modal damping ratios of link 1's and link 2's modes.

        Returns
        -------
        tuple of float
            ``(zeta1, zeta2)``, each ``zeta`` where it is `SAME_AS_ZETA`.

        Examples
        --------
        >>> from tlfm import TLFMParameters
        >>> TLFMParameters.paper().replace(zeta2=0.05).damping_ratios()
        (0.01, 0.05)
        """
        return tuple(self.zeta if z == SAME_AS_ZETA else z
                     for z in (self.zeta1, self.zeta2))

    def _set(self, name, value):
        # Store the validated float (frozen dataclasses need object.__setattr__).
        object.__setattr__(self, name, value)

    @classmethod
    def paper(cls, payload=TABLE2["payload"]):
        r"""Table 2 of the paper, read as documented here.

        Parameters
        ----------
        payload : float, default 0.145
            Payload mass ``Mp`` [kg]; the paper's figures use 0.145 kg.

        Returns
        -------
        TLFMParameters

        Notes
        -----
        Table 2 is not a complete parameter set for eq (3); it is read so:

        * :math:`EI_i = K_{s,i} L_i / 3`.  Table 2 gives a link stiffness
          :math:`K_s` in N m/rad: the static stiffness of a cantilever of
          rigidity :math:`EI` whose tip deflection is seen as a rotation
          :math:`w(L)/L` at its root, :math:`K_s = 3 EI / L`.  This gives
          :math:`EI_1 = 1.474` and :math:`EI_2 = 0.1675` N m².
        * :math:`J_{h,i} = J_{eq,i}`, the equivalent inertia at the load of
          each drive.
        * ``mh2 = 0``, ``Jp = 0``, ``Jt1 = 0`` and ``Jr2 = 0``: Table 2
          gives none of them.
        * ``zeta = 0.01``: Table 2 gives no structural damping, but eq (3)
          needs a positive definite D.
        * No Coulomb friction (``coulomb1 = coulomb2 = 0``): Table 2 gives only the
          viscous ``Beq``.
        * ``Jarm_i`` is not used: it is implied by ``m_i L_i^2 / 3`` (within
          1 % for link 1 and 0.02 % for link 2).

        Examples
        --------
        >>> from tlfm import TLFMParameters
        >>> round(TLFMParameters.paper().EI2, 5)
        0.1675
        """
        return cls(Mp=check_real("payload", payload, nonnegative=True))

    @classmethod
    def quanser_2dsfl(cls, stiffness="geometry", reading="data-sheet"):
        r"""Quanser's 2-DOF Serial Flexible Link, read for the assumed-modes model.

        Parameters
        ----------
        stiffness : {"geometry", "experimental"}, default "geometry"
            ``"geometry"``: :math:`EI = E w t^3 / 12` from the strips;
            ``"experimental"``: :math:`EI = K_s L / 3` from Quanser's measured
            :math:`K_{s1} = 27` (an old torque impulse test) and
            :math:`K_{s2} = 2.5` N m/rad.  For the data-sheet reading only.
        reading : {"data-sheet", "unit-2011", "unit-2026"}, default "data-sheet"
            ``"data-sheet"``: the published numbers, as the notes below;
            a unit: the parameters identified from that unit's recorded
            full-state run (`tlfm.identify`), their standard errors and
            validation in `tlfm.readings.quanser_reading`.

        Returns
        -------
        TLFMParameters

        Raises
        ------
        ValueError
            If ``stiffness`` is not one of `QUANSER_STIFFNESS`, ``reading``
            not one of `tlfm.readings.READINGS`, or both are given.

        Notes
        -----
        Each field from the entries of `QUANSER_2DSFL` (sources there):

        * ``L1 = Lb1 = 0.202``, ``L2 = Lb2 = 0.20185`` m: the flexing
          length, from the base strain gauge (the clamp) to the tip load.
        * ``EI_i = E w_i t_i^3 / 12`` = 2.690 and 0.4614 N m²; Quanser's
          tip stiffness :math:`E w t^3 / (4 L) = 3 EI / L` is then 40.0 and
          6.86 N m/rad, its ``Ks1_th``, ``Ks2_th``.
        * ``m_i = rho w_i t_i L_i`` = 0.1534 and 0.0537 kg, with the density
          7850 kg/m³ that reproduces Table 2's link masses.
        * ``Jh1 = Kg1^2 Jm1 + J1fix`` = 0.06354 kg m², Quanser's J11: drive
          1's rotor (at ``Kg1`` times the joint rate, its housing being
          fixed) and its fixture (turning with the joint).
        * ``Jh2 = J2fix`` = 4.446e-4 kg m², the fixture of drive 2, which
          turns with link 2's root; ``Jr2 = Kg2^2 Jm2`` = 2.575e-3 kg m², drive
          2's rotor, which turns at the joint rate relative to its housing
          (Quanser's J21 is their sum).
        * ``Mp = M22`` = 0.157 kg and ``Jp = M22 (a22^2 + b22^2) / 12`` =
          3.25e-5 kg m²: link 2's end effector as the payload; with
          ``Mp L2^2 + Jp`` = 0.006429 kg m² the model's inertia of it about
          joint 2 is Quanser's J22 = 0.0064387 within 0.15 % (J22 puts it at
          ``L22`` = 0.202 m rather than 0.20185 m).
        * ``mh2 = M12 - m2 - Mp`` = 1.367 kg: M12 = 1.578 kg carries the whole
          stage 2, whose link and end effector the model already has; the
          rest (drive 2 and its mount) sits at link 1's tip.
        * ``Jt1`` = 0.08345 kg m²: what remains of Quanser's J12 = 0.17043
          kg m² (the inertia about joint 1 of everything beyond link 1,
          stage 2 straight) after the bodies the model already places there
          (``mh2 L1^2``, ``Jh2``, link 2 and the payload, 0.08698 kg m²), kept
          as a rotary inertia at link 1's tip that turns with link 1's tip
          frame.  The model's rigid-arm inertia beyond link 1 is then J12
          exactly.  A radius of gyration of 0.25 m for 1.37 kg is more than
          a drive's housing alone: the CAD value holds inertia this reading
          can place nowhere else.  The identified readings fit a lighter
          tip body (``Jt1``), with drive 1's inertia ``Jh1`` beside it: the
          rigs' gauges say where the inertia turns (the docs page "The
          model against the real rig").
        * ``Beq1 = B11 = 4.0``, ``Beq2 = B21 = 1.5`` N m s/rad, at the drives'
          outputs.  Quanser's link damping is not represented: B12 = 0 for
          link 1 and B22 = 0.0856 N m s/rad on link 2's deflection, a
          damping ratio near 0.2, which the single modal ratio of the model
          cannot give one link only; ``zeta`` stays the paper's 0.01.
        * ``Km_i = Kt_i`` = 0.119 and 0.0232 (Quanser's; Table 2 has 0.0234
          for drive 2), ``Kg_i`` = 100 and 50.  ``eta_g_i = 0.75``,
          ``eta_m_i = 1``: Quanser gives only the product, Ktg = 0.75 Kt Kg
          (8.925 and 0.87 N m/A), and every drive block uses the product.
        * ``Rm1 = 11.5``, ``Rm2 = 2.32`` ohm from Table 2: Quanser's sources
          give no armature resistance (nor inductance).

        Examples
        --------
        >>> from tlfm import TLFMParameters
        >>> rig = TLFMParameters.quanser_2dsfl()
        >>> round(3 * rig.EI1 / rig.L1, 1)          # Quanser's Ks1_th
        40.0
        >>> round(rig.eta_g1 * rig.eta_m1 * rig.Kt1 * rig.Kg1, 3)   # Ktg1
        8.925
        >>> fitted = TLFMParameters.quanser_2dsfl(reading="unit-2011")
        >>> rig.coulomb2, fitted.coulomb2 > 0         # the fit finds friction
        (0.0, True)
        """
        check_choice("stiffness", stiffness, QUANSER_STIFFNESS)
        check_choice("reading", reading, READINGS)
        if reading != "data-sheet":
            if stiffness != "geometry":
                raise ValueError(f"stiffness={stiffness!r} applies to the data-sheet "
                                 f"reading, not reading={reading!r} (its EI are fitted)")
            return cls.from_dict(quanser_reading(reading)["parameters"], base=cls())
        q = QUANSER_2DSFL
        L1, L2 = q["Lb1"], q["Lb2"]
        if stiffness == "geometry":
            EI1 = q["E"] * q["w1"] * q["t1"] ** 3 / 12.0
            EI2 = q["E"] * q["w2"] * q["t2"] ** 3 / 12.0
        else:
            EI1 = _rigidity_from_tip_stiffness(q["Ks1_exp"], L1)
            EI2 = _rigidity_from_tip_stiffness(q["Ks2_exp"], L2)
        m1 = q["rho"] * q["w1"] * q["t1"] * L1
        m2 = q["rho"] * q["w2"] * q["t2"] * L2
        Mp = q["M22"]
        Jp = Mp * (q["a22"] ** 2 + q["b22"] ** 2) / 12.0
        Jh2 = q["J2fix"]
        mh2 = q["M12"] - m2 - Mp
        placed = (mh2 * L1 ** 2 + Jh2 + m2 * (L1 ** 2 + L1 * L2 + L2 ** 2 / 3)
                  + Mp * (L1 + L2) ** 2 + Jp)
        return cls(
            L1=L1, L2=L2, m1=m1, m2=m2, EI1=EI1, EI2=EI2,
            Jh1=q["Kg1"] ** 2 * q["Jm1"] + q["J1fix"], Jh2=Jh2, mh2=mh2,
            Mp=Mp, Jp=Jp, Beq1=q["B11"], Beq2=q["B21"], zeta=PAPER_ZETA,
            Km1=q["Km1"], Km2=q["Km2"], Kt1=q["Km1"], Kt2=q["Km2"],
            Kg1=q["Kg1"], Kg2=q["Kg2"], Rm1=TABLE2["Rm1"], Rm2=TABLE2["Rm2"],
            eta_g1=q["eta"], eta_g2=q["eta"], eta_m1=1.0, eta_m2=1.0,
            Jt1=q["J12"] - placed, Jr2=q["Kg2"] ** 2 * q["Jm2"])

    @classmethod
    def field_names(cls):
        """Names of all fields, in declaration order.

        Returns
        -------
        tuple of str
        """
        return tuple(f.name for f in dataclasses.fields(cls))

    def as_dict(self):
        """The parameters as a python-control ``params`` dict.

        Returns
        -------
        dict
            ``{field name: float}``, ready for ``params=`` of
            `control.input_output_response` and of the system factories.
        """
        return {name: getattr(self, name) for name in self.field_names()}

    @classmethod
    def from_dict(cls, params, *, base=None, ignore=()):
        """Build parameters from a ``params`` dict.

        Parameters
        ----------
        params : mapping
            Field values by name.
        base : TLFMParameters, optional
            Values for fields absent from ``params``; the paper set if None.
        ignore : collection of str, default ()
            Other keys that may be present and are not fields (e.g. the
            other blocks' parameters in the merged ``params`` dict of an
            interconnected system).

        Returns
        -------
        TLFMParameters

        Raises
        ------
        ValueError
            If a key is neither a field nor in ``ignore`` (the message
            suggests the nearest field), or a value is out of its range.

        Examples
        --------
        >>> from tlfm import TLFMParameters
        >>> TLFMParameters.from_dict({"Mp": 0.3}).Mp
        0.3
        >>> TLFMParameters.from_dict({"MP": 0.3})
        Traceback (most recent call last):
            ...
        ValueError: params: unknown parameter 'MP'; did you mean 'Mp'?
        """
        base = cls() if base is None else base
        fields = cls.field_names()
        check_parameter_names((k for k in params if k not in ignore), fields)
        changes = {k: params[k] for k in fields if k in params}
        return dataclasses.replace(base, **changes) if changes else base

    def save(self, path):
        """Write the parameters to a JSON file (atomically).

        ``{"format": "tlfm-parameters 1", "parameters": {field: value}}``,
        each value the shortest decimal that reads back to the same float.

        Parameters
        ----------
        path : str or os.PathLike
            The file to write (``.json``).

        Examples
        --------
        >>> import os, tempfile
        >>> from tlfm import TLFMParameters
        >>> p = TLFMParameters.quanser_2dsfl().replace(coulomb1=0.9)
        >>> path = os.path.join(tempfile.mkdtemp(), "rig.json")
        >>> p.save(path)
        >>> TLFMParameters.load(path) == p
        True
        """
        write_json(path, {"format": PARAMETERS_FORMAT, "parameters": self.as_dict()})

    @classmethod
    def load(cls, path):
        """Read parameters written by `save` (or any JSON of that form).

        Parameters
        ----------
        path : str or os.PathLike
            A file written by `save`.

        Returns
        -------
        TLFMParameters
            Fields absent from the file take their defaults.

        Raises
        ------
        ValueError
            If the file is not such JSON, names an unknown field (with the
            nearest valid name) or holds a value out of range; the message
            names the file.
        """
        data = read_json(path, PARAMETERS_FORMAT, "parameters")["parameters"]
        try:
            return cls.from_dict(data, base=cls())
        except (TypeError, ValueError) as exc:
            raise type(exc)(f"{path}: {exc}") from None

    def replace(self, **changes):
        """A copy with some fields changed (`dataclasses.replace`).

        Parameters
        ----------
        **changes
            New values of fields, by name; they are validated as at
            construction.

        Returns
        -------
        TLFMParameters

        Examples
        --------
        >>> from tlfm import TLFMParameters
        >>> TLFMParameters.paper().replace(Mp=0.3, zeta=0.02).Mp
        0.3
        """
        return dataclasses.replace(self, **changes)

    @property
    def linear_density(self):
        """Linear mass densities ``(m1 / L1, m2 / L2)`` [kg/m]."""
        return (self.m1 / self.L1, self.m2 / self.L2)
