"""Fixed-step integrators for m u'' = F(u): one ``step`` each, and one loop for all.

An integrator is a NamedTuple whose type selects the compiled ``step``; its state is a
2D array ``y[row, bead]`` (rows listed per integrator below) and ``work`` is the step's
scratch space (where Gear5 also keeps its current state). Beads ``lo <= i < hi`` are
advanced; every other bead is left untouched, which is how a held bead (lo = 1) and the
front-following window (hi < N, beyond which the state is exactly zero) are realised.
"""

from fractions import Fraction
from math import comb
from typing import NamedTuple

import numpy as np
from numba import njit, prange
from numba.extending import overload

from .arith import fma
from .forces import accelerations, aligned_parts, kick
from .fpenv import enter_flush_to_zero, leave_flush_to_zero
from .observe import N_FIELDS, observe, observe_scratch

_GEAR5_CORRECTOR_EXACT = tuple(Fraction(*c) for c in ((3, 16), (251, 360), (1, 1), (11, 18),
                                                        (1, 6), (1, 60)))
GEAR5_CORRECTOR = tuple(float(c) for c in _GEAR5_CORRECTOR_EXACT)
#: Gear's predictor on the scaled derivatives: r(t+dt) = P r(t), P[i, j] = binomial(j, i)
#: (for analysis and tests; the kernel predicts in backward differences, see Gear5)
GEAR5_PREDICTOR = np.array([[comb(j, i) for j in range(6)] for i in range(6)],
                           dtype=np.float64)
#: T: the backward differences d_j = nabla^j q(t) of the quintic q(t + s dt) =
#: sum_k r_k s^k from its scaled derivatives r, d = T r: T[j, k] = sum_i (-1)^i C(j, i) (-i)^k
_GEAR5_DIFFERENCES_EXACT = tuple(
    tuple(sum((-1) ** i * comb(j, i) * Fraction(-i) ** k for i in range(j + 1))
          for k in range(6)) for j in range(6))


def _exact_inverse(matrix):
    """Inverse of a square matrix of Fractions (Gauss-Jordan, exact)."""
    n = len(matrix)
    rows = [list(row) + [Fraction(int(i == j)) for j in range(n)]
            for i, row in enumerate(matrix)]
    for c in range(n):
        pivot = next(r for r in range(c, n) if rows[r][c] != 0)
        rows[c], rows[pivot] = rows[pivot], rows[c]
        rows[c] = [x / rows[c][c] for x in rows[c]]
        for r in range(n):
            if r != c and rows[r][c] != 0:
                f = rows[r][c]
                rows[r] = [a - f * b for a, b in zip(rows[r], rows[c], strict=True)]
    return tuple(tuple(row[n:]) for row in rows)


_GEAR5_FROM_DIFFERENCES_EXACT = _exact_inverse(_GEAR5_DIFFERENCES_EXACT)
#: T and its inverse (exact integers and fractions, as float64 arrays)
GEAR5_DIFFERENCES = np.array(_GEAR5_DIFFERENCES_EXACT, dtype=np.float64)
GEAR5_FROM_DIFFERENCES = np.array([[float(x) for x in row]
                                   for row in _GEAR5_FROM_DIFFERENCES_EXACT])
#: r_1 and r_2 from the differences: rows 1 and 2 of T^-1 (r_2's first two entries are 0)
GEAR5_R1_WEIGHTS = tuple(float(x) for x in _GEAR5_FROM_DIFFERENCES_EXACT[1])
GEAR5_R2_WEIGHTS = tuple(float(x) for x in _GEAR5_FROM_DIFFERENCES_EXACT[2])
assert GEAR5_R2_WEIGHTS[:4] == (0.0, 0.0, 0.5, 0.5)  # as _gear5_mismatch writes them
#: G = Q T C with Q[j, k] = 1 for k >= j (T P T^-1: a quintic's differences one step on):
#: the correction as it enters the next prediction in differences (exact, rounded once)
_GEAR5_DIFFERENCE_CORRECTOR_EXACT = tuple(
    sum(_GEAR5_DIFFERENCES_EXACT[k][m] * _GEAR5_CORRECTOR_EXACT[m]
        for k in range(j, 6) for m in range(6)) for j in range(6))
