"""Fixed-step integrators for m u'' = F(u): one ``step`` each, and one loop for all.

An integrator is a NamedTuple whose type selects the compiled ``step``; its state is a
2D array ``y[row, bead]`` (rows listed per integrator below) and ``work`` is scratch
space the step may overwrite. Beads ``lo <= i < hi`` are advanced; every other bead is
left untouched, which is how a held bead (lo = 1) and the front-following window
(hi < N, beyond which the state is exactly zero) are realised.
"""

from typing import NamedTuple

import numpy as np
from numba import njit, prange
from numba.extending import overload

from .arith import fma
from .forces import accelerations, aligned_parts, kick
from .fpenv import enter_flush_to_zero, leave_flush_to_zero
from .observe import N_FIELDS, observe

GEAR5_CORRECTOR = (3.0 / 16.0, 251.0 / 360.0, 1.0, 11.0 / 18.0, 1.0 / 6.0, 1.0 / 60.0)
#: Gear's predictor on the scaled derivatives: r(t+dt) = P r(t), P[i, j] = binomial(j, i)
#: (written out term by term in _gear5_predict; this matrix is for analysis and tests)
GEAR5_PREDICTOR = np.array([[1, 1, 1, 1, 1, 1],
                            [0, 1, 2, 3, 4, 5],
                            [0, 0, 1, 3, 6, 10],
                            [0, 0, 0, 1, 4, 10],
                            [0, 0, 0, 0, 1, 5],
                            [0, 0, 0, 0, 0, 1]], dtype=np.float64)


class Verlet(NamedTuple):
    """Velocity Verlet, in its kick-drift form.

    y rows: u_n [m] and w = v_n - dt/2 a(u_n) [m/s], the velocity half a step back. A step
    is w += dt a(u_n) (now v_{n+1/2}), u_{n+1} = u_n + dt w: the positions of velocity
    Verlet, algebraically, with one force pass and two arrays (one stream fewer than
    u, v, a). The velocity at t_n, v_n = w + dt/2 a(u_n), is formed only when observed
    (:func:`velocity`). work row 0: that velocity.
    """

    dt: float


class RK4(NamedTuple):
    """Classical 4th-order Runge-Kutta on (u, v). y rows: u, v.

    work rows: the four stage accelerations k1..k4, the stage positions.
    """

    dt: float


class Gear5(NamedTuple):
    """Gear's 5th-order predictor-corrector for second-order equations.

    y rows: the six scaled derivatives r_k = dt^k / k! d^k u/dt^k, k = 0..5 [m].
    work rows: acceleration at the predicted positions.
    """

    dt: float


# Each step is a sequence of passes over beads [i0, i1), written once as block functions:
# the serial step runs each pass over [lo, hi); the parallel step splits [lo, hi) into
# blocks, one per thread, and runs each pass on the blocks in parallel (a pass reads the
# neighbours that the previous pass wrote, so passes are separated by a join). The same
# operations reach every element in both, so the results are the same to the bit.
# Passes loop over slices (see forces.accelerations: vectorisation), in two parts (see
# forces.aligned_parts).


@njit(cache=True)
def _verlet_drift(y, dt, i0, i1):
    for j0, j1 in aligned_parts(i0, i1):
        u = y[0][j0:j1]
        w = y[1][j0:j1]
        for i in range(u.size):
            u[i] += dt * w[i]


@njit(cache=True)
def verlet_step(integrator, law, y, work, inv_mass, lo, hi):
    kick(law, y[0], inv_mass, y[1], integrator.dt, lo, hi)
    _verlet_drift(y, integrator.dt, lo, hi)


@njit(cache=True)
def verlet_velocity(integrator, law, y, work, inv_mass, lo, hi):
    """work[0] = v_n = w + dt/2 a(u_n) on [lo, hi), = w elsewhere below hi [m/s]."""
    v = work[0]
    w = y[1]
    for i in range(min(lo, hi)):
        v[i] = w[i]
    accelerations(law, y[0], inv_mass, v, lo, hi)
    half = 0.5 * integrator.dt
    for j0, j1 in aligned_parts(lo, hi):
        vs = v[j0:j1]
        ws = w[j0:j1]
        for i in range(vs.size):
            vs[i] = ws[i] + half * vs[i]
    return v


