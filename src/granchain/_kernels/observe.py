"""On-the-fly observations of the chain, computed inside the compiled loop.

The front (see :mod:`granchain.observe` for the full definition): the bead of largest
velocity, i_max, and the contiguous run of beads around it whose velocity exceeds
``front_threshold * A`` with A = v[i_max].
"""

import math

from numba import njit

from .laws import contact_energy

FIELDS = ("t", "energy", "energy_error", "front_amplitude", "front_index", "front_width",
          "leading_index", "front_centroid", "front_energy")
N_FIELDS = len(FIELDS)

# obs_params layout
E0, FRONT_THRESHOLD, LEADING_THRESHOLD, MAX_ENERGY_ERROR = 0, 1, 2, 3

OK, NOT_FINITE, ENERGY_DRIFT = 0, 1, 2


@njit(cache=True)
def _energies(law, u, v_raw, v_scale, mass, hi):
    """Kinetic and elastic energy of beads [0, hi) and their contacts [J].

    Four partial sums keyed on the bead index (i mod 4), combined in a fixed order: the
    sums run in parallel, and beads at rest beyond ``hi`` would only add exact zeros to
    the same partial sums, so the result does not depend on ``hi`` (window on or off).
    """
    n = u.size
    k0 = k1 = k2 = k3 = 0.0
    p0 = p1 = p2 = p3 = 0.0
    m4 = hi - hi % 4
    for i in range(0, m4, 4):
        w0 = v_raw[i] * v_scale
        w1 = v_raw[i + 1] * v_scale
        w2 = v_raw[i + 2] * v_scale
        w3 = v_raw[i + 3] * v_scale
        k0 += 0.5 * mass[i] * w0 * w0
        k1 += 0.5 * mass[i + 1] * w1 * w1
        k2 += 0.5 * mass[i + 2] * w2 * w2
        k3 += 0.5 * mass[i + 3] * w3 * w3
    for i in range(m4, hi):
        w = v_raw[i] * v_scale
        e = 0.5 * mass[i] * w * w
        r = i % 4
        if r == 0:
            k0 += e
        elif r == 1:
            k1 += e
        else:
            k2 += e
    nc = min(hi, n - 1)
    c4 = nc - nc % 4
    for j in range(0, c4, 4):
        p0 += contact_energy(law, u[j] - u[j + 1])
        p1 += contact_energy(law, u[j + 1] - u[j + 2])
        p2 += contact_energy(law, u[j + 2] - u[j + 3])
        p3 += contact_energy(law, u[j + 3] - u[j + 4])
    for j in range(c4, nc):
        e = contact_energy(law, u[j] - u[j + 1])
        r = j % 4
        if r == 0:
            p0 += e
        elif r == 1:
            p1 += e
        else:
            p2 += e
    return (k0 + k1) + (k2 + k3), (p0 + p1) + (p2 + p3)


@njit(cache=True)
def observe(law, u, v_raw, v_scale, mass, lo, hi, params, out):
    """Fill out[1:] for the state (u, v = v_raw * v_scale); beads >= hi are at rest.

    Returns OK, NOT_FINITE (energy is NaN or inf) or ENERGY_DRIFT (relative energy error
    above params[MAX_ENERGY_ERROR]).
    """
    n = u.size
    kinetic, potential = _energies(law, u, v_raw, v_scale, mass, hi)
    amplitude = -math.inf
    i_max = -1
    for i in range(max(lo, 0), hi):
        vi = v_raw[i] * v_scale
        if vi > amplitude:
            amplitude = vi
            i_max = i
    energy = kinetic + potential
    e0 = params[E0]
    error = abs(energy - e0) / (e0 if e0 > 0.0 else 1.0)
    out[1] = energy
    out[2] = error

    if i_max < 0 or not amplitude > 0.0:
        out[3] = 0.0
        out[4] = -1.0
        out[5] = 0.0
        out[6] = -1.0
        out[7] = math.nan
        out[8] = 0.0
    else:
        level = params[FRONT_THRESHOLD] * amplitude
        left = i_max
        while left - 1 >= lo and v_raw[left - 1] * v_scale > level:
            left -= 1
        right = i_max
        while right + 1 < hi and v_raw[right + 1] * v_scale > level:
            right += 1
        weight = 0.0
        moment = 0.0
        front_kinetic = 0.0
        for i in range(left, right + 1):
            vi = v_raw[i] * v_scale
            weight += vi
            moment += i * vi
            front_kinetic += 0.5 * mass[i] * vi * vi
        front_potential = 0.0
        for j in range(max(left - 1, 0), min(right + 1, n - 1)):
            front_potential += contact_energy(law, u[j] - u[j + 1])
        lead_level = params[LEADING_THRESHOLD] * amplitude
        leading = right
        for i in range(hi - 1, right, -1):
            if abs(v_raw[i] * v_scale) > lead_level:
                leading = i
                break
        out[3] = amplitude
        out[4] = i_max
        out[5] = right - left + 1
        out[6] = leading
        out[7] = moment / weight
        out[8] = front_kinetic + front_potential

    if not math.isfinite(energy):
        return NOT_FINITE
    if error > params[MAX_ENERGY_ERROR]:
        return ENERGY_DRIFT
    return OK