GEAR5_DIFFERENCE_CORRECTOR = tuple(float(g) for g in _GEAR5_DIFFERENCE_CORRECTOR_EXACT)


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
    """Gear's 5th-order predictor-corrector for second-order equations, in backward
    differences.

    The method (Gear 1971; Allen & Tildesley): the state is the six scaled derivatives
    r_k = dt^k / k! d^k u/dt^k [m] (the Nordsieck vector). Each step predicts p = P r(t_n)
    (P: GEAR5_PREDICTOR, the Taylor series), takes the acceleration a at the predicted
    positions p_0 and the mismatch e = dt^2/2 a - p_2, and corrects:
    r(t_{n+1}) = p + C e (C: GEAR5_CORRECTOR).

    Stored form. y rows: the prediction for the coming step as the backward differences
    q_j = nabla^j of the predicted quintic at t_{n+1}, q = T p [m] (T: GEAR5_DIFFERENCES,
    an exact integer matrix; q_0 = p_0, the predicted positions). In differences the
    predictor is a running sum, T P T^-1 = Q with Q[j, k] = 1 for k >= j, so a step is
    p_2 = (T^-1 q)_2, e as above, and the next prediction q' = Q q + (Q T C) e: 16
    floating-point operations per bead where the Nordsieck form takes 26 (the sweep is
    1.15x faster on Zen 1, where it is then bound by its six stores). It is the textbook
    method, algebraically (a change of basis); the bits differ at rounding level.
    work rows: 0 the acceleration at the predicted positions; 1 u(t_n) [m] and 2
    r_1(t_n) = dt v(t_n) [m], the corrected state, written by the steps that ``keep`` it
    (observed steps and the last of a segment).
    """

    dt: float


# Each step is a sequence of passes over beads [i0, i1), written once as block functions:
# the serial step runs each pass over [lo, hi); the parallel step splits [lo, hi) into
# blocks, one per thread, and runs each pass on the blocks in parallel (a pass reads the
# neighbours that the previous pass wrote, so passes are separated by a join). The same
# operations reach every element in both, so the results are the same to the bit.
# Passes loop over slices (see forces.accelerations: vectorisation), in two parts (see
# forces.aligned_parts). Steps and passes are inlined into the loop: a call cost 50 to
# 100 ns a step (at N = 4, a step took 137 -> 90 ns for verlet and 191 -> 129 for
# gear5). Two exceptions: Gear's two sweeps, slower inlined (the paper's run 2.93 ->
# 3.25 s), and rk4_step, whose passes are inlined into it but which stays a call
# (875 -> 603 ns a step; inlined into the loop too, 519 ns, but the loop then took 37 s
# to compile instead of 16).


@njit(cache=True, inline="always")
def _verlet_drift(y, dt, i0, i1):
    for j0, j1 in aligned_parts(i0, i1):
        u = y[0][j0:j1]
        w = y[1][j0:j1]
        for i in range(u.size):
            u[i] += dt * w[i]


@njit(cache=True, inline="always")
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
@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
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


#: the set-up: the differences of the first prediction from the initial scaled
#: derivatives, q = T P r (integers: exact in float64)
_GEAR5_START = GEAR5_DIFFERENCES @ GEAR5_PREDICTOR


@njit(cache=True)
def _gear5_start(y, i0, i1):
    start = _GEAR5_START
    r = np.empty(6)
    for i in range(i0, i1):
        for k in range(6):
            r[k] = y[k, i]
        for j in range(6):
            q = 0.0
            for k in range(5, -1, -1):  # the smaller terms first
                q += start[j, k] * r[k]
            y[j, i] = q


@njit(cache=True, inline="always")
def _gear5_mismatch(h2, a, x2, x3, x4, x5):
    """e = dt^2/2 a - p_2, with p_2 = (T^-1 q)_2 from the differences."""
    _, _, _, _, w4, w5 = GEAR5_R2_WEIGHTS
    # w2 = w3 = 1/2: one addition for a multiply-add (8 % faster on Zen 1: its adders idle)
    predicted_r2 = fma(0.5, x2 + x3, fma(w4, x4, w5 * x5))
    return fma(h2, a, -predicted_r2)


