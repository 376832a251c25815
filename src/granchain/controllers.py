"""Time controllers: how the driver turns a run's times [s] into steps.

The driver (:class:`granchain.integrate.Simulation`) works in time. It asks its
controller which step a recording time (a snapshot, a contact map, a sample) falls on,
what time a step is at, and how many steps the next compiled segment takes without
passing the next recording time or the end; the compiled loop only counts steps.

The controller of every run today is :class:`FixedStep`: steps of one size ``run.dt``,
t_n = n dt. Every integrator uses it, the events integrator too: it locates each
contact's switches inside the fixed step. A controller that chooses its own steps
(adaptive, or one step per event) is a second class with the same methods and a line
in :data:`CONTROLLERS`; the driver needs no change.
"""

from __future__ import annotations

from collections.abc import Iterable


class FixedStep:
    """Steps of one size: step n is at time n dt.

    Args:
        dt: the time step [s].
        t_end: the run's end [s], a whole number of steps (``config.Run`` checks it).
    """

    name = "fixed"

    def __init__(self, dt: float, t_end: float):
        if not dt > 0:
            raise ValueError(f"invalid dt = {dt!r}; allowed: dt > 0 [s]")
        self.dt = float(dt)
        self.t_end = float(t_end)
        self.n_steps = int(round(t_end / dt))

    @classmethod
    def for_run(cls, run) -> FixedStep:
        """The controller of a run's settings.

        Args:
            run: a :class:`granchain.config.Run` (its ``dt`` and ``t_end`` [s]).
        """
        return cls(run.dt, run.t_end)

    def time_of(self, step: int) -> float:
        """The time of a step [s].

        Args:
            step: the step's number, from 0 at t = 0.
        """
        return step * self.dt

    def step_at(self, t: float) -> int:
        """The step at a time (the nearest: a recording time is a whole number of
        steps, within rounding, as ``config.Run`` checks).

        Args:
            t: the time [s].
        """
        return int(round(t / self.dt))

    def steps_at(self, times: Iterable[float]) -> list[int]:
        """:meth:`step_at` of each of several times, in their order.

        Args:
            times: the times [s].
        """
        return [self.step_at(t) for t in times]

    def every(self, interval: float) -> range:
        """The steps at interval, 2 interval, ... up to the end.

        Args:
            interval: the recording interval [s], a whole number of steps.
        """
        stride = self.step_at(interval)
        return range(stride, self.n_steps + 1, stride)

    def records(self, interval: float) -> int:
        """How many records a run keeps at a regular interval: at t = 0 and at each
        of :meth:`every`.

        Args:
            interval: the recording interval [s], a whole number of steps.
        """
        return len(self.every(interval)) + 1

    def finished(self, step: int) -> bool:
        """Whether a step is the run's last (or beyond it).

        Args:
            step: the step's number.
        """
        return step >= self.n_steps

    def segment(self, step: int, stop: int, most: int) -> int:
        """How many steps the next segment takes: up to the next recording step, the
        end, or the longest segment allowed, whichever comes first.

        Args:
            step: the step the segment starts from.
            stop: the next step that records something.
            most: the longest segment allowed, in steps.
        """
        return max(0, min(self.n_steps, stop, step + most) - step)


#: the time controllers by name
CONTROLLERS = {FixedStep.name: FixedStep}

__all__ = ["FixedStep", "CONTROLLERS"]
