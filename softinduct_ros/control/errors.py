"""Errors of the control layer (controllers, PID, pressure safety, reference sequences)."""

from softinduct_ros.errors import ConfigurationError, InputFileError, SoftinductError

__all__ = ["ControlConfigError", "ControlError", "ReferenceFileError"]


class ControlError(SoftinductError, ValueError):
    """A control input breaks the API contract (e.g. a negative ``dt``); the message says the fix."""


class ControlConfigError(ControlError, ConfigurationError):
    """A controller, PID or safety configuration value is invalid (named, with its limit)."""


class ReferenceFileError(InputFileError):
    """A reference-sequence YAML file is missing or malformed; the message names the file and key."""
