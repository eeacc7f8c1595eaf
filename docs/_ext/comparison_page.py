"""The numbers, tables and figures of ``docs/comparison.rst``.

A small controller-comparison study, `tlfm.run_comparison` with `ARMS`
perturbed arms (seed `SEED`) on `WORKERS` processes, and the linear analysis
of why the backstepping law is the least robust.  About 40 s on two busy
cores, and about 30 s more for every law on an arm of 4 clamped-mass
modes (`TRUTH`); the page's findings are checked here (see `page_data`).
"""

from __future__ import annotations

import math

import numpy as np

from page_data import PageData, controller_label, list_table, num, pct, short

__all__ = ["generate", "ARMS", "SEED", "WORKERS"]

#: Perturbed arms of the build-time study, its seed and its processes.
ARMS = 8
SEED = 0
WORKERS = 2

#: The classical controllers and the robust laws of the backstepping family.
CLASSICAL = ("pd", "computed_torque", "sliding_mode", "lqr")
ROBUST = ("backstepping-robust", "backstepping-damped")


#: Column headers of the result tables: short, with the unit.
HEADERS = {"iae": "IAE [rad s]", "ise": "ISE [rad² s]",
           "max_error_after_2s": "error after 2 s [rad]",
           "settling_time": "settling [s]", "max_torque": "max \\|τ\\| [N m]",
           "control_energy": "energy [N² m² s]",
           "rms_tip_after_3s": "vibration [rad]"}


#: What each metric of `tlfm.studies.comparison.METRICS` measures, typeset (its
#: description there is plain text for the command line).
MEANINGS = {
    "iae": r":math:`\int |\theta_d - \theta|\,dt`, summed over the joints",
    "ise": r":math:`\int (\theta_d - \theta)^2\,dt`, summed over the joints",
    "max_error_after_2s": r"largest :math:`|\theta_d - \theta|` for "
                          r":math:`t \ge 2` s",
    "settling_time": "time after which both joints stay within 2 % of their "
                     "travel from the final value (never: not within the run)",
    "max_torque": r"largest :math:`|\tau_i|`",
    "control_energy": r":math:`\int \tau^\top \tau\,dt`",
    "rms_tip_after_3s": r"RMS over :math:`t \ge 3` s of the tip deflection "
                        "angles (norm over the links): residual vibration",
}


def _cell(value, metric):
    if isinstance(value, str):
        return value
    if math.isinf(value):
        # Not settled, or a diverged run (infinitely bad on every metric).
        return "never" if metric == "settling_time" else "∞"
    return num(value, 3)


def _gains(data):
    import tlfm

    kp, kd = tlfm.backstepping_error_polynomial()
    data["kp_bs"] = ", ".join(short(v) for v in kp.diagonal())
    data["kd_bs"] = ", ".join(short(v) for v in kd.diagonal())
    data["sigma"] = ", ".join(short(v) for v in kd.diagonal() / 2)
    pd = tlfm.pd_controller().law
    smc = tlfm.sliding_mode_controller().law
    lqr = tlfm.lqr_controller().law
    slowest = np.abs(lqr.poles.real).min()
    data["lqr_slowest"] = num(-slowest, 3)
    data.check(abs(slowest - kd[0, 0] / 2) < 0.1 * kd[0, 0] / 2,
               "the LQR design's slowest closed-loop pole sits near the "
               "slowest backstepping rate")
    pair = lambda v, d=3: ", ".join(num(x, d) for x in v)
    rows = [
        ["backstepping", "eq (10) of the full nominal model",
         ":math:`c_1 = c_2 = \\mathrm{diag}(2, 40)` (eq 27)"],
        ["joint PD", "none (the rule uses the rigid inertia at θ_f)",
         f"K_p = ({pair(pd.kp.diagonal())}) N m/rad, "
         f"K_d = ({pair(pd.kd.diagonal())}) N m s/rad"],
        ["rigid computed torque", ":math:`N_{11}(\\theta, 0)`, :math:`h_1`, "
         ":math:`B_{eq}` with straight links",
         f"k_p = ({data.numbers['kp_bs']}) 1/s², k_d = ({data.numbers['kd_bs']}) 1/s"],
        ["sliding mode", "as computed torque",
         f"Λ = ({pair(smc.bandwidth)}) 1/s, k = ({pair(smc.gain)}) rad/s², "
         f"φ = ({pair(smc.layer)}) rad/s"],
        ["LQR", "linearisation at the final configuration (modes included)",
         f"slowest closed-loop pole {num(-slowest, 3)} 1/s"],
    ]
    data.table("controllers", list_table(
        ["controller", "model it uses", "gains (the rule)"], rows,
        widths=[18, 37, 45]))


