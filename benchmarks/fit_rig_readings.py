"""Identify each Quanser unit's reading of the preset from its recorded runs.

Run:  python benchmarks/fit_rig_readings.py [--unit unit-2011 unit-2026]
      [--out src/tlfm/data/readings] [--workers 2] [--max-nfev 150]
      [--free F1,F2,...] [--stribeck-starts 0.1,0.3,1.0] [--inertia-starts 1,2]
      [--skew-starts 0.5,1] [--jacobian-step 0.01]

For each unit, `tlfm.identify` fits `FREE` (friction and a steady torque
per joint, the links' damping and rigidities, the gauges' gains and slopes,
drive 1's inertia from each of `INERTIA_STARTS` and the tip body's from
`light_tip_start`; a joint's breakaway left at its Coulomb level dropped,
`without_breakaway`; the friction's asymmetries last, `fit_asymmetries`;
about 57 minutes for the two units on a 2-core machine, 40 of them unit
2011's) to the first
part of its full-state LQR run, replayed with Quanser's controller as the
rig ran it (`tlfm.quanser_lqr_controller`, 500 Hz, its 40 Hz and 2 Hz
filters), and validates on the rest of the run, which the fit never saw:

* unit-2011: `tlfm.recordings.quanser_2011_full_state`, fit 0-9.8 s,
  validation 9.8-19.4 s (both stages hold at 9.8 s);
* unit-2026: `tlfm.recordings.unit_2026_full_state`, fit 82.174-92.174 s,
  validation 92.174-102.168 s.

It prints, per unit, the fit's report and the validation's RMS errors per
channel beside those of Quanser's lumped model with its published numbers
(`tlfm.recordings.replay_lumped`) on the same window, the ratio the issue's
target bounds by 0.5, the gauges' ringing frequencies and the peak
currents, and writes ``quanser-2dsfl-<unit>.json`` (the fitted parameters,
their standard errors and the validation) atomically into ``--out``; the
preset `tlfm.TLFMParameters.quanser_2dsfl` reads those files
(``reading="unit-2011"``).
"""

import argparse
import math
import os
import time

import numpy as np

import tlfm
from tlfm.readings import write_reading
from tlfm.recordings.identification import DEFAULT_BOUNDS, JACOBIAN_STEP
from tlfm.recordings.replays import RINGING_CUTOFF

