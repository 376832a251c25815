"""Gear's 5th-order predictor-corrector (six scaled derivatives)."""

from functools import cache

import numpy as np

from .._kernels.gear5 import GEAR5_CORRECTOR, GEAR5_PREDICTOR
from .._kernels.gear5 import Gear5 as Gear5Kernel
from .base import Integrator, factorial_scaled, stability_by_bisection


def amplification(w: float, eta: float = 0.0) -> np.ndarray:
    """Gear5's step on x'' = -w^2 x - eta x' in scaled derivatives r_k = dt^k x^(k) / k!:
    r <- (I + c g^T) P r, the correction being dt^2/2 x''(p) - p_2 with the predicted
    velocity p_1 / dt in the dissipative force.

    Args:
        w: omega dt [dimensionless].
        eta: b dt, the damping rate times the step [dimensionless].

    Returns:
        The 6 x 6 amplification matrix.
    """
    g = np.zeros(6)
    g[0] = -0.5 * w * w
    g[1] = -0.5 * eta
    g[2] = -1.0
    return (np.eye(6) + np.outer(GEAR5_CORRECTOR, g)) @ GEAR5_PREDICTOR


@cache
def stability_limit() -> float:
    return stability_by_bisection(amplification, 2.0)


class Gear5(Integrator):
    name = "gear5"
    description = "Gear 5th-order predictor-corrector (6 scaled derivatives)"
    kernel = Gear5Kernel
    relative_cost = 2.5

    @property
    def stability(self) -> float:
        return stability_limit()

    def damped_amplification(self, w, eta):
        return amplification(w, eta)

    def velocity_scale(self, dt: float) -> float:
        return 1.0 / dt  # the kernel reports r_1 = dt v

    def initial_rows(self, law, u0, v0, a0, inv_mass, lo, dt):
        # The higher derivatives follow from the equations of motion, with the contact
        # stiffnesses of the branch each contact is in (or entering, at delta = 0). For a
        # piecewise-linear force: u''' = J v, u'''' = J u'', u''''' = J u'''.
        delta = u0[:-1] - u0[1:]
        k = law.stiffness_at(delta, v0[:-1] - v0[1:], a0[:-1] - a0[1:])
        # walls at the ends (a ChainModel knows them; a bare law has none)
        k_left, k_right = getattr(law, "end_stiffnesses", lambda u: (0.0, 0.0))(u0)

        # a dissipative law's dashpots c_j (0 for an elastic one): u''' gets C u'';
        # a dissipating wall's too (its viscous coefficient's change is left out: a wall
        # contact moving at t = 0 starts one order lower)
        c = getattr(law, "damping_at", lambda d, r: np.zeros(d.size))(delta,
                                                                     v0[:-1] - v0[1:])
        c_left, c_right = getattr(law, "end_dampings", lambda u, v: (0.0, 0.0))(u0, v0)

        def jmul(x, spring=k):
            x = x.copy()
            if x.size == 0:
                return x
            x[:lo] = 0.0
            f = spring * (x[:-1] - x[1:])
            out = (np.concatenate(([0.0], f)) - np.concatenate((f, [0.0]))) * inv_mass
            if spring is k:
                out[0] -= k_left * x[0] * inv_mass[0]
                out[-1] -= k_right * x[-1] * inv_mass[-1]
            elif c_left or c_right:
                out[0] -= c_left * x[0] * inv_mass[0]
                out[-1] -= c_right * x[-1] * inv_mass[-1]
            out[:lo] = 0.0
            return out

        # a force on bead 0 that depends on time adds its own derivatives there
        f1, f2, f3 = getattr(law, "drive_derivatives", lambda: (0.0, 0.0, 0.0))()
        damped = bool(np.any(c) or c_left or c_right)  # (elastic: the same operations)
        d3 = jmul(v0) + jmul(a0, c) if damped else jmul(v0)
        if damped and d3.size:  # a viscous term's coefficient changes with the overlap
            g = getattr(law, "damping_change", lambda d, r: np.zeros(d.size))(
                delta, v0[:-1] - v0[1:])
            change = (np.concatenate(([0.0], g)) - np.concatenate((g, [0.0]))) * inv_mass
            change[:lo] = 0.0
            d3 = d3 + change
        if d3.size:
            d3[0] += f1 * inv_mass[0]
        d4 = jmul(a0) + jmul(d3, c) if damped else jmul(a0)
        if d4.size:
            d4[0] += f2 * inv_mass[0]
        d5 = jmul(d3) + jmul(d4, c) if damped else jmul(d3)
        if d5.size:
            d5[0] += f3 * inv_mass[0]
        return factorial_scaled(dt, [u0, v0, a0, d3, d4, d5])