def _definitions(data):
    from tlfm.studies.comparison import METRICS, PERTURBATION_RANGES

    def unit(text):
        return text.replace("^2", "²")

    data.check(set(MEANINGS) == set(METRICS), "every metric is explained, "
               "typeset, in the table of metrics")
    data.table("metrics", list_table(
        ["metric", "column below", "meaning"],
        [[f"``{m}``", HEADERS[m], MEANINGS[m]] for m in METRICS],
        widths=[22, 22, 56]))
    data.check(all(unit(u) in HEADERS[m] for m, (u, _) in METRICS.items()),
               "the table headers carry the metrics' units")
    data.table("ranges", list_table(
        ["field", "range"],
        [[f"``{k}``", f"± {100 * r:g} %"] for k, r in PERTURBATION_RANGES.items()],
        widths=[30, 30]))


def _study(data, srcdir):
    import tlfm
    from tlfm.studies.comparison import METRICS, STUDY_DISTURBANCES

    out = srcdir / "generated" / "comparison"
    result = tlfm.run_comparison(samples=ARMS, seed=SEED, workers=WORKERS,
                                 out=str(out))
    data.check(not result.failures(), "every run of the study integrates")
    study = result.study
    data["arms"] = str(ARMS)
    data["seed"] = str(SEED)
    data["workers"] = str(WORKERS)
    data["runs"] = str(len(result.runs))
    data["elapsed"] = f"{result.elapsed:.0f}"
    data["solver"] = f"{study.method}, rtol {study.rtol:g}"
    data["disturbance_amplitude"] = short(study.disturbance_amplitude)
    data["disturbance_start"] = short(study.disturbance_start)
    data["sinusoid_frequency"] = short(study.sinusoid_frequency)
    data["divergence_angle"] = short(study.divergence_angle)

    header = ["controller"] + [HEADERS[m] for m in METRICS]
    nominal = result.nominal_table()
    for d in STUDY_DISTURBANCES:
        rows = [[controller_label(r["controller"])] + [_cell(r[m], m) for m in METRICS]
                for r in nominal if r["disturbance"] == d]
        data.table(f"nominal_{d}", list_table(header, rows, css_class="results"))
    robust = result.robustness_table()
    rows = [[controller_label(r["controller"]), f"{r['diverged']} of {r['arms']}"]
            + [_cell(r[f"{m}_median"], m) for m in METRICS] for r in robust]
    data.table("perturbed", list_table(
        ["controller", "diverged"] + [HEADERS[m] for m in METRICS], rows,
        css_class="results"))
    wins = result.winners()
    cases = list(dict.fromkeys(c for c, _ in wins))
    titles = {"none": "nominal arm", "step": "step", "sinusoid": "sinusoid",
              "perturbed (median)": f"{ARMS} perturbed arms (median)"}
    data.table("winners", list_table(
        ["metric"] + [titles[c] for c in cases],
        [[HEADERS[m]] + [controller_label(wins[(c, m)]) if (c, m) in wins else "–"
                         for c in cases]
         for m in METRICS]))

    # The findings the page states.
    def best(case, metric, among=None):
        if among is None:
            return wins.get((case, metric))
        rows = [r for r in nominal if r["disturbance"] == case
                and r["controller"] in among and r["status"] == "completed"]
        return min(rows, key=lambda r: r[metric])["controller"]

    for d in STUDY_DISTURBANCES:
        data.check(best(d, "iae") in ROBUST and best(d, "ise") in ROBUST
                   and best(d, "max_error_after_2s") in ROBUST,
                   f"a robust backstepping law has the smallest IAE, ISE and "
                   f"error after 2 s ({d})")
        data.check(best(d, "iae", CLASSICAL) == "lqr"
                   and best(d, "ise", CLASSICAL) == "lqr",
                   f"among the classical controllers LQR has the smallest IAE "
                   f"and ISE ({d})")
        data.check(best(d, "max_error_after_2s", CLASSICAL) == "sliding_mode",
                   f"among the classical controllers sliding mode holds the "
                   f"smallest error after 2 s ({d})")
        data.check(best(d, "max_torque") == "pd"
                   and best(d, "control_energy") == "pd",
                   f"joint PD needs the least torque and energy ({d})")
        vib = {r["controller"]: r["rms_tip_after_3s"] for r in nominal
               if r["disturbance"] == d}
        if d == "sinusoid":
            # The damped law's injection and LQR leave within a few per
            # cent of each other: the page calls it a tie, which a change
            # of platform or solver does not overturn.
            data.check(abs(vib["backstepping-damped"] / vib["lqr"] - 1) < 0.1
                       and best(d, "rms_tip_after_3s") in ("lqr", "backstepping-damped"),
                       "LQR and the damped law leave the least vibration, "
                       "within 10 % of each other (sinusoid)")
        else:
            data.check(best(d, "rms_tip_after_3s") == "lqr",
                       f"LQR leaves the least vibration ({d})")
        data.check(vib["backstepping-damped"] < 2 * vib["lqr"],
                   f"damped backstepping leaves less than twice LQR's "
                   f"vibration ({d})")
    data.check("backstepping" not in wins.values(),
               "backstepping wins no metric")
    rows = {r["controller"]: r for r in nominal if r["disturbance"] == "none"}
    vibration = {c: r["rms_tip_after_3s"] for c, r in rows.items()}
    data.check(max(vibration, key=vibration.get) == "backstepping",
               "backstepping leaves the most vibration on the nominal arm")
    lag = {c: r["max_error_after_2s"] for c, r in rows.items()}
    data.check(max(lag, key=lag.get) == "pd", "joint PD lags the most")
    data.check(abs(rows["backstepping"]["iae"] / rows["computed_torque"]["iae"] - 1) < 0.1,
               "backstepping's IAE is on a par with rigid computed torque's")
    from tlfm.metrics import signal
    quiet = result.responses("none")["backstepping"]
    t = np.asarray(quiet.time)
    e2 = np.abs(signal(quiet, "theta_d")[1] - signal(quiet, "theta")[1])
    data.check(e2[(t >= 0.5) & (t < study.disturbance_start)].max() < 1e-6,
               "backstepping's joint-2 error falls to the solver's noise "
               "within half a second")
    data["bs_iae"] = num(rows["backstepping"]["iae"])
    data["ct_iae"] = num(rows["computed_torque"]["iae"])
    data["lqr_iae"] = num(rows["lqr"]["iae"])
    data["bs_vibration"] = num(vibration["backstepping"], 2)
    data["lqr_vibration"] = num(vibration["lqr"], 2)
    data["damped_vibration"] = num(vibration["backstepping-damped"], 2)
    shaken = {r["controller"]: r["rms_tip_after_3s"] for r in nominal
              if r["disturbance"] == "sinusoid"}
    data["damped_sinusoid_vibration"] = num(shaken["backstepping-damped"], 2)
    data["lqr_sinusoid_vibration"] = num(shaken["lqr"], 2)
    data["damped_iae"] = num(rows["backstepping-damped"]["iae"])
    data["robust_iae"] = num(rows["backstepping-robust"]["iae"])
    diverged = {r["controller"]: r["diverged"] for r in robust}
    data["bs_diverged"] = str(diverged["backstepping"])
    others = max(v for c, v in diverged.items() if c != "backstepping")
    data.check(diverged["backstepping"] > others,
               "backstepping diverges on more perturbed arms than any other "
               "controller")
    data.check(others == 0, "no other controller diverges on these arms")

    # A step disturbance: joint 2 under backstepping and under joint PD.
    steps = result.responses("step")
    # The page's figures at twice the resolution of those the study writes.
    from tlfm.plotting import plot_comparison_overlay, plot_robustness_boxplots
    data.figure("boxplots", plot_robustness_boxplots(result))
    data.figure("overlay_step", plot_comparison_overlay(
        steps, title="Nominal arm, disturbance: step"))

    def joint2_after(response, start):
        late = np.asarray(response.time) >= start
        e = signal(response, "theta_d")[1] - signal(response, "theta")[1]
        return np.abs(e[late]).max()

    start = study.disturbance_start
    bs, pd = joint2_after(steps["backstepping"], start), joint2_after(steps["pd"], start)
    data["bs_step_joint2"] = num(bs, 2)
    data["pd_step_joint2"] = num(pd, 2)
    data.check(bs > 100 * pd, "a step moves backstepping's joint 2 a hundred "
               "times more than joint PD's")
    tip = signal(steps["backstepping"], "y_tip")
    t = np.asarray(steps["backstepping"].time)
    early = np.abs(tip[:, (t >= start) & (t < start + 1)]).max()
    late = np.abs(tip[:, t >= t[-1] - 1]).max()
    data["bs_step_tip_early"] = num(early, 2)
    data["bs_step_tip_late"] = num(late, 2)
    data.check(late > early, "under the step the backstepping loop's link "
               "vibration grows")
    data.check(math.isinf(next(r for r in nominal if r["disturbance"] == "step"
                               and r["controller"] == "backstepping")["settling_time"]),
               "with the step the backstepping loop never settles")
    return nominal


