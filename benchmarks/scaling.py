"""Cost against chain length at fixed simulated time, and against simulated time.

Run: python benchmarks/scaling.py [--t-end 1.4e-2] [--integrator gear5] [--repeat 3]
                                  [--snapshots]

``--snapshots`` takes the run's default snapshots (each one holds u and v of every bead)
instead of none.

The chain lengths are run in turn (N = 1500, 1e4, 1e5, 1e6, then again), and the median
of --repeat whole-call times (set-up and result included) is printed with the kernel's
own time and the bead-steps it computed.

With the front-following window only the beads the disturbance has reached are
computed, so at fixed simulated time the cost should not grow with N once N exceeds the
distance the front and its precursor travel; without the window it grows like N.
"""

from __future__ import annotations

import argparse
import statistics
import time

from _figures import figure

import granchain as gc


def timed(n, t_end, integrator, window=True, snapshots=False):
    t0 = time.perf_counter()
    res = gc.simulate(gc.Chain(n=n), t_end=t_end, integrator=integrator, window=window,
                      sample_every=1e-6, **({} if snapshots else {"snapshots": []}))
    return time.perf_counter() - t0, res


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--t-end", type=float, default=1.4e-2)
    ap.add_argument("--integrator", default="gear5")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--snapshots", action="store_true",
                    help="the run's default snapshots instead of none")
    args = ap.parse_args()
    ap_repeat = args.repeat
    timed(100, 1e-5, args.integrator)  # compile
    snaps = "default snapshots" if args.snapshots else "no snapshots"
    print(f"cost against N at t_end = {args.t_end:g} s ({args.integrator}, window on, "
          f"{snaps}, median of {ap_repeat}, run in turn)")
    sizes = (1500, 10_000, 100_000, 1_000_000)
    walls = {n: [] for n in sizes}
    kernel = {n: [] for n in sizes}
    last = {}
    for _ in range(ap_repeat):
        for n in sizes:
            wall, res = timed(n, args.t_end, args.integrator, snapshots=args.snapshots)
            walls[n].append(wall)
            kernel[n].append(res.diagnostics["run_s"])
            last[n] = res
    base = statistics.median(walls[1500])
    base_k = statistics.median(kernel[1500])
    for n in sizes:
        wall, res = statistics.median(walls[n]), last[n]
        k = statistics.median(kernel[n])
        reach = int(res.data.leading_index[-1])
        print(f"  N = {n:>9}: {wall:7.2f} s ({wall / base:5.3f}x N=1500; kernel {k:6.2f} s, "
              f"{k / base_k:5.3f}x)  front at bead {int(res.data.front_index[-1])}, "
              f"precursor (1e-6 A) at {reach}, {res.diagnostics['bead_steps']:.4g} bead-steps")
        if n != 1500:
            figure(f"N = {n:g} / N = 1500 at t_end = {args.t_end:g} s, wall"
                   + (", default snapshots" if args.snapshots else ""),
                   wall / base, "x", "the window: ~1")
    print(f"cost against simulated time at N = 1e6 ({args.integrator}, window on)")
    for t_end in (1e-3, 3e-3, 1e-2):
        wall, res = timed(1_000_000, t_end, args.integrator)
        print(f"  t_end = {t_end:g} s: {wall:7.2f} s, front at bead "
              f"{int(res.data.front_index[-1])}")


if __name__ == "__main__":
    main()