#: The fitted fields: the joints' viscous, Coulomb and breakaway friction,
#: Stribeck speeds and steady torques, the links' damping and rigidities,
#: the gauges' gains
#: and their slopes with their joint's angle (which start from
#: `Recording.gauge_slopes`), drive 1's inertia and the rotary inertia of the
#: body at link 1's tip (which starts at `LIGHT_TIP`).  The inertias are what
#: the gauges' spectra asked for (the rig model page: where the gauges ring):
#: with the data sheet's tip body, the remainder of Quanser's J12 as a rotary
#: inertia at link 1's tip (0.083 kg m^2, a radius of gyration of 25 cm for
#: drive 2's 1.37 kg), the model's gauge 1 carried 1-8 % of the rig's
#: variance in link 2's band (data sheet and earlier readings alike), and
#: rang at a mode of link 1's tip near 10 Hz that the rig's gauges do not
#: show; lighter, the tip lets link 2's mode
#: into link 1 as the rig's does, and drive 1's inertia takes up what the
#: drives' currents need.  With the tip body, link 2's rigidity is freed
#: too: with the data sheet's tip it fitted a link whose mode rang 20-23 %
#: low; with a light tip, both units' fits give 0.31-0.35 N m^2 (the data
#: sheet's 0.46) with link 2 ringing within 3 % of the rig's.  Link 1's
#: rigidity carries its ringing frequency (a fit of drive 1's inertia
#: instead, with the data sheet's EI1, left link 1 ringing 7-13 % low in
#: closed loop).  The breakaway levels and the Stribeck speeds act only
#: above the Coulomb levels (max(stiction, coulomb)): they are fitted in a
#: second stage, from the first stage's fit of the rest, the breakaway
#: levels starting from the torques the drives hold between moves
#: (`hold_torques`) or above the fitted Coulomb levels, where the fit's steps
#: see them, the Stribeck speeds from each of `STRIBECK_STARTS`.
#:
#: The earlier set (without EI2, Jh1, Jt1, from the data sheet's tip)
#: ended at a cost of 0.296 (unit 2011) and 0.1366 (unit 2026) against this
#: set's 0.111 and 0.0964 (from the data sheet's drive-1 inertia; 0.0893
#: on unit 2026 from twice it, see INERTIA_STARTS); its validation ratios
#: (fitted / lumped for hub 1, hub 2, gauge 1, gauge 2, current 1, current
#: 2) were 0.75 0.40 0.56 0.56 0.51 0.23 and 0.28 0.17 0.40 0.33 0.37 0.11,
#: this set's 0.46 0.40 0.28 0.42 0.43 0.28 and 0.28 0.15 0.26 0.24 0.38
#: 0.10 (0.33 0.15 0.24 0.22 0.34 0.10 from twice it).  Tried beside this set
#: or the earlier one (``--free`` with the fields named):
#:
#: * the tip body alone, ``Jt1`` with the earlier set: it stays where it
#:   starts, and the fitted window's cost falls with it (unit 2011: 0.296,
#:   0.248, 0.217, 0.189 from 0.083, 0.04, 0.02, 0.008 kg m^2), but link 2's
#:   mode rises (+11.8 % from 0.008) and drive 1's peak current falls: the
#:   tip needs link 2's rigidity and drive 1's inertia beside it;
#: * the payload's mass and link 2's rigidity, ``Mp,EI2``, with the earlier
#:   set: both units fit a payload of 0.26-0.29 kg against the data sheet's
#:   0.157 and every ratio falls (unit 2011: 0.61 0.34 0.37 0.47 0.50 0.27;
#:   unit 2026: 0.25 0.15 0.31 0.29 0.34 0.09), but link 2 then rings 18-28 %
#:   below the rig's: the heavier payload stood in for the coupling of the
#:   stages at link 1's tip, not for a payload the rig carries;
#: * the gearboxes' efficiencies, ``eta_g1,eta_g2``, with the earlier set:
#:   the fit ends at a higher cost on unit 2011 (0.36 against 0.30), every
#:   ratio but hub 1's higher, drive 2's peak 22 % high;
#: * hub 2's inertia, ``Jh2``, with the earlier set: it stays within 2 % of
#:   the data sheet's, the ratios within 0.05.
#:
#: A larger Jacobian step (``--jacobian-step 0.05``, ``0.1``) ended unit
#: 2011's fit of the earlier set at a lower cost (0.243, 0.237 against
#: 0.296), its validation ratios up to 0.10 better (0.05) or 0.19 worse
#: (0.1): near-equal optima of a stick-slip cost that validate differently.
#: The spread between them is how loosely the friction model pins the rig,
#: not a better fit; the readings keep the default step.
#:
#: The steady torques on the joints, ``torque_bias1`` and ``torque_bias2``,
#: came last: the rigs' drives draw more current in their moves one way
#: than the other (`tlfm.recordings.repeats`, the rig model page).  With
#: them the fitted windows' costs fall from 0.1110 to 0.1070 (unit 2011)
#: and from 0.0893 to 0.0854 (unit 2026), the validation ratios to 0.40
#: 0.41 0.28 0.43 0.41 0.28 and 0.30 0.15 0.25 0.22 0.31 0.10, the peak
#: currents' errors from -7.0 % and -18.9 % to -4.2 % and -17.2 % (unit
#: 2011) and from -14.5 % and -12.9 % to -12.5 % and -11.9 % (unit 2026).
#: The torques come out small (0.051 and -0.0018 N m; -0.022 and -0.0036 N
#: m): what differs between the directions is mostly in the moves, not a
#: steady load (the rig model page's findings).
#:
#: The joints' friction asymmetries, ``coulomb_skew1`` and ``coulomb_skew2``
#: (`SKEWS`), are fitted in a last stage (`fit_asymmetries`), beside the
#: rest: fitted with the rest from 0, they stay at 0 (0 +- 0.003 on both
#: units), a local minimum of the stick-slip cost; started from what the
#: kept fit's drive currents lack in the moves each way (`skewed_start`,
#: `SKEW_STARTS`) they move off it.  On unit 2026 the fitted window's cost
#: falls from 0.0854 to 0.0837 (from 0.5 of the gap: 0.0838), with both
#: joints' friction about 6 % stronger forward (0.059 +- 0.002 and 0.062 +-
#: 0.002), the validation ratios to 0.29 0.14 0.25 0.23 0.30 0.10 and the
#: peak currents' errors from -12.5 % and -11.9 % to -11.2 % and -11.4 %:
#: the drives' mean currents no longer differ with the direction, their
#: peaks still do.  On unit 2011 both starts left joint 1's breakaway at or
#: below its Coulomb level; fitted on without it, the cost falls from
#: 0.1070 to 0.1055 (from 0.5 of the gap; from all of it 0.1074), with
#: joint 1's friction 19 % stronger backward (-0.186 +- 0.007) and joint
#: 2's 1.6 % (-0.016 +- 0.001), the validation ratios to 0.27 0.42 0.27
#: 0.43 0.41 0.28 (hub 1's from 0.40) and the peak currents' errors from
#: -4.2 % and -17.2 % to -0.3 % and -16.8 %.
FREE = ("Beq1", "Beq2", "coulomb1", "coulomb2", "stiction1", "stiction2",
        "stribeck_speed1", "stribeck_speed2", "zeta1", "zeta2", "gauge_gain1",
        "gauge_gain2", "gauge_slope1", "gauge_slope2", "EI1", "EI2", "Jh1", "Jt1",
        "torque_bias1", "torque_bias2", "coulomb_skew1", "coulomb_skew2")

