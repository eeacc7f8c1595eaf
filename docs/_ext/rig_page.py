"""The numbers, tables and figures of ``docs/rig.rst``.

Quanser's 2-DOF Serial Flexible Link as the package reads it: the fields of
`tlfm.TLFMParameters.quanser_2dsfl` and where each comes from in Quanser's
numbers (`tlfm.parameters.QUANSER_2DSFL`), the preset's natural frequencies
against Quanser's lumped model and the ringing measured on the rig, the
drives' constants and signals, the rig's sensors and limits, and the rig
comparison (`tlfm.run_rig_comparison` with its defaults, the study of ``tlfm
compare --rig quanser``) on `WORKERS` processes.  About 20 s alone on two
cores, 50 s beside the other pages' computations; the page's findings are
checked here (see `page_data`).
"""

from __future__ import annotations

import math

import numpy as np

from page_data import (PageData, controller_label, list_table, num, pct, short,
                       zero_crossing_frequency)

__all__ = ["generate", "WORKERS", "MEASURED_RINGING", "READINGS"]

#: Processes of the rig comparison (one run per law).
WORKERS = 2

#: Frequency at which stage 1 rings in closed loop on the real rig [Hz], as
#: measured there (Quanser's lumped model with Table 2's Ks1 = 22 gives the
#: same).
MEASURED_RINGING = 1.8

#: How `tlfm.TLFMParameters.quanser_2dsfl` reads each field: (fields, the
#: reading as rst, the same reading computed from `QUANSER_2DSFL` here).
#: `_preset` checks each computation against the preset, so that the words
#: cannot drift from the code.
READINGS = (
    (("L1", "L2"), r"the strips' flexing length, base strain gauge to tip "
     r"load, :math:`L_{b1}`, :math:`L_{b2}`",
     lambda q: (q["Lb1"], q["Lb2"])),
    (("EI1", "EI2"), r":math:`E w_i t_i^3 / 12` from the strips' width and "
     r"thickness (the identified readings fit both, :doc:`rig_model`)",
     lambda q: tuple(q["E"] * q[f"w{i}"] * q[f"t{i}"] ** 3 / 12 for i in (1, 2))),
    (("m1", "m2"), r":math:`\rho\, w_i t_i L_{bi}`, with the density that "
     r"gives Table 2's link masses",
     lambda q: tuple(q["rho"] * q[f"w{i}"] * q[f"t{i}"] * q[f"Lb{i}"]
                     for i in (1, 2))),
    (("Jh1",), r":math:`K_{g1}^2 J_{m1} + J_{1,fix}`: drive 1's rotor and its "
     r"fixture, as Quanser's :math:`J_{11}` (the identified readings fit it, "
     r":doc:`rig_model`)",
     lambda q: (q["Kg1"] ** 2 * q["Jm1"] + q["J1fix"],)),
    (("Jh2",), r":math:`J_{2,fix}`: drive 2's fixture, which turns with "
     r"link 2's root",
     lambda q: (q["J2fix"],)),
    (("Jr2",), r":math:`K_{g2}^2 J_{m2}`: drive 2's rotor, which turns at the "
     r"joint rate relative to its housing",
     lambda q: (q["Kg2"] ** 2 * q["Jm2"],)),
    (("mh2",), r":math:`M_{12} - m_2 - M_p`: stage 2 but its link and end "
     r"effector (drive 2 and its mount), at link 1's tip",
     lambda q: (q["M12"] - q["rho"] * q["w2"] * q["t2"] * q["Lb2"] - q["M22"],)),
    (("Jt1",), r"what remains of :math:`J_{12}` after the bodies the model "
     r"places beyond link 1, as a rotary inertia at link 1's tip (the "
     r"identified readings fit it, :doc:`rig_model`)",
     None),
    (("Mp", "Jp"), r":math:`M_{22}` and :math:`M_{22}(a_{22}^2 + b_{22}^2)/12`: "
     r"link 2's end effector as the payload",
     lambda q: (q["M22"], q["M22"] * (q["a22"] ** 2 + q["b22"] ** 2) / 12)),
    (("Beq1", "Beq2"), r":math:`B_{11}`, :math:`B_{21}`: the viscous damping at "
     r"the drives' outputs",
     lambda q: (q["B11"], q["B21"])),
    (("zeta",), r"the paper's: Quanser's link damping (:math:`B_{22}` on "
     r"link 2 only) has no place in one modal ratio",
     None),
    (("zeta1", "zeta2"), r"−1: each link's modes take ``zeta`` (the identified "
     r"readings fit each link's own, :doc:`rig_model`)",
     None),
    (("coulomb1", "coulomb2"), r"none: Quanser gives viscous damping only (the "
     r"identified readings fit a Coulomb friction, :doc:`rig_model`)",
     None),
    (("stiction1", "stiction2"), r"none: the joints break away at their "
     r"Coulomb level (the identified readings fit a higher breakaway level, "
     r":doc:`rig_model`)",
     None),
    (("stribeck_speed1", "stribeck_speed2"), r"0: a sliding joint's friction is "
     r"at the Coulomb level as soon as it moves (the identified readings fit a "
     r"Stribeck speed, :doc:`rig_model`)",
     None),
    (("coulomb_skew1", "coulomb_skew2"), r"0: each joint's friction the same in "
     r"both directions (the identified readings fit an asymmetry, :doc:`rig_model`)",
     None),
    (("torque_bias1", "torque_bias2"), r"0: no steady torque on the joints, the "
     r"friction alike both ways (the identified readings fit one, "
     r":doc:`rig_model`)",
     None),
    (("coulomb_speed",), "the package's default: the joint rate over which the "
     "Coulomb friction's sign is smoothed",
     None),
    (("current_lag1", "current_lag2"), "none: the amplifiers are ideal current "
     "sources, as in Quanser's model",
     None),
    (("gauge_gain1", "gauge_gain2"), r"1: the gauges read as calibrated (the "
     r"identified readings fit their gains, :doc:`rig_model`)",
     None),
    (("gauge_slope1", "gauge_slope2"), r"0: the gauges read a straight link as "
     r"zero at every angle (the rigs' do not; the identified readings fit the "
     r"slope, :doc:`rig_model`)",
     None),
    (("Kt1", "Kt2"), r":math:`K_{m1}`, :math:`K_{m2}`: Quanser gives one "
     r"constant for torque and back-EMF",
     lambda q: (q["Km1"], q["Km2"])),
    (("Km1", "Km2"), r":math:`K_{m1}`, :math:`K_{m2}`",
     lambda q: (q["Km1"], q["Km2"])),
    (("Kg1", "Kg2"), "the harmonic drives' ratios",
     lambda q: (q["Kg1"], q["Kg2"])),
    (("eta_g1", "eta_g2"), r"Quanser's factor of :math:`K_{tg} = \eta\,K_t "
     r"K_g`: it gives only the product of the efficiencies",
     lambda q: (q["eta"], q["eta"])),
    (("eta_m1", "eta_m2"), "the product is the gearbox's",
     lambda q: (1.0, 1.0)),
    (("Rm1", "Rm2"), "Table 2's: Quanser's sources give no armature "
     "resistance", None),
)

