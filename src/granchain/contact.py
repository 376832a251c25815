"""Contact laws: the pointwise force and energy of one contact, in plain numpy.

``delta`` is the overlap of two neighbours, delta_{i,i+1} = u_i - u_{i+1} [m], positive
when they are pressed together. Each law here has a compiled twin in
:mod:`granchain._kernels.laws` selected through :meth:`kernel_law`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._kernels.laws import BilinearLaw, FputLaw, HertzLaw, NoTensionLaw, PowerLaw, TodaLaw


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
        """The force pushing the two beads apart.

        Args:
            delta: the overlap [m], a number or an array (positive in compression).

        Returns:
            The force [N], positive when repulsive, of delta's shape.
        """
        raise NotImplementedError

    def energy(self, delta):
        """The elastic energy the contact stores.

        Args:
            delta: the overlap [m], a number or an array.

        Returns:
            The energy [J], with force = dE/d(delta), of delta's shape.
        """
        raise NotImplementedError

    def stiffness_at(self, delta, rate=0.0, accel=0.0):
        """The stiffness dF/d(delta) of the contact.

        Args:
            delta: the overlap [m], a number or an array.
            rate: d(delta)/dt [m/s]: at a kink (delta = 0 for the laws that only push)
                the branch the contact is heading into is the one its sign gives.
            accel: d2(delta)/dt2 [m/s^2], which decides where ``rate`` is 0 too
                (compression if both vanish).

        Returns:
            The stiffness [N/m] at delta.
        """
        raise NotImplementedError

    #: whether the law only pushes (F = 0 for delta <= 0): beads may then separate
    pushes_only: bool = True

    @property
    def max_stiffness(self) -> float:
        """The largest stiffness at any overlap [N/m] (inf when unbounded: use
        :meth:`stiffness_bound`)."""
        return math.inf

    def stiffness_bound(self, lowest: float, highest: float) -> float:
        """The largest stiffness over a range of overlaps: the stability limit of a run
        whose overlaps stay there. Sampled densely, plus both ends, which is exact for
        the laws here (monotone or convex stiffness).

        Args:
            lowest: the smallest overlap [m].
            highest: the largest overlap [m].

        Returns:
            The largest dF/d(delta) [N/m] over [lowest, highest].
        """
        if math.isfinite(self.max_stiffness):
            return self.max_stiffness
        deltas = np.linspace(lowest, highest, 1001)
        return float(np.max(self.stiffness_at(deltas, 1.0)))

    def overlap_at_energy(self, energy: float, side: float = 1.0) -> float:
        """The largest overlap a contact can reach in a run that holds a given energy.

        Args:
            energy: the energy [J].
            side: +1 for compression, -1 for traction.

        Returns:
            The overlap [m] on that side of zero at which the contact stores
            ``energy`` (inf if it never stores that much there).
        """
        return overlap_at_energy(self.energy, energy, side)

    def excess_energy(self, delta, static):
        """The energy above the static state of a contact pressed ``static`` at rest:
        E(ds + delta) - E(ds) - F(ds) delta, as the plain difference (good to ~1e-16
        E(ds) absolute: enough for bounds; the kernel's form keeps the digits).

        Args:
            delta: the overlap beyond the static one [m], a number or an array.
            static: the static overlap ds [m], a number or an array like delta.

        Returns:
            The excess energy [J], of delta's shape.
        """
        delta = np.asarray(delta, dtype=np.float64)
        if np.all(np.asarray(static) == 0.0):
            return self.energy(delta)
        return self.energy(delta + static) - self.energy(static) - self.force(static) * delta

    def scale_between(self, radius_1, radius_2):
        """How much stronger the law is between two beads of given radii than as given.

        Args:
            radius_1: the radii of the left beads [m], an array.
            radius_2: the radii of the right beads [m], an array like radius_1.

        Returns:
            The factors [dimensionless] by which the force exceeds the law's own (Hertz:
            through R_eff), or None when every factor is 1 (laws without geometry).
        """
        return None

    def against_wall(self, radius: float) -> ContactLaw:
        """The law between a bead and a rigid flat wall of the beads' material.

        Args:
            radius: the bead's radius [m].

        Returns:
            The same law, except where the geometry enters (Hertz).
        """
        return self

    def kernel_law(self):
        """The compiled law the force loop inlines.

        Returns:
            A NamedTuple of :mod:`granchain._kernels.laws` holding the law's parameters
            in SI units; its type selects the kernel's specialisation.
        """
        raise NotImplementedError

    def describe(self) -> dict:
        """The law as a result file records it.

        Returns:
            A dict of the law's name and parameters (SI units), stored in the result's
            attributes and enough to rebuild the law.
        """
        raise NotImplementedError


def overlap_at_energy(energy_of, energy: float, side: float = 1.0) -> float:
    """The overlap at which a contact stores a given energy, for an energy that grows
    away from zero (bisection to the float).

    Args:
        energy_of: the contact's energy [J] as a function of the overlap [m].
        energy: the energy [J].
        side: +1 for compression, -1 for traction.

    Returns:
        The overlap x [m] of sign ``side`` with energy_of(x) = energy (inf, of that
        sign, if never reached).
    """
    if energy <= 0.0:
        return 0.0
    hi = 1e-12 * side
    while not energy_of(hi) >= energy:
        hi *= 2.0
        if not math.isfinite(hi):
            return math.inf * side
    lo = 0.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if energy_of(mid) >= energy:
            hi = mid
        else:
            lo = mid
    return float(hi)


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

    @property
    def pushes_only(self) -> bool:
        """Whether the contact only pushes (traction ratio r = 0)."""
        return self.traction_ratio == 0.0

    def force(self, delta):
        """The force pushing the two beads apart: k delta compressed, r k delta stretched.

        Args:
            delta: the overlap [m], a number or an array (positive in compression).

        Returns:
            The force [N], of delta's shape.
        """
        delta = np.asarray(delta, dtype=np.float64)
        push, pull = np.maximum(delta, 0.0), np.minimum(delta, 0.0)
        return self.stiffness * (push + self.traction_ratio * pull)

    def energy(self, delta):
        """The elastic energy the contact stores: k delta^2 / 2 (times r stretched).

        Args:
            delta: the overlap [m], a number or an array.

        Returns:
            The energy [J], of delta's shape.
        """
        delta = np.asarray(delta, dtype=np.float64)
        push, pull = np.maximum(delta, 0.0), np.minimum(delta, 0.0)
        return 0.5 * self.stiffness * (push * push + self.traction_ratio * pull * pull)

    def stiffness_at(self, delta, rate=0.0, accel=0.0):
        """The stiffness dF/d(delta): k compressed, r k stretched.

        Args:
            delta: the overlap [m], a number or an array.
            rate: d(delta)/dt [m/s]: at delta = 0 (the kink) the branch the contact is
                heading into is the one its sign gives.
            accel: d2(delta)/dt2 [m/s^2], which decides where ``rate`` is 0 too
                (compression if both vanish).

        Returns:
            The stiffness [N/m], of the arguments' broadcast shape.
        """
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


def _heading(delta, rate, accel):
    """The overlaps with delta == 0 replaced by the side the contact is heading to."""
    delta, rate, accel = np.broadcast_arrays(*(np.asarray(x, dtype=np.float64)
                                               for x in (delta, rate, accel)))
    return np.where(delta != 0.0, delta, np.where(rate != 0.0, rate, accel))


@dataclass(frozen=True)
class PowerContact(ContactLaw):
    """A power law that only pushes: F = A delta^p for delta > 0, 0 otherwise.

    E(delta) = A delta^(p+1) / (p+1); p = 1 is the no-tension linear chain, p = 3/2 Hertz.

    Args:
        prefactor: A [N/m^p], > 0.
        exponent: p >= 1 (dimensionless).
    """

    prefactor: float
    exponent: float
    name = "power"

    def force(self, delta):
        d = np.maximum(np.asarray(delta, dtype=np.float64), 0.0)
        return self.prefactor * d ** self.exponent

    def energy(self, delta):
        d = np.maximum(np.asarray(delta, dtype=np.float64), 0.0)
        p1 = self.exponent + 1.0
        return self.prefactor * d ** p1 / p1

    def stiffness_at(self, delta, rate=0.0, accel=0.0):
        """The stiffness dF/d(delta) = p A delta^(p-1), 0 stretched.

        Args:
            delta: the overlap [m], a number or an array.
            rate: d(delta)/dt [m/s], which decides the branch at delta = 0.
            accel: d2(delta)/dt2 [m/s^2], which decides it where ``rate`` is 0 too.

        Returns:
            The stiffness [N/m]; at delta = 0 heading into compression, A for p = 1 and
            0 for p > 1.
        """
        heading = _heading(delta, rate, accel)
        d = np.maximum(np.asarray(delta, dtype=np.float64), 0.0)
        k = self.exponent * self.prefactor * d ** (self.exponent - 1.0)
        return np.where(heading > 0.0, k, 0.0) if self.exponent > 1.0 else \
            np.where(heading >= 0.0, self.prefactor, 0.0)

    @property
    def max_stiffness(self) -> float:
        """The prefactor A [N/m] for p = 1; inf for p > 1 (unbounded: see stiffness_bound)."""
        return self.prefactor if self.exponent == 1.0 else math.inf

    def stiffness_bound(self, lowest, highest):
        if self.exponent == 1.0:
            return self.prefactor
        return float(self.stiffness_at(max(highest, 0.0), 1.0))

    def kernel_law(self):
        """p = 3/2 and p = 1 get laws of their own (a square root, a product: the same
        numbers as the power, several times faster than a pow call per contact)."""
        if self.exponent == 1.5:
            return HertzLaw(float(self.prefactor))
        if self.exponent == 1.0:
            return NoTensionLaw(float(self.prefactor))
        return PowerLaw(float(self.prefactor), float(self.exponent))

    def describe(self) -> dict:
        return {"law": self.name, "prefactor": self.prefactor, "exponent": self.exponent}


def hertz_prefactor(young: float, poisson: float, radius_1: float, radius_2: float,
                    young_2: float | None = None, poisson_2: float | None = None) -> float:
    """Hertz's prefactor of two elastic spheres, F = A delta^(3/2).

    Args:
        young: Young's modulus E1 [Pa] of the first sphere.
        poisson: its Poisson's ratio nu1 [1].
        radius_1: its radius R1 [m].
        radius_2: the second's radius R2 [m] (inf: a flat wall).
        young_2: the second's Young's modulus E2 [Pa] (None: E1).
        poisson_2: the second's Poisson's ratio nu2 (None: nu1).

    Returns:
        A = (4/3) E* sqrt(R_eff) [N/m^(3/2)], with 1/E* = (1 - nu1^2)/E1 +
        (1 - nu2^2)/E2 and 1/R_eff = 1/R1 + 1/R2.
    """
    young_2 = young if young_2 is None else young_2
    poisson_2 = poisson if poisson_2 is None else poisson_2
    e_star = 1.0 / ((1.0 - poisson**2) / young + (1.0 - poisson_2**2) / young_2)
    r_eff = 1.0 / (1.0 / radius_1 + 1.0 / radius_2)
    return 4.0 / 3.0 * e_star * math.sqrt(r_eff)


@dataclass(frozen=True)
class HertzContact(PowerContact):
    """Hertz's law between two equal elastic spheres: F = A delta^(3/2),
    A = (4/3) E* sqrt(R_eff) with E* = E / (2 (1 - nu^2)) and R_eff = R / 2.

    Args (besides those of :class:`PowerContact`, computed from them):
        young: Young's modulus E [Pa]; poisson: Poisson's ratio nu; radius: R [m].
    """

    young: float = 0.0
    poisson: float = 0.0
    radius: float = 0.0
    name = "hertz"

    @classmethod
    def from_materials(cls, young: float, poisson: float, radius: float) -> HertzContact:
        """The Hertz law between two equal spheres.

        Args:
            young: Young's modulus E [Pa].
            poisson: Poisson's ratio nu [1].
            radius: the spheres' radius R [m].

        Returns:
            F = A delta^(3/2) with A = (E / (3 (1 - nu^2))) sqrt(2 R) [N m^-3/2].
        """
        return cls(hertz_prefactor(young, poisson, radius, radius), 1.5, young, poisson,
                   radius)

    def scale_between(self, radius_1, radius_2):
        """How much stronger the law is between two beads of given radii than between
        two of the law's radius R: A(R1, R2) / A(R, R), with A = (4/3) E* sqrt(R_eff).

        Args:
            radius_1: the radii of the left beads [m], an array.
            radius_2: the radii of the right beads [m], an array like radius_1.

        Returns:
            The factors [dimensionless], or None when every bead has the law's radius.
        """
        r1 = np.asarray(radius_1, dtype=np.float64)
        r2 = np.asarray(radius_2, dtype=np.float64)
        if np.all(r1 == self.radius) and np.all(r2 == self.radius):
            return None
        return np.sqrt((r1 * r2 / (r1 + r2)) / (0.5 * self.radius))

    def against_wall(self, radius):
        """The law between a bead and a flat rigid wall of the same material: R_eff = R.

        Args:
            radius: the bead's radius [m].

        Returns:
            A :class:`PowerContact` of exponent 3/2.
        """
        return PowerContact(hertz_prefactor(self.young, self.poisson, radius, math.inf), 1.5)

    def describe(self) -> dict:
        return {"law": self.name, "young": self.young, "poisson": self.poisson,
                "radius": self.radius, "prefactor": self.prefactor, "exponent": 1.5}


@dataclass(frozen=True)
class TodaContact(ContactLaw):
    """The Toda lattice, V(r) = (a/b) e^(-b r) + a r in the extension r = -delta:
    F(delta) = a (e^(b delta) - 1) [N], E(delta) = (a/b)(e^(b delta) - 1 - b delta) [J].

    Args:
        a: [N], > 0; b: [1/m], > 0 (the linear stiffness is a b).
    """

    a: float
    b: float
    name = "toda"
    pushes_only = False

    def force(self, delta):
        return self.a * np.expm1(self.b * np.asarray(delta, dtype=np.float64))

    def energy(self, delta):
        x = self.b * np.asarray(delta, dtype=np.float64)
        return self.a / self.b * (np.expm1(x) - x)

    def stiffness_at(self, delta, rate=0.0, accel=0.0):
        delta = np.asarray(delta, dtype=np.float64) + 0.0 * np.asarray(rate)
        return self.a * self.b * np.exp(self.b * delta)

    def stiffness_bound(self, lowest, highest):
        return float(self.stiffness_at(highest))

    def kernel_law(self):
        return TodaLaw(float(self.a), float(self.b))

    def describe(self) -> dict:
        return {"law": self.name, "a": self.a, "b": self.b}


@dataclass(frozen=True)
class FputContact(ContactLaw):
    """The FPUT lattice, V(r) = k r^2/2 + alpha r^3/3 + beta r^4/4 in the extension
    r = -delta: F(delta) = k delta - alpha delta^2 + beta delta^3 [N].

    Args:
        stiffness: k [N/m], > 0; alpha [N/m^2]; beta [N/m^3] (FPUT-alpha: beta = 0,
        FPUT-beta: alpha = 0).
    """

    stiffness: float
    alpha: float
    beta: float
    name = "fput"
    pushes_only = False

    def force(self, delta):
        d = np.asarray(delta, dtype=np.float64)
        return d * (self.stiffness + d * (self.beta * d - self.alpha))

    def energy(self, delta):
        d = np.asarray(delta, dtype=np.float64)
        return d * d * (0.5 * self.stiffness + d * (0.25 * self.beta * d - self.alpha / 3.0))

    def stiffness_at(self, delta, rate=0.0, accel=0.0):
        d = np.asarray(delta, dtype=np.float64) + 0.0 * np.asarray(rate)
        return self.stiffness - 2.0 * self.alpha * d + 3.0 * self.beta * d * d

    def kernel_law(self):
        return FputLaw(float(self.stiffness), float(self.alpha), float(self.beta))

    def describe(self) -> dict:
        return {"law": self.name, "stiffness": self.stiffness, "alpha": self.alpha,
                "beta": self.beta}


@dataclass(frozen=True)
class ScaledContact(ContactLaw):
    """``law`` with its force, energy and stiffness times ``scale`` (> 0): one contact
    of a chain whose contacts differ (the numpy twin of
    :class:`granchain._kernels.laws.Scaled` at one contact)."""

    law: ContactLaw
    scale: float

    @property
    def name(self):
        """The name of the law it scales."""
        return self.law.name

    @property
    def pushes_only(self):
        """Whether the law it scales only pushes."""
        return self.law.pushes_only

    def force(self, delta):
        return self.scale * self.law.force(delta)

    def energy(self, delta):
        return self.scale * self.law.energy(delta)

    def stiffness_at(self, delta, rate=0.0, accel=0.0):
        return self.scale * self.law.stiffness_at(delta, rate, accel)

    @property
    def max_stiffness(self):
        """The scaled law's largest stiffness [N/m]."""
        return self.scale * self.law.max_stiffness

    def stiffness_bound(self, lowest, highest):
        return self.scale * self.law.stiffness_bound(lowest, highest)

    def kernel_law(self):
        raise TypeError("a scaled contact is compiled as the chain's Scaled law")

    def describe(self):
        return {**self.law.describe(), "scale": self.scale}


#: the contact laws by name
LAWS: dict[str, type[ContactLaw]] = {"bilinear": BilinearContact, "power": PowerContact,
                                     "hertz": HertzContact, "toda": TodaContact,
                                     "fput": FputContact}