#: The truth arm of the page's spillover table: modes per link and basis.
TRUTH = (4, "clamped-mass")


def _truth(data, nominal):
    """Every law on an arm of 4 clamped-mass modes, designed on 2 clamped-free."""
    import tlfm
    from tlfm.studies.comparison import ComparisonStudy

    modes, shapes = TRUTH
    study = ComparisonStudy(scenario=tlfm.paper_scenario(truth_modes=modes,
                                                         truth_shapes=shapes))
    two = {r["controller"]: r for r in nominal if r["disturbance"] == "none"}
    runs = {}
    for sample in study.nominal_samples():
        if sample["disturbance"] == "none":
            runs[sample["controller"]] = study(sample)
    metric = "max_error_after_2s"
    rows = []
    for name, run in runs.items():
        # A run stopped as diverged within the first output step says so.
        status = ("diverged before t = " + short(max(run["t_end"], study.step)) + " s"
                  if run["status"] == "diverged" else "completed")
        rows.append([controller_label(name), _cell(two[name][metric], metric),
                     _cell(run[metric], metric),
                     _cell(run["rms_tip_after_3s"], "rms_tip_after_3s"), status])
    data.table("truth", list_table(
        ["controller", "error after 2 s, 2-mode arm [rad]",
         f"error after 2 s, {modes}-mode arm [rad]", "vibration [rad]", "run"],
        rows, css_class="results"))
    data["truth_modes"] = str(modes)
    diverged = [c for c, r in runs.items() if r["status"] == "diverged"]
    data.check(diverged == ["lqr"],
               "on the 4-mode clamped-mass arm only LQR diverges")
    for name in ROBUST + ("backstepping",):
        data.check(runs[name][metric] < 2 * two[name][metric],
                   f"{name} keeps its error after 2 s within twice the 2-mode "
                   "arm's on the 4-mode arm")
    data["lqr_truth_t"] = short(runs["lqr"]["t_end"])

    def lqr_diverges(**fields):
        other = ComparisonStudy(scenario=tlfm.paper_scenario(**fields),
                                controllers=("lqr",))
        return other.simulate("lqr")[1]

    data.check(lqr_diverges(truth_modes=modes),
               "LQR on 2 clamped-free modes diverges on 4 clamped-free ones")
    data.check(not lqr_diverges(truth_modes=3),
               "LQR on 2 clamped-free modes tracks the arm of 3 clamped-free ones")


