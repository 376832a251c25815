"""Contact laws, written once pointwise.

A law is a small NamedTuple; its *type* selects the compiled specialisation, so the
force loop is written once (:mod:`granchain._kernels.forces`) and the law is inlined into
it. ``delta`` is the overlap of two neighbours, delta_{i,i+1} = u_i - u_{i+1} [m]:
positive in compression, negative in traction (beads apart).

To add a law: a NamedTuple here, one branch in each ``@overload`` below, its numpy twin in
:mod:`granchain.reference`, and a constructor in :mod:`granchain.contact`.
"""

from typing import NamedTuple

from numba.extending import overload


class BilinearLaw(NamedTuple):
    """F = k delta for delta > 0 and r k delta for delta < 0 [N].

    r = 0 is the no-tension chain of the paper, r = 1 the harmonic chain.
    """

    stiffness: float  # k [N/m]
    traction_ratio: float  # r, dimensionless, in [0, 1]


class NoTensionLaw(NamedTuple):
    """F = k max(delta, 0) [N]: BilinearLaw at r = 0, the paper's chain, with the traction
    branch compiled out (the same bits as BilinearLaw(k, 0.0): adding r min(delta, 0) =
    -0.0 changes nothing; ~20 % fewer operations in the force loop).
    """

    stiffness: float  # k [N/m]


def contact_force(law, delta):
    """Force pushing the two beads apart [N] (positive = repulsive)."""
    raise NotImplementedError("compiled only; see granchain.reference for numpy")


def contact_energy(law, delta):
    """Elastic energy stored in the contact [J]."""
    raise NotImplementedError("compiled only; see granchain.reference for numpy")


@overload(contact_force)
def _contact_force(law, delta):
    if law.instance_class is BilinearLaw:

        def impl(law, delta):
            # branch-free so that the force loop vectorises
            return law.stiffness * (max(delta, 0.0) + law.traction_ratio * min(delta, 0.0))

        return impl
    if law.instance_class is NoTensionLaw:

        def impl(law, delta):
            return law.stiffness * max(delta, 0.0)

        return impl
    return None


@overload(contact_energy)
def _contact_energy(law, delta):
    if law.instance_class is BilinearLaw:

        def impl(law, delta):
            push = max(delta, 0.0)
            pull = min(delta, 0.0)
            return 0.5 * law.stiffness * (push * push + law.traction_ratio * pull * pull)

        return impl
    if law.instance_class is NoTensionLaw:

        def impl(law, delta):
            push = max(delta, 0.0)
            return 0.5 * law.stiffness * (push * push)

        return impl
    return None