# Classical RK4 on (u, v) for u'' = a(u), written with position stages only (the same
# method, algebraically): k1 = a(u), k2 = a(u + h/2 v), k3 = a(u + h/2 v + h^2/4 k1),
# k4 = a(u + h v + h^2/2 k2); u += h v + h^2/6 (k1 + k2 + k3),
# v += h/6 (k1 + 2 k2 + 2 k3 + k4). Fewer arrays per pass than the textbook form: the
# step is memory bound. work rows: k1, k2, k3, k4, stage positions.
@njit(cache=True)
def _rk4_stage(y, work, cv, ck, k_row, i0, i1):
    """stage positions = u + cv v + ck k[k_row] (ck = 0: no k term)."""
    for j0, j1 in aligned_parts(i0, i1):
        u = y[0][j0:j1]
        v = y[1][j0:j1]
        k = work[k_row][j0:j1]
        us = work[4][j0:j1]
        if ck == 0.0:
            for i in range(u.size):
                us[i] = u[i] + cv * v[i]
        else:
            for i in range(u.size):
                us[i] = u[i] + cv * v[i] + ck * k[i]


@njit(cache=True)
def _rk4_final(y, work, h, i0, i1):
    h2_6 = h * h / 6.0
    sixth = h / 6.0
    for j0, j1 in aligned_parts(i0, i1):
        u = y[0][j0:j1]
        v = y[1][j0:j1]
        k1 = work[0][j0:j1]
        k2 = work[1][j0:j1]
        k3 = work[2][j0:j1]
        k4 = work[3][j0:j1]
        for i in range(u.size):
            vi = v[i]
            u[i] += h * vi + h2_6 * (k1[i] + k2[i] + k3[i])
            v[i] = vi + sixth * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])


@njit(cache=True)
def _rk4_freeze_edges(y, work, lo, hi):
    # beads just outside [lo, hi) are frozen: their stage positions are their positions
    if lo >= 1:
        work[4][lo - 1] = y[0][lo - 1]
    if hi < y.shape[1]:
        work[4][hi] = y[0][hi]


@njit(cache=True)
def rk4_step(integrator, law, y, work, inv_mass, lo, hi):
    h = integrator.dt
    _rk4_freeze_edges(y, work, lo, hi)
    accelerations(law, y[0], inv_mass, work[0], lo, hi)
    _rk4_stage(y, work, 0.5 * h, 0.0, 0, lo, hi)
    accelerations(law, work[4], inv_mass, work[1], lo, hi)
    _rk4_stage(y, work, 0.5 * h, 0.25 * h * h, 0, lo, hi)
    accelerations(law, work[4], inv_mass, work[2], lo, hi)
    _rk4_stage(y, work, h, 0.5 * h * h, 1, lo, hi)
    accelerations(law, work[4], inv_mass, work[3], lo, hi)
    _rk4_final(y, work, h, lo, hi)


@njit(cache=True, inline="always")
def _gear5_rows(y, i0, i1):
    return y[0][i0:i1], y[1][i0:i1], y[2][i0:i1], y[3][i0:i1], y[4][i0:i1], y[5][i0:i1]


@njit(cache=True)
def _gear5_predict(y, i0, i1):
    # Taylor series, i.e. the Pascal-triangle matrix on scaled derivatives
    for j0, j1 in aligned_parts(i0, i1):
        r0, r1, r2, r3, r4, r5 = _gear5_rows(y, j0, j1)
        for i in range(r0.size):
            x5 = r5[i]
            x4 = r4[i]
            x3 = r3[i]
            x2 = r2[i]
            x1 = r1[i]
            # the smaller terms first: each row's one rounding at its own scale comes last
            r0[i] += x1 + x2 + x3 + x4 + x5
            r1[i] = x1 + fma(2.0, x2, fma(3.0, x3, fma(4.0, x4, 5.0 * x5)))
            r2[i] = x2 + fma(3.0, x3, fma(6.0, x4, 10.0 * x5))
            r3[i] = x3 + fma(4.0, x4, 10.0 * x5)
            r4[i] = fma(5.0, x5, x4)


