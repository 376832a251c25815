"""The driver: :func:`simulate` owns the loop; integrators only step.

The compiled segment runner (:func:`granchain._kernels.steppers.run_segment`) advances
the chain from one Python-side event to the next (a snapshot, a contact-map time, a
progress update); samples of the energy and the front are taken inside it.
"""

from __future__ import annotations

import os
import signal
import sys
import time
import uuid
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from . import checkpoint as checkpoint_io
from . import integrators
from ._kernels import KERNEL_DIGEST, steppers
from ._kernels.observe import FIELDS, N_FIELDS
from ._version import __version__
from .config import Chain, Run, check_compatible
from .controllers import CONTROLLERS
from .errors import ConfigError
from .model import ChainModel
from .result import Result, build_dataset

#: Time a compiled segment runs between two returns to Python (progress, Ctrl-C) [s].
SEGMENT_WALL_TIME = 0.25


#: the integrators by name (see :mod:`granchain.integrators`)
INTEGRATORS = integrators.INTEGRATORS
_gear5_amplification = integrators.gear5.amplification  # for tests


def simulate(chain: Chain | None = None, *, initial: tuple[Any, Any] | None = None,
             progress: bool = False, **run_parameters) -> Result:
    """Simulate a chain and return its :class:`~granchain.Result`.

    Args:
        chain: the :class:`~granchain.Chain` (default: the paper's chain).
        initial: optional (u0 [m], v0 [m/s]) arrays of shape [n] replacing the default
            initial state (u0 = [delta0, 0, ...], v0 = 0). A held bead 0 keeps u0[0].
        progress: show a progress bar (steps, simulated time, time left).
        **run_parameters: the fields of :class:`~granchain.config.Run`: ``t_end`` [s],
            ``dt`` [s], ``integrator`` ("verlet", "rk4", "gear5", "events"), ``snapshots`` [s],
            ``sample_every`` [s], ``record_contacts``, ``contacts_every`` [s],
            ``contacts_first``, ``front_threshold``, ``leading_threshold``, ``window``,
            ``window_tolerance``, ``flush_subnormals``, ``max_energy_error``,
            ``event_log`` (see :class:`~granchain.config.Run` for all).

    Example:
        >>> import granchain as gc
        >>> res = gc.simulate(gc.Chain(n=50), t_end=1e-4, dt=1e-8, snapshots=[1e-4])
        >>> res.status
        'completed'
    """
    chain = Chain() if chain is None else chain
    run = Run(**run_parameters)
    model = chain.model(initial)
    check_compatible(chain, run, model)
    return run_simulation(chain, run, initial=initial, progress=progress, model=model)


def rerun(result: Result, *, progress: bool = False, **run_parameters) -> Result:
    """Run again what a result ran: the same configuration gives the same bits.

    Args:
        result: a :class:`Result` (e.g. from :func:`granchain.load`); its chain, run
            parameters, per-bead arrays and a user's initial state are read from it.
        progress: show a progress bar.
        **run_parameters: fields of :class:`~granchain.config.Run` to change (e.g.
            ``dt=5e-9``); none: the same run.

    Returns:
        The new :class:`Result`.
    """
    run = Run(**{**result.run.model_dump(), **run_parameters}) if run_parameters \
        else result.run
    beads = result.beads if result.chain.masses or result.chain.radii else None
    model = result.chain.model(result.initial_state, beads)
    check_compatible(result.chain, run, model)
    return run_simulation(result.chain, run, initial=result.initial_state, progress=progress,
                          beads=beads, model=model)


