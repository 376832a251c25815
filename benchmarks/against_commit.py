"""The paper's run on this checkout against an earlier commit, alternating fresh processes.

Each round runs the paper's chain (N = 1500 to 1.4e-2 s, dt = 1e-8 s, window on) once
with each source tree, per integrator, in fresh processes that share one kernel cache
folder per tree (compiled before the first timed round), and records the run time the
result reports (``run_s``, compilation excluded). Prints min and median per tree and
their ratio (this checkout over the commit).

    python benchmarks/against_commit.py HEAD~1 [--rounds 5] [--integrators gear5 verlet rk4]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CODE = """
import json, sys
sys.path.insert(0, sys.argv[1])
import granchain as gc
res = gc.simulate(gc.Chain(), integrator=sys.argv[2], snapshots=[], t_end=float(sys.argv[3]))
print(json.dumps({"run_s": float(res.diagnostics["run_s"]), "status": res.status}))
"""


def timed(src: Path, integrator: str, t_end: float, cache: Path) -> float:
    env = {**os.environ, "XDG_CACHE_HOME": str(cache)}
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run([sys.executable, "-c", CODE, str(src), integrator, str(t_end)],
                         env=env, capture_output=True, text=True, check=True).stdout
    row = json.loads(out.strip().splitlines()[-1])
    assert row["status"] == "completed", row
    return row["run_s"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("commit")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--t-end", type=float, default=1.4e-2)
    parser.add_argument("--integrators", nargs="+", default=["gear5", "verlet", "rk4"])
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q",
                        str(tmp / "old"), args.commit], check=True)
        try:
            trees = {"this checkout": ROOT / "src", args.commit: tmp / "old" / "src"}
            caches = {name: tmp / f"cache{i}" for i, name in enumerate(trees)}
            print(f"paper's run, t_end = {args.t_end:g} s, {args.rounds} alternating rounds; "
                  "run_s [s] (min / median)")
            for integrator in args.integrators:
                for name, src in trees.items():  # compile into each tree's cache
                    timed(src, integrator, 1e-5, caches[name])
                times: dict[str, list[float]] = {name: [] for name in trees}
                for _ in range(args.rounds):
                    for name, src in trees.items():
                        times[name].append(timed(src, integrator, args.t_end, caches[name]))
                cells = [f"{name}: {min(t):.3f} / {statistics.median(t):.3f}"
                         for name, t in times.items()]
                new, old = (times[n] for n in trees)
                print(f"{integrator:7s} {'; '.join(cells)}; ratio (min) "
                      f"{min(new) / min(old):.3f}, (median) "
                      f"{statistics.median(new) / statistics.median(old):.3f}", flush=True)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                            str(tmp / "old")], check=False)


if __name__ == "__main__":
    main()