@njit(cache=True)
def _gear5_correct(y, work, h2, i0, i1):
    # the mismatch between the force and the predicted r2
    c0, c1, c2, c3, c4, c5 = GEAR5_CORRECTOR
    for j0, j1 in aligned_parts(i0, i1):
        r0, r1, r2, r3, r4, r5 = _gear5_rows(y, j0, j1)
        a = work[0][j0:j1]
        for i in range(r0.size):
            corr = h2 * a[i] - r2[i]
            r0[i] += c0 * corr
            r1[i] += c1 * corr
            r2[i] += c2 * corr
            r3[i] += c3 * corr
            r4[i] += c4 * corr
            r5[i] += c5 * corr


@njit(cache=True)
def gear5_step(integrator, law, y, work, inv_mass, lo, hi):
    _gear5_predict(y, lo, hi)
    accelerations(law, y[0], inv_mass, work[0], lo, hi)
    _gear5_correct(y, work, 0.5 * integrator.dt * integrator.dt, lo, hi)


@njit(cache=True, inline="always")
def _block(lo, hi, b, nblocks):
    size = hi - lo
    return lo + size * b // nblocks, lo + size * (b + 1) // nblocks


# Parallel steps: the flush-to-zero mode is per thread, so every block sets its own.
@njit(cache=True, parallel=True)
def verlet_step_parallel(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush):
    # One parallel region: each block kicks all its beads, then drifts all but its two
    # edge beads, whose positions the neighbouring blocks' kicks may still be reading;
    # those are drifted after the join.
    dt = integrator.dt
    for b in prange(nblocks):
        i0, i1 = _block(lo, hi, b, nblocks)
        old = enter_flush_to_zero(flush)
        kick(law, y[0], inv_mass, y[1], dt, i0, i1)
        _verlet_drift(y, dt, i0 + 1, i1 - 1)
        leave_flush_to_zero(old)
    u = y[0]
    w = y[1]
    for b in range(nblocks):
        i0, i1 = _block(lo, hi, b, nblocks)
        if i1 > i0:
            u[i0] += dt * w[i0]
        if i1 - 1 > i0:
            u[i1 - 1] += dt * w[i1 - 1]


@njit(cache=True, parallel=True)
def _parallel_accelerations(law, u, inv_mass, acc, lo, hi, nblocks, flush):
    for b in prange(nblocks):
        i0, i1 = _block(lo, hi, b, nblocks)
        old = enter_flush_to_zero(flush)
        accelerations(law, u, inv_mass, acc, i0, i1)
        leave_flush_to_zero(old)


@njit(cache=True, parallel=True)
def _parallel_rk4_stage(y, work, cv, ck, k_row, lo, hi, nblocks, flush):
    for b in prange(nblocks):
        i0, i1 = _block(lo, hi, b, nblocks)
        old = enter_flush_to_zero(flush)
        _rk4_stage(y, work, cv, ck, k_row, i0, i1)
        leave_flush_to_zero(old)


@njit(cache=True, parallel=True)
def _parallel_rk4_final(y, work, h, lo, hi, nblocks, flush):
    for b in prange(nblocks):
        i0, i1 = _block(lo, hi, b, nblocks)
        old = enter_flush_to_zero(flush)
        _rk4_final(y, work, h, i0, i1)
        leave_flush_to_zero(old)


@njit(cache=True)
def rk4_step_parallel(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush):
    h = integrator.dt
    _rk4_freeze_edges(y, work, lo, hi)
    _parallel_accelerations(law, y[0], inv_mass, work[0], lo, hi, nblocks, flush)
    _parallel_rk4_stage(y, work, 0.5 * h, 0.0, 0, lo, hi, nblocks, flush)
    _parallel_accelerations(law, work[4], inv_mass, work[1], lo, hi, nblocks, flush)
    _parallel_rk4_stage(y, work, 0.5 * h, 0.25 * h * h, 0, lo, hi, nblocks, flush)
    _parallel_accelerations(law, work[4], inv_mass, work[2], lo, hi, nblocks, flush)
    _parallel_rk4_stage(y, work, h, 0.5 * h * h, 1, lo, hi, nblocks, flush)
    _parallel_accelerations(law, work[4], inv_mass, work[3], lo, hi, nblocks, flush)
    _parallel_rk4_final(y, work, h, lo, hi, nblocks, flush)


