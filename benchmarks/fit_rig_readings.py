"""Identify each Quanser unit's reading of the preset from its recorded runs.

Run:  python benchmarks/fit_rig_readings.py [--unit unit-2011 unit-2026]
      [--out src/tlfm/data/readings] [--workers 2] [--max-nfev 150]
      [--free F1,F2,...] [--stribeck-starts 0.1,0.3,1.0] [--jacobian-step 0.01]

For each unit, `tlfm.identify` fits `FREE` (friction, the links' damping,
link 1's rigidity, the gauges' gains and slopes) to the first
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
from tlfm._files import write_json
from tlfm.recordings.identification import JACOBIAN_STEP
from tlfm.recordings.replays import RINGING_CUTOFF

#: The fitted fields: the joints' viscous, Coulomb and breakaway friction
#: and Stribeck speeds, the links' damping, link 1's rigidity, the gauges'
#: gains and their slopes with their joint's angle (which start from
#: `Recording.gauge_slopes`).  Link 2's rigidity keeps the data sheet's: at
#: it, link 2's closed-loop mode rings within 0.4 % of both units' (5.5-5.6
#: Hz); freed, the fit softens the link to 0.26-0.29 N m^2, its mode 20-23 %
#: low, for at most 0.06 off the RMS ratios (``--free`` with EI2 shows it).
#: Link 1's rigidity carries its ringing frequency (a fit of drive 1's
#: inertia instead, with the data sheet's EI1, left link 1 ringing 7-13 %
#: low in closed loop).  The breakaway levels and the Stribeck speeds act
#: only above the Coulomb levels (max(stiction, coulomb)): they are fitted
#: in a second stage, from the first stage's fit of the rest, the breakaway
#: levels starting from the torques the drives hold between moves
#: (`hold_torques`) or above the fitted Coulomb levels, where the fit's
#: steps see them, the Stribeck speeds from each of `STRIBECK_STARTS`.
#:
#: Tried beside this set (``--free`` with FREE plus the fields named;
#: validation ratios fitted / lumped for hub 1, hub 2, gauge 1, gauge 2,
#: current 1, current 2):
#:
#: * the payload's mass and link 2's rigidity, ``Mp,EI2``: both units fit a
#:   payload of 0.26-0.29 kg against the data sheet's 0.157 and every ratio
#:   falls (unit 2011: 0.61 0.34 0.37 0.47 0.50 0.27; unit 2026: 0.25 0.15
#:   0.31 0.29 0.34 0.09), but link 2 then rings 18-28 % below the rig's:
#:   the heavier payload stands in for a coupling of the stages that the
#:   model lacks, not for a payload the rig carries;
#: * the gearboxes' efficiencies, ``eta_g1,eta_g2``: the fit ends at a higher
#:   cost on unit 2011 (0.36 against 0.30), every ratio but hub 1's higher,
#:   drive 2's peak 22 % high;
#: * the rotary inertia at link 1's tip, ``Jt1``, or hub 2's, ``Jh2``: each
#:   stays within 4 % of the data sheet's, the ratios within 0.05 of FREE's.
#:   Started lower (with EI1 lowered to keep link 1's ringing), ``Jt1``
#:   stays near where it starts and the fitted window's cost falls with it:
#:   on unit 2011 0.296, 0.248, 0.217, 0.189 from 0.083 (the data sheet's
#:   remainder of J12), 0.04, 0.02, 0.008 kg m^2, with gauge 1's ratio 0.56,
#:   0.45, 0.37, 0.35 and hub 1's 0.75, 0.73, 0.55, 0.66, but current 1's
#:   0.51, 0.57, 0.59, 0.59; on unit 2026 0.1366 against 0.1202 from 0.04.
#:   The lighter tip lowers drive 1's peak current (unit 2026: -12 % from
#:   -8 %) and raises link 2's mode (unit 2011 from 0.008: +11.8 %), and the
#:   model's rocking mode of link 1's tip (9.6-10.7 Hz, which the rig's
#:   gauges do not show: the rig model page's spectra) moves but stays: a
#:   cost that falls with a field the fit cannot move is the model's
#:   structure at link 1's tip, not a finding about Jt1, so FREE keeps the
#:   data sheet's.
#:
#: A larger Jacobian step (``--jacobian-step 0.05``, ``0.1``) ends unit 2011's
#: fit at a lower cost (0.243, 0.237 against 0.296), its validation ratios
#: up to 0.10 better (0.05) or 0.19 worse (0.1): near-equal optima of a
#: stick-slip cost that validate differently.  The spread between them is
#: how loosely the friction model pins the rig, not a better fit; the
#: readings keep the default step.
FREE = ("Beq1", "Beq2", "coulomb1", "coulomb2", "stiction1", "stiction2",
        "stribeck_speed1", "stribeck_speed2", "zeta1", "zeta2", "gauge_gain1",
        "gauge_gain2", "gauge_slope1", "gauge_slope2", "EI1")

#: Where the fit's second stage starts the joints' Stribeck speeds [rad/s]:
#: one fit from each, from a tenth of the moves' rates to the moves' own
#: (about 1 rad/s).  Each fit ends near its start; the fitted window's cost
#: is 0.46, 0.33, 0.296 on unit 2011 and 0.142, 0.138, 0.1366 on unit 2026
#: (from 3 rad/s, ``--stribeck-starts 3``: 0.303 and 0.1363): a minimum
#: near 1 rad/s on unit 2011, a flat cost beyond 0.3 rad/s on unit 2026.
STRIBECK_STARTS = (0.1, 0.3, 1.0)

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


def hold_torques(rec, params):
    """The largest torque each drive holds, steady, between two moves [N m].

    Per hold (`Recording.hold_means`), the mean measured current times the
    drive's torque constant: with the hub off its reference and the current
    steady, what static friction holds.
    """
    ktg = tlfm.drives.drive_constants(params.as_dict())[0]
    current = np.array([rec.hold_means(f"i_m[{i}]") for i in range(2)])
    return np.abs(current).max(axis=1, initial=0.0) * ktg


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
    parser.add_argument("--jacobian-step", type=float, default=JACOBIAN_STEP,
                        help="the fit's forward-difference step, relative to each "
                             "parameter's scale (tlfm.identify's jacobian_step)")
    args = parser.parse_args()
    if not os.path.isdir(args.out):
        parser.error(f"--out: no such directory {args.out!r}")
    lqr = tlfm.quanser_lqr_controller()
    for unit in args.unit:
        fitted_on, validated_on, fit_part, check_part = split(unit)
        start = time.perf_counter()
        free = args.free.split(",")
        params = tlfm.TLFMParameters.quanser_2dsfl()
        # The gauges' slopes start from the line through their readings in
        # the holds (`Recording.gauge_slopes`): from 0, the fit's first steps
        # are too small to move the hubs' stops, and it ends there.
        slopes = fit_part.gauge_slopes()
        params = params.replace(**{f"gauge_slope{i}": slopes[i - 1] for i in (1, 2)
                                   if f"gauge_slope{i}" in free})
        print(f"== {unit}: the gauges read {slopes[0]:.2e}, {slopes[1]:.2e} rad per rad "
              "of their joint in the holds")
        sticking = [f for f in free if f.startswith(("stiction", "stribeck_speed"))]
        if sticking:
            # First without the breakaway levels, from the data sheet; then
            # all of FREE from there, each breakaway level starting above
            # its fitted Coulomb level (below it, it has no effect).
            first = tlfm.identify([(fit_part, lqr)],
                                  free=[f for f in free if f not in sticking],
                                  params=params, workers=args.workers,
                                  max_nfev=args.max_nfev,
                                  jacobian_step=args.jacobian_step)
            params = first.params
            held = hold_torques(fit_part, params)
            print(f"== {unit}: first stage in {time.perf_counter() - start:.0f} s; "
                  f"drives hold {held[0]:.3f}, {held[1]:.3f} N m between moves")
            params = params.replace(**{
                f"stiction{i}": max(float(held[i - 1]), 1.25 * getattr(params, f"coulomb{i}"))
                for i in (1, 2)})
        # The second stage (or the only one), from each start of the
        # Stribeck speeds when they are free: the fit barely moves them from
        # where it starts (its steps are too small for where the hubs stop
        # to change), so it starts from each of STRIBECK_STARTS and keeps
        # the lowest cost on the fitted window.
        speeds = [f for f in free if f.startswith("stribeck_speed")]
        fit = None
        starts = [float(v) for v in args.stribeck_starts.split(",")]
        for speed in starts if speeds else (None,):
            trial = tlfm.identify([(fit_part, lqr)], free=free,
                                  params=params.replace(**{f: speed for f in speeds}),
                                  validation=[(check_part, lqr)], workers=args.workers,
                                  max_nfev=args.max_nfev,
                                  jacobian_step=args.jacobian_step)
            if speeds:
                print(f"== {unit}: Stribeck speeds from {speed:g} rad/s: cost "
                      f"{trial.optimizer.cost:.6g}")
            if fit is None or trial.optimizer.cost < fit.optimizer.cost:
                fit = trial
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
        document = {
            "format": "tlfm-parameters 1",
            "parameters": fit.params.as_dict(),
            "stderr": fit.stderr,
            "fitted_on": fitted_on,
            "validated_on": validated_on,
            "validation_rms": {c: fitted.errors[c]["rms"] for c in CHANNELS},
            "lumped_rms": {c: lumped.errors[c]["rms"] for c in CHANNELS},
            "made_by": "benchmarks/fit_rig_readings.py",
        }
        write_json(os.path.join(args.out, f"quanser-2dsfl-{unit}.json"), document)
        print()


if __name__ == "__main__":
    main()