#: The drives' signals: name -> (unit, meaning, where it is).  `_drives`
#: checks the names against the blocks' ports.
SIGNALS = {
    "tau_cmd": ("N m", "the torque a law asks for", "into a converter"),
    "i_cmd": ("A", "current command", "converter to current drive"),
    "v_cmd": ("V", "voltage command", "converter to voltage drive"),
    "i_m": ("A", "armature current", "drive output"),
    "v_m": ("V", "armature voltage (with a rail)", "drive output"),
    "tau": ("N m", "torque at the gearbox output, into the plant; the "
            "law's torque command at the input of `tlfm.drives.driven_plant` "
            "and among the loops' outputs", "drive output, plant input"),
    "tau_m": ("N m", "the torque the drive delivers", "driven plant, loops"),
    "sat": ("–", "1 while the drive does not deliver its command, else 0",
            "drive output"),
}


def _value(v):
    """A field's value for a table: four significant digits, no exponent
    below 10⁴ unless it is smaller than 10⁻⁴."""
    text = f"{float(v):.4g}"
    return num(v, 4) if "e" in text else text.replace("-", "−")


def _values(values):
    """Values of a table as given (`_value`), comma-separated."""
    return ", ".join(_value(v) for v in values)


def _unit(text):
    return {"-": "–", "ohm": "Ω"}.get(text, text.replace("^2", "²"))


def _pair(values, digits=3):
    """Computed values, one per joint, for prose: ``8.39, 1.04``."""
    return ", ".join(num(v, digits) for v in values)


def _range(values, digits=3):
    """``a–b`` for the smallest and the largest of values."""
    lo, hi = num(min(values), digits), num(max(values), digits)
    if lo == hi:
        return lo
    # A dash between powers of ten would read as a minus sign.
    powers = any(c in "⁰¹²³⁴⁵⁶⁷⁸⁹" for c in lo + hi)
    return f"{lo} to {hi}" if powers else f"{lo}–{hi}"


