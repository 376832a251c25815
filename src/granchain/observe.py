"""What is observed during a run, and how the front is defined.

Sampled every ``sample_every`` seconds, inside the compiled loop:

``energy``
    E = sum_i m v_i^2 / 2 + sum_contacts E_c(u_i - u_{i+1}) [J]. The model conserves it
    (the held bead does no work), so ``energy_error`` = |E - E(0)| / E(0) measures the
    integrator.

The front. Let i_max be the bead of largest velocity (beads that can move only; the
first one on ties) and A = v[i_max] > 0 its velocity. The front is the contiguous run of
beads i_left..i_right containing i_max on which v_i > theta A, theta = ``front_threshold``
(default 1e-2). This is the paper's "beads with velocities greater than zero belonging to
the front" (section 4.1) made precise: behind the front the detached beads move backwards
(v < 0) and end it; ahead of it an explicit scheme leaves an exponentially small
precursor (v > 0 but ~1e-300 a few hundred beads on), which theta excludes. The precursor
falls off like an Airy tail whose length scale grows as t^(1/3), like the front itself, so
theta shifts the width by a factor, not its exponent (tested in the analysis).

``front_amplitude`` A [m/s]; ``front_index`` i_max; ``front_width`` i_right - i_left + 1
[beads]; ``front_centroid`` sum i v_i / sum v_i over the front [bead index]; ``front_energy``
kinetic energy of the front's beads plus the elastic energy of every contact touching one
of them [J]; ``leading_index`` the right-most bead with |v| > ``leading_threshold`` * A
(default 1e-6): how far the precursor has reached at that level (threshold zero would only
measure floating-point underflow). Indices are -1 and widths 0 while no bead moves forward.
"""

from ._kernels.observe import FIELDS

#: name -> (long_name, units, dtype) of every sampled variable
SAMPLE_VARIABLES = {
    "energy": ("total energy (kinetic + elastic)", "J", "f8"),
    "energy_error": ("relative energy error |E - E(0)| / E(0)", "1", "f8"),
    "front_amplitude": ("front amplitude A: largest bead velocity", "m s-1", "f8"),
    "front_index": ("index of the bead of largest velocity", "1", "i8"),
    "front_width": ("front width L: beads of the front with v > front_threshold * A",
                    "1", "i8"),
    "leading_index": ("right-most bead with |v| > leading_threshold * A", "1", "i8"),
    "front_centroid": ("velocity-weighted mean bead index of the front", "1", "f8"),
    "front_energy": ("energy carried by the front's beads and contacts", "J", "f8"),
}

assert tuple(SAMPLE_VARIABLES) == FIELDS[1:]
