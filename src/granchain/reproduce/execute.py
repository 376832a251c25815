"""Run a plan's simulations on a pool of processes, one NetCDF file each.

A run whose file already exists with the same configuration and status "completed" is
not run again, so an interrupted ``granchain reproduce`` resumes where it stopped.
"""

from __future__ import annotations

import json
import os
import time
from concurrent.futures import as_completed
from pathlib import Path

from .._pool import process_pool
from ..config import Chain, Config, Run, check_compatible
from ..errors import ConfigError
from ..result import Result, load
from .plan import RunSpec


def _config_of(spec: RunSpec) -> Config:
    chain, run = Chain(**spec.chain), Run(**spec.run)
    check_compatible(chain, run)
    return Config(chain=chain, run=run)


def _is_done(spec: RunSpec, path: Path, force: bool = False) -> bool:
    """Whether ``path`` holds this run, completed, by these very kernels. A file there
    that is no granchain result is not replaced without ``force``."""
    from .._kernels import KERNEL_DIGEST

    if not path.exists():
        return False
    try:
        res = load(path)
    except ConfigError as err:
        if force:
            return False
        raise ConfigError(f"{err}; reproduce would replace it: move it away or pass "
                          "--force") from None
    stored = json.loads(res.data.attrs["config_json"])
    return (res.status == "completed" and stored == _config_of(spec).as_dict()
            and res.diagnostics.get("kernel_digest") == KERNEL_DIGEST)


def _run_one(spec: RunSpec, path: str) -> tuple[str, float]:
    from ..integrate import run_simulation

    cfg = _config_of(spec)
    t0 = time.perf_counter()
    res = run_simulation(cfg.chain, cfg.run)
    res.save(path)
    return spec.name, time.perf_counter() - t0


def cost(spec: RunSpec) -> float:
    """Rough relative cost (steps x beads x integrator factor), to start long runs first.

    Args:
        spec: the run's :class:`~granchain.reproduce.plan.RunSpec`.
    """
    from ..integrators import INTEGRATORS

    factor = INTEGRATORS[spec.run.get("integrator", "gear5")].relative_cost
    steps = spec.run["t_end"] / spec.run.get("dt", 1e-8)
    return steps * spec.chain.get("n", 1500) * factor


def kernel_key(spec: RunSpec) -> tuple[str, str]:
    """What selects a run's compiled kernels: its integrator and the numba type of its
    compiled law (runs of one key share every kernel).

    Args:
        spec: the run's :class:`~granchain.reproduce.plan.RunSpec`.

    Returns:
        (integrator name, the numba type of the compiled law).
    """
    from numba import typeof

    cfg = _config_of(spec)
    return cfg.run.integrator, str(typeof(cfg.chain.model().kernel_law()))


def each_kernel_first(todo: list[RunSpec]) -> list[RunSpec]:
    """``todo`` (longest first) with the longest run of each kernel key moved ahead: the
    processes then compile each kernel once, side by side, before the runs that share it
    load it, instead of two compiling the same one at once.

    Args:
        todo: the run specs to run, longest first.

    Returns:
        The same specs, reordered.
    """
    seen, first, rest = set(), [], []
    for spec in todo:
        key = kernel_key(spec)
        (rest if key in seen else first).append(spec)
        seen.add(key)
    return first + rest


def execute(runs: list[RunSpec], data_dir: Path, workers: int = 2, log=print,
            force: bool = False) -> list[str]:
    """Run every spec not already done, each into ``data_dir/NAME.nc``.

    Args:
        runs: the run specs of the plan.
        data_dir: where each run's result file is written.
        workers: the processes that run them.
        log: where progress is printed.
        force: whether a file that is no granchain result may be replaced.

    Returns:
        The names of the runs reused (already done), sorted.
    """
    data_dir.mkdir(parents=True, exist_ok=True)
    paths = {s.name: data_dir / f"{s.name}.nc" for s in runs}
    todo = [s for s in runs if not _is_done(s, paths[s.name], force)]
    todo = each_kernel_first(sorted(todo, key=cost, reverse=True))
    skipped = len(runs) - len(todo)
    if skipped:
        log(f"  {skipped} runs already done in {data_dir}, reused")
    if todo:
        workers = max(1, min(workers, len(todo), os.cpu_count() or 1))
        log(f"  {len(todo)} run{'s' if len(todo) != 1 else ''} on {workers} "
            f"process{'es' if workers != 1 else ''}")
        done = 0
        with process_pool(workers) as pool:
            futures = [pool.submit(_run_one, s, str(paths[s.name])) for s in todo]
            for fut in as_completed(futures):
                name, seconds = fut.result()
                done += 1
                log(f"  [{done}/{len(todo)}] {name} ({seconds:.1f} s)")
    ran = {s.name for s in todo}
    return sorted(s.name for s in runs if s.name not in ran)


def load_runs(runs: list[RunSpec], data_dir: Path) -> dict:
    """Every run's result from ``data_dir``, and its compute time.

    Args:
        runs: the run specs of the plan.
        data_dir: where :func:`execute` wrote them.

    Returns:
        A dict of ``results`` (``{name: Result}``) and ``timings`` (each run's compute
        time [s], from its file: a reused run keeps the time it took).
    """
    results: dict[str, Result] = {s.name: load(data_dir / f"{s.name}.nc") for s in runs}
    runs_s = {name: float(res.diagnostics.get("wall_time_s", float("nan")))
              for name, res in results.items()}
    return {"results": results, "timings": runs_s}