#: The fields of the last stage (`fit_asymmetries`).
SKEWS = ("coulomb_skew1", "coulomb_skew2")

#: Where the last stage starts the friction's levels and asymmetries: these
#: shares of the way to what the drives' currents lack in the moves each way
#: (`skewed_start`); one fit from each, the lowest cost kept (the kept fit
#: of the earlier stages if none is lower).
SKEW_STARTS = (0.5, 1.0)

#: Where the fit starts the rotary inertia of the body at link 1's tip
#: (drive 2's housing), when ``Jt1`` is free [kg m^2]: a fifth of the data
#: sheet's (a radius of gyration of 11 cm for drive 2's 1.37 kg, against
#: the data sheet's 25 cm).  From the data sheet's the fit stays where it
#: starts: the cost falls with a lighter tip along a valley, with link 1's
#: rigidity, that its steps do not follow (see FREE).  Both units' fits end
#: lighter still (0.0014 and 0.012 kg m^2).
LIGHT_TIP = 0.0175

#: Where the fit's second stage starts the joints' Stribeck speeds [rad/s]:
#: one fit from each, from a tenth of the moves' rates to the moves' own
#: (about 1 rad/s).  Each fit ends near its start; the fitted window's cost
#: is 0.46, 0.33, 0.296 on unit 2011 and 0.142, 0.138, 0.1366 on unit 2026
#: (from 3 rad/s, ``--stribeck-starts 3``: 0.303 and 0.1363): a minimum
#: near 1 rad/s on unit 2011, a flat cost beyond 0.3 rad/s on unit 2026.
STRIBECK_STARTS = (0.1, 0.3, 1.0)

#: Where the fit starts drive 1's inertia, as multiples of the data sheet's
#: (its rotor's, reflected, and its fixture's): one fit from each, the
#: lowest cost kept among those that identify every field they free.  From
#: twice the data sheet's, a harmonic drive's wave generator turning with
#: the rotor, unit 2026's fits end at lower costs (0.0896-0.0906 against
#: 0.0964 from the data sheet's), each with one joint's breakaway level
#: below its Coulomb level, which `without_breakaway` drops: fitted on
#: without it, the kept fit costs 0.0893, with drive 1's inertia at twice
#: the data sheet's and link 1 ringing within 1 % of the rig's (from the
#: data sheet's: 4.0 % low).  Unit 2011's fits from twice it cost more
#: (0.1112-0.1114 against 0.1110), and its reading was the one from the
#: data sheet's.  With the steady torques (see FREE) both units' kept fits
#: start from twice it: 0.0854 (against 0.0918 from the data sheet's) and
#: 0.1070 (against 0.1083-0.1108), unit 2011's drive-1 inertia then at 4.3
#: times the data sheet's.
INERTIA_STARTS = (1.0, 2.0)

