"""Errors of the simulation layer."""

from softinduct_ros.errors import ConfigurationError, SoftinductError

__all__ = ["SimConfigError", "SimError"]


class SimConfigError(ConfigurationError):
    """A simulator configuration value is invalid (the message names it, its limit and the fix)."""


class SimError(SoftinductError, RuntimeError):
    """A simulation cannot proceed (e.g. a controller returned a command of the wrong shape)."""