@njit(cache=True, inline="always")
def _gear5_next(x0, x1, x2, x3, x4, x5, e):
    """Q x + (Q T C) e, one bead: the next prediction from x, with the correction e."""
    g0, g1, g2, g3, g4, g5 = GEAR5_DIFFERENCE_CORRECTOR
    s4 = x4 + x5
    s3 = x3 + s4
    s2 = x2 + s3
    s1 = x1 + s2
    return (fma(g0, e, x0 + s1), fma(g1, e, s1), fma(g2, e, s2), fma(g3, e, s3),
            fma(g4, e, s4), fma(g5, e, x5))


# Correct and predict in one sweep. Two functions, not one with a flag: a loop beside
# the other in one function made the unflagged one 1.25x slower on Zen 1.
@njit(cache=True)
def _gear5_advance(y, work, h2, i0, i1):
    for j0, j1 in aligned_parts(i0, i1):
        q0, q1, q2, q3, q4, q5 = _gear5_rows(y, j0, j1)
        a = work[0][j0:j1]
        for i in range(q0.size):
            x2, x3, x4, x5 = q2[i], q3[i], q4[i], q5[i]
            e = _gear5_mismatch(h2, a[i], x2, x3, x4, x5)
            q0[i], q1[i], q2[i], q3[i], q4[i], q5[i] = _gear5_next(
                q0[i], q1[i], x2, x3, x4, x5, e)


@njit(cache=True)
def _gear5_advance_kept(y, work, h2, i0, i1):
    # _gear5_advance, also writing the corrected u = p_0 + C_0 e and
    # r_1 = (T^-1 q)_1 + C_1 e to work rows 1 and 2
    c0, c1 = GEAR5_CORRECTOR[0], GEAR5_CORRECTOR[1]
    _, _, w2, w3, w4, w5 = GEAR5_R1_WEIGHTS
    for j0, j1 in aligned_parts(i0, i1):
        q0, q1, q2, q3, q4, q5 = _gear5_rows(y, j0, j1)
        a = work[0][j0:j1]
        u = work[1][j0:j1]
        s = work[2][j0:j1]
        for i in range(q0.size):
            x0, x1, x2, x3, x4, x5 = q0[i], q1[i], q2[i], q3[i], q4[i], q5[i]
            e = _gear5_mismatch(h2, a[i], x2, x3, x4, x5)
            u[i] = fma(c0, e, x0)
            s[i] = fma(c1, e, x1 + fma(w2, x2, fma(w3, x3, fma(w4, x4, w5 * x5))))
            q0[i], q1[i], q2[i], q3[i], q4[i], q5[i] = _gear5_next(
                x0, x1, x2, x3, x4, x5, e)


@njit(cache=True, inline="always")
def _gear5_advance_either(y, work, h2, i0, i1, keep):
    if keep:
        _gear5_advance_kept(y, work, h2, i0, i1)
    else:
        _gear5_advance(y, work, h2, i0, i1)


@njit(cache=True, inline="always")
def gear5_step(integrator, law, y, work, inv_mass, lo, hi, keep=True):
    accelerations(law, y[0], inv_mass, work[0], lo, hi)
    _gear5_advance_either(y, work, 0.5 * integrator.dt * integrator.dt, lo, hi, keep)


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
def gear5_step_parallel(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush, keep=True):
    for b in prange(nblocks):
        i0, i1 = _block(lo, hi, b, nblocks)
        old = enter_flush_to_zero(flush)
        accelerations(law, y[0], inv_mass, work[0], i0, i1)
        leave_flush_to_zero(old)
    h2 = 0.5 * integrator.dt * integrator.dt
    for b in prange(nblocks):
        i0, i1 = _block(lo, hi, b, nblocks)
        old = enter_flush_to_zero(flush)
        _gear5_advance_either(y, work, h2, i0, i1, keep)
        leave_flush_to_zero(old)


@njit(cache=True, inline="always")
def extend_active(y, active, threshold=0.0, margin=1):
    """One past the last bead of the disturbance, from ``active`` on.

    threshold = 0: the smallest index >= active beyond which every row of y is exactly
    zero. threshold > 0 [m]: one past the last bead whose displacement |y[0]| exceeds it,
    looked for among the ``margin`` beads from ``active`` (those a step computes beyond
    it): beads beyond are then treated as at rest, an approximation (see
    Run.window_tolerance).
    """
    n = y.shape[1]
    if threshold > 0.0:
        u = y[0]
        while True:
            j = min(n, active + margin) - 1
            while j >= active and not abs(u[j]) > threshold:
                j -= 1
            if j < active:
                return active
            active = j + 1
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


