"""Speed of TLFMModel.forward_dynamics: one state and a batch of 10,000.

Run:  python benchmarks/bench_model.py [--repeat 7]

Prints a table of the best and median time over repeats (the machine is
shared, so the best is the fairest figure of the code's own cost).
"""

import argparse
import statistics
import timeit

import numpy as np

import tlfm


def _stats(fn, number, repeat):
    times = [t / number for t in timeit.repeat(fn, number=number, repeat=repeat)]
    return min(times), statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    rows = []
    for n_modes in (2, 4):
        model = tlfm.TLFMModel(n_modes=n_modes)
        nq = model.nq
        scale = np.r_[1.0, 1.0, np.full(nq - 2, 1e-3)]
        q, qd = rng.normal(size=nq) * scale, rng.normal(size=nq) * scale
        tau = np.array([0.1, -0.05])
        best, med = _stats(lambda: model.forward_dynamics(q, qd, tau), 5000, args.repeat)
        rows.append((n_modes, "one state", best * 1e6, med * 1e6, "us/call"))
        Q = rng.normal(size=(10000, nq)) * scale
        QD = rng.normal(size=(10000, nq)) * scale
        T = rng.normal(size=(10000, 2))
        best, med = _stats(lambda: model.forward_dynamics(Q, QD, T), 5, args.repeat)
        rows.append((n_modes, "batch of 10,000", best / 1e4 * 1e6, med / 1e4 * 1e6,
                     "us/state"))
    print(f"{'n_modes':>7}  {'case':<16}  {'best':>8}  {'median':>8}  unit")
    for n, case, best, med, unit in rows:
        print(f"{n:>7}  {case:<16}  {best:8.2f}  {med:8.2f}  {unit}")
    print("bars (n_modes = 2): <= 30 us for one state, <= 1 us per state in the batch")


if __name__ == "__main__":
    main()
