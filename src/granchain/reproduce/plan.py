"""What ``granchain reproduce`` runs: every simulation behind the paper's figures.

A :class:`Plan` lists the runs (name -> chain and run parameters) and the times the
analysis uses. ``paper_plan()`` is the paper at full size; ``quick_plan()`` the same
study on a shorter chain for a shorter time (every time scaled by the same factor).

Runs at other stiffnesses use dt and t_end scaled by sqrt(1e7 / k): the chain then
makes the same number of steps per oscillation period 2 pi sqrt(m/k) as the paper's,
for as many periods, so every k is resolved alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

PAPER_K = 1e7


@dataclass(frozen=True)
class RunSpec:
    name: str
    chain: dict
    run: dict
    purpose: str


@dataclass
class Plan:
    quick: bool
    n: int
    t_end: float  # [s], the paper's 1.4e-2 s scaled
    scale: float  # t_end / 1.4e-2
    dt: float
    fig1_times: tuple
    collapse_times: tuple
    peak_times: tuple  # successive snapshots for the peak speeds
    traction_ratios: tuple
    fig3_time: float
    stiffnesses: tuple
    overlaps: tuple
    peak_dts: tuple  # the agreed-peak count is measured between dt and dt/2
    study_dts: tuple
    study_t_end: float
    contacts_until: float
    first_beads_until: float
    width_thresholds: tuple = (1e-1, 1e-2, 1e-3, 1e-4)
    runs: list[RunSpec] = field(default_factory=list)

    def by_name(self) -> dict[str, RunSpec]:
        return {r.name: r for r in self.runs}


def _name_k(k: float) -> str:
    return f"k{k:.0e}".replace("+0", "").replace("+", "")


def build(quick: bool) -> Plan:
    scale = 0.2 if quick else 1.0
    n = 400 if quick else 1500
    t_end = 1.4e-2 * scale
    dt = 1e-8
    p = Plan(
        quick=quick, n=n, t_end=t_end, scale=scale, dt=dt,
        fig1_times=tuple(t * scale for t in (6e-3, 1e-2, 1.4e-2)),
        collapse_times=tuple(t * scale for t in (3e-3, 6e-3, 9e-3, 1.2e-2)),
        peak_times=tuple(t * scale for t in np.linspace(1.0e-2, 1.4e-2, 9)),
        traction_ratios=(1.0, 0.3, 0.0) if quick else (1.0, 0.5, 0.25, 0.1, 0.0),
        fig3_time=1e-2 * scale,
        stiffnesses=(1e6, 1e7, 1e8),
        overlaps=(5e-4,) if quick else (3e-4, 5e-4, 7e-4),
        peak_dts=(2e-8, 1e-8) if quick else (2e-8, 1e-8, 5e-9),
        study_dts=(4e-7, 1e-7, 1e-8) if quick else (4e-7, 2e-7, 1e-7, 1e-8, 1e-9),
        study_t_end=2e-4 if quick else 1e-3,
        contacts_until=2.5e-3 * scale,
        first_beads_until=9e-5,
    )
    # width-threshold study: log-spaced snapshots over the fit window
    width_times = tuple(float(t) for t in np.geomspace(t_end / 14, t_end, 30))
    first_beads = tuple(round(i * 1e-6, 12) for i in range(0, 91))
    main_snaps = sorted({round(t, 12) for t in (p.fig1_times + p.collapse_times + p.peak_times
                                                + (p.fig3_time,) + width_times + first_beads)})
    base_run = dict(t_end=t_end, dt=dt, integrator="gear5", snapshots=[t_end])
    chain = dict(n=n)
    runs = [RunSpec("main", chain, dict(base_run, snapshots=main_snaps, record_contacts=True,
                                        contacts_every=1e-5, contacts_first=100),
                    "Figs. 1, 2, 4-8: the paper's chain")]
    for integ in ("verlet", "rk4"):
        runs.append(RunSpec(f"main_{integ}", chain, dict(base_run, integrator=integ),
                            "integrator comparison at dt = 1e-8 s; peaks by a second method"))
    for r in p.traction_ratios:
        if r == 0.0:
            continue  # the main run
        runs.append(RunSpec(f"traction_r{r:g}", dict(chain, traction_ratio=r),
                            dict(base_run, t_end=p.fig3_time, snapshots=[p.fig3_time]),
                            "Fig. 3: from the harmonic to the no-tension chain"))
    for k in p.stiffnesses:
        if k == PAPER_K:
            continue  # the main run
        runs.append(RunSpec(f"{_name_k(k)}_d0.5mm", dict(chain, stiffness=k, delta0=5e-4),
                            dict(base_run, **scaled_times(k, t_end, dt), snapshots=[]),
                            "sound speed at another stiffness"))
    for pdt in p.peak_dts:
        for d in (pdt, pdt / 2):
            if d == dt or any(r.name == f"peaks_dt{d:g}" for r in runs):
                continue
            runs.append(RunSpec(f"peaks_dt{d:g}", chain, dict(base_run, dt=d),
                                "secondary peaks resolved against dt"))
    for r in (0.0, 1.0):
        for integ in ("verlet", "rk4", "gear5"):
            for sdt in p.study_dts:
                runs.append(RunSpec(f"study_{integ}_r{r:g}_dt{sdt:g}",
                                    dict(chain, traction_ratio=r),
                                    dict(t_end=p.study_t_end, dt=sdt, integrator=integ,
                                         snapshots=[], sample_every=4e-7),
                                    "integrator study: energy error against dt"))
    p.runs = runs
    return p


def scaled_times(k: float, t_end: float, dt: float) -> dict:
    """dt, t_end and sample_every scaled by sqrt(1e7 / k) (see the module docstring)."""
    f = math.sqrt(PAPER_K / k)
    return {"t_end": t_end * f, "dt": dt * f, "sample_every": 1e-7 * f}


def robustness_sweep(plan: Plan):
    """The robustness study (alpha and beta for every k and delta0) as a sweep."""
    from ..sweep import SweepSpec

    base = {"chain": {"n": plan.n}, "run": {"integrator": "gear5", "snapshots": []}}
    points = []
    for k in plan.stiffnesses:
        for d0 in plan.overlaps:
            times = scaled_times(k, plan.t_end, plan.dt)
            points.append({"chain.stiffness": k, "chain.delta0": d0,
                           **{f"run.{key}": value for key, value in times.items()}})
    swept = list(dict.fromkeys(key for point in points for key in point))
    return SweepSpec(base, points, (), 2, "generated by granchain reproduce", swept)


def paper_plan() -> Plan:
    return build(quick=False)


def quick_plan() -> Plan:
    return build(quick=True)


def peaks_run_name(plan: Plan, dt: float) -> str:
    return "main" if dt == plan.dt else f"peaks_dt{dt:g}"
