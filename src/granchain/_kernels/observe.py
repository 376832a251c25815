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


# Reductions may be reassociated (vectorised); NaN and inf keep their IEEE meaning so
# that a blow-up is still seen. Both window modes reduce over the same range [0, hi)
# (hi: one past the last nonzero bead), so they still agree to the bit.
_REDUCE = {"reassoc", "contract", "nsz"}


@njit(cache=True, fastmath=_REDUCE)
def _energies(law, u, v_raw, v_scale, mass, hi):
    """Kinetic and elastic energy of beads [0, hi) and their contacts [J]."""
    n = u.size
    kinetic = 0.0
    for i in range(hi):
        w = v_raw[i] * v_scale
        kinetic += mass[i] * w * w
    potential = 0.0
    for j in range(min(hi, n - 1)):
        potential += contact_energy(law, u[j] - u[j + 1])
    return 0.5 * kinetic, potential


@njit(cache=True, fastmath=_REDUCE)
def _largest(x, lo, hi):
    best = -math.inf
    for i in range(lo, hi):
        best = max(best, x[i])
    return best


@njit(cache=True)
def observe(law, u, v_raw, v_scale, mass, lo, hi, params, out):
    """Fill out[1:] for the state (u, v = v_raw * v_scale); beads >= hi are at rest.

    Returns OK, NOT_FINITE (energy is NaN or inf) or ENERGY_DRIFT (relative energy error
    above params[MAX_ENERGY_ERROR]).
    """
    n = u.size
    kinetic, potential = _energies(law, u, v_raw, v_scale, mass, hi)
    lo = max(lo, 0)
    # the fastest bead: its (scaled) velocity by a vectorised max, then the first bead
    # that has it; v_scale > 0 preserves the order
    top = _largest(v_raw, lo, hi)
    i_max = -1
    for i in range(lo, hi):
        if v_raw[i] == top:
            i_max = i
            break
    amplitude = top * v_scale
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
