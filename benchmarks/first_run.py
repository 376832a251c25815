"""A first run without waiting: wall time of `granchain run` (the default configuration)
with an empty kernel cache, with a warm one, and from a second copy of the package (a
second clone or environment of the same version) that shares the per-user cache.

Each case runs in a fresh process with XDG_CACHE_HOME pointing at a temporary folder, so
nothing outside it is read or written. `--reproduce` also times `granchain reproduce`
(the full paper; `--quick` for the quick one) into a new folder, first with an empty
cache of its own (the issue's target: at most 150 s wall, compilation included) and
then warm. `--validate` times `granchain validate --quick` on one process and on two,
each first with an empty cache of its own and then warm, side by side.

    python benchmarks/first_run.py [--reproduce [--quick]] [--validate]
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _figures import figure

import granchain
import granchain as gc


def cli_command(python_path: Path, *args) -> list[str]:
    """`granchain ARGS` in a fresh interpreter that imports granchain from python_path."""
    code = ("import sys; sys.path.insert(0, sys.argv[1]); sys.argv = ['granchain'] + "
            "sys.argv[2:]; from granchain.cli import main; main()")
    return [sys.executable, "-c", code, str(python_path), *map(str, args)]


def timed_run(python_path: Path, env: dict, out: Path) -> tuple[float, float, float]:
    """(wall, compile_s, run_s) of `granchain run --out OUT -q` importing from python_path."""
    t0 = time.perf_counter()
    p = subprocess.run(cli_command(python_path, "run", "--out", out, "-q"), env=env,
                       capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(p.stderr[-3000:])
    diag = gc.load(out).diagnostics
    out.unlink()
    return wall, float(diag["compile_s"]), float(diag["run_s"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reproduce", action="store_true")
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--validate", action="store_true")
    args = parser.parse_args()
    source = Path(granchain.__file__).parent
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        env = {**os.environ, "XDG_CACHE_HOME": str(tmp / "cache")}
        env.pop("NUMBA_CACHE_DIR", None)
        for copy in ("first", "second"):
            shutil.copytree(source, tmp / copy / "granchain",
                            ignore=shutil.ignore_patterns("__pycache__"))
        rows = [("empty cache", timed_run(tmp / "first", env, tmp / "a.nc")),
                ("warm cache", timed_run(tmp / "first", env, tmp / "a.nc")),
                ("second copy, shared cache", timed_run(tmp / "second", env, tmp / "a.nc"))]
        print(f"granchain run (default configuration), {os.cpu_count()} cores")
        print(f"{'case':28s} {'wall [s]':>9s} {'kernels [s]':>12s} {'run [s]':>8s}")
        for name, (wall, compile_s, run_s) in rows:
            print(f"{name:28s} {wall:9.2f} {compile_s:12.2f} {run_s:8.2f}")
            figure(f"granchain run, {name}", wall, "s", "wall time of the default run")
        if args.reproduce:
            reproduce_empty_then_warm(tmp, env, args.quick)
        if args.validate:
            validate_side_by_side(tmp, env)


def reproduce_empty_then_warm(tmp: Path, env: dict, quick: bool) -> None:
    """`granchain reproduce` (full, or `--quick`) with an empty kernel cache, then warm."""
    cache_env = {**env, "XDG_CACHE_HOME": str(tmp / "cache_reproduce")}
    name = "reproduce --quick" if quick else "reproduce"
    for state in ("empty cache", "warm cache"):
        cmd = cli_command(tmp / "first", "reproduce", "--out",
                          tmp / f"paper_{state.split()[0]}", *(["--quick"] if quick else []))
        t0 = time.perf_counter()
        p = subprocess.run(cmd, env=cache_env, capture_output=True, text=True)
        if p.returncode != 0:
            raise SystemExit(p.stderr[-3000:])
        wall = time.perf_counter() - t0
        print(f"granchain {name}, {state}: {wall:.1f} s wall")
        figure(f"granchain {name}, {state}", wall, "s",
               "wall time; target <= 150 s with an empty cache" if not quick and
               state == "empty cache" else "wall time")


def validate_side_by_side(tmp: Path, env: dict) -> None:
    """`granchain validate --quick` on 1 and 2 processes, empty cache then warm."""
    walls = {}
    for workers in (1, 2):
        cache_env = {**env, "XDG_CACHE_HOME": str(tmp / f"cache_validate_{workers}")}
        for state in ("empty cache", "warm cache"):
            out = tmp / f"validation_{workers}_{state.split()[0]}"
            cmd = cli_command(tmp / "first", "validate", "--quick", "--out", out,
                              "--workers", workers)
            t0 = time.perf_counter()
            p = subprocess.run(cmd, env=cache_env, capture_output=True, text=True)
            if p.returncode != 0:
                raise SystemExit(p.stderr[-3000:])
            walls[workers, state] = time.perf_counter() - t0
    print(f"granchain validate --quick, {os.cpu_count()} cores")
    for state in ("empty cache", "warm cache"):
        one, two = walls[1, state], walls[2, state]
        print(f"{state:12s} 1 process {one:7.1f} s, 2 processes {two:7.1f} s: "
              f"ratio {one / two:.2f}")
        figure(f"validate --quick, {state}, 2 processes", two, "s",
               "wall time; target <= 60 s" + (" (empty cache)" if state == "empty cache"
                                              else ""))
        figure(f"validate --quick, {state}, 1 / 2 processes", one / two, "x",
               "wall time on one process over two")


if __name__ == "__main__":
    main()