def run_simulation(chain: Chain, run: Run, *, initial=None, progress: bool = False,
                   checkpoint: str | os.PathLike | None = None,
                   checkpoint_every: float = 60.0, beads=None,
                   model: ChainModel | None = None) -> Result:
    """:func:`simulate` for an already validated (chain, run) pair.

    Args:
        chain: the chain's configuration (:class:`~granchain.config.Chain`).
        run: the run's (:class:`~granchain.config.Run`).
        initial: optional (u0 [m], v0 [m/s]) arrays of n replacing the excitation's
            initial state.
        progress: show a progress bar.
        checkpoint: a file the full state is written to every ``checkpoint_every``
            seconds of wall time and when the run is interrupted (Ctrl-C, SIGTERM); see
            :class:`Simulation` to resume from it.
        checkpoint_every: the wall time between two checkpoints [s].
        beads: the beads (:class:`~granchain.model.Beads`) as a result stored them,
            instead of reading chain.masses and chain.radii again.
        model: the :class:`~granchain.model.ChainModel` already built from these, as
            ``chain.model(initial, beads)`` (None: built here).

    Returns:
        The :class:`Result`; its status says whether the run completed, failed or was
        interrupted.
    """
    sim = Simulation(chain, run, initial=initial, beads=beads, model=model)
    sim.advance(progress=progress, checkpoint=checkpoint, checkpoint_every=checkpoint_every)
    return sim.result()


def estimate_resources(chain: Chain, run: Run) -> dict[str, int]:
    """What a run will need, before it starts.

    Args:
        chain: the chain's configuration.
        run: the run's.

    Returns:
        {"memory": bytes of memory (state, samples, snapshots, contact map), "disk": an
        upper bound on the bytes of its result file (uncompressed)}.
    """
    n, clock = chain.n, CONTROLLERS[INTEGRATORS[run.integrator].controller].for_run(run)
    samples = clock.records(run.sample_every) * N_FIELDS * 8
    snapshots = len(run.snapshot_times) * n * 16
    contacts = 0
    if run.record_contacts:
        contacts = clock.records(run.contacts_every) * min(run.contacts_first, n - 1)
    kernel = INTEGRATORS[run.integrator].kernel
    state = (kernel.STATE_ROWS + kernel.WORK_ROWS + 2) * n * 8
    return {"memory": samples + snapshots + contacts + state + 200_000_000,
            "disk": samples + snapshots + contacts + n * 16 + 100_000}