def _why(data):
    """Eq (10)'s reduced inertia and what it does to the law."""
    import tlfm
    from tlfm.studies.reproduce import closed_loop_abscissa, robustness_margins

    s = tlfm.paper_scenario()
    model = s.plant().model
    q = np.zeros(model.nq)
    q[:2] = s.trajectory.trajectory.final_value()
    N = model.mass_matrix(q)
    A = N[:2, :2] - N[:2, 2:] @ np.linalg.solve(N[2:, 2:], N[2:, :2])
    kp, kd = tlfm.backstepping_error_polynomial()
    p = s.params
    data["A22"] = num(A[1, 1])
    data["N22"] = num(N[1, 1])
    data["inertia_ratio"] = f"{N[1, 1] / A[1, 1]:.0f}"
    stiffness = {"backstepping": (A @ kp)[1, 1],
                 "computed_torque": (N[:2, :2] @ kp)[1, 1],
                 "pd": tlfm.pd_controller().law.kp[1, 1]}
    data["stiffness_bs"] = num(stiffness["backstepping"], 2)
    data["stiffness_ct"] = num(stiffness["computed_torque"], 3)
    data["stiffness_pd"] = num(stiffness["pd"], 3)
    data.check(min(stiffness, key=stiffness.get) == "backstepping",
               "backstepping is the softest on joint 2")
    damping = A[1, 1] * kd[1, 1]
    data["law_damping"] = num(damping, 3)
    data["law_damping_fraction"] = pct(damping / p.Beq2)
    margin = robustness_margins(s, parameters=("Beq2",), tol=1e-4)["Beq2"]
    lower = margin[0]
    data.check(lower is not None and abs(-lower * p.Beq2 / damping - 1) < 0.1,
               "the loop becomes unstable once Beq2 is lower than modelled by "
               "about A22 (c1 + c2)")
    data["beq2_margin"] = pct(-lower)
    data["beq2_unstable"] = num(p.Beq2 * (1 + lower), 4)
    # The nominal loop's slowest pole is the clamped arm's first mode: the
    # law holds the joints on the reference and leaves the links to ring.
    abscissa = closed_loop_abscissa(s, p)
    clamped = tlfm.modal_analysis(s.plant(), q[1], hubs="clamped")
    data["abscissa"] = num(abscissa, 3)
    data["clamped_frequency"] = num(clamped.frequency[0], 3)
    data["clamped_damping"] = num(clamped.damping[0], 2)
    data.check(abs(abscissa / clamped.poles[0].real - 1) < 0.01,
               "the nominal loop's slowest pole is the clamped arm's first mode")


def generate(srcdir):
    """Compute and write the page's data into ``srcdir/generated/comparison``."""
    from pathlib import Path

    data = PageData("comparison")
    _gains(data)
    _definitions(data)
    nominal = _study(data, Path(srcdir))
    _truth(data, nominal)
    _why(data)
    data.write(srcdir)
