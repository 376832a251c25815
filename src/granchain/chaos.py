"""The chaos behind the front: the largest Lyapunov exponent of the disordered region.

Two trajectories a small distance apart are advanced side by side with the events
integrator (every contact switch located, so that the separation is the dynamics' own,
not the truncation's at the kinks), and the perturbed one is brought back to the initial
distance after every ``interval`` (Benettin's method). The distance is
||(du, dv / omega)||, omega = sqrt(k/m), over every bead [m]; the exponent is the mean
of ln(d / d0) / interval, in units of omega.

Its uncertainty has two parts, reported apart:

- ``stat``: the spread of the exponent over blocks of consecutive intervals (the block
  means' standard error; blocks, not intervals, because successive stretches are
  correlated);
- ``sys``: what the method's choices move, the largest change of the exponent when the
  initial distance is 100 times larger or the interval twice as long.

The disordered region changes as the front moves on, so the exponent is that of a
stated window of time, and the estimate of each half of the window is reported too.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .config import Chain, Run
from .integrate import Simulation


@dataclass(frozen=True)
class LyapunovEstimate:
    """The largest Lyapunov exponent [omega] over [t_start, t_end] [s]."""

    exponent: float  # [omega]
    stat: float  # [omega], block standard error
    sys: float  # [omega], the method's choices (distance, interval)
    first_half: float  # [omega]
    second_half: float  # [omega]
    t_start: float  # [s]
    t_end: float  # [s]
    interval: float  # [s]
    separation: float  # initial distance / delta0
    omega: float  # sqrt(k/m) [rad/s]
    blocks: int  # of the statistical part
    transient: int  # intervals left out at the start (the perturbation aligning)
    stretches: tuple[float, ...]  # ln(d / d0) of every interval, the transient's too

    def as_dict(self) -> dict:
        """The estimate as plain data (summary.json)."""
        out = asdict(self)
        out["stretches"] = list(self.stretches)
        return out

    def predictability_time(self, relative_error: float = 2.0**-52,
                            amplitude: float = 1.0) -> float:
        """How long an error takes to grow to a given size at this exponent.

        Args:
            relative_error: the initial error, in units of delta0 (default float64's
                rounding).
            amplitude: the size it grows to, in units of delta0.

        Returns:
            ln(amplitude / relative_error) / (exponent omega) [s].
        """
        return math.log(amplitude / relative_error) / (self.exponent * self.omega)


def _state_at(chain: Chain, u0, v0, duration: float, dt: float):
    run = Run(t_end=duration, dt=dt, integrator="events", sample_every=duration,
              snapshots=[duration], event_log=0, window_tolerance=0.0)
    sim = Simulation(chain, run, initial=(u0, v0))
    sim.advance(signals=())
    data = sim.result().data
    return data.u.values[-1].copy(), data.v.values[-1].copy()


def _stretches(chain: Chain, u, v, t_start, t_end, interval, separation, dt, seed):
    omega = math.sqrt(chain.stiffness / chain.mass)
    rng = np.random.default_rng(seed)
    moving = np.flatnonzero((u != 0.0) | (v != 0.0))
    moving = moving[moving >= (1 if chain.left_end != "free" else 0)]
    du = np.zeros(chain.n)
    dv = np.zeros(chain.n)
    du[moving] = rng.standard_normal(moving.size)
    dv[moving] = rng.standard_normal(moving.size) * omega
    d0 = separation * chain.delta0
    norm = math.sqrt(float((du**2).sum() + ((dv / omega) ** 2).sum()))
    du, dv = du * d0 / norm, dv * d0 / norm
    out = []
    steps = int(round((t_end - t_start) / interval))
    for _ in range(steps):
        u_next, v_next = _state_at(chain, u, v, interval, dt)
        up, vp = _state_at(chain, u + du, v + dv, interval, dt)
        du, dv = up - u_next, vp - v_next
        d = math.sqrt(float((du**2).sum() + ((dv / omega) ** 2).sum()))
        out.append(math.log(d / d0))
        du, dv = du * d0 / d, dv * d0 / d
        u, v = u_next, v_next
    return np.array(out)


def lyapunov_exponent(chain: Chain | None = None, *, t_start: float = 4e-3,
                      t_end: float = 1.4e-2, interval: float = 2e-4,
                      separation: float = 1e-9, dt: float = 1e-6, blocks: int = 5,
                      transient: int = 2, seed: int = 0) -> LyapunovEstimate:
    """The largest Lyapunov exponent of a chain, from two nearby trajectories.

    Both are run with the events integrator and renormalised to their initial distance
    every ``interval``; the first ``transient`` intervals (a random perturbation turning
    towards the most unstable direction) are left out of the mean. See the module for
    the uncertainty's parts.

    Args:
        chain: the chain (None: the paper's).
        t_start: when the perturbation is made [s].
        t_end: when the measurement ends [s].
        interval: the time between two renormalisations [s].
        separation: the trajectories' distance after each renormalisation, in units
            of delta0.
        dt: the events integrator's step [s].
        blocks: the number of blocks whose means give the statistical part.
        transient: the intervals left out at the start.
        seed: the seed of the random perturbation's direction.

    Returns:
        A :class:`LyapunovEstimate`: the exponent in units of omega = sqrt(k/m), with
        its statistical and systematic parts.
    """
    chain = Chain() if chain is None else chain
    if chain.contact.law != "bilinear":
        raise ValueError("lyapunov_exponent needs the events integrator's bilinear law")
    omega = math.sqrt(chain.stiffness / chain.mass)
    run = Run(t_end=t_start, dt=dt, integrator="events", sample_every=t_start,
              snapshots=[t_start], event_log=0)
    start = Simulation(chain, run)
    start.advance(signals=())
    data = start.result().data
    u, v = data.u.values[-1].copy(), data.v.values[-1].copy()

    def exponent(stretches, interval, skip=transient):
        return float(np.mean(stretches[skip:]) / (interval * omega))

    everything = _stretches(chain, u, v, t_start, t_end, interval, separation, dt, seed)
    main = everything[transient:]
    lam = exponent(main, interval, 0)
    block_means = [exponent(b, interval, 0) for b in np.array_split(main, blocks)]
    stat = float(np.std(block_means, ddof=1) / math.sqrt(blocks))
    wider = exponent(_stretches(chain, u, v, t_start, t_end, interval, 100 * separation, dt,
                                seed + 1), interval)
    longer = exponent(_stretches(chain, u, v, t_start, t_end, 2 * interval, separation, dt,
                                 seed + 2), 2 * interval, max(1, transient // 2))
    half = len(main) // 2
    return LyapunovEstimate(
        exponent=lam, stat=stat, sys=max(abs(wider - lam), abs(longer - lam)),
        first_half=exponent(main[:half], interval, 0),
        second_half=exponent(main[half:], interval, 0), t_start=t_start, t_end=t_end,
        interval=interval, separation=separation, omega=omega, blocks=blocks,
        transient=transient, stretches=tuple(float(s) for s in everything))