def step(integrator, law, y, work, inv_mass, lo, hi, keep):
    """Advance beads [lo, hi) by one time step (compiled only); ``keep``: the step is
    observed or ends a segment, so the current state must be readable afterwards
    (:func:`positions`, :func:`velocity`)."""
    raise NotImplementedError


def reach(integrator):
    """Beads beyond the last nonzero one that one step can disturb, plus one (compiled)."""
    raise NotImplementedError


# The impls call the step kernels by their global names: numba then emits direct,
# inlinable calls (a kernel held in a variable would become an indirect call).
@overload(step, inline="always")
def _step(integrator, law, y, work, inv_mass, lo, hi, keep):
    cls = integrator.instance_class
    if cls is Verlet:
        def impl(integrator, law, y, work, inv_mass, lo, hi, keep):
            verlet_step(integrator, law, y, work, inv_mass, lo, hi)
        return impl
    if cls is RK4:
        def impl(integrator, law, y, work, inv_mass, lo, hi, keep):
            rk4_step(integrator, law, y, work, inv_mass, lo, hi)
        return impl
    if cls is Gear5:
        def impl(integrator, law, y, work, inv_mass, lo, hi, keep):
            gear5_step(integrator, law, y, work, inv_mass, lo, hi, keep)
        return impl
    return None


def positions(integrator, y, work):
    """The displacements of every bead [m] at the current time (compiled)."""
    raise NotImplementedError


@overload(positions)
def _positions(integrator, y, work):
    if integrator.instance_class is Gear5:
        return lambda integrator, y, work: work[1]
    if integrator.instance_class in (Verlet, RK4):
        return lambda integrator, y, work: y[0]
    return None


def prepare(integrator, y, work, lo, hi):
    """Turn the initial state rows into the stepping form (compiled). Beads >= hi must be
    at rest (every row zero) and their work rows zero: they are not touched, so that a
    long chain's untouched memory stays unallocated."""
    raise NotImplementedError


@overload(prepare)
def _prepare(integrator, y, work, lo, hi):
    if integrator.instance_class is Gear5:
        def impl(integrator, y, work, lo, hi):
            # the current state as a kept step leaves it, then the first prediction
            # (loops, not slice assignments: those take seconds to compile)
            for i in range(hi):
                work[1, i] = y[0, i]
                work[2, i] = y[1, i]
            _gear5_start(y, lo, hi)
        return impl
    if integrator.instance_class is RK4:
        def impl(integrator, y, work, lo, hi):
            for i in range(lo):  # a held bead's stage positions are its position
                work[4, i] = y[0, i]
        return impl
    if integrator.instance_class is Verlet:
        return lambda integrator, y, work, lo, hi: None
    return None


@njit(cache=True)
def prepare_now(integrator, y, work, lo, hi, flush):
    """:func:`prepare`, under the kernels' FP environment (once, before the first step)."""
    old = enter_flush_to_zero(flush)
    prepare(integrator, y, work, lo, hi)
    leave_flush_to_zero(old)


@njit(cache=True)
def positions_now(integrator, y, work):
    """A copy of the displacements of every bead [m] (for snapshots and contact maps)."""
    return positions(integrator, y, work).copy()


def velocity(integrator, law, y, work, inv_mass, lo, hi, v_scale):
    """(array, scale): the velocities of beads [0, hi) are array * scale [m/s] (compiled)."""
    raise NotImplementedError


@overload(velocity)
def _velocity(integrator, law, y, work, inv_mass, lo, hi, v_scale):
    if integrator.instance_class is Verlet:
        def impl(integrator, law, y, work, inv_mass, lo, hi, v_scale):
            return verlet_velocity(integrator, law, y, work, inv_mass, lo, hi), 1.0
        return impl
    if integrator.instance_class is RK4:
        def impl(integrator, law, y, work, inv_mass, lo, hi, v_scale):
            return y[1], v_scale
        return impl
    if integrator.instance_class is Gear5:
        def impl(integrator, law, y, work, inv_mass, lo, hi, v_scale):
            return work[2], v_scale
        return impl
    return None


def step_parallel(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush, keep):
    """:func:`step` with the beads split into ``nblocks`` blocks run in parallel."""
    raise NotImplementedError


