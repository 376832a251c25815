"""The paper's chain to t = 1 s, two decades beyond the paper, on both cores.

Run: python benchmarks/long_time.py [--out long.nc] [--threads 2]
     (resumable: rerun with granchain run --resume long.nc.checkpoint --threads 2)

N = 110000 beads: at t = 1 s the front is near bead 1e5 and its precursor a few thousand
beads further (computed down to 1e-20 delta0, the default window_tolerance); the front
never reaches the free end. Velocity
Verlet at dt = 1e-7 s: symplectic, so its relative energy error stays bounded (2.1e-5
here, against 2.1e-7 at 1e-8 s, order 2), over [1e-3, 1.4e-2] s its front speed agrees
with the gear5 dt = 1e-8 s run to 3e-6 relative, and the front is no more sensitive than
that: a one-ulp change of delta0 moves its amplitude by ~1e-14 relative at t = 0.1 s
while the disordered tail behind it changes by ~7e-2. Prints alpha and beta over
several windows and the front speed in successive windows.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import granchain as gc
from granchain import analysis as an


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default="long.nc")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    out = Path(args.out)
    if not out.exists():
        subprocess.run([sys.executable, "-m", "granchain.cli", "run", "--set", "chain.n=110000",
                        "--set", "run.t_end=1.0", "--set", "run.dt=1e-7", "--set",
                        "run.integrator=verlet", "--set", "run.sample_every=1e-6", "--set",
                        "run.snapshots=[0.1, 1.0]", "--set", "run.parallel_min_beads=10000",
                        "--threads", str(args.threads),
                        "--out", str(out)], check=True)
    res = gc.load(out)
    print(f"{res}; run {res.diagnostics['run_s']:.0f} s; max energy error "
          f"{float(res.data.energy_error.max()):.2e}")
    for window in ((1e-3, 1.0), (1e-2, 1.0), (1e-1, 1.0), (1e-3, 1.4e-2)):
        a, b = an.amplitude_decay(res, window), an.width_growth(res, window)
        print(f"  [{window[0]:g}, {window[1]:g}] s: alpha = {-a.exponent:.6f} +- "
              f"{a.stderr:.1e}, beta = {b.exponent:.6f} +- {b.stderr:.1e}")
    # the front maximum trails a front that broadens like t^(1/3): its speed should
    # approach c_s from below like t^(-2/3); c_s - speed times t_mid^(2/3) is then constant
    c_s = res.chain.sound_speed
    for window in ((1e-3, 1.4e-2), (1e-2, 0.1), (0.1, 0.3), (0.3, 1.0)):
        speed = an.front_speed_fit(res, window)[0]
        t_mid = 0.5 * (window[0] + window[1])
        print(f"  front speed over [{window[0]:g}, {window[1]:g}] s: {speed:.3f} m/s "
              f"(maximum), {an.front_speed_fit(res, window, series='front_centroid')[0]:.3f} "
              f"m/s (centroid); c_s = {c_s:.3f} m/s; (c_s - speed) t_mid^(2/3) = "
              f"{(c_s - speed) * t_mid ** (2 / 3):.4f} m s^(-1/3)")

if __name__ == "__main__":
    main()