# ----------------------------------------------------------------------
# The preset
# ----------------------------------------------------------------------
def _preset(data):
    import tlfm
    from tlfm.parameters import FIELD_INFO, QUANSER_2DSFL, TABLE2

    q = QUANSER_2DSFL
    rig = tlfm.TLFMParameters.quanser_2dsfl()
    paper = tlfm.TLFMParameters.paper()
    covered = [f for fields, _, _ in READINGS for f in fields]
    data.check(sorted(covered) == sorted(rig.field_names()),
               "the table gives the reading of every field of the preset")
    rows = []
    for fields, reading, compute in READINGS:
        values = [getattr(rig, f) for f in fields]
        if compute is not None:
            data.check(np.allclose(compute(q), values, rtol=1e-12, atol=0),
                       f"{', '.join(fields)} read as the table says")
        units = list(dict.fromkeys(_unit(FIELD_INFO[f][0]) for f in fields))
        rows.append([", ".join(f"``{f}``" for f in fields), _values(values),
                     _values(getattr(paper, f) for f in fields),
                     ", ".join(units), reading])
    data.check(rig.zeta == paper.zeta, "zeta is the paper's")
    data.check((rig.Rm1, rig.Rm2) == (TABLE2["Rm1"], TABLE2["Rm2"]),
               "the armature resistances are Table 2's")
    data.table("preset", list_table(
        ["field", "rig preset", "paper's reading", "unit",
         "the rig's reading (Quanser's names)"], rows,
        widths=[14, 17, 17, 9, 43], css_class="results"))

    # Jt1, independently: the model's rigid inertia about joint 1 of what
    # lies beyond link 1 (stage 2 straight) is Quanser's J12.
    model = tlfm.TLFMModel(rig)
    N = model.mass_matrix(np.zeros(model.nq))
    beyond = N[0, 0] - rig.Jh1 - rig.m1 * rig.L1 ** 2 / 3
    data.check(abs(beyond / q["J12"] - 1) < 1e-9, "the model's inertia beyond "
               "link 1 about joint 1 is Quanser's J12")
    data["J12"] = short(q["J12"])
    end_effector = rig.Mp * rig.L2 ** 2 + rig.Jp
    data["J22"] = short(q["J22"])
    data["J22_model"] = num(end_effector, 4)
    data["J22_error"] = pct(abs(end_effector / q["J22"] - 1))
    data.check(abs(end_effector / q["J22"] - 1) < 0.002,
               "the model's inertia of the end effector about joint 2 is "
               "Quanser's J22 within 0.2 %")
    ks = [3 * rig.EI1 / rig.L1, 3 * rig.EI2 / rig.L2]
    data["ks_geometry"] = _pair(ks)
    data["ks_table2"] = f"{short(TABLE2['Ks1'])}, {short(TABLE2['Ks2'])}"
    data["ks_experimental"] = f"{short(q['Ks1_exp'])}, {short(q['Ks2_exp'])}"
    exp = tlfm.TLFMParameters.quanser_2dsfl(stiffness="experimental")
    data.check(np.allclose([3 * exp.EI1 / exp.L1, 3 * exp.EI2 / exp.L2],
                           [q["Ks1_exp"], q["Ks2_exp"]]),
               "stiffness='experimental' gives Quanser's measured Ks")
    data["mh2"] = num(rig.mh2, 3)
    data["M12"] = short(q["M12"])
    data["jt1"] = num(rig.Jt1, 3)
    data["jt1_gyration"] = num(math.sqrt(rig.Jt1 / rig.mh2), 2)
    return rig


