"""Plain-numpy twins of the compiled kernels, written for clarity, used as test oracles.

Each function mirrors one kernel of :mod:`granchain._kernels` but returns new arrays
instead of writing in place. ``law`` is a :class:`granchain.contact.BilinearContact`.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq

from ._kernels.steppers import GEAR5_CORRECTOR, GEAR5_PREDICTOR


def accelerations(law, u, inv_mass, lo=1, hi=None):
    """a_i = (F(u_{i-1} - u_i) - F(u_i - u_{i+1})) / m_i on [lo, hi), zero elsewhere.

    Args:
        law: the contact law (a :class:`~granchain.contact.ContactLaw`).
        u: the displacements [m].
        inv_mass: 1/m of each bead [1/kg].
        lo: the first bead with an acceleration.
        hi: one past the last (None: all).

    Returns:
        The accelerations [m/s^2], a new array.
    """
    n = u.size
    hi = n if hi is None else hi
    f = law.force(u[:-1] - u[1:])  # f[j]: contact between beads j and j+1
    left = np.concatenate(([0.0], f))
    right = np.concatenate((f, [0.0]))
    a = np.zeros(n)
    a[lo:hi] = ((left - right) * inv_mass)[lo:hi]
    return a


def verlet_step(dt, law, y, inv_mass, lo=1, hi=None):
    """Velocity Verlet in kick-drift form on y = (u, w = v - dt/2 a(u)).

    Args:
        dt: the time step [s].
        law: the contact law (a :class:`~granchain.contact.ContactLaw`).
        y: the state [2, n]: u [m] and w [m/s].
        inv_mass: 1/m of each bead [1/kg].
        lo: the first bead advanced (1: bead 0 held).
        hi: one past the last bead advanced (None: all).

    Returns:
        The state after the step, a new [2, n] array.
    """
    u, w = (row.copy() for row in y)
    s = slice(lo, hi)
    w[s] += dt * accelerations(law, u, inv_mass, lo, hi)[s]
    u[s] += dt * w[s]
    return np.array([u, w])


def verlet_velocity(dt, law, y, inv_mass, lo=1, hi=None):
    """The velocities of a Verlet state: v = w + dt/2 a(u) on [lo, hi), w elsewhere.

    Args:
        dt: the time step [s].
        law: the contact law (a :class:`~granchain.contact.ContactLaw`).
        y: the state [2, n]: u [m] and w [m/s].
        inv_mass: 1/m of each bead [1/kg].
        lo: the first bead advanced (1: bead 0 held).
        hi: one past the last bead advanced (None: all).

    Returns:
        The velocities [m/s], a new array.
    """
    v = y[1].copy()
    s = slice(lo, hi)
    v[s] += 0.5 * dt * accelerations(law, y[0], inv_mass, lo, hi)[s]
    return v


def rk4_step(dt, law, y, inv_mass, lo=1, hi=None):
    """One classical RK4 step in plain numpy (the test oracle of the compiled RK4).

    Args:
        dt: the time step [s].
        law: the contact law (a :class:`~granchain.contact.ContactLaw`).
        y: the state [2, n]: displacements [m] and velocities [m/s].
        inv_mass: 1/m of each bead [1/kg].
        lo: the first bead advanced (1: bead 0 held).
        hi: one past the last bead advanced (None: all).

    Returns:
        The state after the step, a new [2, n] array.
    """
    u, v = y[0].copy(), y[1].copy()
    s = slice(lo, hi)

    def slope(uu, vv):
        return vv, accelerations(law, uu, inv_mass, lo, hi)

    def shifted(base, incr, h):
        out = base.copy()
        out[s] += h * incr[s]
        return out

    k1u, k1v = slope(u, v)
    k2u, k2v = slope(shifted(u, k1u, dt / 2), shifted(v, k1v, dt / 2))
    k3u, k3v = slope(shifted(u, k2u, dt / 2), shifted(v, k2v, dt / 2))
    k4u, k4v = slope(shifted(u, k3u, dt), shifted(v, k3v, dt))
    u[s] += dt / 6 * (k1u + 2 * k2u + 2 * k3u + k4u)[s]
    v[s] += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)[s]
    return np.array([u, v])


def gear5_step(dt, law, y, inv_mass, lo=1, hi=None):
    """One Gear5 step in the textbook order: correct, then predict (steppers.Gear5
    stores the same prediction as backward differences, T y).

    Args:
        dt: the time step [s].
        law: the contact law (a :class:`~granchain.contact.ContactLaw`).
        y: the predicted scaled derivatives y = P r(t_n) [6, n], r_q = dt^q u^(q) / q!
            [m].
        inv_mass: 1/m of each bead [1/kg].
        lo: the first bead advanced (1: bead 0 held).
        hi: one past the last bead advanced (None: all).

    Returns:
        (next predicted rows, corrected rows), new [6, n] arrays.
    """
    s = slice(lo, hi)
    a = accelerations(law, y[0], inv_mass, lo, hi)
    corr = 0.5 * dt * dt * a[s] - y[2, s]
    corrected = y.copy()
    corrected[:, s] += np.asarray(GEAR5_CORRECTOR)[:, None] * corr[None, :]
    predicted = corrected.copy()
    predicted[:, s] = GEAR5_PREDICTOR @ corrected[:, s]
    return predicted, corrected


def observe(law, u, v, mass, lo, front_threshold, leading_threshold, e0):
    """The observation fields of the compiled observer for one state.

    Args:
        law: the contact law (a :class:`~granchain.contact.ContactLaw`).
        u: the displacements [m].
        v: the velocities [m/s].
        mass: the beads' masses [kg].
        lo: the first bead that moves.
        front_threshold: the front's edge, as a fraction of its amplitude.
        leading_threshold: the leading edge's, as a fraction of the amplitude.
        e0: the injected energy [J].

    Returns:
        A dict of the fields (energy [J], energy_error, front amplitude [m/s], index,
        width [beads], leading index, centroid [bead] and energy [J]).
    """
    energy = float(np.sum(0.5 * mass * v * v) + np.sum(law.energy(u[:-1] - u[1:])))
    out = {"energy": energy, "energy_error": abs(energy - e0) / (e0 if e0 > 0 else 1.0)}
    i_max = lo + int(np.argmax(v[lo:]))
    amp = v[i_max]
    if not amp > 0:
        return out | {"front_amplitude": 0.0, "front_index": -1, "front_width": 0,
                      "leading_index": -1, "front_centroid": np.nan, "front_energy": 0.0}
    fast = v > front_threshold * amp
    left = i_max
    while left - 1 >= lo and fast[left - 1]:
        left -= 1
    right = i_max
    while right + 1 < v.size and fast[right + 1]:
        right += 1
    idx = np.arange(left, right + 1)
    beyond = np.nonzero(np.abs(v[right + 1:]) > leading_threshold * amp)[0]
    leading = right + 1 + beyond[-1] if beyond.size else right
    contacts = np.arange(max(left - 1, 0), min(right + 1, u.size - 1))
    front_energy = float(np.sum(0.5 * mass[idx] * v[idx] ** 2)
                         + np.sum(law.energy(u[contacts] - u[contacts + 1])))
    return out | {"front_amplitude": float(amp), "front_index": i_max,
                  "front_width": right - left + 1, "leading_index": int(leading),
                  "front_centroid": float(np.sum(idx * v[idx]) / np.sum(v[idx])),
                  "front_energy": front_energy}


def _maybe_switching(z_a, z_b, width, sign, n, j0):
    """The contacts from j0 on for which :func:`_first_switch` may find a root in an
    interval of ``width`` [s] (its two tests, on every contact at once)."""
    g_a, g_b = (sign * (zz[:n - 1] - zz[1:n]) for zz in (z_a, z_b))
    r_a, r_b = (sign * (zz[n:2 * n - 1] - zz[n + 1:2 * n]) for zz in (z_a, z_b))
    crossing = (g_b < 0.0) & (0.0 <= g_a)
    dipping = (r_a < 0.0) & (0.0 < r_b) & (np.minimum(g_a + r_a * width,
                                                      g_b - r_b * width) < 0.0)
    return [int(j) for j in np.flatnonzero(crossing | dipping) if j >= j0]


def _first_switch(b, z_a, z_b, s_a, s_b, j, sign, n, xtol):
    """The first time in (s_a, s_b] where contact j's signed overlap (sign x overlap)
    falls below zero, or None: z' = b z, z_a and z_b the states at s_a and s_b."""
    def signed(s, row):  # row 0: the overlap, n: its rate
        zz = expm(b * (s - s_a)) @ z_a
        return sign * (zz[row + j] - zz[row + j + 1])

    def solve(row, lo, hi):
        return brentq(signed, lo, hi, args=(row,), xtol=xtol, rtol=1e-15)

    g_a, g_b = (sign * (zz[j] - zz[j + 1]) for zz in (z_a, z_b))
    r_a, r_b = (sign * (zz[n + j] - zz[n + j + 1]) for zz in (z_a, z_b))
    if g_b < 0.0 <= g_a:
        # rising first (as just after a switch): the root is after its maximum
        left = solve(n, s_a, s_b) if r_a > 0.0 else s_a
        return solve(0, left, s_b)
    width = s_b - s_a
    # a minimum inside that the tangents at the ends (below a convex minimum) do not
    # keep above zero
    if r_a < 0.0 < r_b and min(g_a + r_a * width, g_b - r_b * width) < 0.0:
        s_min = solve(n, s_a, s_b)
        if signed(s_min, 0) < 0.0:
            return solve(0, s_a, s_min)
    return None