CHANNELS = ("theta[0]", "theta[1]", "gauge[0]", "gauge[1]", "i_m[0]", "i_m[1]")


#: Each unit's run (a call of `tlfm.recordings`) and the time that splits
#: it into the fitted and the validation window [s].
RUNS = {"unit-2011": ("quanser_2011_full_state()", 9.8),
        "unit-2026": ("unit_2026_full_state()", 92.174)}


def split(unit):
    call, cut = RUNS[unit]
    rec = getattr(tlfm.recordings, call.rstrip("()"))()
    first, last = float(rec.time[0]), float(rec.time[-1])
    return ({"run": call, "window": [first, cut]}, {"run": call, "window": [cut, last]},
            rec.window(first, cut), rec.window(cut, last))


def light_tip_start(params, free):
    """The start with link 1's tip body at `LIGHT_TIP`, if ``Jt1`` is free.

    Link 1's rigidity then starts where link 1's first mode with the hubs
    clamped stays the data sheet's (`tlfm.modal_analysis`), so that the
    fit starts with link 1 ringing where the data sheet puts it.
    """
    if "Jt1" not in free:
        return params
    from scipy.optimize import brentq

    def first_mode(p):
        return tlfm.modal_analysis(p, theta2=0.0, n_modes=2, hubs="clamped",
                                   mode_shapes="clamped-mass").frequency[0]

    target, light = first_mode(params), params.replace(Jt1=LIGHT_TIP)
    lo, hi = tlfm.recordings.DEFAULT_BOUNDS["EI1"]
    EI1 = brentq(lambda e: first_mode(light.replace(EI1=e)) - target, lo, hi)
    return light.replace(EI1=EI1)


def hold_torques(rec, params):
    """The largest torque each drive holds, steady, between two moves [N m].

    Per hold (`Recording.hold_means`), the mean measured current times the
    drive's torque constant: with the hub off its reference and the current
    steady, what static friction holds.
    """
    ktg = tlfm.drives.drive_constants(params.as_dict())[0]
    current = np.array([rec.hold_means(f"i_m[{i}]") for i in range(2)])
    return np.abs(current).max(axis=1, initial=0.0) * ktg


def without_breakaway(params, unidentified):
    """The breakaway fields to drop from a fit that did not identify them.

    A joint whose breakaway level ended at or below its Coulomb level breaks
    away at the Coulomb level (max(stiction, coulomb)): its breakaway level
    and Stribeck speed move no sample, and setting both to the data sheet's
    0 leaves the model as it is.  Returns those fields of such joints when
    they are all that ``unidentified`` holds (else none: the fit is not
    kept).
    """
    flat = [i for i in (1, 2) if getattr(params, f"stiction{i}")
            <= getattr(params, f"coulomb{i}")]
    fields = [f"{name}{i}" for i in flat for name in ("stiction", "stribeck_speed")]
    if not unidentified or not set(unidentified) <= set(fields):
        return []
    return fields


def fit_window(fit_part, check_part, lqr, fields, initial, args, validate=True):
    """One fit of ``fields`` on the fitted window from ``initial``, validated
    on the other window (but if ``validate`` is false)."""
    return tlfm.identify([(fit_part, lqr)], free=fields, params=initial,
                         validation=[(check_part, lqr)] if validate else (),
                         workers=args.workers, max_nfev=args.max_nfev,
                         jacobian_step=args.jacobian_step)


def unidentified(fit):
    """The fields a fit gave no finite standard error (a step moved no sample)."""
    return [f for f, e in fit.stderr.items() if not math.isfinite(e)]


