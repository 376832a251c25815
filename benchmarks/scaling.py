"""Cost against chain length at fixed simulated time, and against simulated time.

Run: python benchmarks/scaling.py [--t-end 1.4e-2] [--integrator gear5]

With the front-following window only the beads the disturbance has reached are
computed, so at fixed simulated time the cost should not grow with N once N exceeds the
distance the front and its precursor travel; without the window it grows like N.
"""

from __future__ import annotations

import argparse
import time

import granchain as gc


def timed(n, t_end, integrator, window=True):
    t0 = time.perf_counter()
    res = gc.simulate(gc.Chain(n=n), t_end=t_end, integrator=integrator, snapshots=[],
                      window=window, sample_every=1e-6)
    return time.perf_counter() - t0, res


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--t-end", type=float, default=1.4e-2)
    ap.add_argument("--integrator", default="gear5")
    args = ap.parse_args()
    timed(100, 1e-5, args.integrator)  # compile
    print(f"cost against N at t_end = {args.t_end:g} s ({args.integrator}, window on)")
    base = None
    for n in (1500, 10_000, 100_000, 1_000_000):
        wall, res = timed(n, args.t_end, args.integrator)
        base = base or wall
        reach = int(res.data.leading_index[-1])
        print(f"  N = {n:>9}: {wall:7.2f} s  ({wall / base:5.2f}x N=1500)  front at bead "
              f"{int(res.data.front_index[-1])}, precursor (1e-6 A) at {reach}, "
              f"{res.diagnostics['bead_steps']:.3g} bead-steps")
    print(f"cost against simulated time at N = 1e6 ({args.integrator}, window on)")
    for t_end in (1e-3, 3e-3, 1e-2):
        wall, res = timed(1_000_000, t_end, args.integrator)
        print(f"  t_end = {t_end:g} s: {wall:7.2f} s, front at bead "
              f"{int(res.data.front_index[-1])}")


if __name__ == "__main__":
    main()
