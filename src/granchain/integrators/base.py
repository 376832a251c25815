"""What the driver needs to know about an integrator besides its compiled step."""

from __future__ import annotations

import math
from functools import cache
from typing import ClassVar

import numpy as np

from .._kernels.forces import accelerations_rated
from ..model import state_extent

# Beads kept beyond the last moving one when the initial state is built: u'' and u'''
# reach one bead further, u'''' and u''''' two, and the cut's last contact must be at
# rest; 2 is the least that gives the same bits (tested), 4 leaves a margin.
COUPLINGS_REACHED = 4


def spectral_radius(matrix_fn, w: float) -> float:
    """The spectral radius of an integrator's amplification matrix.

    Args:
        matrix_fn: the matrix as a function of w.
        w: omega dt [dimensionless].
    """
    return float(max(abs(np.linalg.eigvals(matrix_fn(w)))))


def stability_by_bisection(matrix_fn, hi: float) -> float:
    """The largest omega dt up to a bound whose amplification matrix (on x'' =
    -omega^2 x) has spectral radius <= 1, the first unstable value being located on a
    grid of 400 steps before it is bisected (so that a stable island beyond it is not
    taken).

    Args:
        matrix_fn: the amplification matrix as a function of w = omega dt.
        hi: the largest w searched.

    Returns:
        The stability limit of omega dt (``hi`` if stable up to it).
    """
    lo = 1e-3
    tol = 1e-12
    grid = np.linspace(lo, hi, 401)
    unstable = [w for w in grid if spectral_radius(matrix_fn, w) > 1 + tol]
    if not unstable:
        return hi
    hi = unstable[0]
    lo = max(lo, hi - (grid[1] - grid[0]))
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if spectral_radius(matrix_fn, mid) <= 1 + tol:
            lo = mid
        else:
            hi = mid
    return lo


