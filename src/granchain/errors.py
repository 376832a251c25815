"""Exceptions raised by granchain."""


class ConfigError(ValueError):
    """An invalid parameter. The message is one line naming the parameter, its value and
    the allowed range; the CLI prints it and exits with status 2."""