# ----------------------------------------------------------------------
# Natural frequencies
# ----------------------------------------------------------------------
def _frequencies(data, rig):
    import tlfm
    from tlfm.analysis import natural_frequencies
    from tlfm.drives import quanser_lumped_modes
    from tlfm.parameters import TABLE2
    from tlfm.trajectories import PAPER_FINAL_THETA

    model = tlfm.TLFMModel(rig)
    arm = tlfm.plant(rig)
    angles = np.array([0.0, np.pi / 2])
    f = {hubs: natural_frequencies(model, angles, hubs=hubs)
         for hubs in ("clamped", "free")}
    final = {hubs: tlfm.modal_analysis(arm, PAPER_FINAL_THETA[1], hubs=hubs)
             for hubs in ("clamped", "free")}

    def damped(modes, k):
        return f"{num(modes.frequency[k], 3)} ({num(modes.damping[k], 2)})"

    rows = [[str(k + 1), num(f["clamped"][0, k], 3), num(f["clamped"][1, k], 3),
             damped(final["clamped"], k), num(f["free"][0, k], 3),
             num(f["free"][1, k], 3), damped(final["free"], k)]
            for k in range(f["clamped"].shape[-1])]
    data.table("modes", list_table(
        ["mode", "clamped, θ₂ = 0", "clamped, θ₂ = π/2",
         r"clamped at :math:`\theta_f` (damping)", "free, θ₂ = 0",
         "free, θ₂ = π/2", r"free at :math:`\theta_f` (damping)"], rows,
        css_class="results"))

    rows, lumped = [], {}
    for stage, table2 in ((1, TABLE2["Ks1"]), (2, TABLE2["Ks2"])):
        for Ks, source in ((None, "the strips"), (table2, "Table 2")):
            m = quanser_lumped_modes(stage, Ks)
            lumped[stage, source] = m
            rows.append([str(stage), f"{num(m.Ks, 3)} ({source})",
                         num(m.clamped, 3), num(m.free, 3),
                         f"{num(m.damped, 3)} ({num(m.damping, 2)})"])
    data.table("lumped", list_table(
        ["stage", "Ks [N m/rad]", "drive clamped [Hz]", "drive free [Hz]",
         "drive free, damped [Hz] (ratio)"], rows, widths=[10, 24, 20, 20, 26],
        css_class="results"))

    first = f["clamped"][0, 0]
    strips, table2 = lumped[1, "the strips"].clamped, lumped[1, "Table 2"].clamped
    data["first_clamped"] = num(first, 3)
    data["first_clamped_final"] = num(final["clamped"].frequency[0], 3)
    data["first_free_final"] = num(final["free"].frequency[0], 3)
    data["first_free_damping"] = num(final["free"].damping[0], 2)
    data["lumped_strips"] = num(strips, 3)
    data["lumped_table2"] = num(table2, 3)
    data["ks1_table2"] = short(TABLE2["Ks1"])
    data["measured"] = short(MEASURED_RINGING)
    data.check(abs(first / MEASURED_RINGING - 1) < 0.03
               and abs(final["clamped"].frequency[0] / MEASURED_RINGING - 1) < 0.03,
               "the preset's first clamped mode is the measured ringing within "
               "3 %")
    data.check(abs(first / table2 - 1) < 0.01, "the preset's first clamped mode "
               "is that of Quanser's lumped model with Table 2's Ks1 within 1 %")
    data.check(strips > 1.25 * first, "with the strips' own stiffness Quanser's "
               "lumped model puts the mode a quarter higher or more")
    # Jt1 turns with link 1's tip slope: held instead as a point mass at the
    # tip (the same inertia about joint 1), the mode nears the lumped one.
    as_mass = rig.replace(Jt1=0.0, mh2=rig.mh2 + rig.Jt1 / rig.L1 ** 2)
    f_mass = natural_frequencies(tlfm.TLFMModel(as_mass), angles, hubs="clamped")[0, 0]
    data["first_as_mass"] = num(f_mass, 3)
    data.check(f_mass > 1.15 * first and abs(f_mass / strips - 1) < 0.1,
               "with Jt1 as a point mass the first clamped mode would be well "
               "above the measured ringing, within 10 % of the lumped model's")
    data.check(final["free"].damping[0] > 10 * final["clamped"].damping[0],
               "the joint damping damps the first mode of the free arm, not "
               "that of the clamped arm")
    data["clamped_damping"] = num(final["clamped"].damping[0], 2)
    return final["clamped"].frequency[0]