def exact_bilinear_chain(stiffness, masses, u0, v0, t_end, *, traction_ratio=0.0, lo=0,
                         grid=None):
    """The exact motion of a chain of bilinear contacts (the events integrator's oracle).

    Contact j joins beads j and j + 1: F = k delta compressed, r k delta stretched.
    Between switches the motion is linear, z' = B z with z = (u, v, 1), taken exactly,
    z(t) = expm(B t) z(0); a switch is a root of an overlap, bracketed on a grid, where
    a sign change or an extremum that crosses zero (two roots in one interval: a graze)
    is refined by brentq. Assumed: an overlap has at most one extremum in a grid
    interval, convex there (the grid is fine against every frequency).

    Args:
        stiffness: k of each of the n - 1 contacts [N/m].
        masses: the n beads' masses [kg].
        u0: the displacements at t = 0 [m].
        v0: the velocities at t = 0 [m/s].
        t_end: the end [s].
        traction_ratio: r [dimensionless].
        lo: the beads below it are held.
        grid: the bracketing grid [s] (default: 1/20 of the fastest period).

    Returns:
        (u [m], v [m/s], events) at t_end, events a list of (time [s], contact, +1
        closed or -1 opened).
    """
    k = np.asarray(stiffness, dtype=float)
    m = np.asarray(masses, dtype=float)
    n = m.size
    r = float(traction_ratio)
    u = np.array(u0, dtype=float)
    v = np.array(v0, dtype=float)
    v[:lo] = 0.0
    stretched = (u[:-1] - u[1:]) < 0.0
    if grid is None:
        grid = 0.05 * 2 * np.pi / (2.0 * np.sqrt(k.max() / m.min()))

    def generator(stretched):
        kk = k * np.where(stretched, r, 1.0)
        a = np.zeros((n, n))
        for j in range(n - 1):
            for i, sign in ((j, -1.0), (j + 1, 1.0)):
                a[i, j] += sign * kk[j] / m[i]
                a[i, j + 1] -= sign * kk[j] / m[i]
        a[:lo] = 0.0
        b = np.zeros((2 * n + 1, 2 * n + 1))
        b[:n, n:2 * n] = np.eye(n)
        b[n:2 * n, :n] = a
        return b

    events = []
    t = 0.0
    z = np.concatenate((u, v, [1.0]))
    while t < t_end:
        b = generator(stretched)
        step = expm(b * grid)
        sign = np.where(stretched, -1.0, 1.0)
        found = None
        z_a, s_a = z, 0.0
        while found is None and t + s_a < t_end:
            whole = s_a + grid <= t_end - t
            s_b = s_a + grid if whole else t_end - t
            z_b = step @ z_a if whole else expm(b * (s_b - s_a)) @ z_a
            for j in _maybe_switching(z_a, z_b, s_b - s_a, sign, n, max(lo - 1, 0)):
                root = _first_switch(b, z_a, z_b, s_a, s_b, j, sign[j], n,
                                     1e-15 * max(t, grid))
                if root is not None and root <= 1e-12 * grid:
                    root = None  # the switch that started this piece (rounding)
                if root is not None and (found is None or root < found[0]):
                    found = (root, j)
            if found is None:
                z_a, s_a = z_b, s_b
        if found is None:
            z = z_a
            break
        s, j = found
        z = expm(b * (s - s_a)) @ z_a
        t += s
        stretched = stretched.copy()
        stretched[j] = not stretched[j]
        events.append((t, j, -1 if stretched[j] else 1))
    return z[:n], z[n:2 * n], events