@njit(cache=True, parallel=True)
def gear5_step_parallel(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush):
    for b in prange(nblocks):
        i0, i1 = _block(lo, hi, b, nblocks)
        old = enter_flush_to_zero(flush)
        _gear5_predict(y, i0, i1)
        leave_flush_to_zero(old)
    for b in prange(nblocks):
        i0, i1 = _block(lo, hi, b, nblocks)
        old = enter_flush_to_zero(flush)
        accelerations(law, y[0], inv_mass, work[0], i0, i1)
        leave_flush_to_zero(old)
    h2 = 0.5 * integrator.dt * integrator.dt
    for b in prange(nblocks):
        i0, i1 = _block(lo, hi, b, nblocks)
        old = enter_flush_to_zero(flush)
        _gear5_correct(y, work, h2, i0, i1)
        leave_flush_to_zero(old)


@njit(cache=True)
def extend_active(y, active):
    """Smallest index >= active beyond which every row of y is exactly zero."""
    n = y.shape[1]
    rows = y.shape[0]
    while active < n:
        nonzero = False
        for r in range(rows):
            if y[r, active] != 0.0:
                nonzero = True
                break
        if not nonzero:
            break
        active += 1
    return active


@njit(cache=True)
def last_nonzero(y):
    """Index of the last bead with a nonzero entry in any row of y, -1 if none."""
    for i in range(y.shape[1] - 1, -1, -1):
        for r in range(y.shape[0]):
            if y[r, i] != 0.0:
                return i
    return -1


def step(integrator, law, y, work, inv_mass, lo, hi):
    """Advance beads [lo, hi) by one time step (compiled only)."""
    raise NotImplementedError


def reach(integrator):
    """Beads beyond the last nonzero one that one step can disturb, plus one (compiled)."""
    raise NotImplementedError


# The impls call the step kernels by their global names: numba then emits direct,
# inlinable calls (a kernel held in a variable would become an indirect call).
@overload(step)
def _step(integrator, law, y, work, inv_mass, lo, hi):
    cls = integrator.instance_class
    if cls is Verlet:
        def impl(integrator, law, y, work, inv_mass, lo, hi):
            verlet_step(integrator, law, y, work, inv_mass, lo, hi)
        return impl
    if cls is RK4:
        def impl(integrator, law, y, work, inv_mass, lo, hi):
            rk4_step(integrator, law, y, work, inv_mass, lo, hi)
        return impl
    if cls is Gear5:
        def impl(integrator, law, y, work, inv_mass, lo, hi):
            gear5_step(integrator, law, y, work, inv_mass, lo, hi)
        return impl
    return None


def velocity(integrator, law, y, work, inv_mass, lo, hi, v_scale):
    """(array, scale): the velocities of beads [0, hi) are array * scale [m/s] (compiled)."""
    raise NotImplementedError


@overload(velocity)
def _velocity(integrator, law, y, work, inv_mass, lo, hi, v_scale):
    if integrator.instance_class is Verlet:
        def impl(integrator, law, y, work, inv_mass, lo, hi, v_scale):
            return verlet_velocity(integrator, law, y, work, inv_mass, lo, hi), 1.0
        return impl
    if integrator.instance_class in (RK4, Gear5):
        def impl(integrator, law, y, work, inv_mass, lo, hi, v_scale):
            return y[1], v_scale
        return impl
    return None


def step_parallel(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush):
    """:func:`step` with the beads split into ``nblocks`` blocks run in parallel."""
    raise NotImplementedError


@overload(step_parallel)
def _step_parallel(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush):
    cls = integrator.instance_class
    if cls is Verlet:
        def impl(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush):
            verlet_step_parallel(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush)
        return impl
    if cls is RK4:
        def impl(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush):
            rk4_step_parallel(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush)
        return impl
    if cls is Gear5:
        def impl(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush):
            gear5_step_parallel(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush)
        return impl
    return None