# ----------------------------------------------------------------------
# The drives
# ----------------------------------------------------------------------
def _drives(data, rig):
    import tlfm
    from tlfm.drives import (QUANSER_CURRENT_LIMIT, QUANSER_VOLTAGE_LIMIT,
                             drive_limits, joint_drives, torque_to_current,
                             torque_to_voltage)
    from tlfm.parameters import QUANSER_2DSFL

    i_max = np.array(QUANSER_CURRENT_LIMIT)
    v_max = QUANSER_VOLTAGE_LIMIT
    drives = joint_drives(rig)
    ktg, emf, rm = drives.ktg, drives.emf, drives.rm
    kt = np.array([rig.Kt1, rig.Kt2])
    kg = np.array([rig.Kg1, rig.Kg2])
    eta = np.array([rig.eta_g1 * rig.eta_m1, rig.eta_g2 * rig.eta_m2])
    data.check(np.allclose(ktg, eta * kt * kg), "K_tg is η_g η_m K_t K_g")
    current = drive_limits(rig)
    voltage = drive_limits(rig, "voltage")
    rail_speed = (v_max - rm * i_max) / emf
    # The same numbers through the blocks: full current at rest, the rail
    # just above and below that speed, a voltage drive at stall.
    block = tlfm.current_drive(rig)

    def outputs(i_cmd, dtheta):
        y = block.output(0.0, [], np.r_[i_cmd, dtheta])
        return dict(zip(block.output_labels, y))

    at_rest = outputs(2 * i_max, [0.0, 0.0])
    below = outputs(0.999 * i_max, 0.99 * rail_speed)
    above = outputs(0.999 * i_max, 1.01 * rail_speed)
    data.check(np.allclose([at_rest["tau[0]"], at_rest["tau[1]"]],
                           current.torque_available)
               and at_rest["sat[0]"] == at_rest["sat[1]"] == 1,
               "a current drive commanded beyond its limit delivers K_tg I_max "
               "and raises sat")
    data.check(below["sat[0]"] == below["sat[1]"] == 0
               and above["sat[0]"] == above["sat[1]"] == 1
               and above["v_m[0]"] == above["v_m[1]"] == v_max,
               "at full current the rail is met above (V_max - R_m I_max)/(K_m K_g)")
    stall = tlfm.voltage_drive(rig).output(0, [], [v_max, v_max, 0, 0])[:2]
    data.check(np.allclose(stall, voltage.torque_available),
               "a voltage drive delivers K_tg V_max / R_m at stall")
    pair = _values
    rows = [
        [":math:`K_t = K_m`", pair(kt), "N m/A, V s/rad",
         "torque constant and back-EMF constant of the motor"],
        [":math:`K_g`", pair(kg), "–", "gear ratio"],
        [r":math:`\eta_g\eta_m`", pair(eta), "–",
         "gearbox and motor efficiencies (only their product enters)"],
        [r":math:`K_{tg} = \eta_g\eta_m K_t K_g`", pair(ktg), "N m/A",
         "torque at the gearbox output per ampere"],
        [":math:`R_m`", pair(rm), "Ω", "armature resistance"],
        [":math:`I_{max}`", pair(i_max), "A",
         "current limit of Quanser's controllers"],
        [":math:`V_{max}`", short(v_max), "V", "the amplifier's voltage rail"],
        [":math:`K_{tg} I_{max}`", _pair(current.torque_available), "N m",
         "the most a current drive delivers"],
        [r":math:`(V_{max} - R_m I_{max}) / (K_m K_g)`", _pair(rail_speed),
         "rad/s", "joint rate above which full current meets the rail"],
        [":math:`K_{tg} V_{max} / R_m`", _pair(voltage.torque_available), "N m",
         "a voltage drive's torque at stall"],
        [":math:`V_{max} / (K_m K_g)`", _pair(current.speed), "rad/s",
         "a voltage drive's speed without load"],
    ]
    data.table("drives", list_table(["constant", "drive 1, 2", "unit", "meaning"],
                                    rows, widths=[30, 18, 14, 38]))
    data["eta"] = short(QUANSER_2DSFL["eta"])
    data.check(np.allclose(eta, QUANSER_2DSFL["eta"]), "the preset's "
               "efficiencies multiply to Quanser's factor of K_tg")
    data["i_max"] = _pair(i_max, 2)
    data["v_max"] = short(v_max)
    data["ktg"] = _values(ktg)

    # The signal names, as the blocks and the loops have them.
    plant = tlfm.plant(rig)
    ports = set()
    for sys in (block, tlfm.voltage_drive(rig), torque_to_current(rig),
                torque_to_voltage(rig), tlfm.driven_plant(plant),
                tlfm.driven_plant(plant, "voltage")):
        ports |= {label.split("[")[0] for label in
                  [*sys.input_labels, *sys.output_labels]}
    ports |= {label.split("[")[0] for label in drives.output_labels}
    ports -= {label.split("[")[0] for label in
              [*plant.input_labels, *plant.output_labels]} - {"tau"}
    data.check(ports == set(SIGNALS), "the table names every signal of the "
               "drive blocks, converters, driven plant and loop drives")
    data.table("signals", list_table(
        ["signal", "unit", "meaning", "where"],
        [[f"``{name}[i]``", unit, meaning, where]
         for name, (unit, meaning, where) in SIGNALS.items()],
        widths=[14, 8, 52, 26]))
    data.check([label.split("[")[0] for label in drives.output_labels[::2]]
               == ["tau_m", "i_m", "v_m", "sat", "i_cmd"],
               "a loop behind current drives outputs tau_m, i_m, v_m, sat and "
               "i_cmd")


def _stiffness(data, rig):
    """Whether the arm is stiff: the paper's reading is, the rig's is not."""
    import tlfm
    from tlfm.loops import arm_substeps
    from tlfm.trajectories import PAPER_FINAL_THETA

    def reduced_inertia(params):
        # Joint 2's inertia seen through the flexible links (eq 10's A22).
        model = tlfm.TLFMModel(params)
        q = np.zeros(model.nq)
        q[:2] = PAPER_FINAL_THETA
        N = model.mass_matrix(q)
        A = N[:2, :2] - N[:2, 2:] @ np.linalg.solve(N[2:, 2:], N[2:, :2])
        return A[1, 1]

    paper = tlfm.TLFMParameters.paper()
    rig_model, paper_model = tlfm.TLFMModel(rig), tlfm.TLFMModel(paper)
    T = np.linspace(0.0, 10.0, 11)
    rig_solver, rig_rate = tlfm.suggest_solver(tlfm.plant(rig), T)
    paper_solver, _ = tlfm.suggest_solver(tlfm.plant(paper), T)
    a22_rig, a22_paper = reduced_inertia(rig), reduced_inertia(paper)
    data["paper_rate"] = num(paper_model.stiff_rate(), 3)
    data["paper_solver"] = paper_solver
    data["rig_rate"] = num(rig_model.rest_spectral_radius(), 3)
    data["rig_solver"] = rig_solver
    data["a22_rig"] = num(a22_rig, 3)
    data["a22_paper"] = num(a22_paper, 3)
    data["jr2"] = num(rig.Jr2, 3)
    data["beq2_over_a22"] = num(rig.Beq2 / a22_rig, 3)
    data["rig_substeps"] = str(arm_substeps(rig_model, 1e-3))
    data["paper_substeps"] = str(arm_substeps(paper_model, 1e-3))
    data.check(paper_model.stiff_rate() > 0 and rig_model.stiff_rate() == 0,
               "the paper's reading is stiff and the rig's is not")
    data.check(paper_solver == "LSODA" and rig_solver == "RK45",
               "tlfm.simulate picks LSODA for the paper's arm and RK45 for the rig")
    data.check(abs(rig_model.rest_spectral_radius() * a22_rig / rig.Beq2 - 1) < 0.03,
               "the rig's fastest rate is Beq2 / A22 within 3 %")
    data.check(rig.Jr2 > 0.8 * a22_rig, "drive 2's rotor is most of A22")
    data.check(arm_substeps(rig_model, 1e-3) == 1, "the rig's digital loop "
               "needs one RK4 substep per sample")
    data.check(abs(rig_rate / rig_model.rest_spectral_radius() - 1) < 1e-3,
               "suggest_solver finds the model's fastest rate")


