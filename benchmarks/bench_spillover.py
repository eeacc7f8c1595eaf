"""Spillover: laws and filter on 2 clamped-free modes, the arm on 4 clamped-mass.

The target of the toolbox's design-model-and-truth loops: on the paper's
scenario, in sampled-data output feedback at 1 kHz through the EKF, the
robust and damped backstepping laws and the filter are built on the
nominal arm with 2 clamped-free modes per link; the arm (the truth) has 4
clamped-mass modes per link, the sensors read it, and the law reads the
filter's estimate.  On the nominal arm and on perturbed arms drawn from the
comparison study's ranges (`tlfm.studies.comparison.perturbed_arms`), each
run is compared with the same run on the 2-mode clamped-free truth (the
design's own model, i.e. no unmodelled modes): the largest joint error
after 3 s, its ratio, and whether the run diverged (the integration failed,
a state stopped being finite, a joint error exceeded pi or a tip deflection
angle exceeded `tlfm.scenarios.paper.DIVERGENCE_TIP_ANGLE`).

Run: ``nice python benchmarks/bench_spillover.py [--arms 20] [--t-final 5]``.
Prints one row per law and arm as it goes, then a summary per law.
"""

from __future__ import annotations

import argparse
import math
import time
import warnings

import numpy as np

import tlfm
from tlfm.metrics import signal
from tlfm.scenarios.paper import DIVERGENCE_TIP_ANGLE
from tlfm.studies.comparison import comparison_controllers, perturbed_arms

LAWS = ("backstepping-robust", "backstepping-damped")
AFTER = 3.0


def run(law, truth_modes, truth_shapes, params, t_final, controllers):
    scenario = tlfm.paper_scenario(t_final=t_final, truth_modes=truth_modes,
                                   truth_shapes=truth_shapes)
    setup = tlfm.paper_output_feedback(scenario=scenario, controller=controllers[law])
    start = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            r = setup.simulate(params)
    except (RuntimeError, np.linalg.LinAlgError, FloatingPointError, ValueError) as exc:
        return math.inf, True, time.perf_counter() - start, type(exc).__name__
    wall = time.perf_counter() - start
    theta = r.states[:2]
    error = np.abs(theta - signal(r, "theta_d"))
    tip = np.abs(signal(r, "y_tip"))
    if not (np.isfinite(error).all() and np.isfinite(tip).all()):
        return math.inf, True, wall, "not finite"
    if error.max() > math.pi or tip.max() > DIVERGENCE_TIP_ANGLE:
        return float(error[:, r.time >= AFTER].max()), True, wall, "left the model"
    return float(error[:, r.time >= AFTER].max()), False, wall, ""


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--arms", type=int, default=20, help="perturbed arms")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--t-final", type=float, default=5.0,
                        help="horizon [s] (the error is taken after 3 s)")
    parser.add_argument("--laws", default=",".join(LAWS))
    args = parser.parse_args(argv)
    laws = args.laws.split(",")
    controllers = comparison_controllers(names=laws)
    arms = [("nominal", None)] + [(f"arm {k + 1}", p) for k, p in
                                  enumerate(perturbed_arms(args.arms, args.seed))]
    print(f"EKF at 1 kHz, laws and filter on 2 clamped-free modes, t_final = "
          f"{args.t_final:g} s, max |theta - theta_d| for t >= {AFTER:g} s [rad]")
    print(f"{'law':22s} {'arm':8s} {'2-mode truth':>13s} {'4-mode CM truth':>16s} "
          f"{'ratio':>7s} {'diverged':>9s} {'wall 2/4 [s]':>13s}")
    summary = {law: [] for law in laws}
    total = time.perf_counter()
    for law in laws:
        for label, params in arms:
            e2, d2, w2, _ = run(law, None, None, params, args.t_final, controllers)
            e4, d4, w4, why = run(law, 4, "clamped-mass", params, args.t_final,
                                  controllers)
            ratio = e4 / e2 if e2 > 0 else math.inf
            summary[law].append((ratio, d2, d4))
            print(f"{law:22s} {label:8s} {e2:13.3e} {e4:16.3e} {ratio:7.2f} "
                  f"{('yes ' + why) if d4 else ('2-mode!' if d2 else 'no'):>9s} "
                  f"{w2:6.1f}/{w4:6.1f}", flush=True)
    print()
    print(f"{'law':22s} {'runs':>5s} {'diverged':>9s} {'max ratio':>10s} "
          f"{'within 2x':>10s}")
    for law, rows in summary.items():
        ratios = [r for r, _, _ in rows]
        diverged = sum(d4 for _, _, d4 in rows)
        within = sum(r <= 2.0 and not d4 for r, _, d4 in rows)
        print(f"{law:22s} {len(rows):5d} {diverged:9d} {max(ratios):10.2f} "
              f"{within:6d}/{len(rows)}")
    print(f"\nwall time {time.perf_counter() - total:.0f} s")


if __name__ == "__main__":
    main()