@overload(reach)
def _reach(integrator):
    # One force evaluation moves the disturbance by one bead; RK4 chains two in a step.
    # One bead of margin: computing zeros costs no bit.
    if integrator.instance_class is RK4:
        return lambda integrator: 3
    if integrator.instance_class in (Verlet, Gear5):
        return lambda integrator: 2
    return None


@njit(cache=True)
def run_segment(integrator, law, y, work, inv_mass, mass, lo, window, active, step0, n_steps,
                stride, samples, n_samples, v_scale, obs_params, flush, nblocks=1,
                parallel_min=1 << 62):
    """Advance ``n_steps`` steps from step number ``step0``; observe every ``stride`` steps.

    The one loop of granchain, for every integrator and contact law (their types select
    the compiled step and force). Observations go to ``samples[n_samples, :]`` onwards
    (fields: observe.FIELDS). With ``window`` only beads below ``active + reach`` are
    computed; ``active`` (one past the last bead whose state is nonzero) is updated after
    each step. With ``nblocks`` > 1, steps over at least ``parallel_min`` beads run on
    ``nblocks`` threads (the same result to the bit).

    Returns (step, active, n_samples, status): status 0 ok, else the fault code of
    :func:`observe`, in which case the loop stopped at that sample.
    """
    old = enter_flush_to_zero(flush)
    n = y.shape[1]
    dt = integrator.dt
    margin = reach(integrator)
    step_no = step0
    status = 0
    for _ in range(n_steps):
        hi = min(n, active + margin) if window else n
        if nblocks > 1 and hi - lo >= parallel_min:
            step_parallel(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush)
        else:
            step(integrator, law, y, work, inv_mass, lo, hi)
        step_no += 1
        active = extend_active(y, active)  # tracked in both modes: observations use it
        if step_no % stride == 0:
            row = samples[n_samples]
            row[0] = step_no * dt
            status = _observe_state(integrator, law, y, work, inv_mass, mass, lo, active,
                                    v_scale, obs_params, row)
            n_samples += 1
            if status != 0:
                break
    leave_flush_to_zero(old)
    return step_no, active, n_samples, status


@njit(cache=True, inline="always")
def _observe_state(integrator, law, y, work, inv_mass, mass, lo, active, v_scale, obs_params,
                   row):
    # One bead beyond the last nonzero one: Verlet's velocity there is dt/2 a, nonzero as
    # soon as its left contact closes (zeros change no other observation).
    hi = min(y.shape[1], active + 1)
    vel, scale = velocity(integrator, law, y, work, inv_mass, lo, hi, v_scale)
    return observe(law, y[0], vel, scale, mass, lo, hi, obs_params, row)


@njit(cache=True)
def observe_now(integrator, law, y, work, inv_mass, mass, lo, active, v_scale, obs_params,
                row, flush):
    """One observation outside the loop (e.g. at t = 0), under the same FP environment."""
    old = enter_flush_to_zero(flush)
    status = _observe_state(integrator, law, y, work, inv_mass, mass, lo, active, v_scale,
                            obs_params, row)
    leave_flush_to_zero(old)
    return status


@njit(cache=True)
def velocities_now(integrator, law, y, work, inv_mass, lo, v_scale, flush):
    """A copy of the velocities of every bead [m/s] (for snapshots)."""
    old = enter_flush_to_zero(flush)
    vel, scale = velocity(integrator, law, y, work, inv_mass, lo, y.shape[1], v_scale)
    out = vel * scale
    leave_flush_to_zero(old)
    return out


STATE_ROWS = {Verlet: 2, RK4: 2, Gear5: 6}
WORK_ROWS = {Verlet: 1, RK4: 5, Gear5: 1}

__all__ = ["Verlet", "RK4", "Gear5", "run_segment", "observe_now", "extend_active",
           "last_nonzero", "velocities_now", "STATE_ROWS", "WORK_ROWS", "N_FIELDS"]
