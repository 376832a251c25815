"""The fixed-step integrators, found by name.

Each is one module here (its Python side: stability, initial state) and one in
:mod:`granchain._kernels` (its compiled passes). To add one: both modules and a line in
``_REGISTERED`` below (and its kernel type in ``steppers.KERNELS``).
"""

from __future__ import annotations

from .base import Integrator
from .events import EventTaylor
from .gear5 import Gear5
from .rk4 import RK4
from .verlet import Verlet

_REGISTERED: tuple[type[Integrator], ...] = (Verlet, RK4, Gear5, EventTaylor)

#: name -> integrator
INTEGRATORS: dict[str, Integrator] = {cls.name: cls() for cls in _REGISTERED}


def get(name: str) -> Integrator:
    """The integrator of a name.

    Args:
        name: its registry name (``run.integrator``).

    Raises:
        KeyError: naming the known ones.
    """
    try:
        return INTEGRATORS[name]
    except KeyError:
        raise KeyError(f"unknown integrator {name!r}; known: {', '.join(INTEGRATORS)}") from None


__all__ = ["INTEGRATORS", "Integrator", "get"]
