"""``granchain reproduce``: rerun the whole paper and write every figure and number."""

from __future__ import annotations

import json
import time
from datetime import UTC, datetime
from pathlib import Path

from .._version import __version__
from .plan import Plan, paper_plan, quick_plan

#: the file that marks a directory as a reproduction's own (its files may be replaced)
MARKER = ".granchain-reproduce"


def claim_directory(out: Path, force: bool = False) -> None:
    """Refuse (ConfigError) an existing, non-empty directory that holds no reproduction,
    unless ``force``; then mark ``out`` as a reproduction's.

    Args:
        out: the reproduction's folder.
        force: whether the user said ``--force``.
    """
    from ..errors import ConfigError

    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out '{out}' exists and is not a directory")
    if out.is_dir() and any(out.iterdir()) and not (out / MARKER).exists() and not force:
        raise ConfigError(f"'{out}' is not empty and holds no granchain reproduction; its "
                          "files could be overwritten: choose another --out or pass --force")
    out.mkdir(parents=True, exist_ok=True)
    (out / MARKER).write_text("granchain reproduce writes here\n")


def reproduce(out: str | Path, quick: bool = False, workers: int = 2, log=print,
              force: bool = False) -> dict:
    """Run every simulation of the paper (or its quick version), analyse, plot, report.

    Writes ``out/report.html``, ``out/summary.json``, ``out/figures/*.png|pdf`` and
    ``out/data/*.nc`` (the result behind every figure). Runs already in ``out/data``
    with the same configuration and kernels are reused, so an interrupted reproduction
    resumes.

    Args:
        out: the output directory (refused if it exists, is not empty and holds no
            reproduction, unless ``force``).
        quick: the same study on a shorter chain for a shorter time (``--quick``).
        workers: processes running the simulations side by side.
        log: where progress lines go (``print``; a function of one string).
        force: write into such a directory anyway, replacing files in its data folder
            that are no granchain results, and the robustness sweep's store.

    Returns:
        The summary (what ``summary.json`` holds).
    """
    from .. import figures
    from .._pool import check_workers
    from ..figures.common import save, style
    from ..files import atomic_write
    from . import report, summary
    from .execute import execute

    check_workers(workers)
    out = Path(out)
    claim_directory(out, force)
    t0 = time.perf_counter()
    plan: Plan = quick_plan() if quick else paper_plan()
    log(f"granchain reproduce: {len(plan.runs)} simulations "
        f"({'quick' if quick else 'full size'}) into {out}/")
    reused = execute(plan.runs, out / "data", workers=workers, log=log, force=force)
    ran, robustness, lyapunov = _after_the_runs(plan, out, workers, force, log)
    t_sim = time.perf_counter() - t0
    log("analysis")
    s, notes = summary.compute(plan, ran["results"], robustness, lyapunov)
    s["version"] = __version__
    s["created"] = datetime.now(UTC).isoformat(timespec="seconds")
    s["notes"] = notes
    log("figures")
    made = []
    for module in figures.FIGURES:
        with style():
            fig = module.make(ran["results"], s, plan)
        png, _pdf = save(fig, out / "figures", module.NAME)
        made.append((module.NAME, module.CAPTION, png))
        log(f"  {module.NAME}")
    total = time.perf_counter() - t0
    timing = {"total_s": total, "simulations_s": t_sim, "analysis_s": total - t_sim,
              "workers": workers, "runs_s": ran["timings"], "reused": reused}
    s["timing"] = timing
    text = json.dumps(s, indent=1, default=float)
    atomic_write(out / "summary.json", lambda tmp: Path(tmp).write_text(text))
    report.write(out, s, notes, made, timing)
    log(f"wrote {out / 'report.html'} and {out / 'summary.json'} ({total:.1f} s)")
    return s


