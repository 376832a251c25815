"""The events integrator against fixed-step gear5 on the paper's run, and its cost.

Run: python benchmarks/events.py [--t-end 1.4e-2] [--gear5-dt 1e-8] [--repeat 2]

1. Accuracy for time, one process, alternating: the paper's run (N = 1500, t = 1.4e-2 s)
   with the events integrator at dt = 4e-6 ... 2.5e-7 s and with gear5 at --gear5-dt;
   for each, the run time (kernels compiled beforehand, median of --repeat), the largest
   relative energy error and the number of contact switches; then the ratio of gear5's
   time to the time of the cheapest events run whose error is 100 times smaller.
2. Cost: the events run's whole time per bead-step and per switch (each the whole time:
   the two are not separable from whole runs, whose switch count grows with their
   bead-steps), at N = 1500 and 3000 (where the front has not reached the end, the same
   work: a check of the window).
3. Cost against t, per bead-step and per switch, separated: one step from the paper's
   state at t = 2, 4, 7, 10 and 14 ms (dt = 1e-6 s), whole, and without its switches
   (the series, each contact's first search and the evaluation); the second over the
   beads moving is the cost of a bead-step, the difference over the switches the cost of
   a switch. The switches' share of the step bounds what two threads could gain (the
   switches run one after another).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np
from _figures import figure
from kernels import cpu_model  # benchmarks/kernels.py
from numba import njit

import granchain as gc
from granchain._kernels import events as ev
from granchain.integrate import Simulation

EVENT_DTS = (4e-6, 2e-6, 1e-6, 5e-7, 2.5e-7)


def timed(chain, **run):
    sim = Simulation(chain, gc.Run(**run))
    t0 = time.perf_counter()
    sim.advance(signals=())
    elapsed = time.perf_counter() - t0
    res = sim.result()
    return elapsed, res


@njit(cache=False)
def step_without_switches(law, y, work, inv_mass, lo, hi, h):
    """The events step's work on every bead and contact, its switches left out: the
    series, each contact's first search, the evaluation at the step's end (the parts of
    events.event_step before and after its switches). Returns the contacts that switch
    in the step."""
    ev.start_series(law, y, work, inv_mass, lo, hi)
    j_lo, j_hi = ev.contact_range(y.shape[1], lo, hi)
    pending = np.empty(max(j_hi - j_lo, 1), dtype=np.int64)
    switching = ev.first_searches(y, work, lo, hi, h, pending, np.empty((2, ev.DEGREE + 1)),
                                  np.empty((3, ev.DEGREE + 1)), np.empty((4, 128)))
    ev.end_of_step(y, work, lo, hi, h)
    return switching


def step_parts(t_stop: float, reps: int = 300) -> tuple[float, float, int, int]:
    """(whole step [s], the step without its switches [s], switches, beads moving) from
    the paper's state at t_stop, each the best of three means over ``reps`` steps."""
    dt = 1e-6
    sim = Simulation(gc.Chain(), gc.Run(t_end=t_stop, dt=dt, integrator="events",
                                        sample_every=1e-5))
    sim.advance(signals=())
    n = sim.chain.n
    hi = min(n, sim.active + 2 * ev.EventTaylor.REACH + 2)
    log = np.zeros((0, 4))

    def whole(y, work):
        return ev.event_step(sim.law, y, work, sim.inv_mass, sim.lo, hi, dt, log)

    def part(y, work):
        return step_without_switches(sim.law, y, work, sim.inv_mass, sim.lo, hi, dt)

    times, counts = {}, {}
    for f in (whole, part, whole, part):  # the first of each compiles
        best = math.inf
        for _ in range(3):
            total = 0.0
            for _ in range(reps):
                y, work = sim.y.copy(), sim.work.copy()
                t0 = time.perf_counter()
                counts[f] = f(y, work)
                total += time.perf_counter() - t0
            best = min(best, total / reps)
        times[f] = best
    return times[whole], times[part], counts[whole], hi - sim.lo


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
        figure("paper's run, gear5 / events at a 100x smaller energy error", gear_time / t,
               "x", f"events dt = {dt:g} s: {e:.2g}; gear5 dt = {args.gear5_dt:g} s: "
               f"{gear_error:.2g}")
    print(f"\ncost of the events run at dt = 1e-6 s, the whole run (median of {args.repeat})")
    cost = {}
    for n in (1500, 3000):
        chain = gc.Chain(n=n)
        runs = [timed(chain, integrator="events", dt=1e-6, **common)
                for _ in range(args.repeat)]
        elapsed = statistics.median(t for t, _ in runs)
        res = runs[0][1]
        switches, bead_steps = (res.diagnostics["contact_switches"],
                                res.diagnostics["bead_steps"])
        cost[n] = elapsed
        print(f"  N = {n:5d}: {elapsed:6.3f} s, {switches} switches, {bead_steps} bead-steps: "
              f"{1e9 * elapsed / bead_steps:6.1f} ns per bead-step, "
              f"{1e6 * elapsed / switches:5.2f} us per switch (each the whole time)")
        if n == 1500:
            figure("events, run time per bead-step (all of it)", 1e9 * elapsed / bead_steps,
                   "ns", "gear5 at dt = 1e-8 s: see kernels.py")
            figure("events, run time per contact switch (all of it)",
                   1e6 * elapsed / switches, "us")
    print(f"  N = 3000 / N = 1500: {cost[3000] / cost[1500]:.2f} (the same work: the "
          "window follows the front)")
    figure("events, N = 3000 / N = 1500 run time", cost[3000] / cost[1500], "x",
           "the window: ~1")
    print("\none step of the paper's run at dt = 1e-6 s, whole and without its switches "
          "(best of 3 means of 300 steps)")
    print(f"  {'t [s]':>7s} {'beads':>6s} {'switches':>8s} {'step [us]':>9s} "
          f"{'no switch':>9s} {'ns/bead-step':>12s} {'us/switch':>9s} {'switches':>8s}")
    for t_stop in (2e-3, 4e-3, 7e-3, 1e-2, 1.4e-2):
        whole, part, switches, beads = step_parts(t_stop)
        share = (whole - part) / whole
        per_switch = (whole - part) / switches if switches else math.nan
        print(f"  {t_stop:7.3g} {beads:6d} {switches:8d} {1e6 * whole:9.1f} "
              f"{1e6 * part:9.1f} {1e9 * part / beads:12.1f} {1e6 * per_switch:9.2f} "
              f"{100 * share:7.0f}%")
        if t_stop == 1.4e-2:
            figure("events, cost of a bead-step without switches (t = 0.014 s)",
                   1e9 * part / beads, "ns", "the series, first searches, evaluation")
            figure("events, cost of a switch (t = 0.014 s)", 1e6 * per_switch, "us",
                   "restart of 10 beads and their searches")
            figure("events, share of a step in its switches (t = 0.014 s)", 100 * share,
                   "%", f"serial: two threads could give at most "
                   f"{1 / (share + (1 - share) / 2):.2f}x")


if __name__ == "__main__":
    main()
