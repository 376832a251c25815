"""The classical 4th-order Runge-Kutta method."""

import math

import numpy as np

from .._kernels.rk4 import RK4 as RK4Kernel
from .base import Integrator


class RK4(Integrator):
    name = "rk4"
    description = "classical 4th-order Runge-Kutta"
    kernel = RK4Kernel
    relative_cost = 6.0

    @property
    def stability(self) -> float:
        return 2.0 * math.sqrt(2.0)

    def initial_rows(self, law, u0, v0, a0, inv_mass, lo, dt):
        return np.array([u0, v0])