def skewed_start(rec, lqr, params, share):
    r"""``params`` with each joint's friction moved ``share`` of the way to
    what its drive's current lacks in the moves each way.

    The model replays ``rec``; `tlfm.recordings.excess_by_direction` reads
    the rig's current less the model's in the joint's moves up and down, as
    torques against the motion (times the drive's torque constant, the
    moves down's sign turned): ``up`` and ``down``.  A friction of level
    :math:`F` and asymmetry :math:`s` resists with :math:`F (1 + s)` and
    :math:`F (1 - s)`, so the level starts at :math:`F +
    \text{share}\,(\text{up} + \text{down}) / 2` and the asymmetry at
    :math:`\text{share}\,(\text{up} - \text{down}) / (2 F)` of it (within
    the fit's bounds).  A joint without moves both ways, or whose level
    would not stay positive, is left as it is.
    """
    run = tlfm.replay(rec, lqr, params=params)
    ktg = tlfm.drives.drive_constants(params.as_dict())[0]
    changes = {}
    for i in (1, 2):
        e = tlfm.recordings.excess_by_direction(run.measured, run.simulated, f"i_m[{i - 1}]")
        if e.up is None or e.down is None:
            continue
        up, down = e.up * ktg[i - 1], -e.down * ktg[i - 1]
        level = getattr(params, f"coulomb{i}") + share * (up + down) / 2
        if level <= 0.0:
            continue
        changes[f"coulomb{i}"] = level
        low, high = DEFAULT_BOUNDS[f"coulomb_skew{i}"]
        changes[f"coulomb_skew{i}"] = min(max(share * (up - down) / (2 * level), low), high)
    return params.replace(**changes)


def fit_asymmetries(unit, fit_part, check_part, lqr, fit, skews, args):
    """The last stage: the joints' friction asymmetries ``skews`` freed beside
    the fields ``fit`` fitted, from each of ``args.skew_starts``
    (`skewed_start` from ``fit``; a joint whose breakaway level ends at or
    below its Coulomb level fitted on without it, as in the second stage);
    the lowest cost among the fits that identify every field, or ``fit``
    itself if none is lower."""
    fields = list(fit.stderr) + list(skews)
    best = fit

    def fit_asymmetric(fields, initial):
        return fit_window(fit_part, check_part, lqr, fields, initial, args)
    for share in args.skew_starts:
        trial = fit_asymmetric(fields, skewed_start(fit_part, lqr, fit.params, share))
        name = f"{unit} (the asymmetries from {share:g} of the direction gap)"
        print(f"== {name}: cost {trial.optimizer.cost:.6g}")
        trial, missing = fitted_on_without_flat_breakaway(name, fit_asymmetric, trial, fields)
        if missing:
            print(f"== {name}: {', '.join(missing)} not identified: not kept")
        elif trial.optimizer.cost < best.optimizer.cost:
            best = trial
    return best


def fitted_on_without_flat_breakaway(name, fit, trial, fields):
    """``trial`` fitted on without the breakaway of each joint whose
    breakaway level ended at or below its Coulomb level, while those are all
    it left unidentified (`without_breakaway`); ``fit(fields, initial)``
    fits.  Returns the fit and the fields it left unidentified."""
    missing = unidentified(trial)
    while dropped := without_breakaway(trial.params, missing):
        # The same model without those joints' breakaway (the data sheet's),
        # fitted on from there over the other fields: their standard errors,
        # and a validation of the model kept.  Fitted on, the other joint's
        # breakaway may fall to its Coulomb level in turn: then it goes too.
        kept = trial.params.replace(**{f: 0.0 for f in dropped})
        gone = [f for f in fields if f in dropped]
        fields = [f for f in fields if f not in dropped]
        print(f"== {name}: {', '.join(missing)} not identified, the breakaway level "
              f"at or below the Coulomb level: without {', '.join(gone)} (cost "
              f"{trial.optimizer.cost:.6g})")
        trial = fit(fields, kept)
        print(f"== {name}: fitted on without them: cost {trial.optimizer.cost:.6g}")
        missing = unidentified(trial)
    return trial, missing


