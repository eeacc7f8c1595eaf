"""Speed of the paper scenario through control.input_output_response.

Run:  python benchmarks/bench_closed_loop.py [--repeat 5]

The paper scenario (10 s, RK45, rtol 1e-8, atol 1e-10) on the fused
closed_loop(...), for three output samplings, plus the interconnect of the
same blocks on a shorter horizon.  Reports wall time, the number of
right-hand-side evaluations and the cost of one evaluation.
"""

import argparse
import statistics
import time

import control as ct
import numpy as np

import tlfm

KW = dict(solve_ivp_method="RK45", solve_ivp_kwargs=dict(rtol=1e-8, atol=1e-10))


class Counting:
    """Count calls to a system's right-hand side without changing it."""

    def __init__(self, system):
        self.system, self.calls = system, 0
        self._rhs = system._rhs

    def __enter__(self):
        def counted(t, x, u):
            self.calls += 1
            return self._rhs(t, x, u)
        self.system._rhs = counted
        return self

    def __exit__(self, *exc):
        del self.system._rhs


def simulate(loop, T, x0):
    start = time.perf_counter()
    ct.input_output_response(loop, T, 0.0, x0, **KW)
    return time.perf_counter() - start


def rhs_cost(loop, x0, number=5000):
    u = np.zeros(loop.ninputs)
    best = float("inf")
    for _ in range(5):
        start = time.perf_counter()
        for _ in range(number):
            loop._rhs(0.3, x0, u)
        best = min(best, (time.perf_counter() - start) / number)
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    scenario = tlfm.paper_scenario()
    x0 = scenario.initial_state
    fused = scenario.closed_loop(fused=True)
    rows = []
    for n_points in (101, 1001, 10001):
        T = np.linspace(0, scenario.t_final, n_points)
        with Counting(fused) as counter:
            simulate(fused, T, x0)
        calls = counter.calls
        times = [simulate(fused, T, x0) for _ in range(args.repeat)]
        rows.append((f"fused, 10 s, {n_points} output points", min(times),
                     statistics.median(times), calls))
    inter = scenario.closed_loop(fused=False)
    T = np.linspace(0, 1.0, 101)
    with Counting(inter) as counter:
        simulate(inter, T, x0)
    times = [simulate(inter, T, x0) for _ in range(max(1, args.repeat // 2))]
    rows.append(("interconnect, first 1 s, 101 points", min(times),
                 statistics.median(times), counter.calls))
    print(f"{'case':<40} {'best [s]':>9} {'median [s]':>11} {'RHS calls':>10}")
    for case, best, med, calls in rows:
        print(f"{case:<40} {best:9.3f} {med:11.3f} {calls:10d}")
    print(f"\none right-hand side: fused {rhs_cost(fused, x0) * 1e6:.1f} us, "
          f"interconnect {rhs_cost(inter, x0, 500) * 1e6:.1f} us")
    print("bar: the 10 s paper scenario <= 1.5 s wall")


if __name__ == "__main__":
    main()
