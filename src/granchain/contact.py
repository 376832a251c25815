"""Contact laws: the pointwise force and energy of one contact, in plain numpy.

``delta`` is the overlap of two neighbours, delta_{i,i+1} = u_i - u_{i+1} [m], positive
when they are pressed together. Each law here has a compiled twin in
:mod:`granchain._kernels.laws` selected through :meth:`kernel_law`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._kernels.laws import BilinearLaw, NoTensionLaw


class ContactLaw:
    """A contact law between two neighbours: the force and energy of one contact as
    functions of its overlap delta [m], in numpy (the test oracle), and the compiled law
    that the force loop inlines (:meth:`kernel_law`, a NamedTuple of
    :mod:`granchain._kernels.laws`).

    A law gives ``force(delta)`` [N] (positive = repulsive), ``energy(delta)`` [J] with
    force = -dE/d(overlap of the beads' positions) = dE/d(delta), ``stiffness_at(delta)``
    = dF/d(delta) [N/m], ``max_stiffness`` [N/m] (the stability limit), ``kernel_law()``
    and ``describe()``. To add one: a class here, its compiled twin in
    :mod:`granchain._kernels.laws` (a NamedTuple and its branch of the two overloads),
    and a line in ``LAWS``.
    """

    name: str = ""

    def force(self, delta):
        raise NotImplementedError

    def energy(self, delta):
        raise NotImplementedError

    def stiffness_at(self, delta, rate=0.0, accel=0.0):
        raise NotImplementedError

    @property
    def max_stiffness(self) -> float:
        raise NotImplementedError

    def kernel_law(self):
        raise NotImplementedError

    def describe(self) -> dict:
        raise NotImplementedError


@dataclass(frozen=True)
class BilinearContact(ContactLaw):
    """Linear spring of stiffness k in compression and r k in traction.

    F(delta) = k delta for delta > 0, r k delta for delta < 0;
    E(delta) = k delta^2 / 2 for delta > 0, r k delta^2 / 2 for delta < 0.

    r = 0 is the no-tension chain of Hascoet, Herrmann & Loreto; r = 1 the harmonic chain.

    Args:
        stiffness: k [N/m].
        traction_ratio: r in [0, 1] (dimensionless).
    """

    stiffness: float
    traction_ratio: float
    name = "bilinear"

    def force(self, delta):
        """Repulsive force [N] for overlap ``delta`` [m] (array or scalar)."""
        delta = np.asarray(delta, dtype=np.float64)
        push, pull = np.maximum(delta, 0.0), np.minimum(delta, 0.0)
        return self.stiffness * (push + self.traction_ratio * pull)

    def energy(self, delta):
        """Elastic energy [J] stored at overlap ``delta`` [m]."""
        delta = np.asarray(delta, dtype=np.float64)
        push, pull = np.maximum(delta, 0.0), np.minimum(delta, 0.0)
        return 0.5 * self.stiffness * (push * push + self.traction_ratio * pull * pull)

    def stiffness_at(self, delta, rate=0.0, accel=0.0):
        """dF/d(delta) [N/m]. At delta == 0 (the kink) the branch the contact is heading
        into is taken: the sign of d(delta)/dt, then of d2(delta)/dt2, compression if
        both vanish."""
        delta, rate, accel = np.broadcast_arrays(*(np.asarray(x, dtype=np.float64)
                                                   for x in (delta, rate, accel)))
        heading = np.where(delta != 0.0, delta, np.where(rate != 0.0, rate, accel))
        return np.where(heading >= 0.0, self.stiffness, self.traction_ratio * self.stiffness)

    @property
    def max_stiffness(self) -> float:
        """The stiffest branch [N/m]: sets the highest frequency 2 sqrt(k_max/m)."""
        return self.stiffness * max(1.0, self.traction_ratio)

    def kernel_law(self) -> BilinearLaw | NoTensionLaw:
        """The compiled law: r = 0 gets its own type, whose force loop skips the traction
        branch (same results to the bit)."""
        if self.traction_ratio == 0.0:
            return NoTensionLaw(float(self.stiffness))
        return BilinearLaw(float(self.stiffness), float(self.traction_ratio))

    def describe(self) -> dict:
        """The law as plain data: its name and parameters (SI)."""
        return {"law": self.name, "stiffness": self.stiffness,
                "traction_ratio": self.traction_ratio}


#: the contact laws by name
LAWS: dict[str, type[ContactLaw]] = {"bilinear": BilinearContact}
