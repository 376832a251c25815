"""The physical model of a chain, apart from how it is configured (SI units throughout).

A :class:`ChainModel` is what is simulated: the beads (per-bead masses and radii), the
contact law between neighbours, a left and a right boundary, and the excitation that sets
the state at t = 0. :mod:`granchain.config` parses TOML into one
(:meth:`granchain.config.Chain.model`); the driver (:mod:`granchain.integrate`) reads only
the model, so that a new law, boundary or excitation is a class here or in
:mod:`granchain.contact`, not a change across the configuration and the kernels.

Bead i rests at x_i0 (touching its neighbours); its displacement from there is u_i [m]. The
overlap of contact j (beads j and j+1) is delta_j = u_j - u_{j+1} [m], positive when the
beads are pressed together.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from .contact import BilinearContact


def sphere_mass(radius: float, density: float) -> float:
    """m = rho 4/3 pi R^3 [kg] (inf when R^3 overflows float64)."""
    try:
        return density * 4.0 / 3.0 * math.pi * radius**3
    except OverflowError:
        return math.inf


def long_wave_speed(radius: float, stiffness: float, mass: float) -> float:
    """Sound speed c_s = 2R sqrt(k/m) of a chain of equal beads in contact [m/s]."""
    return 2.0 * radius * math.sqrt(stiffness / mass)


def highest_frequency(max_stiffness: float, min_mass: float) -> float:
    """Highest angular frequency of a chain, 2 sqrt(k_max / m_min) [rad/s]: the top of the
    linear spectrum of equal beads, and a bound for unequal ones."""
    return 2.0 * math.sqrt(max_stiffness / min_mass) if min_mass > 0 else math.inf


@dataclass(frozen=True, eq=False)
class Beads:
    """Per-bead masses [kg] and radii [m], arrays of shape [n]."""

    masses: np.ndarray
    radii: np.ndarray

    def __post_init__(self):
        masses = np.ascontiguousarray(self.masses, dtype=np.float64)
        radii = np.ascontiguousarray(self.radii, dtype=np.float64)
        if masses.ndim != 1 or masses.shape != radii.shape or masses.size < 2:
            raise ValueError("masses and radii must be arrays of one shape [n], n >= 2")
        masses.flags.writeable = False
        radii.flags.writeable = False
        object.__setattr__(self, "masses", masses)
        object.__setattr__(self, "radii", radii)

    @classmethod
    def uniform(cls, n: int, radius: float, density: float) -> Beads:
        """n equal spheres of radius R [m] and density rho [kg/m^3]."""
        return cls(np.full(n, sphere_mass(radius, density)), np.full(n, float(radius)))

    @property
    def n(self) -> int:
        return int(self.masses.size)

    def rest_positions(self) -> np.ndarray:
        """x_i0 of beads touching in a row from x = 0 [m]: R_0, then + R_i + R_{i+1}
        ((2i+1) R for equal beads, computed as such to the bit)."""
        r = self.radii
        if np.all(r == r[0]):
            return (2.0 * np.arange(self.n) + 1.0) * r[0]
        return np.concatenate(([0.0], np.cumsum(r[:-1] + r[1:]))) + r[0]


@dataclass(frozen=True)
class Boundary:
    """An end of the chain. ``held``: the end bead does not move (its displacement stays
    what the excitation sets); otherwise the end is free."""

    kind: str
    KINDS: ClassVar[tuple[str, ...]] = ("held", "free")

    def __post_init__(self):
        if self.kind not in self.KINDS:
            raise ValueError(f"unknown boundary {self.kind!r}; known: {', '.join(self.KINDS)}")

    @property
    def held(self) -> bool:
        return self.kind == "held"


HELD = Boundary("held")
FREE = Boundary("free")


class Excitation:
    """What sets the chain in motion: the state at t = 0 (and, later, forces in time)."""

    kind: ClassVar[str]

    def initial_state(self, beads: Beads) -> tuple[np.ndarray, np.ndarray]:
        """(u0 [m], v0 [m/s]), arrays of shape [n]."""
        raise NotImplementedError

    def as_dict(self) -> dict:
        raise NotImplementedError


@dataclass(frozen=True)
class WallDisplacement(Excitation):
    """The paper's shock: bead 0 displaced by delta0 [m] into bead 1 at t = 0 (and held
    there when the left end is held), every other bead at rest."""

    delta0: float
    kind: ClassVar[str] = "wall"

    def initial_state(self, beads):
        u0 = np.zeros(beads.n)
        u0[0] = self.delta0
        return u0, np.zeros(beads.n)

    def as_dict(self):
        return {"kind": self.kind, "delta0": self.delta0}


@dataclass(frozen=True, eq=False)
class InitialState(Excitation):
    """A user's state at t = 0: displacements u0 [m] and velocities v0 [m/s], shape [n]."""

    u0: np.ndarray
    v0: np.ndarray
    kind: ClassVar[str] = "state"

    def initial_state(self, beads):
        u0 = np.array(self.u0, dtype=np.float64)
        v0 = np.array(self.v0, dtype=np.float64)
        if u0.shape != (beads.n,) or v0.shape != (beads.n,):
            raise ValueError(f"arrays of shape ({beads.n},) expected, got {u0.shape} and "
                             f"{v0.shape}")
        if not (np.isfinite(u0).all() and np.isfinite(v0).all()):
            raise ValueError("displacements [m] and velocities [m/s] must be finite")
        return u0, v0

    def as_dict(self):
        return {"kind": self.kind}  # the arrays are stored as result variables


@dataclass(frozen=True, eq=False)
class ChainModel:
    """A chain: beads, one contact law for all contacts, two boundaries, an excitation."""

    beads: Beads
    law: BilinearContact
    left: Boundary = HELD
    right: Boundary = FREE
    excitation: Excitation = field(default_factory=lambda: WallDisplacement(0.0))

    def __post_init__(self):
        if self.right.held:
            raise ValueError("a held right end is not available (right: 'free')")

    @property
    def n(self) -> int:
        return self.beads.n

    @property
    def masses(self) -> np.ndarray:
        return self.beads.masses

    @property
    def first_moving(self) -> int:
        """Index of the first bead that moves: 1 with a held left end, else 0."""
        return 1 if self.left.held else 0

    @property
    def omega_max(self) -> float:
        """Highest angular frequency, 2 sqrt(k_max / m_min) [rad/s] (the stability limit
        of every integrator is a bound on omega_max dt)."""
        return highest_frequency(self.law.max_stiffness, float(self.masses.min()))

    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """(u0 [m], v0 [m/s]) at t = 0; a held left bead has v0 = 0."""
        u0, v0 = self.excitation.initial_state(self.beads)
        if self.left.held:
            v0[0] = 0.0
        return u0, v0

    def describe(self) -> dict:
        """The model as plain data (the arrays' sizes only), for results and messages."""
        return {"n": self.n, "law": self.law.describe(), "left": self.left.kind,
                "right": self.right.kind, "excitation": self.excitation.as_dict()}