@overload(step_parallel)
def _step_parallel(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush, keep):
    cls = integrator.instance_class
    if cls is Verlet:
        def impl(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush, keep):
            verlet_step_parallel(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush)
        return impl
    if cls is RK4:
        def impl(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush, keep):
            rk4_step_parallel(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush)
        return impl
    if cls is Gear5:
        def impl(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush, keep):
            gear5_step_parallel(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush,
                                keep)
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


class Blocks(NamedTuple):
    """Steps over at least ``min_beads`` beads run on ``count`` threads, one block of beads
    each (the same result to the bit). Passed as ``blocks`` to :func:`run_segment`;
    ``None`` there is the serial loop, compiled without the parallel steps (they take
    about as long to compile as the rest of the loop)."""

    count: int
    min_beads: int


@njit(cache=True)
def run_segment(integrator, law, y, work, inv_mass, mass, lo, window, active, step0, n_steps,
                stride, samples, n_samples, v_scale, obs_params, flush, blocks=None,
                threshold=0.0):
    """Advance ``n_steps`` steps from step number ``step0``; observe every ``stride`` steps.

    The one loop of granchain, for every integrator and contact law (their types select
    the compiled step and force). Observations go to ``samples[n_samples, :]`` onwards
    (fields: observe.FIELDS). With ``window`` only beads below ``active + reach`` are
    computed; ``active`` (one past the last bead whose state is nonzero, or whose
    displacement exceeds ``threshold`` [m] if that is > 0: :func:`extend_active`) is
    updated after each step. ``blocks`` (a :class:`Blocks`, or None: serial) runs large
    steps on several threads (the same result to the bit).

    Returns (step, active, n_samples, status): status 0 ok, else the fault code of
    :func:`observe`, in which case the loop stopped at that sample.
    """
    old = enter_flush_to_zero(flush)
    n = y.shape[1]
    dt = integrator.dt
    margin = reach(integrator)
    step_no = step0
    status = 0
    last = step0 + n_steps
    scratch = observe_scratch(n)
    for _ in range(n_steps):
        hi = min(n, active + margin) if window else n
        keep = (step_no + 1) % stride == 0 or step_no + 1 == last
        # blocks is None: numba prunes the parallel branch at compile time
        if blocks is not None and hi - lo >= blocks.min_beads:
            step_parallel(integrator, law, y, work, inv_mass, lo, hi, blocks.count, flush,
                          keep)
        else:
            step(integrator, law, y, work, inv_mass, lo, hi, keep)
        step_no += 1
        # tracked in both modes: observations use it
        active = extend_active(y, active, threshold, margin)
        if step_no % stride == 0:
            row = samples[n_samples]
            row[0] = step_no * dt
            status = _observe_state(integrator, law, y, work, inv_mass, mass, lo, active,
                                    v_scale, obs_params, row, scratch)
            n_samples += 1
            if status != 0:
                break
    leave_flush_to_zero(old)
    return step_no, active, n_samples, status


@njit(cache=True, inline="always")
def _observe_state(integrator, law, y, work, inv_mass, mass, lo, active, v_scale, obs_params,
                   row, scratch):
    # One bead beyond the last nonzero one: Verlet's velocity there is dt/2 a, nonzero as
    # soon as its left contact closes (zeros change no other observation).
    hi = min(y.shape[1], active + 1)
    vel, scale = velocity(integrator, law, y, work, inv_mass, lo, hi, v_scale)
    return observe(law, positions(integrator, y, work), vel, scale, mass, lo, hi, obs_params,
                   row, scratch)


@njit(cache=True)
def observe_now(integrator, law, y, work, inv_mass, mass, lo, active, v_scale, obs_params,
                row, flush):
    """One observation outside the loop (e.g. at t = 0), under the same FP environment."""
    old = enter_flush_to_zero(flush)
    status = _observe_state(integrator, law, y, work, inv_mass, mass, lo, active, v_scale,
                            obs_params, row, observe_scratch(y.shape[1]))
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
WORK_ROWS = {Verlet: 1, RK4: 5, Gear5: 3}

__all__ = ["Verlet", "RK4", "Gear5", "Blocks", "run_segment", "observe_now", "extend_active",
           "last_nonzero", "velocities_now", "positions_now", "prepare_now", "STATE_ROWS",
           "WORK_ROWS", "N_FIELDS"]
