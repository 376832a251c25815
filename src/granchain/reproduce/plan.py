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
    #: the events integrator's steps [s]: peaks counted between the two finest (a decade);
    #: the energy error's order over the four coarsest (the finest is at rounding)
    event_dts: tuple = (5e-6, 4e-6, 2e-6, 1e-6, 1e-7)
    #: the Lyapunov exponent's window start and renormalisation interval [s]
    lyapunov_start: float = 4e-3
    lyapunov_interval: float = 2e-4
    runs: list[RunSpec] = field(default_factory=list)

    def by_name(self) -> dict[str, RunSpec]:
        return {r.name: r for r in self.runs}


def _name_k(k: float) -> str:
    return f"k{k:.0e}".replace("+0", "").replace("+", "")


def build(quick: bool) -> Plan:
    """The plan of the reproduction.

    Args:
        quick: the reduced size of ``reproduce --quick`` (N = 400, a fifth of the times).

    Returns:
        The :class:`Plan`, with every run, the figures' times and the fit windows.
    """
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
        peak_dts=(2e-8, 1e-8) if quick else (2e-8, 1e-8, 5e-9, 1e-9),
        study_dts=(4e-7, 1e-7, 1e-8) if quick else (4e-7, 2e-7, 1e-7, 1e-8, 1e-9),
        study_t_end=2e-4 if quick else 1e-3,
        contacts_until=2.5e-3 * scale,
        first_beads_until=9e-5,
        lyapunov_start=(1.2e-3 if quick else 4e-3),
        lyapunov_interval=(1e-4 if quick else 2e-4),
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
    events_snaps = sorted({round(float(t), 12) for t in p.peak_times + (t_end,)})
    for edt in p.event_dts:
        runs.append(RunSpec(events_run_name(edt), chain,
                            dict(t_end=t_end, dt=edt, integrator="events",
                                 snapshots=events_snaps, sample_every=2e-5),
                            "secondary peaks with every contact switch located"))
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
    """dt, t_end and sample_every scaled by sqrt(1e7 / k) (see the module docstring).

    Args:
        k: the stiffness [N/m].
        t_end: the run's end at k = 1e7 N/m [s].
        dt: its time step [s].

    Returns:
        {"t_end", "dt", "sample_every"} [s] at k.
    """
    f = math.sqrt(PAPER_K / k)
    return {"t_end": t_end * f, "dt": dt * f, "sample_every": 1e-7 * f}


#: the bead spacing 2R of the paper's chain [m]
SPACING = 1e-2


def nice_dt(limit: float, t_end: float) -> float:
    """The largest dt <= ``limit`` of the form {1, 2, 2.5, 5} x 10^k [s] that divides
    ``t_end`` into a whole number of steps.

    Args:
        limit: the largest time step allowed [s].
        t_end: the run's end [s].
    """
    candidates = [m * 10.0 ** e for e in range(-13, -5) for m in (1.0, 2.0, 2.5, 5.0)]
    for dt in sorted(candidates, reverse=True):
        steps = t_end / dt
        if dt <= limit * (1 + 1e-12) and abs(steps - round(steps)) < 1e-6 * steps:
            return float(f"{dt:.3g}")
    raise ValueError(f"no dt below {limit:g} s divides {t_end:g} s")


def fixed_time_point(plan: Plan, k: float) -> dict:
    """A run at stiffness ``k`` over the paper's times in seconds (t_end = plan.t_end):
    the fit window [t_end / 14, t_end] then spans omega t from sqrt(k/m) t_end / 14 to
    sqrt(k/m) t_end, ten times farther at 100 times k. dt keeps at least the paper's
    steps per period (1e-8 s sqrt(1e7/k), rounded down to a divisor of t_end); the
    chain holds the front with a margin.

    Args:
        plan: the :class:`Plan`.
        k: the stiffness [N/m].

    Returns:
        The point's overrides, ``{dotted key: value}``.
    """
    speed = 1002.59 * math.sqrt(k / PAPER_K)  # c_s = 2R sqrt(k/m) of the paper's beads
    n = max(plan.n, int(math.ceil(1.07 * speed * plan.t_end / SPACING)) + 50)
    dt = nice_dt(plan.dt * math.sqrt(PAPER_K / k), plan.t_end)
    return {"chain.stiffness": k, "chain.n": n, "run.t_end": plan.t_end, "run.dt": dt,
            "run.sample_every": max(1e-7, dt)}


#: delta0 of the invariance check [m] (the paper's 0.5 mm in every other run)
INVARIANCE_DELTA0 = 3e-4


def robustness_sweep(plan: Plan):
    """The k sweep at fixed times in seconds (:func:`fixed_time_point`), and one run at
    another delta0 that checks the model's scale invariance.

    Args:
        plan: the :class:`Plan`.

    Returns:
        The :class:`~granchain.sweep.SweepSpec`.
    """
    from ..sweep import SweepSpec

    base = {"chain": {"n": plan.n, "delta0": 5e-4},
            "run": {"integrator": "gear5", "snapshots": []}}
    points = [dict(fixed_time_point(plan, k), **{"chain.delta0": 5e-4})
              for k in plan.stiffnesses]
    points.append(dict(fixed_time_point(plan, PAPER_K), **{"chain.delta0": INVARIANCE_DELTA0}))
    swept = list(dict.fromkeys(key for point in points for key in point))
    return SweepSpec(base, points, (), 2, "generated by granchain reproduce", swept)


def paper_plan() -> Plan:
    return build(quick=False)


def quick_plan() -> Plan:
    return build(quick=True)


def events_run_name(dt: float) -> str:
    """The name of the events integrator's run at a time step.

    Args:
        dt: its time step [s].
    """
    return f"events_dt{dt:g}"


def peaks_run_name(plan: Plan, dt: float) -> str:
    """The name of the fixed-step run that counts the secondary peaks at a time step
    (the main run at the plan's own dt).

    Args:
        plan: the :class:`Plan`.
        dt: the time step [s].
    """
    return "main" if dt == plan.dt else f"peaks_dt{dt:g}"
