"""Bit fingerprints of the paper's cases, to compare two versions of the kernels.

Each case (integrator x traction ratio x window x threads, and a resume from a
checkpoint; then the events integrator at dt = 1e-6 s) runs the paper's chain for a
short time and prints a SHA-256 of everything it recorded: samples, snapshots, the
contact map and the switch log. A refactoring that must keep the
bits keeps every line; run it before and after and compare (`diff`).

    python benchmarks/fingerprint.py [--n 1500] [--t-end 1e-3] > before.txt
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import tempfile
from pathlib import Path

import numpy as np

import granchain as gc
from granchain.config import Run
from granchain.integrate import Simulation


def digest(result) -> str:
    h = hashlib.sha256()
    data = result.data
    recorded = [name for name in sorted(data.data_vars)  # on a time axis: what was run
                if set(data[name].dims) & {"t", "t_snap", "t_contact", "event"}]
    for name in recorded:
        a = np.ascontiguousarray(data[name].values)
        if a.dtype.kind in "fiub":
            h.update(name.encode())
            h.update(a.tobytes())
    return h.hexdigest()[:16]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1500)
    parser.add_argument("--t-end", type=float, default=1e-3)
    args = parser.parse_args()
    t_end = args.t_end
    common = dict(t_end=t_end, dt=1e-8, sample_every=1e-6, snapshots=[t_end / 2, t_end],
                  record_contacts=True, contacts_every=t_end / 10)
    for integrator, r, window, threads in itertools.product(
            ("verlet", "rk4", "gear5"), (0.0, 1.0), (True, False), (1, 2)):
        chain = gc.Chain(n=args.n, traction_ratio=r)
        run = Run(integrator=integrator, window=window, threads=threads,
                  parallel_min_beads=2, **common)
        res = Simulation(chain, run)
        res.advance()
        print(f"{integrator:6s} r={r:g} window={window!s:5s} threads={threads} "
              f"{digest(res.result())}", flush=True)
    for integrator in ("verlet", "rk4", "gear5"):
        chain = gc.Chain(n=args.n)
        run = Run(integrator=integrator, **common)
        whole = Simulation(chain, run)
        whole.advance()
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "checkpoint.npz"
            sim = Simulation(chain, run)
            sim._advance_loop(None, None, 60.0, _AfterSegments(3))
            sim.save_checkpoint(path)
            resumed = Simulation.from_checkpoint(path)
            resumed.advance()
        same = digest(resumed.result()) == digest(whole.result())
        print(f"{integrator:6s} resumed at step {sim.step_no}: "
              f"{'same bits' if same else 'DIFFERENT'}", flush=True)
    # the events integrator (after the lines above, so that older outputs still compare)
    events = dict(common, dt=1e-6)
    for r, window in itertools.product((0.0, 0.5), (True, False)):
        chain = gc.Chain(n=args.n, traction_ratio=r)
        res = Simulation(chain, Run(integrator="events", window=window, **events))
        res.advance()
        print(f"events r={r:g} window={window!s:5s} {digest(res.result())}", flush=True)


class _AfterSegments(list):
    """A 'signals received' list that turns true after k segments (an interruption at a
    deterministic step, as Ctrl-C would make at a random one)."""

    def __init__(self, k: int):
        super().__init__()
        self.k = k

    def __bool__(self) -> bool:
        self.k -= 1
        return self.k < 0


if __name__ == "__main__":
    main()
