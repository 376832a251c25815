"""Hertz chains: the Hertz kernel against the bilinear one, against LAMMPS, and the window.

Run: python benchmarks/hertz.py [--steps 20000] [--repeat 3] [--skip-lammps]

1. Kernel: velocity Verlet per bead-step, Hertz (F = A delta^(3/2)) against the paper's
   bilinear law on the same 1500-bead chain, every bead computed (window off), runs
   alternating (A B A B ...): medians and their ratio. Beside it, what the one square
   root per contact and step costs in a loop that does little else (a vectorised loop
   of A d sqrt(d) against the same loop of A d d, over the same overlaps), the part of
   Hertz's cost that no arrangement of the loop removes while it takes an IEEE square
   root (in the full step it overlaps with other work, so it is not a lower bound).
2. LAMMPS (`pair_style gran/hertz/history` with no damping and no friction, Kn = A /
   sqrt(R_eff) so that its force Kn sqrt(R_eff) delta^(3/2) is ours): physics check (the
   fastest bead and its velocity after the same Verlet steps agree to 1e-8 relative), then
   LAMMPS's loop time against granchain's kernel time per bead-step, alternating.
3. Window: a striker launches a solitary wave on 1e4 and on 1e6 beads; the same
   simulated time, with and without default snapshots; the wall-time ratio, and each
   run's time outside the kernel (set-up and result: the arrays of n beads a run must
   hold, state, masses, radii and the result's, cost O(n) however little of the chain
   the wave reaches).
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import time

import numpy as np
from _figures import figure
from vs_lammps import R, run_lammps  # the same chain geometry and LAMMPS driver

import granchain as gc

N, RHO, DELTA0 = 1500, 7850.0, 1e-5
HERTZ = {"law": "hertz", "young": 2e11, "poisson": 0.3}
DT = 2e-8


def chain(law: str, n: int = N, **kw) -> gc.Chain:
    contact = HERTZ if law == "hertz" else {"law": "bilinear"}
    return gc.Chain(n=n, radius=R, density=RHO, stiffness=1e7, delta0=DELTA0,
                    contact=contact, **kw)


def kernel_ns(law: str, steps: int) -> float:
    res = gc.simulate(chain(law), t_end=steps * DT, dt=DT, integrator="verlet",
                      snapshots=[steps * DT], window=False, sample_every=steps * DT)
    return res.diagnostics["run_s"] / (steps * N) * 1e9


def sqrt_cost_ns(steps: int) -> float:
    """ns per bead that the square root of A d sqrt(d), d = max(u_i - u_{i+1}, 0), adds
    to the same vectorised loop computing A d d: what Hertz's force costs beyond a
    polynomial one."""
    from numba import njit

    @njit(cache=False, fastmath=False)
    def with_sqrt(u, out, prefactor, steps):
        for _ in range(steps):
            for i in range(u.size - 1):
                d = max(u[i] - u[i + 1], 0.0)
                out[i] = prefactor * (d * np.sqrt(d))
            u[0] += 1e-30  # a dependency between steps: the loop is not hoisted
        return out[0]

    @njit(cache=False, fastmath=False)
    def without(u, out, prefactor, steps):
        for _ in range(steps):
            for i in range(u.size - 1):
                d = max(u[i] - u[i + 1], 0.0)
                out[i] = prefactor * (d * d)
            u[0] += 1e-30
        return out[0]

    rng = np.random.default_rng(0)
    u = np.cumsum(rng.uniform(-1e-6, 0.0, N))  # overlaps of both signs
    out = np.empty(N - 1)
    times = {}
    for kernel in (with_sqrt, without):
        kernel(u, out, 1e10, 10)
        t0 = time.perf_counter()
        kernel(u, out, 1e10, steps)
        times[kernel] = (time.perf_counter() - t0) / (steps * N) * 1e9
    return times[with_sqrt] - times[without]


def lammps_run(lmp: str, steps: int) -> dict:
    """LAMMPS on the same chain: gran/hertz/history, no damping, no friction."""
    kn = float(chain("hertz").law.prefactor / np.sqrt(R / 2))
    return run_lammps(lmp, steps, N, pair_style=f"gran/hertz/history {kn!r} 0.0 0.0 0.0 0.0 0",
                      rho=RHO, delta0=DELTA0, dt=DT)


def window_run(n: int, snapshots: bool) -> dict:
    c = gc.Chain(n=n, radius=R, density=RHO, contact=HERTZ,
                 excitation={"kind": "striker", "velocity": 1.0})
    t_end = 1e-2  # the wave at bead ~670
    t0 = time.perf_counter()
    res = gc.simulate(c, t_end=t_end, dt=2e-8, integrator="verlet", sample_every=1e-6,
                      **({} if snapshots else {"snapshots": []}))
    return {"wall_s": time.perf_counter() - t0, "run_s": res.diagnostics["run_s"],
            "front": int(res.data.front_index[-1])}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--skip-lammps", action="store_true")
    args = ap.parse_args()
    cpu = next((ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo")
                if ln.startswith("model name")), "unknown")
    print(f"CPU: {cpu}; granchain {gc.__version__}")

    kernel_ns("hertz", 100), kernel_ns("bilinear", 100)  # compile
    hertz, linear = [], []
    for _ in range(args.repeat):
        hertz.append(kernel_ns("hertz", args.steps))
        linear.append(kernel_ns("bilinear", args.steps))
    h, b = statistics.median(hertz), statistics.median(linear)
    print(f"1. Verlet, {N} beads, {args.steps} steps: hertz {h:.3f} ns/bead-step, bilinear "
          f"{b:.3f}; hertz / bilinear = {h / b:.2f} (target <= 1.5)")
    figure("verlet, Hertz / bilinear per bead-step", h / b, "x", "target <= 1.5")
    root = statistics.median(sqrt_cost_ns(args.steps) for _ in range(args.repeat))
    print(f"   one square root per contact adds {root:.3f} ns/bead to a vectorised force "
          f"loop that does little else ({root / b:.2f}x the bilinear step; in the Hertz "
          f"step it overlaps with the rest: Hertz - bilinear = {h - b:.3f} ns)")
    figure("one square root per contact, alone", root, "ns/bead",
           f"Hertz - bilinear per bead-step: {h - b:.3g} ns")

    lmp = shutil.which("lmp") or shutil.which("lmp_serial")
    if args.skip_lammps or lmp is None:
        print("2. LAMMPS skipped" + ("" if args.skip_lammps else
              ": install it with `apt-get install lammps` (binary `lmp`)"))
    else:
        steps = args.steps
        ours = gc.simulate(chain("hertz"), t_end=steps * DT, dt=DT, integrator="verlet",
                           snapshots=[steps * DT], window=False, sample_every=steps * DT)
        theirs = lammps_run(lmp, steps)
        v_ours, v_theirs = ours.data.v.values[-1], theirs["v"]
        i, j = int(np.argmax(v_ours)), int(np.argmax(v_theirs))
        rel = abs(v_ours[i] - v_theirs[j]) / abs(v_ours[i])
        print(f"2. physics: fastest bead {i} (LAMMPS {j}), velocity {v_ours[i]:.10g} m/s "
              f"(LAMMPS {v_theirs[j]:.10g}), relative difference {rel:.1e} "
              f"({'agree' if i == j and rel < 1e-8 else 'DISAGREE'} to 1e-8)")
        ratios = []
        for _ in range(args.repeat):
            ours_ns = kernel_ns("hertz", steps)
            theirs_ns = lammps_run(lmp, steps)["loop_s"] / (steps * N) * 1e9
            ratios.append(theirs_ns / ours_ns)
            print(f"   granchain {ours_ns:.3f} ns/bead-step, LAMMPS {theirs_ns:.2f}: "
                  f"ratio {theirs_ns / ours_ns:.1f}")
        print(f"   LAMMPS / granchain median {statistics.median(ratios):.1f} (target >= 30)")
        figure("Hertz, LAMMPS / granchain per bead-step", statistics.median(ratios), "x",
               "LAMMPS gran/hertz/history; target >= 30")

    for snaps in (False, True):
        window_run(10_000, snaps)  # compile, allocate once
        small, large = [], []
        for _ in range(args.repeat):
            small.append(window_run(10_000, snaps))
            large.append(window_run(1_000_000, snaps))
        ws = statistics.median(r["wall_s"] for r in small)
        wl = statistics.median(r["wall_s"] for r in large)
        ks = statistics.median(r["run_s"] for r in small)
        kl = statistics.median(r["run_s"] for r in large)
        print(f"3. striker, {'default snapshots' if snaps else 'no snapshots'}: 1e4 beads "
              f"{ws:.3f} s wall ({ks:.3f} s kernel), 1e6 beads {wl:.3f} s ({kl:.3f} s); "
              f"ratio {wl / ws:.2f} wall, {kl / ks:.2f} kernel (target <= 1.1); front at "
              f"bead {small[0]['front']} and {large[0]['front']}")
        outside = [statistics.median(r["wall_s"] - r["run_s"] for r in runs) * 1e3
                   for runs in (small, large)]
        print(f"   outside the kernel (set-up and result): {outside[0]:.0f} ms on 1e4 beads, "
              f"{outside[1]:.0f} ms on 1e6")
        figure(f"striker, 1e6 / 1e4 beads, wall ({'snapshots' if snaps else 'no snapshots'})",
               wl / ws, "x", "the window: target <= 1.1")


if __name__ == "__main__":
    main()
