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
def observe(law, u, v_raw, v_scale, mass, lo, hi, params, out):
    """Fill out[1:] for the state (u, v = v_raw * v_scale); beads >= hi are at rest.

    Returns OK, NOT_FINITE (energy is NaN or inf) or ENERGY_DRIFT (relative energy error
    above params[MAX_ENERGY_ERROR]).
    """
    n = u.size
    kinetic = 0.0
    amplitude = -math.inf
    i_max = -1
    for i in range(hi):
        vi = v_raw[i] * v_scale
        kinetic += 0.5 * mass[i] * vi * vi
        if i >= lo and vi > amplitude:
            amplitude = vi
            i_max = i
    potential = 0.0
    for j in range(min(hi, n - 1)):
        potential += contact_energy(law, u[j] - u[j + 1])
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
