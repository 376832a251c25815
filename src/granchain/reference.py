"""Plain-numpy twins of the compiled kernels, written for clarity, used as test oracles.

Each function mirrors one kernel of :mod:`granchain._kernels` but returns new arrays
instead of writing in place. ``law`` is a :class:`granchain.contact.BilinearContact`.
"""

from __future__ import annotations

import numpy as np

from ._kernels.steppers import GEAR5_CORRECTOR, GEAR5_PREDICTOR


def accelerations(law, u, inv_mass, lo=1, hi=None):
    """a_i = (F(u_{i-1} - u_i) - F(u_i - u_{i+1})) / m_i on [lo, hi), zero elsewhere."""
    n = u.size
    hi = n if hi is None else hi
    f = law.force(u[:-1] - u[1:])  # f[j]: contact between beads j and j+1
    left = np.concatenate(([0.0], f))
    right = np.concatenate((f, [0.0]))
    a = np.zeros(n)
    a[lo:hi] = ((left - right) * inv_mass)[lo:hi]
    return a


def verlet_step(dt, law, y, inv_mass, lo=1, hi=None):
    """Velocity Verlet in kick-drift form on y = (u, w = v - dt/2 a(u))."""
    u, w = (row.copy() for row in y)
    s = slice(lo, hi)
    w[s] += dt * accelerations(law, u, inv_mass, lo, hi)[s]
    u[s] += dt * w[s]
    return np.array([u, w])


def verlet_velocity(dt, law, y, inv_mass, lo=1, hi=None):
    """v = w + dt/2 a(u) on [lo, hi), w elsewhere [m/s]."""
    v = y[1].copy()
    s = slice(lo, hi)
    v[s] += 0.5 * dt * accelerations(law, y[0], inv_mass, lo, hi)[s]
    return v


def rk4_step(dt, law, y, inv_mass, lo=1, hi=None):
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
    """(next predicted rows, corrected rows) from the predicted scaled derivatives
    y = P r(t_n), in the textbook order: correct, then predict (steppers.Gear5 stores
    the same prediction as backward differences, T y)."""
    s = slice(lo, hi)
    a = accelerations(law, y[0], inv_mass, lo, hi)
    corr = 0.5 * dt * dt * a[s] - y[2, s]
    corrected = y.copy()
    corrected[:, s] += np.asarray(GEAR5_CORRECTOR)[:, None] * corr[None, :]
    predicted = corrected.copy()
    predicted[:, s] = GEAR5_PREDICTOR @ corrected[:, s]
    return predicted, corrected


def observe(law, u, v, mass, lo, front_threshold, leading_threshold, e0):
    """The observation fields of :mod:`granchain.observe` for one state, as a dict."""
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
