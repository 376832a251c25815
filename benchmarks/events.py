"""The events integrator against fixed-step gear5 on the paper's run, and its cost.

Run: python benchmarks/events.py [--t-end 1.4e-2] [--gear5-dt 1e-8] [--repeat 2]

1. Accuracy for time, one process, alternating: the paper's run (N = 1500, t = 1.4e-2 s)
   with the events integrator at dt = 4e-6 ... 2.5e-7 s and with gear5 at --gear5-dt;
   for each, the run time (kernels compiled beforehand, median of --repeat), the largest
   relative energy error and the number of contact switches; then the ratio of gear5's
   time to the time of the cheapest events run whose error is 100 times smaller.
2. Cost: the events run's time per bead-step and per switch, over four stretches of the
   run (the switch rate grows as the disordered region does), and at N = 1500 and 3000
   (where the front has not reached the end, the same work: a check of the window);
   then both costs apart, by least squares of the stretches' times on their bead-steps
   and switches.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from kernels import cpu_model  # benchmarks/kernels.py

import granchain as gc
from granchain.integrate import Simulation

EVENT_DTS = (4e-6, 2e-6, 1e-6, 5e-7, 2.5e-7)


def timed(chain, **run):
    sim = Simulation(chain, gc.Run(**run))
    t0 = time.perf_counter()
    sim.advance(signals=())
    elapsed = time.perf_counter() - t0
    res = sim.result()
    return elapsed, res


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t-end", type=float, default=1.4e-2)
    parser.add_argument("--gear5-dt", type=float, default=1e-8)
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args()
    chain = gc.Chain()
    common = dict(t_end=args.t_end, sample_every=2e-5)
    print(f"{cpu_model()}; the paper's run, N = {chain.n}, t_end = {args.t_end:g} s")
    timed(chain, integrator="events", dt=1e-6, **dict(common, t_end=2e-5))  # compile
    timed(chain, integrator="gear5", dt=args.gear5_dt, **dict(common, t_end=2e-5))
    rows = {}
    for _ in range(args.repeat):
        for dt in EVENT_DTS:
            elapsed, res = timed(chain, integrator="events", dt=dt, **common)
            rows.setdefault(("events", dt), []).append((elapsed, res))
        elapsed, res = timed(chain, integrator="gear5", dt=args.gear5_dt, **common)
        rows.setdefault(("gear5", args.gear5_dt), []).append((elapsed, res))
    summary = {}
    print(f"{'integrator':10s} {'dt [s]':>8s} {'time [s]':>9s} {'max |dE|/E':>11s} "
          f"{'switches':>9s}")
    for (name, dt), runs in rows.items():
        median = statistics.median(t for t, _ in runs)
        res = runs[0][1]
        error = float(np.abs(res.data.energy_error).max())
        switches = res.diagnostics.get("contact_switches", "")
        summary[(name, dt)] = (median, error)
        print(f"{name:10s} {dt:8.2g} {median:9.3f} {error:11.3g} {switches!s:>9s}")
    gear_time, gear_error = summary[("gear5", args.gear5_dt)]
    better = [(t, dt, e) for (name, dt), (t, e) in summary.items()
              if name == "events" and e <= gear_error / 100]
    if better:
        t, dt, e = min(better)
        print(f"events at dt = {dt:g} s reaches {e:.3g} (gear5: {gear_error:.3g}) in "
              f"{t:.3f} s: gear5 takes {gear_time / t:.1f}x as long")
    print("\ncost of the events run at dt = 1e-6 s over stretches of the run (from runs "
          "to each stretch's end: differences)")
    edges = np.linspace(0.0, args.t_end, 5)
    stretches = []
    for n in (1500, 3000):
        chain = gc.Chain(n=n)
        before = (0.0, 0, 0)
        for k in range(4):
            elapsed, res = timed(chain, integrator="events", dt=1e-6,
                                 **dict(common, t_end=float(edges[k + 1])))
            now = (elapsed, res.diagnostics["contact_switches"],
                   res.diagnostics["bead_steps"])
            spent, switches, bead_steps = (a - b for a, b in zip(now, before, strict=True))
            before = now
            stretches.append((spent, bead_steps, switches))
            print(f"  N = {n:5d}, t in [{edges[k]:.4f}, {edges[k + 1]:.4f}] s: "
                  f"{switches:7d} switches, {bead_steps:10d} bead-steps, "
                  f"{1e9 * spent / max(bead_steps, 1):6.1f} ns per bead-step, "
                  f"{1e6 * spent / max(switches, 1):6.2f} us per switch (all of it)")
    # time = a bead_steps + b switches, least squares over the stretches
    spent, bead_steps, switches = (np.array(x, dtype=float) for x in zip(*stretches,
                                                                          strict=True))
    (a, b), *_ = np.linalg.lstsq(np.column_stack([bead_steps, switches]), spent, rcond=None)
    share = b * switches.sum() / spent.sum()
    print(f"least squares over the {len(spent)} stretches: {1e9 * a:.1f} ns per bead-step "
          f"and {1e6 * b:.2f} us per switch; the switches take {share:.0%} of the time")

if __name__ == "__main__":
    main()