def available_memory() -> int | None:
    """The memory available to new allocations [bytes] (MemAvailable of /proc/meminfo), None
    where unknown."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def check_resources(chain: Chain, run: Run, out_dir: Path | None = None) -> dict[str, int]:
    """Refuse a run whose estimated memory or disk exceeds what is free.

    Args:
        chain: the chain's configuration.
        run: the run's.
        out_dir: where the result will be written (None: no disk check).

    Returns:
        The estimate (:func:`estimate_resources`).

    Raises:
        ConfigError: one line saying what is short: what the run needs, what is free.
    """
    need = estimate_resources(chain, run)
    free = available_memory()
    if free is not None and need["memory"] > free:
        raise ConfigError(f"the run needs about {need['memory'] / 2**30:.2f} GiB of memory "
                          f"(samples, snapshots, state) but {free / 2**30:.2f} GiB is "
                          "available; raise run.sample_every or take fewer snapshots")
    if out_dir is not None:
        import shutil

        disk = shutil.disk_usage(out_dir).free
        if need["disk"] > disk:
            raise ConfigError(f"the result file needs up to {need['disk'] / 2**20:.1f} MiB "
                              f"but '{out_dir}' has {disk / 2**20:.1f} MiB free")
    return need


class Snapshots:
    """A run's snapshots: their times [s], and the displacements [m] and velocities [m/s]
    of every bead, in two blocks allocated zero for all the run will take. A snapshot
    writes only the beads that may have moved (the rest hold u = v = 0 exactly): the
    pages it leaves untouched cost nothing, and the snapshots of a long chain struck at
    one end cost what its disturbance does."""

    def __init__(self, capacity: int, n: int):
        self.times: list[float] = []
        self._u = np.zeros((capacity, n))
        self._v = np.zeros((capacity, n))

    def add(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Take a snapshot.

        Args:
            t: its time [s].

        Returns:
            Its rows of u [m] and v [m/s], zero, to be filled.
        """
        i = len(self.times)
        self.times.append(t)
        return self._u[i], self._v[i]

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t [snapshot], u [snapshot, bead], v [snapshot, bead]) so far (views of the
        blocks: later snapshots go to rows beyond them)."""
        k = len(self.times)
        return np.array(self.times, dtype=np.float64), self._u[:k], self._v[:k]

    def restore(self, times, u, v):
        """Take the snapshots a checkpoint kept.

        Args:
            times: their times [s], in order.
            u: their displacements [m], a row of every bead per time.
            v: their velocities [m/s], likewise.
        """
        self.times = [float(t) for t in times]
        self._u[:len(self.times)] = u
        self._v[:len(self.times)] = v


class Simulation:
    """One run in progress: the integrator's state and everything recorded so far.

    ``advance()`` runs it (to the end, or until interrupted); ``save_checkpoint()`` and
    ``Simulation.from_checkpoint()`` stop and resume it; the resumed run's result is bit
    for bit the uninterrupted one's. ``result()`` gives the :class:`Result`.
    """

    def __init__(self, chain: Chain, run: Run, *, initial=None, beads=None,
                 model: ChainModel | None = None):
        self._start(chain, run, initial, beads, model)

    def _start(self, chain: Chain, run: Run, initial, beads=None, model=None):
        check_resources(chain, run)
        # a caller's model is chain.model(initial, beads), built once for its own checks
        model = chain.model(initial, beads) if model is None else model
        if initial is not None:  # a user's state sets the largest overlap, hence dt's limit
            check_compatible(chain, run, model)
        self._bind(chain, run, model)
        n, dt = chain.n, run.dt
        u0, v0 = self.model.initial_state()
        extent = self.model.initial_extent  # beads beyond are at rest: no pass reads them
        self.initial = None if initial is None else (u0.copy(), v0.copy())
        self.window_threshold = _window_threshold(self.model, run, u0[:extent],
                                                  v0[:extent])
        self.y = np.ascontiguousarray(self.spec.initial_state(
            self.model, u0, v0, self.inv_mass, self.lo, dt, extent=extent))
        self.work = np.zeros((self.spec.kernel.WORK_ROWS, n))
        self.integ = self.spec.kernel_for(dt, run)
        reach = self.spec.initial_reach(self.model, extent, n, self.lo)
        moving = int(max(steppers.last_nonzero(self.y, reach) + 1, self.lo))
        steppers.prepare_now(self.integ, self.y, self.work, self.lo, moving,
                             run.flush_subnormals)
        self.samples = np.zeros((self.clock.records(run.sample_every), N_FIELDS))
        self.obs = np.array([0.0, run.front_threshold, run.leading_threshold,
                             run.max_energy_error, 0.0])
        self.active = moving
        # maxima over the samples start from the state at t = 0 (beads the run never
        # reaches keep it)
        maxima = np.zeros((2, n if run.record_maxima else 0))
        if run.record_maxima:
            maxima[0] = v0
            maxima[1, :-1] = self.model.contact_forces(u0)
        self.probes = steppers.Probes(self.sensors, np.zeros((
            self.samples.shape[0], steppers.PROBE_COLUMNS + self.sensors.size)), maxima,
            self._initial_totals(u0, v0), self._initial_per_contact(u0, v0))
        self.step_no, self.n_samples, self.bead_steps = 0, 1, 0
        self.state, self.message = "running", "running"
        self.contact_t, self.contacts = [], []
        self.run_s, self.compile_s = 0.0, 0.0
        self.run_id = uuid.uuid4().hex  # names this run in its checkpoints and result
        self._own_checkpoints: set[str] = set()
        self.checkpoint_error: str | None = None
        self._setup_schedule()
        self._compile()
        for _ in range(2):  # the second time with E(0) known
            self._segment(0, 0, self.samples, 0, self.probes, observe_first=True)
            self.obs[0] = self.samples[0, 1]  # E(0)
            # the energy error's scale: E(0), or what a force pulse can put in
            self.obs[4] = self.obs[0] if self.obs[0] > 0 else self.model.energy_scale()
        self._record(0)

    def _initial_power(self, u0, v0) -> float:
        """The power the contacts dissipate at t = 0 [W] (the trapezoid's first point)."""
        if not self.model.dissipative:
            return 0.0
        from ._kernels.observe import dissipated_power

        return float(dissipated_power(self.model.kernel_law(), u0, v0, 1.0, 0, u0.size))

    def _initial_totals(self, u0, v0) -> np.ndarray:
        """Probes.totals at t = 0: no work yet, bead 0's displacement, no dissipated
        energy; the dissipated power P(0) as the first of the powers kept (one known),
        and its slope P'(0) for the trapezoid's end correction."""
        totals = np.zeros(steppers.TOTALS)
        totals[1] = u0[0]
        totals[3] = self._initial_power(u0, v0)
        totals[6] = self._initial_power_slope(u0, v0, totals[3])
        totals[7] = 1.0
        return totals

    def records_per_contact(self) -> bool:
        """Whether the kernels keep each contact's dissipated energy: asked for, and the
        chain dissipates (an elastic chain's are zero: the result says so without them)."""
        return self.run.record_dissipation and self.model.dissipative

    def _initial_per_contact(self, u0, v0) -> np.ndarray:
        """Probes.per_contact at t = 0: each contact's and wall's P(0) and P'(0) as
        :meth:`_initial_totals` has the chain's (shape [rows, 0] when not recorded)."""
        from ._kernels.observe import PC_POWER, PC_SLOPE0, contact_dissipated_powers

        if not self.records_per_contact():
            return np.zeros((steppers.PER_CONTACT_ROWS, 0))
        law, n = self.model.kernel_law(), u0.size
        acc = np.zeros((steppers.PER_CONTACT_ROWS, n + 1))
        contact_dissipated_powers(law, u0, v0, 1.0, 0, n, acc[PC_POWER])
        u_ahead, v_ahead, h = self._state_ahead(u0, v0)
        ahead = np.zeros(n + 1)
        contact_dissipated_powers(law, u_ahead, v_ahead, 1.0, 0, n, ahead)
        acc[PC_SLOPE0] = (ahead - acc[PC_POWER]) / h
        return acc

    def contact_dissipated(self) -> np.ndarray | None:
        """The energy each contact dissipated so far [J] (n - 1 values), then the left and
        the right wall's: the trapezoid of each one's power with its end correction, as
        ``dissipated`` is the chain's (whose sum they are, up to rounding); None when not
        recorded."""
        if not self.run.record_dissipation:
            return None
        if not self.records_per_contact():
            return np.zeros(self.chain.n + 1)
        from ._kernels.observe import PC_CORRECTION, PC_SUM

        return self.probes.per_contact[PC_SUM] + self.probes.per_contact[PC_CORRECTION]

    def _initial_power_slope(self, u0, v0, now: float) -> float:
        """dP/dt at t = 0+ [W/s]: the forward difference of P along the motion,
        (P(u + h v, v + h a) - P(u, v)) / h with h = dt / 1000. Forward, because a
        contact may close at t = 0 (P has a kink there); its error, h P''/2, enters D
        multiplied by dt^2/12, far below the trapezoid's own error."""
        if not self.model.dissipative:
            return 0.0
        from ._kernels.observe import dissipated_power

        u_ahead, v_ahead, h = self._state_ahead(u0, v0)
        ahead = dissipated_power(self.model.kernel_law(), u_ahead, v_ahead, 1.0, 0, u0.size)
        return float((ahead - now) / h)

    def _state_ahead(self, u0, v0):
        """(u + h v, v + h a, h): the state a step h = dt / 1000 along the motion from
        t = 0, for the forward differences of the dissipated powers."""
        from ._kernels.forces import accelerations_rated

        n, h = u0.size, self.run.dt * 1e-3
        a0 = np.zeros(n)
        accelerations_rated(self.model.kernel_law(), u0, v0, self.inv_mass, a0, self.lo, n)
        return u0 + h * v0, v0 + h * a0, h

    # -- set-up shared by a fresh start and a resumption
    def _bind(self, chain: Chain, run: Run, model: ChainModel):
        """What a run is made of: its configuration, model and integrator."""
        self.chain, self.run, self.model = chain, run, model
        self._no_velocities = np.empty(0)  # run_segment's velocities_out when none are asked
        self.spec = INTEGRATORS[run.integrator]
        self.clock = CONTROLLERS[self.spec.controller].for_run(run)  # times <-> steps
        self.lo = model.first_moving
        self.mass = np.array(model.masses)
        self.inv_mass = 1.0 / self.mass
        self.stride = self.clock.step_at(run.sample_every)
        self.n_contacts = min(run.contacts_first, model.n - 1)
        self.sensors = np.array(run.sensed_contacts, dtype=np.int64)  # sensor beads' too
        self.snapshots = Snapshots(len(set(self.clock.steps_at(run.snapshot_times))),
                                   model.n)

    def _setup_schedule(self):
        run, dt = self.run, self.run.dt
        if getattr(self, "integ", None) is None:  # (a fresh start made it for prepare)
            self.integ = self.spec.kernel_for(dt, run)
        self.law = self.model.kernel_law()
        self.v_scale = self.spec.velocity_scale(dt)
        self.snap_set = set(self.clock.steps_at(run.snapshot_times))
        self.contact_set = (set(self.clock.every(run.contacts_every)) if run.record_contacts
                            else set())
        self.events = sorted(self.snap_set | self.contact_set)

    def _compile(self):
        # compile (or load from numba's cache) before the clock for the run starts
        t0 = time.perf_counter()
        self.blocks = None  # serial: the parallel steps are not even compiled
        if self.run.threads > 1 and not self.spec.serial_only:
            import numba

            count = min(self.run.threads, numba.config.NUMBA_NUM_THREADS)
            numba.set_num_threads(count)
            if count > 1:
                self.blocks = steppers.Blocks(count, self.run.parallel_min_beads)
        scratch = self.samples[:1].copy()
        # always probes, even with nothing to record beyond the samples: one compiled
        # loop per integrator and law, not two (what they record is compiled in by type)
        probes = steppers.Probes(self.sensors, self.probes.values[:1].copy(),
                                 self.probes.maxima[:, :0].copy(), self.probes.totals.copy(),
                                 self.probes.per_contact.copy())
        self.problem = steppers.Problem(
            self.integ, self.law, self.inv_mass, self.mass, self.lo, self.run.window,
            self.stride, self.v_scale, self.obs, self.run.flush_subnormals, self.blocks,
            self.window_threshold)
        self._segment(self.step_no, 0, scratch, 0, probes)
        self.compile_s += time.perf_counter() - t0

    def _segment(self, start, n_steps, samples, n_samples, probes, observe_first=False,
                 velocities=None):
        """run_segment on this run's state (every call with the same argument types: one
        compiled kernel); returns (step, active, n_samples, status)."""
        if velocities is None:
            velocities = self._no_velocities
        run = steppers.run_segment if self.blocks is None else steppers.run_segment_in_blocks
        return run(self.problem, steppers.State(self.y, self.work, samples, probes), start,
                   n_steps, self.active, n_samples, observe_first, velocities)

    def event_log(self) -> np.ndarray | None:
        """The switches logged so far [k, 4] (time [s], contact, branch switched to, the
        overlap's rate [m/s]) by an integrator that logs them (events), else None;
        ``spec.switch_count(work)`` counts them all."""
        if not self.spec.logs_switches:
            return None
        total = self.spec.switch_count(self.work)
        return self.integ.log[:min(total, self.integ.log.shape[0])].copy()

    def _record(self, step_no):
        y, nc, t = self.y, self.n_contacts, self.clock.time_of(step_no)
        if step_no not in self.snap_set and step_no not in self.contact_set:
            return
        # beads beyond two reaches of the disturbance never moved: u = v = 0 exactly
        # (as the kernel's velocities assume)
        n = self.chain.n
        hi = min(n, self.active + 2 * self.spec.kernel.REACH + 2)
        u = None
        if step_no in self.snap_set:
            u, v = self.snapshots.add(t)
            u[:hi] = steppers.positions_now(self.integ, y, self.work, hi)
            self._velocities(v)
        if step_no in self.contact_set:
            if u is None:  # (a snapshot at this step has them already)
                u = np.zeros(max(hi, nc + 1))
                u[:hi] = steppers.positions_now(self.integ, y, self.work, hi)
            self.contacts.append((u[:nc] - u[1:nc + 1] > 0).astype(np.int8))
            self.contact_t.append(t)

    def _velocities(self, out=None):
        """The velocities of every bead [m/s] (valid after a kept step: an observed one
        or the end of a segment), into ``out`` if given, which must hold zeros (the
        beads at rest are left as they are)."""
        out = np.zeros(self.chain.n) if out is None else out
        self._segment(self.step_no, 0, self.samples, self.n_samples, self.probes,
                      velocities=out)
        return out

    @property
    def finished(self) -> bool:
        """Whether the run has ended: completed, or failed (a fault the kernel detected)."""
        return self.state in ("completed", "failed")

    def advance(self, *, progress: bool = False, checkpoint=None,
                checkpoint_every: float = 60.0,
                signals: tuple[int, ...] = (signal.SIGINT,)) -> str:
        """Run to the end, to a fault, or until interrupted.

        On KeyboardInterrupt, or one of ``signals`` (Ctrl-C; the CLI adds SIGTERM), the
        state is "interrupted", a checkpoint is written when ``checkpoint`` is set, and
        the exception is not re-raised. The signals take effect between two segments
        (at most ~0.25 s later), where everything recorded agrees with the state.

        Args:
            progress: show a progress bar (steps, simulated time, time left).
            checkpoint: a file to write the state to every ``checkpoint_every``
                seconds of wall time and on interruption (None: no checkpoints).
            checkpoint_every: the wall time between two checkpoints [s].
            signals: the signals that interrupt the run cleanly.

        Returns:
            The state: "completed", "failed" or "interrupted".
        """
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=self.clock.n_steps, initial=self.step_no, unit="step",
                       unit_scale=True, dynamic_ncols=True,
                       desc=f"{self.spec.name} N={self.chain.n}", leave=True)
        self.state = "running"
        with signals_deferred(signals) as received:
            self._advance_loop(bar, checkpoint, checkpoint_every, received)
        return self.state

    def _advance_loop(self, bar, checkpoint, checkpoint_every, received):
        run, n, clock = self.run, self.chain.n, self.clock
        chunk = 1000
        ev = 0
        last_checkpoint = time.perf_counter()
        try:
            while not clock.finished(self.step_no):
                if received:
                    raise KeyboardInterrupt
                while ev < len(self.events) and self.events[ev] <= self.step_no:
                    ev += 1
                next_event = self.events[ev] if ev < len(self.events) else clock.n_steps
                t0 = time.perf_counter()
                before, start = self.active, self.step_no
                # the state and its step count are recorded together (see signals_deferred)
                self.step_no, self.active, self.n_samples, status = self._segment(
                    start, clock.segment(start, next_event, chunk), self.samples,
                    self.n_samples, self.probes)
                elapsed = time.perf_counter() - t0
                self.run_s += elapsed
                step_no = self.step_no
                done = step_no - start
                self.bead_steps += done * (min(n, (before + self.active) // 2 + 2)
                                           if run.window else n)
                if elapsed > 0:
                    chunk = int(min(max(done / elapsed * SEGMENT_WALL_TIME, 100), 10_000_000))
                if bar is not None:
                    bar.update(done)
                    bar.set_postfix_str(f"t={clock.time_of(step_no):.4g} s", refresh=False)
                if status != 0:
                    self.state = "failed"
                    self.message = _fault_message(status, self.samples[self.n_samples - 1],
                                                  step_no, self.y, self._velocities(), run)
                    break
                self._record(step_no)
                if checkpoint is not None and time.perf_counter() - last_checkpoint \
                        >= checkpoint_every and not clock.finished(self.step_no):
                    self.try_checkpoint(checkpoint, warn=True)
                    last_checkpoint = time.perf_counter()
            else:
                self.state, self.message = "completed", "completed"
        except KeyboardInterrupt:
            self.state = "interrupted"
            self.message = (f"interrupted at step {self.step_no} "
                            f"(t = {clock.time_of(self.step_no):.6g} s)")
            if checkpoint is not None:
                self.try_checkpoint(checkpoint, warn=False)
        finally:
            if bar is not None:
                bar.close()

    def result(self) -> Result:
        """The run so far as a :class:`~granchain.Result`.

        Returns:
            The samples, snapshots, probes, model, configuration, status ("interrupted" while
            running) and diagnostics (steps, compile and run times [s], bead-steps, the kernel
            digest) in one dataset, SI units throughout.
        """
        chain, run, n = self.chain, self.run, self.chain.n
        diagnostics = {
            "steps": self.step_no,
            "compile_s": self.compile_s,
            "run_s": self.run_s,
            "wall_time_s": self.compile_s + self.run_s,
            "bead_steps": int(self.bead_steps) if run.window else n * self.step_no,
            "window_threshold_m": self.window_threshold,
            "dt_stability_limit": min(2.0, self.spec.stability) / self.model.omega_max,
            "granchain_version": __version__,
            "kernel_digest": KERNEL_DIGEST,
        }
        log = self.event_log()
        if log is not None:
            diagnostics["contact_switches"] = self.spec.switch_count(self.work)
        snaps = self.snapshots.arrays()
        contact_map = None
        if run.record_contacts:
            contact_map = (np.array(self.contact_t),
                           np.array(self.contacts, dtype=np.int8).reshape(-1, self.n_contacts))
        state = "interrupted" if self.state == "running" else self.state
        data = build_dataset(chain, run, self.samples[:self.n_samples], FIELDS, snaps=snaps,
                             contacts=contact_map, status=state, message=self.message,
                             diagnostics=diagnostics, model=self.model,
                             initial=self.initial,
                             probes=(self.sensors, self.probes.values[:self.n_samples],
                                     self.probes.maxima, self.contact_dissipated()),
                             event_log=log)
        data.attrs["granchain_run_id"] = self.run_id
        return Result(data)

    # -- checkpoints
    def try_checkpoint(self, path, *, warn: bool) -> bool:
        """:meth:`save_checkpoint`, a failure of which does not end the run: it is kept
        in ``checkpoint_error``.

        Args:
            path: the checkpoint file.
            warn: whether to report the first failure on stderr.

        Returns:
            Whether the checkpoint was written.
        """
        try:
            self.save_checkpoint(path)
        except (OSError, FileExistsError) as err:
            message = f"cannot write checkpoint '{path}': {getattr(err, 'strerror', None) or err}"
            if warn and self.checkpoint_error is None:
                print(f"granchain: warning: {message}; the run goes on", file=sys.stderr)
            self.checkpoint_error = message
            return False
        self.checkpoint_error = None
        return True

    def owns_checkpoint(self, path) -> bool:
        """Whether a path is absent or holds a checkpoint of this run (written by it, or
        the one it was resumed from): the only files its checkpoints may replace.

        Args:
            path: the checkpoint file.
        """
        path = Path(path)
        if not path.exists():
            return True
        if str(path.resolve()) in self._own_checkpoints:
            return True
        return checkpoint_io.checkpoint_run_id(path) == self.run_id

    def claim_checkpoint(self, path) -> None:
        """Let this run's checkpoints replace what a path holds (the CLI's --force).

        Args:
            path: the checkpoint file.
        """
        self._own_checkpoints.add(str(Path(path).resolve()))

    def save_checkpoint(self, path, *, overwrite: bool = False) -> Path:
        """Write the complete state atomically (temporary file, fsync, rename), with a
        SHA-256 of its contents.

        Args:
            path: the checkpoint file (``.npz``).
            overwrite: replace a file at ``path`` that is not this run's checkpoint
                (without it: FileExistsError).

        Returns:
            The path written.
        """
        path = Path(path)
        if not overwrite and not self.owns_checkpoint(path):
            raise FileExistsError(f"'{path}' exists and is not a checkpoint of this run")
        checkpoint_io.write(path, checkpoint_io.state_of(self))
        self._own_checkpoints.add(str(path.resolve()))
        return path

    @classmethod
    def from_checkpoint(cls, path, threads: int | None = None) -> Simulation:
        """Resume a run from a checkpoint written by :meth:`save_checkpoint`.

        A checkpoint is untrusted input: its digest, every field's presence, dtype,
        shape and range, and its agreement with its own configuration are checked
        before any of it reaches compiled code (ConfigError, one line, otherwise).
        ``threads`` may differ from the original run's: the result is the same to the bit.
        """
        path = Path(path)
        meta, arrays = checkpoint_io.read_checkpoint(path)
        chain, run = checkpoint_io.config_of(path, meta)
        if threads is not None:
            run = run.model_copy(update={"threads": int(threads)})
        self = cls.__new__(cls)
        initial = None
        if arrays["u_initial"].size:  # a user's initial state: part of the model
            initial = (arrays["u_initial"], arrays["v_initial"])
        try:
            model = chain.model(initial)
        except ConfigError as err:
            raise checkpoint_io.corrupt(path, str(err)) from None
        if meta["beads_sha256"] != checkpoint_io.beads_digest(model.beads):
            raise ConfigError(f"cannot resume from '{path}': the chain's beads differ from the "
                              "checkpoint's (chain.masses or chain.radii changed since)")
        self._bind(chain, run, model)
        self.initial = initial
        checkpoint_io.check_state(path, meta, arrays, self)
        if meta["kernel_digest"] != KERNEL_DIGEST:
            print(f"granchain: warning: checkpoint '{path}' was written by other kernels "
                  f"(granchain {meta['granchain_version']}); the resumed result will not be "
                  "bit-identical to an uninterrupted run", file=sys.stderr)
        checkpoint_io.restore(self, meta, arrays)
        self._own_checkpoints = {str(path.resolve())}
        self.checkpoint_error = None
        self.integ = None
        self._setup_schedule()
        if self.spec.logs_switches:
            self.integ.log[:arrays["event_log"].shape[0]] = arrays["event_log"]
        self._compile()
        return self


@contextmanager
def signals_deferred(signals):
    """While a run advances, ``signals`` only append to the yielded list; the loop raises
    KeyboardInterrupt itself between segments.

    Python raises KeyboardInterrupt wherever the main thread happens to be, and that is
    most often just after a compiled segment returns, before its step count is recorded:
    a checkpoint written then held the new state with the old step count, and resuming
    from it ran past the end of the sample buffers. Off the main thread (a sweep's worker)
    no signal can be installed, nor reaches the thread; a signal whose disposition is
    "ignore" stays ignored.

    Args:
        signals: the signal numbers to defer (SIGINT, SIGTERM).

    Yields:
        The list of the signals received, in their order.
    """
    received: list[int] = []
    previous = {}
    try:
        for sig in signals:
            try:
                if signal.getsignal(sig) == signal.SIG_IGN:
                    continue
                previous[sig] = signal.signal(sig, lambda signum, frame: received.append(signum))
            except ValueError:  # not the main thread
                pass
        yield received
    finally:
        for sig, old in previous.items():
            signal.signal(sig, signal.SIG_DFL if old is None else old)


def _window_threshold(model: ChainModel, run: Run, u0, v0) -> float:
    """The displacement [m] beyond which a bead joins the front-following window:
    run.window_tolerance times the excitation's scale max |u0| + max |v0| / omega_max
    (a velocity v0 displaces a bead by about v0 / omega; a pulse of impulse J gives bead 0
    about J / m_0); 0 (exact) without a window. u0 and v0 may stop after the last bead
    displaced or moving (beyond it they are 0)."""
    if not run.window:
        return 0.0
    # max |x| as max(max x, -min x): no temporary array the length of the chain
    scale = float(max(u0.max(), -u0.min()) + max(v0.max(), -v0.min()) / model.omega_max
                  if u0.size else 0.0)
    impulse = getattr(model.excitation, "impulse", 0.0)  # a force pulse: J / (m_0 omega)
    scale += impulse / (float(model.masses[0]) * model.omega_max)
    return run.window_tolerance * scale


def _fault_message(status, row, step_no, y, v, run) -> str:
    t = step_no * run.dt
    bad = np.nonzero(~np.isfinite(y).all(axis=0))[0]
    where = f", first at bead {bad[0]}" if bad.size else ""
    if status == 1:
        return (f"non-finite state at t = {t:.6g} s (step {step_no}){where}: the run is "
                f"unstable; try a smaller dt (now {run.dt:g} s)")
    bead = int(np.argmax(np.abs(v)))
    return (f"relative energy error {row[2]:.3g} exceeds max_energy_error = "
            f"{run.max_energy_error:g} at t = {t:.6g} s (step {step_no}), fastest bead "
            f"{bead}; try a smaller dt (now {run.dt:g} s) or another integrator")