# ----------------------------------------------------------------------
# Sensors
# ----------------------------------------------------------------------
def _sensors(data, rig):
    import tlfm
    from tlfm.scenarios import SENSOR_PRESETS
    from tlfm.parameters import QUANSER_2DSFL

    q = QUANSER_2DSFL
    s = tlfm.quanser_sensors(rig)
    counts = [q["encoder_counts"] * rig.Kg1, q["encoder_counts"] * rig.Kg2]
    data.check(np.allclose(s.quantum, 2 * np.pi / np.array(counts)),
               "an encoder count is 2π over 4096 K_g at the joint")
    data.check(s.strain_reading == "root" and s.dt == 1e-3,
               "the rig's strain gauges read the root strain, at 1 kHz")
    data.check(SENSOR_PRESETS == ("generic", "quanser"), "the sensor presets "
               "are the generic sensors and the rig's")
    data["encoder_counts"] = str(q["encoder_counts"])
    data["encoder_lines"] = str(q["encoder_counts"] // 4)      # quadrature
    data["joint_counts"] = ", ".join(f"{c:.0f}" for c in counts)
    data["quantum"] = _pair(s.quantum, 3)
    data["rounding_std"] = _pair(s.quantum / np.sqrt(12), 3)
    data["strain_std"] = num(s.std[2])
    data["k_strain"] = num(q["K_strain"])
    data["k_strain_b"] = _pair([q["K1_strain_b"], q["K2_strain_b"]], 4)
    data["quanser_rate"] = short(q["sample_rate"])
    factor = [2 * rig.L1 / (3 * q["t1"]), 2 * rig.L2 / (3 * q["t2"])]
    data["calibration"] = _pair(factor, 3)
    data["volts_to_tip"] = _pair(np.array(factor) * q["K_strain"], 3)
    # What the root gauge reads of each mode, against the tip deflection
    # angle w(L)/L that a tip-reading gauge would give.
    root, tip = tlfm.quanser_sensors(rig, "strain"), tlfm.sensors(rig, "strain")
    nq, n = s.model.nq, s.model.n_modes
    ratios = []
    for j in range(2, nq):
        x = np.zeros(2 * nq)
        x[j] = 1e-3                   # one modal coordinate, the others zero
        link = (j - 2) // n
        ratios.append(root.map(x)[link] / tip.map(x)[link])
    data.check(np.allclose(ratios[:n], ratios[n:]), "both links' gauges read "
               "their modes alike")
    data["mode1_ratio"] = num(ratios[0], 3)
    data["mode2_ratio"] = num(ratios[1], 3)
    data.check(1 < ratios[0] < 1.5 and ratios[1] < -3, "a root gauge reads the "
               "first mode somewhat above its tip angle and the second several "
               "times, with the opposite sign")


# ----------------------------------------------------------------------
# Limits
# ----------------------------------------------------------------------
def _limits(data, rig):
    from tlfm.drives import LIMIT_CHECKS, drive_limits

    limits = drive_limits(rig)
    deg = lambda v: f"{math.degrees(v):g}°"
    rows = [
        ["torque the drive can deliver", _pair(limits.torque_available), "N m",
         r":math:`K_{tg} I_{max}` (current drives)", "``saturation``"],
        ["load-shaft speed", _pair(limits.speed), "rad/s",
         r":math:`V_{max} / (K_m K_g)`", "``speed``"],
        ["load-shaft torque", _pair(limits.torque), "N m",
         r":math:`K_s \cdot 2°`, :math:`K_s = 3 EI / L`", "``torque``"],
        ["link deflection", _pair(limits.deflection), "rad",
         f"{deg(limits.deflection[0])}, the angle behind the torque limit",
         "``deflection``"],
        ["watchdog", _pair(limits.watchdog), "rad",
         f"{deg(limits.watchdog[0])}, {deg(limits.watchdog[1])}: the rig's "
         "controller stops", "``watchdog``"],
    ]
    data.check([r[-1].strip("`") for r in rows] == list(LIMIT_CHECKS),
               "the table lists the checks of LIMIT_CHECKS, in order")
    signals = [f"``{LIMIT_CHECKS[r[-1].strip('`')][0]}[i]``" for r in rows]
    data.table("limits", list_table(
        ["limit", "joint 1, 2", "unit", "definition", "check", "signal"],
        [r + [s] for r, s in zip(rows, signals)], widths=[20, 16, 8, 30, 14, 12]))
    # The script's comment on drive 2's speed (14.96 rad/s) is not what its
    # own formula gives; the page says so with the formula's value.
    quanser_comment = 14.96
    data.check(abs(limits.speed[1] - quanser_comment) > 1,
               "drive 2's speed by the formula differs from the script's comment")
    data["speed2"] = num(limits.speed[1], 3)
    data["speed2_comment"] = num(quanser_comment, 4)
    data["torque_limit"] = _pair(limits.torque)
    data["deflection_deg"] = deg(limits.deflection[0])
    return limits


# ----------------------------------------------------------------------
# The rig comparison
# ----------------------------------------------------------------------
def _study(data, limits, clamped_frequency):
    import tlfm
    from tlfm.metrics import signal
    from tlfm.plotting import plot_comparison_overlay, plot_drive_usage
    from tlfm.drives import LIMIT_CHECKS

    study = tlfm.RigStudy()
    result = tlfm.run_rig_comparison(study, workers=WORKERS)
    rows = {r["controller"]: r for r in result.table()}
    data.check(all(r["status"] == "completed" for r in rows.values()),
               "every law completes its run on the rig")
    data["elapsed"] = f"{result.elapsed:.0f}"
    data["workers"] = str(WORKERS)
    data["laws"] = str(len(rows))
    data["t_final"] = short(study.t_final)
    data["rate"] = short(1 / study.dt)
    data["estimator"] = study.kind.upper()

    reports = result.limit_reports()
    header = ["law", "IAE [rad s]", "error after 2 s [rad]",
              r":math:`\max|\tau_{m,1}|` [N m]", r":math:`\max|\tau_{m,2}|` [N m]",
              "saturated 1, 2 [s]", "vibration [rad]"]
    body = [[controller_label(c), num(r["iae"]), num(r["max_error_after_2s"]),
             num(r["max_torque_1"]), num(r["max_torque_2"]),
             f"{short(r['saturated_1'])}, {short(r['saturated_2'])}",
             num(r["rms_tip_after_3s"], 2)] for c, r in rows.items()]
    data.table("results", list_table(header, body, css_class="results"))

    def over(report, check, joint):
        d = report.duration(check, joint)
        return num(d) if d else "–"

    body = [[controller_label(c)] + [over(rep, check, j) for check in
                           ("torque", "deflection", "speed", "watchdog")
                           for j in (0, 1)] for c, rep in reports.items()]
    data.table("exceeded", list_table(
        ["law", "torque 1", "torque 2", "deflection 1", "deflection 2",
         "speed 1", "speed 2", "watchdog 1", "watchdog 2"], body,
        css_class="results"))

    # One law's report, as `LimitReport` holds it.
    shown = "lqr"
    report = reports[shown]
    body = []
    for (check, joint), intervals in report.intervals.items():
        attr = LIMIT_CHECKS[check][1] or "torque_available"
        body.append([f"``{check}``", str(joint + 1),
                     num(getattr(limits, attr)[joint]),
                     num(report.peaks[check, joint]),
                     num(report.duration(check, joint), 3) if intervals else "0",
                     num(intervals[0].start, 3) if intervals else "–",
                     str(len(intervals))])
    data.table("report", list_table(
        ["check", "joint", "limit", "peak", "time over [s]", "first [s]",
         "intervals"], body, css_class="results"))
    data["report_law"] = controller_label(shown)
    data["resolution"] = short(report.resolution)

    # The findings.
    data.check(not result.saturating(), "no law saturates a drive")
    for j in (0, 1):
        data.check(all(math.isclose(r[f"max_torque_{j + 1}"], r[f"max_command_{j + 1}"],
                                    rel_tol=1e-9)
                       for r in rows.values()),
                   f"every law's torque on joint {j + 1} is delivered as "
                   "commanded")
    peaks = [[r[f"max_torque_{j}"] for r in rows.values()] for j in (1, 2)]
    data["peak_1"] = _range(peaks[0])
    data["peak_2"] = _range(peaks[1])
    share = [max(p) / a for p, a in zip(peaks, limits.torque_available)]
    data["share_1"] = pct(share[0], 2)
    data["share_2"] = pct(share[1], 2)
    data["available_1"] = num(limits.torque_available[0])
    data["available_2"] = num(limits.torque_available[1])
    data.check(max(share) < 1, "the largest torque stays below what the drives "
               "can deliver")
    torque_time = [[rep.duration("torque", j) for rep in reports.values()]
                   for j in (0, 1)]
    data.check(min(min(t) for t in torque_time) > 0,
               "every law exceeds both load-shaft torque limits")
    data["torque_time_1"] = _range(torque_time[0])
    data["torque_time_2"] = _range(torque_time[1])
    last = max(iv.stop for rep in reports.values() for j in (0, 1)
               for iv in rep.intervals["torque", j])
    data["torque_last"] = num(last, 2)
    data.check(last < 2.0, "the torque limits are exceeded only in the first "
               "two seconds, while the arm accelerates")
    bent = {c: rep.duration("deflection", 0) for c, rep in reports.items()
            if rep.duration("deflection", 0) > 0}
    data.check(set(bent) == {"lqr", "backstepping-robust", "backstepping-damped"},
               "LQR and the two robust laws, and only they, bend link 1 "
               "beyond the deflection limit")
    data.check(all(rep.duration("deflection", 1) == 0 for rep in reports.values()),
               "no law bends link 2 beyond the deflection limit")
    data["bent_time"] = _range(bent.values(), 2)
    bent_until = max(reports[c].intervals["deflection", 0][-1].stop for c in bent)
    data["bent_until"] = num(bent_until, 2)
    data.check(bent_until < 0.5, "link 1 is bent beyond the limit only at the "
               "start")
    data.check(all(rep.duration(check, j) == 0 for rep in reports.values()
                   for check in ("watchdog", "speed") for j in (0, 1)),
               "no law reaches the watchdog's deflection or the speed limits")
    crossings = {c: len(rep.intervals["torque", 0]) for c, rep in reports.items()}
    others = max(v for c, v in crossings.items() if c != "sliding_mode")
    data.check(crossings["sliding_mode"] > 10 * others,
               "sliding mode's torque chatters across joint 1's torque limit")
    data["smc_crossings"] = str(crossings["sliding_mode"])
    data["other_crossings"] = str(others)

    iae = {c: r["iae"] for c, r in rows.items()}
    ranked = sorted(iae, key=iae.get)
    data.check(ranked[:3] == ["backstepping-robust", "lqr", "backstepping-damped"],
               "robust backstepping, LQR and damped backstepping track best, "
               "in that order")
    data.check(ranked[-1] == "pd", "joint PD tracks worst")
    data["iae_robust"] = num(iae["backstepping-robust"], 2)
    data["iae_lqr"] = num(iae["lqr"], 2)
    data["iae_damped"] = num(iae["backstepping-damped"], 2)
    data["iae_paper"] = _range([iae["backstepping"], iae["computed_torque"],
                                iae["sliding_mode"]], 2)
    data["iae_pd"] = num(iae["pd"], 2)
    vib = {c: r["rms_tip_after_3s"] for c, r in rows.items()}
    by_vib = sorted(vib, key=vib.get, reverse=True)
    data.check(by_vib[:2] == ["backstepping", "sliding_mode"]
               and vib[by_vib[2]] < 0.1 * vib["sliding_mode"],
               "the paper's law leaves the most vibration, sliding mode the "
               "next, the others ten times less")
    data["vib_paper"] = num(vib["backstepping"], 2)
    data["vib_smc"] = num(vib["sliding_mode"], 2)
    data["vib_others"] = _range([vib[c] for c in by_vib[2:]], 2)

    # The paper's law leaves link 1 ringing: at what frequency.
    responses = result.responses()
    bs = responses["backstepping"]
    t, tip = np.asarray(bs.time), signal(bs, "y_tip")[0]
    late = t >= 3.0                   # the ringing about its mean, after 3 s
    ringing = zero_crossing_frequency(t[late], tip[late] - tip[late].mean())
    data["ringing"] = num(ringing, 3)
    data.check(abs(ringing / clamped_frequency - 1) < 0.02,
               "the paper's law leaves link 1 ringing at the clamped arm's "
               "first mode within 2 %")
    data.check(abs(ringing / MEASURED_RINGING - 1) < 0.03,
               "the ringing is the rig's measured 1.8 Hz within 3 %")

    data.figure("tracking", plot_comparison_overlay(responses))
    data.figure("drives", plot_drive_usage(responses, limits))
    return result


def generate(srcdir):
    """Compute and write the page's data into ``srcdir/generated/rig``."""
    data = PageData("rig")
    rig = _preset(data)
    clamped = _frequencies(data, rig)
    _drives(data, rig)
    _stiffness(data, rig)
    _sensors(data, rig)
    limits = _limits(data, rig)
    _study(data, limits, clamped)
    data.write(srcdir)
