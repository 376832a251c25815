"""The driver: :func:`simulate` owns the loop; integrators only step.

The compiled segment runner (:func:`granchain._kernels.steppers.run_segment`) advances
the chain from one Python-side event to the next (a snapshot, a contact-map time, a
progress update); samples of the energy and the front are taken inside it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np

from . import reference
from ._kernels import steppers
from ._kernels.observe import FIELDS, N_FIELDS
from ._version import __version__
from .config import Chain, Run, check_compatible
from .errors import ConfigError
from .result import Result, build_dataset

#: Time a compiled segment runs between two returns to Python (progress, Ctrl-C) [s].
SEGMENT_WALL_TIME = 0.25


def _spectral_radius(matrix_fn, w):
    return max(abs(np.linalg.eigvals(matrix_fn(w))))


def _stability_by_bisection(matrix_fn, hi):
    """Largest omega*dt <= hi whose amplification matrix has spectral radius <= 1."""
    lo = 1e-3
    tol = 1e-12
    if _spectral_radius(matrix_fn, hi) <= 1 + tol:
        return hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if _spectral_radius(matrix_fn, mid) <= 1 + tol:
            lo = mid
        else:
            hi = mid
    return lo


def _gear5_amplification(w):
    # x'' = -w^2 x in scaled derivatives: r <- (I + c g^T) P r
    g = np.zeros(6)
    g[0] = -0.5 * w * w
    g[2] = -1.0
    return (np.eye(6) + np.outer(steppers.GEAR5_CORRECTOR, g)) @ reference.PASCAL


@cache
def gear5_stability() -> float:
    return _stability_by_bisection(_gear5_amplification, 2.0)


@dataclass(frozen=True)
class IntegratorSpec:
    """What the driver needs to know about an integrator besides its compiled step."""

    name: str
    kernel: type  # the NamedTuple that selects the compiled step
    order: int  # global order of accuracy on smooth problems
    description: str

    @property
    def stability(self) -> float:
        """Largest stable omega*dt on a harmonic oscillator."""
        if self.name == "verlet":
            return 2.0
        if self.name == "rk4":
            return 2.0 * math.sqrt(2.0)
        return gear5_stability()

    def velocity_scale(self, dt: float) -> float:
        """Factor turning state row 1 into velocities [m/s]."""
        return 1.0 / dt if self.name == "gear5" else 1.0

    def initial_state(self, chain: Chain, u0, v0, inv_mass, lo, dt):
        """State rows at t = 0 from displacements u0 [m] and velocities v0 [m/s]."""
        law = chain.contact
        a0 = reference.accelerations(law, u0, inv_mass, lo)
        if self.name == "verlet":
            return np.array([u0, v0, a0])
        if self.name == "rk4":
            return np.array([u0, v0])
        # Gear: the higher derivatives follow from the equations of motion, with the
        # contact stiffnesses of the branch each contact is in (or entering, at delta=0).
        # For a piecewise-linear force: u''' = J v, u'''' = J u'', u''''' = J u'''.
        delta = u0[:-1] - u0[1:]
        k = law.stiffness_at(delta, v0[:-1] - v0[1:], a0[:-1] - a0[1:])

        def jmul(x):
            x = x.copy()
            x[:lo] = 0.0
            f = k * (x[:-1] - x[1:])
            out = (np.concatenate(([0.0], f)) - np.concatenate((f, [0.0]))) * inv_mass
            out[:lo] = 0.0
            return out

        d3 = jmul(v0)
        d4 = jmul(a0)
        d5 = jmul(d3)
        derivs = [u0, v0, a0, d3, d4, d5]
        return np.array([dt**q / math.factorial(q) * d for q, d in enumerate(derivs)])


INTEGRATORS: dict[str, IntegratorSpec] = {
    "verlet": IntegratorSpec("verlet", steppers.Verlet, 2, "velocity Verlet (symplectic)"),
    "rk4": IntegratorSpec("rk4", steppers.RK4, 4, "classical 4th-order Runge-Kutta"),
    "gear5": IntegratorSpec("gear5", steppers.Gear5, 5,
                            "Gear 5th-order predictor-corrector (6 scaled derivatives)"),
}


def _steps_of(times, dt):
    return [int(round(t / dt)) for t in times]


def simulate(chain: Chain | None = None, *, initial: tuple[Any, Any] | None = None,
             progress: bool = False, **run_parameters) -> Result:
    """Simulate a chain and return its :class:`~granchain.Result`.

    Args:
        chain: the :class:`~granchain.Chain` (default: the paper's chain).
        initial: optional (u0 [m], v0 [m/s]) arrays of shape [n] replacing the default
            initial state (u0 = [delta0, 0, ...], v0 = 0). A held bead 0 keeps u0[0].
        progress: show a progress bar (steps, simulated time, time left).
        **run_parameters: the fields of :class:`~granchain.config.Run`: ``t_end`` [s],
            ``dt`` [s], ``integrator`` ("verlet", "rk4", "gear5"), ``snapshots`` [s],
            ``sample_every`` [s], ``record_contacts``, ``contacts_every`` [s],
            ``contacts_first``, ``front_threshold``, ``leading_threshold``, ``window``,
            ``flush_subnormals``, ``max_energy_error``.

    Example:
        >>> import granchain as gc
        >>> res = gc.simulate(gc.Chain(n=50), t_end=1e-4, dt=1e-8, snapshots=[1e-4])
        >>> res.status
        'completed'
    """
    chain = Chain() if chain is None else chain
    run = Run(**run_parameters)
    check_compatible(chain, run)
    return run_simulation(chain, run, initial=initial, progress=progress)


def run_simulation(chain: Chain, run: Run, *, initial=None, progress: bool = False) -> Result:
    """:func:`simulate` for an already validated (chain, run) pair."""
    wall_start = time.perf_counter()
    spec = INTEGRATORS[run.integrator]
    n, dt = chain.n, run.dt
    lo = 1 if chain.left_end == "held" else 0
    mass = np.full(n, chain.mass)
    inv_mass = 1.0 / mass
    if initial is None:
        u0 = np.zeros(n)
        u0[0] = chain.delta0
        v0 = np.zeros(n)
    else:
        u0, v0 = (np.array(x, dtype=np.float64) for x in initial)
        if u0.shape != (n,) or v0.shape != (n,):
            raise ConfigError(f"invalid initial state: arrays of shape ({n},) expected, "
                              f"got {u0.shape} and {v0.shape}")
        if lo == 1:
            v0[0] = 0.0
    y = np.ascontiguousarray(spec.initial_state(chain, u0, v0, inv_mass, lo, dt))
    work = np.zeros((steppers.WORK_ROWS[spec.kernel], n))
    work[:, :lo] = y[0, :lo]  # stage positions of a held bead are its position
    integ = spec.kernel(float(dt))
    law = chain.contact.kernel_law()
    v_scale = spec.velocity_scale(dt)
    segment = steppers.run_segment

    n_total = run.n_steps
    stride = int(round(run.sample_every / dt))
    samples = np.zeros((n_total // stride + 1, N_FIELDS))
    obs = np.array([0.0, run.front_threshold, run.leading_threshold, run.max_energy_error])
    moving = np.nonzero(np.any(y != 0.0, axis=0))[0]
    active = int(max(moving[-1] + 1 if moving.size else 0, lo))  # one past the last nonzero

    # compile (or load from cache) before the clock for the run starts
    t_compile = time.perf_counter()
    steppers.observe_now(law, y, mass, lo, active, v_scale, obs, samples[0],
                         run.flush_subnormals)
    obs[0] = samples[0, 1]  # E(0)
    steppers.observe_now(law, y, mass, lo, active, v_scale, obs, samples[0],
                         run.flush_subnormals)
    segment(integ, law, y, work, inv_mass, mass, lo, run.window, active, 0, 0,
                         stride, samples, 1, v_scale, obs, run.flush_subnormals)
    compile_s = time.perf_counter() - t_compile

    snap_steps = sorted(set(_steps_of(run.snapshot_times, dt)))
    contact_stride = int(round(run.contacts_every / dt))
    contact_steps = (list(range(contact_stride, n_total + 1, contact_stride))
                     if run.record_contacts else [])
    n_contacts = min(run.contacts_first, n - 1)
    events = sorted(set(snap_steps) | set(contact_steps))
    snaps_u, snaps_v, snap_t = [], [], []
    contacts, contact_t = [], []

    def record(step_no):
        if step_no in snap_set:
            snaps_u.append(y[0].copy())
            snaps_v.append(y[1] * v_scale)
            snap_t.append(step_no * dt)
        if step_no in contact_set:
            contacts.append((y[0, :n_contacts] - y[0, 1:n_contacts + 1] > 0).astype(np.int8))
            contact_t.append(step_no * dt)

    snap_set, contact_set = set(snap_steps), set(contact_steps)
    record(0)

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n_total, unit="step", unit_scale=True, dynamic_ncols=True,
                   desc=f"{spec.name} N={n}", leave=True)

    step_no, n_samples, status = 0, 1, 0
    bead_steps = 0
    chunk = 1000
    ev = 0
    state = "completed"
    message = "completed"
    t_run = time.perf_counter()
    try:
        while step_no < n_total:
            while ev < len(events) and events[ev] <= step_no:
                ev += 1
            target = min(n_total, events[ev] if ev < len(events) else n_total, step_no + chunk)
            t0 = time.perf_counter()
            before = active
            step_no_new, active, n_samples, status = segment(
                integ, law, y, work, inv_mass, mass, lo, run.window, active, step_no,
                target - step_no, stride, samples, n_samples, v_scale, obs,
                run.flush_subnormals)
            elapsed = time.perf_counter() - t0
            bead_steps += (step_no_new - step_no) * (min(n, (before + active) // 2 + 2)
                                                     if run.window else n)
            if elapsed > 0:
                rate = (step_no_new - step_no) / elapsed
                chunk = int(min(max(rate * SEGMENT_WALL_TIME, 100), 10_000_000))
            if bar is not None:
                bar.update(step_no_new - step_no)
                bar.set_postfix_str(f"t={step_no_new * dt:.4g} s", refresh=False)
            step_no = step_no_new
            if status != 0:
                state = "failed"
                message = _fault_message(status, samples[n_samples - 1], step_no, y, run)
                break
            record(step_no)
    except KeyboardInterrupt:
        state = "interrupted"
        message = f"interrupted by the user at step {step_no} (t = {step_no * dt:.6g} s)"
    finally:
        if bar is not None:
            bar.close()
    run_s = time.perf_counter() - t_run

    diagnostics = {
        "steps": step_no,
        "compile_s": compile_s,
        "run_s": run_s,
        "wall_time_s": time.perf_counter() - wall_start,
        "bead_steps": int(bead_steps) if run.window else n * step_no,
        "dt_stability_limit": min(2.0, spec.stability) / chain.omega_max,
        "granchain_version": __version__,
    }
    snaps = (np.array(snap_t), np.array(snaps_u).reshape(-1, n),
             np.array(snaps_v).reshape(-1, n))
    contact_map = None
    if run.record_contacts:
        contact_map = (np.array(contact_t),
                       np.array(contacts, dtype=np.int8).reshape(-1, n_contacts))
    data = build_dataset(chain, run, samples[:n_samples], FIELDS, snaps=snaps,
                         contacts=contact_map, status=state, message=message,
                         diagnostics=diagnostics)
    return Result(data)


def _fault_message(status, row, step_no, y, run) -> str:
    t = step_no * run.dt
    bad = np.nonzero(~np.isfinite(y).all(axis=0))[0]
    where = f", first at bead {bad[0]}" if bad.size else ""
    if status == 1:
        return (f"non-finite state at t = {t:.6g} s (step {step_no}){where}: the run is "
                f"unstable; try a smaller dt (now {run.dt:g} s)")
    return (f"relative energy error {row[2]:.3g} exceeds max_energy_error = "
            f"{run.max_energy_error:g} at t = {t:.6g} s (step {step_no}); try a smaller dt "
            f"(now {run.dt:g} s) or another integrator")