def fit_unit(unit, fit_part, check_part, lqr, params, free, args, label=""):
    """The fit of one unit from ``params``: the first stage, then the second
    from each of the Stribeck speeds' starts; the lowest cost among the
    fits that identify every field they free (None if none does)."""
    start = time.perf_counter()

    def fit(fields, initial, validate=True):
        return fit_window(fit_part, check_part, lqr, fields, initial, args, validate)

    sticking = [f for f in free if f.startswith(("stiction", "stribeck_speed"))]
    if sticking:
        # First without the breakaway levels, from the start; then all of
        # FREE from there, each breakaway level starting above its fitted
        # Coulomb level (below it, it has no effect).
        first = fit([f for f in free if f not in sticking], params, validate=False)
        params = first.params
        held = hold_torques(fit_part, params)
        print(f"== {unit}{label}: first stage in {time.perf_counter() - start:.0f} s; "
              f"drives hold {held[0]:.3f}, {held[1]:.3f} N m between moves")
        params = params.replace(**{
            f"stiction{i}": max(float(held[i - 1]), 1.25 * getattr(params, f"coulomb{i}"))
            for i in (1, 2)})
    # The second stage (or the only one), from each start of the Stribeck
    # speeds when they are free: the fit barely moves them from where it
    # starts (its steps are too small for where the hubs stop to change),
    # so it starts from each of STRIBECK_STARTS and keeps the lowest cost
    # on the fitted window.
    speeds = [f for f in free if f.startswith("stribeck_speed")]
    best = None
    for speed in args.stribeck_starts if speeds else (None,):
        trial = fit(free, params.replace(**{f: speed for f in speeds}))
        if speeds:
            print(f"== {unit}{label}: Stribeck speeds from {speed:g} rad/s: cost "
                  f"{trial.optimizer.cost:.6g}")
        trial, missing = fitted_on_without_flat_breakaway(f"{unit}{label}", fit, trial,
                                                          free)
        if missing:
            # A reading gives every fitted field its uncertainty.
            print(f"== {unit}{label}: {', '.join(missing)} not identified (a "
                  "step moved no sample): this fit is not kept")
            continue
        if best is None or trial.optimizer.cost < best.optimizer.cost:
            best = trial
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--unit", nargs="+", default=["unit-2011", "unit-2026"],
                        choices=["unit-2011", "unit-2026"])
    parser.add_argument("--out", default=os.path.join("src", "tlfm", "data", "readings"))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--max-nfev", type=int, default=150)
    parser.add_argument("--free", default=",".join(FREE),
                        help="comma-separated fields to fit")
    parser.add_argument("--stribeck-starts", default=",".join(map(str, STRIBECK_STARTS)),
                        help="comma-separated starts of the Stribeck speeds [rad/s]")
    parser.add_argument("--inertia-starts", default=None,
                        help="comma-separated starts of drive 1's inertia, as "
                             "multiples of the data sheet's (with Jh1 free; default "
                             + ",".join(map(str, INERTIA_STARTS)) + ")")
    parser.add_argument("--skew-starts", default=",".join(map(str, SKEW_STARTS)),
                        help="comma-separated starts of the friction's asymmetries, as "
                             "shares of the direction gap (skewed_start)")
    parser.add_argument("--jacobian-step", type=float, default=JACOBIAN_STEP,
                        help="the fit's forward-difference step, relative to each "
                             "parameter's scale (tlfm.identify's jacobian_step)")
    args = parser.parse_args()
    if not os.path.isdir(args.out):
        parser.error(f"--out: no such directory {args.out!r}")
    if args.inertia_starts is not None and "Jh1" not in args.free.split(","):
        parser.error(f"--inertia-starts {args.inertia_starts!r}: drive 1's inertia "
                     "starts only where it is fitted (Jh1 in --free)")
    if args.inertia_starts is None:
        args.inertia_starts = ",".join(map(str, INERTIA_STARTS))
    for option in ("stribeck_starts", "inertia_starts", "skew_starts"):
        text = getattr(args, option)
        try:
            values = [float(v) for v in text.split(",")]
        except ValueError:
            values = []
        if not values or not all(math.isfinite(v) and v > 0 for v in values):
            parser.error(f"--{option.replace('_', '-')}: positive numbers separated "
                         f"by commas, got {text!r}")
        setattr(args, option, values)
    lqr = tlfm.quanser_lqr_controller()
    for unit in args.unit:
        fitted_on, validated_on, fit_part, check_part = split(unit)
        start = time.perf_counter()
        free = args.free.split(",")
        # The asymmetries come last (fit_asymmetries), from where the rest is fitted.
        skews = [f for f in free if f in SKEWS]
        free = [f for f in free if f not in SKEWS]
        params = light_tip_start(tlfm.TLFMParameters.quanser_2dsfl(), free)
        # The gauges' slopes start from the line through their readings in
        # the holds (`Recording.gauge_slopes`): from 0, the fit's first steps
        # are too small to move the hubs' stops, and it ends there.
        slopes = fit_part.gauge_slopes()
        params = params.replace(**{f"gauge_slope{i}": slopes[i - 1] for i in (1, 2)
                                   if f"gauge_slope{i}" in free})
        print(f"== {unit}: the gauges read {slopes[0]:.2e}, {slopes[1]:.2e} rad per rad "
              "of their joint in the holds")
        # Drive 1's inertia from each of INERTIA_STARTS times the data
        # sheet's, the lowest cost kept.
        factors = args.inertia_starts if "Jh1" in free else [1.0]
        fit = None
        for factor in factors:
            trial = fit_unit(unit, fit_part, check_part, lqr,
                             params.replace(Jh1=factor * params.Jh1), free, args,
                             label=f" (Jh1 from {factor:g} x the data sheet's)"
                             if len(factors) > 1 else "")
            if trial is not None and (fit is None
                                      or trial.optimizer.cost < fit.optimizer.cost):
                fit = trial
        if fit is None:
            raise SystemExit(f"{unit}: no fit identified every field of --free; "
                             "nothing written")
        if skews:
            fit = fit_asymmetries(unit, fit_part, check_part, lqr, fit, skews, args)
        seconds = time.perf_counter() - start
        print(f"== {unit}: fit {fit_part.time[0]:.1f}-{fit_part.time[-1]:.1f} s, "
              f"validation {check_part.time[0]:.1f}-{check_part.time[-1]:.1f} s, "
              f"{seconds:.0f} s, cost {fit.optimizer.cost:.6g}")
        print(fit.report)
        lumped = tlfm.recordings.replay_lumped(check_part, lqr).metrics
        fitted = fit.validation[0]
        preset = tlfm.replay(check_part, lqr).metrics
        print(f"\n{'validation RMS':16s} {'data sheet':>11s} {'fitted':>9s} {'lumped':>9s} "
              f"{'fitted/lumped':>14s}  unit")
        ratios = {}
        for c in CHANNELS:
            unit_name, k = ("A", 1.0) if c.startswith("i_") else ("deg", math.degrees(1))
            e = [m.errors[c]["rms"] * k for m in (preset, fitted, lumped)]
            ratios[c] = e[1] / e[2]
            print(f"{c:16s} {e[0]:11.4f} {e[1]:9.4f} {e[2]:9.4f} {ratios[c]:14.2f}  {unit_name}")
        for c in ("gauge[0]", "gauge[1]"):
            for mode, what in ((None, f"low-passed at {RINGING_CUTOFF:g} Hz"),
                               (0, "link 1's mode"), (1, "link 2's mode")):
                s, m = fitted.ringing(c, mode)
                print(f"{c} ringing, {what}: fitted {s:.3f} Hz, measured {m:.3f} Hz "
                      f"({100 * (s - m) / m:+.1f} %)")
        for c in ("i_m[0]", "i_m[1]"):
            for key, what in (("peak", "peak"),
                              ("peak_low_passed", f"peak low-passed at {RINGING_CUTOFF:g} Hz")):
                s, m = fitted.currents[c][key]
                print(f"{c} {what}: fitted {s:.3f} A, measured {m:.3f} A "
                      f"({100 * (s - m) / m:+.1f} %)")
        write_reading(os.path.join(args.out, f"quanser-2dsfl-{unit}.json"), fit.params,
                      made_by="benchmarks/fit_rig_readings.py", stderr=fit.stderr,
                      fitted_on=fitted_on, validated_on=validated_on,
                      validation_rms={c: fitted.errors[c]["rms"] for c in CHANNELS},
                      lumped_rms={c: lumped.errors[c]["rms"] for c in CHANNELS})
        print()


if __name__ == "__main__":
    main()