def _after_the_runs(plan: Plan, out: Path, workers: int, force: bool, log):
    """The runs read back, the robustness sweep and the Lyapunov estimate.

    With two workers or more, the Lyapunov estimate runs in a process of its own while
    this one reads the runs and the sweep starts (the sweep's longest point leaves a
    worker idle anyway); with one, after the sweep, in this process.

    Returns:
        (:func:`~granchain.reproduce.execute.load_runs`'s dict, the sweep's dataset,
        the :class:`~granchain.chaos.LyapunovEstimate` or None).
    """
    from .._pool import process_pool
    from .execute import load_runs

    lyapunov_file = out / "data" / "lyapunov.json"
    with process_pool(1) as beside:
        lyapunov = None
        if plan.event_dts and workers > 1:
            log("Lyapunov exponent behind the front (events integrator), beside the sweep")
            lyapunov = beside.submit(lyapunov_of, plan, lyapunov_file)
        ran = load_runs(plan.runs, out / "data")
        robustness = _robustness(plan, out, workers, force, log)
        if lyapunov is not None:
            lyapunov = lyapunov.result()
        elif plan.event_dts:
            log("Lyapunov exponent behind the front (events integrator)")
            lyapunov = lyapunov_of(plan, lyapunov_file)
    return ran, robustness, lyapunov


def _robustness(plan: Plan, out: Path, workers: int, force: bool, log):
    """The robustness sweep (:func:`~granchain.reproduce.plan.robustness_sweep`), run on
    Dask into ``out/data/robustness.zarr`` (resumed there when it is this plan's), and
    opened."""
    from ..errors import ConfigError
    from ..sweep import open_sweep, run_sweep
    from .plan import robustness_sweep

    log("robustness sweep (Dask)")
    store = out / "data" / "robustness.zarr"
    spec = robustness_sweep(plan)
    earlier = _earlier_store(store, spec)
    replace = force or earlier is not None
    if earlier is not None and not force:
        log(f"  the robustness sweep in this folder is {earlier}: run again")
    try:
        run_sweep(spec, store, workers=workers, resume=store.exists() and not replace,
                  force=replace, progress=False, log=lambda m: log(f"  {m}"))
    except ConfigError:  # a store of another sweep or of an older granchain
        if not force:
            raise
        run_sweep(spec, store, workers=workers, force=True, progress=False,
                  log=lambda m: log(f"  {m}"))
    return open_sweep(store)


def lyapunov_of(plan: Plan, path: Path):
    """The main chain's Lyapunov exponent (:func:`granchain.chaos.lyapunov_exponent`),
    from ``path`` when it holds this very computation (same parameters and kernels),
    else computed and written there.

    Args:
        plan: the :class:`~granchain.reproduce.plan.Plan`.
        path: the file that keeps the estimate (JSON).

    Returns:
        The :class:`granchain.chaos.LyapunovEstimate`.
    """
    from .._kernels import KERNEL_DIGEST
    from ..chaos import LyapunovEstimate, lyapunov_exponent
    from ..config import Chain
    from ..files import atomic_write

    key = {"n": plan.n, "t_start": plan.lyapunov_start, "t_end": plan.t_end,
           "interval": plan.lyapunov_interval, "kernel_digest": KERNEL_DIGEST}
    try:
        stored = json.loads(path.read_text())
        if stored.get("key") == key:
            fields = {name: (int(value) if name in ("blocks", "transient") else float(value))
                      for name, value in stored["estimate"].items() if name != "stretches"}
            fields["stretches"] = tuple(float(x) for x in stored["estimate"]["stretches"])
            return LyapunovEstimate(**fields)
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        pass  # absent, or not this computation: computed again
    estimate = lyapunov_exponent(Chain(n=plan.n), t_start=plan.lyapunov_start,
                                 t_end=plan.t_end, interval=plan.lyapunov_interval)
    text = json.dumps({"key": key, "estimate": estimate.as_dict()})
    atomic_write(path, lambda tmp: Path(tmp).write_text(text))
    return estimate


def _earlier_store(store: Path, spec) -> str | None:
    """What replaceable sweep ``store`` is, or None: a granchain sweep store that
    reproduce made in its own folder for an earlier plan (other points) or with an
    older granchain (an older store format, whose values are not reused)."""
    import json

    from ..sweep import STORE_FORMAT

    if not store.is_dir():
        return None
    try:
        import zarr

        attrs = dict(zarr.open_group(str(store), mode="r").attrs)
    except Exception:
        return None
    if "points_json" not in attrs:
        return None  # not a granchain sweep store
    fmt = attrs.get("store_format")
    if isinstance(fmt, int) and fmt < STORE_FORMAT:
        return f"an older granchain's (store format {fmt})"
    if fmt == STORE_FORMAT and attrs["points_json"] != json.dumps(spec.points):
        return "an earlier plan's"
    return None
