"""Taylor series of degree 9 with contact events located exactly (bilinear laws)."""

import math
from functools import cache

import numpy as np

from .._kernels.events import COUNT_ROW, DEGREE
from .._kernels.events import EventTaylor as EventTaylorKernel
from .base import Integrator, stability_by_bisection


def amplification(w: float) -> np.ndarray:
    """The step on x'' = -x with h = w: (x, v) -> (x(h), v(h)) from the series of
    degree DEGREE in x (DEGREE - 1 in v).

    Args:
        w: omega dt [dimensionless].

    Returns:
        The 2 x 2 amplification matrix.
    """
    out = np.zeros((2, 2))
    for col, (x0, v0) in enumerate(((1.0, 0.0), (0.0, 1.0))):
        c = np.zeros(DEGREE + 1)
        c[0], c[1] = x0, v0
        for q in range(DEGREE - 1):
            c[q + 2] = -c[q] / ((q + 1) * (q + 2))
        out[0, col] = sum(c[q] * w**q for q in range(DEGREE + 1))
        out[1, col] = sum(q * c[q] * w ** (q - 1) for q in range(1, DEGREE + 1))
    return out


@cache
def stability_limit() -> float:
    return stability_by_bisection(amplification, 3.0)


class EventTaylor(Integrator):
    name = "events"
    description = ("Taylor series of order 8 with every contact switch located exactly "
                   "(bilinear and no-tension laws)")
    kernel = EventTaylorKernel
    relative_cost = 4.0
    serial_only = True
    logs_switches = True

    def switch_count(self, work):
        value = float(work[COUNT_ROW, 0])
        if not (math.isfinite(value) and value >= 0 and value == int(value)):
            raise ValueError(f"the switch count {value!r} is not a count")
        return int(value)

    @property
    def stability(self) -> float:
        return stability_limit()

    def unsupported(self, model) -> str | None:
        from .._kernels import laws

        plain = model.kernel_law()
        inner = plain.law if isinstance(plain, laws.Scaled) else plain
        if not isinstance(inner, (laws.BilinearLaw, laws.NoTensionLaw)):
            return ("the events integrator needs a piecewise-linear contact law "
                    "(contact.law = \"bilinear\") with free or held ends, no wall, "
                    "precompression, force pulse or dissipation")
        return None

    def kernel_for(self, dt, run):
        return self.kernel(float(dt), np.zeros((run.event_log, 4)))

    def initial_rows(self, law, u0, v0, a0, inv_mass, lo, dt):
        stretched = np.zeros(u0.size)
        stretched[:-1] = (u0[:-1] - u0[1:] < 0.0).astype(float)
        return np.array([u0, v0, stretched])
