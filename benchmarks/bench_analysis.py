"""Speed of the linear analysis: modal analysis over many elbow angles, and
linearisation at one point and along a trajectory.

Run:  python benchmarks/bench_analysis.py [--repeat 7]

Prints a table of the best and median time over repeats (the machine is
shared, so the best is the fairest figure of the code's own cost).
"""

import argparse

import numpy as np

import tlfm
from bench_model import _stats          # best and median per call


class _Samples:
    """The few attributes of a response that linearize_along reads."""

    def __init__(self, arm, count, rng):
        self.time = np.linspace(0.0, 1.0, count)
        scale = np.r_[1.0, 1.0, np.full(4, 1e-3), 1.0, 1.0, np.full(4, 1e-2)]
        self.states = (rng.normal(size=(count, 12)) * scale).T
        self.inputs = rng.normal(size=(4, count)) * 0.1
        self.outputs = None
        self.state_labels = arm.state_labels
        self.input_labels = arm.input_labels
        self.output_labels = None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    arm = tlfm.plant()
    theta2 = np.linspace(-np.pi, np.pi, 1000)
    rows = []
    for hubs in ("free", "clamped"):
        best, med = _stats(lambda: tlfm.modal_analysis(arm, theta2, hubs=hubs),
                           3, args.repeat)
        rows.append((f"modal_analysis, 1,000 theta2, {hubs}", best * 1e3, med * 1e3, "ms"))
    op = tlfm.operating_point(arm, theta=(np.pi / 4, np.pi / 6))
    for method in ("equilibrium", "complex-step"):
        best, med = _stats(lambda: tlfm.linearize(arm, op, method=method), 200,
                           args.repeat)
        rows.append((f"linearize, {method}", best * 1e6, med * 1e6, "us"))
    samples = _Samples(arm, 10001, np.random.default_rng(0))
    best, med = _stats(lambda: tlfm.linearize_along(arm, samples), 1, args.repeat)
    rows.append(("linearize_along, 10,001 samples", best * 1e3, med * 1e3, "ms"))
    best, med = _stats(lambda: tlfm.transfer_pair(arm, op, 1), 20, args.repeat)
    rows.append(("transfer_pair", best * 1e3, med * 1e3, "ms"))
    width = max(len(r[0]) for r in rows)
    print(f"{'case':<{width}}  {'best':>9}  {'median':>9}  unit")
    for case, best, med, unit in rows:
        print(f"{case:<{width}}  {best:9.2f}  {med:9.2f}  {unit}")
    print("bar: modal analysis at 1,000 values of theta2 <= 500 ms")


if __name__ == "__main__":
    main()
