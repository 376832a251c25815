"""Exceptions raised by granchain."""


class ConfigError(ValueError):
    """An invalid parameter. The message is one line naming the parameter, its value and
    the allowed range; the CLI prints it and exits with status 2."""


class SimulationError(RuntimeError):
    """A run that cannot go on (a NaN, an energy drift); the partial result is kept."""