class Integrator:
    """A fixed-step integrator: its name, its compiled kernel type (see
    :mod:`granchain._kernels.stepping`), its stability limit and how its state starts.

    Subclasses set the class attributes and :meth:`initial_rows`; an instance is
    registered in :data:`granchain.integrators.INTEGRATORS`.
    """

    name: ClassVar[str]
    description: ClassVar[str]
    kernel: ClassVar[type]  # the NamedTuple selecting the compiled step
    #: rough cost of a bead-step relative to Verlet's (to start long runs first)
    relative_cost: ClassVar[float] = 1.0
    #: its step is not split into blocks on several threads (run.threads is ignored)
    serial_only: ClassVar[bool] = False
    #: the time controller that drives it (:data:`granchain.controllers.CONTROLLERS`)
    controller: ClassVar[str] = "fixed"
    #: it logs its contact switches (an array in its kernel descriptor, ``log``)
    logs_switches: ClassVar[bool] = False

    def switch_count(self, work: np.ndarray) -> int:
        """The contact switches its steps have made so far.

        Args:
            work: the run's scratch rows, where an integrator that logs switches counts
                them.

        Returns:
            The count (0 if it does not log them).
        """
        return 0

    def kernel_for(self, dt: float, run):
        """The compiled step's descriptor.

        Args:
            dt: the time step [s].
            run: the :class:`granchain.config.Run` (an integrator may size a log from
                it).

        Returns:
            The NamedTuple of :attr:`kernel` whose type selects the compiled step.
        """
        return self.kernel(float(dt))

    def unsupported(self, model) -> str | None:
        """Whether this integrator can run a model.

        Args:
            model: a :class:`granchain.model.ChainModel`.

        Returns:
            Why it cannot (a one-line reason for a ConfigError), or None.
        """
        return None

    @property
    def stability(self) -> float:
        """Largest stable omega*dt on a harmonic oscillator."""
        raise NotImplementedError

    def damped_amplification(self, w: float, eta: float) -> np.ndarray:
        """The step's amplification matrix on a damped oscillator x'' = -omega^2 x - b x',
        with the velocities its dissipative force reads.

        Args:
            w: omega dt.
            eta: b dt.

        Returns:
            The matrix on (x, dt x') or the integrator's own state; None if it does not
            run dissipative laws.
        """
        return None

    def damped_stability(self, ratio: float) -> float:
        """The largest stable omega dt on a damped oscillator.

        Args:
            ratio: the damping rate b over omega (b = 2 zeta omega).

        Returns:
            omega dt, at most the undamped limit (the chain's nonlinear contacts are
            checked at that at most).
        """
        undamped = self.stability
        if ratio <= 0.0 or self.damped_amplification(1.0, 1.0) is None:
            return undamped
        return _damped_limit(type(self), float(ratio), undamped)

    def velocity_scale(self, dt: float) -> float:
        """The factor turning the velocity row the kernel reports into m/s.

        Args:
            dt: the time step [s] (Gear5 keeps dt v).

        Returns:
            The factor (1, or 1/dt [1/s] for a row that holds dt v).
        """
        return 1.0

    def initial_rows(self, law, u0, v0, a0, inv_mass, lo: int, dt: float) -> np.ndarray:
        """The integrator's state rows for a cut of the chain that ends at rest.

        Args:
            law: the :class:`~granchain.model.ChainModel` (a contact law also serves).
            u0: the displacements [m] of the cut's beads.
            v0: their velocities [m/s].
            a0: their accelerations [m/s^2].
            inv_mass: their inverse masses [1/kg].
            lo: the first bead that moves (1: bead 0 held).
            dt: the time step [s].

        Returns:
            The rows [STATE_ROWS, len(u0)].
        """
        raise NotImplementedError

    def initial_reach(self, law, extent: int, n: int, lo: int) -> int:
        """The bead from which every row of :meth:`initial_state` is zero.

        Args:
            law: the :class:`~granchain.model.ChainModel` (a contact law also serves).
            extent: one past the last bead displaced or moving at t = 0 (0: none).
            n: the number of beads.
            lo: the first bead that moves (1: bead 0 held).

        Returns:
            The extent and the few beads the rows' couplings reach beyond it.
        """
        if any(getattr(law, "drive_derivatives", lambda: (0.0,))()):
            extent = max(extent, 1)  # a force drives bead 0 from t = 0
        return min(n, extent + COUPLINGS_REACHED) if extent else min(n, lo)

    def initial_state(self, law, u0, v0, inv_mass, lo: int, dt: float,
                      extent: int | None = None) -> np.ndarray:
        """The integrator's state rows at t = 0 for the whole chain.

        Computed over the beads that move and those the rows' few couplings reach from
        them (:meth:`initial_reach`; the rest is zero), so that a long chain at rest but
        for a shock costs nothing here; the same bits as over the whole chain.

        Args:
            law: the :class:`~granchain.model.ChainModel` (a contact law also serves).
            u0: the displacements of every bead [m].
            v0: their velocities [m/s].
            inv_mass: their inverse masses [1/kg].
            lo: the first bead that moves (1: bead 0 held).
            dt: the time step [s].
            extent: one past the last bead displaced or moving, when known (None: found
                here, a pass over the chain).

        Returns:
            The rows [STATE_ROWS, n].
        """
        n = u0.size
        if extent is None:
            extent = state_extent(u0, v0)
        m = self.initial_reach(law, extent, n, lo)
        y = np.zeros((self.kernel.STATE_ROWS, n))
        a0 = np.zeros(m)
        accelerations_rated(law.kernel_law(), u0[:m], v0[:m], inv_mass[:m], a0, lo, m)
        y[:, :m] = self.initial_rows(law, u0[:m], v0[:m], a0, inv_mass[:m], lo, dt)
        return y

    def __repr__(self) -> str:
        return f"<integrator {self.name}: {self.description}>"


@cache
def _damped_limit(cls, ratio: float, undamped: float) -> float:
    integrator = cls()
    return stability_by_bisection(lambda w: integrator.damped_amplification(w, ratio * w),
                                  undamped)


def factorial_scaled(dt: float, derivatives) -> np.ndarray:
    """The scaled derivatives dt^q / q! d_q of a list of derivatives d_q.

    Args:
        dt: the time step [s].
        derivatives: d_0, d_1, ... (arrays or numbers, d_q in units of x / s^q).
    """
    return np.array([dt**q / math.factorial(q) * d for q, d in enumerate(derivatives)])
