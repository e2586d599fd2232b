"""Errors of the closed-loop experiments."""

from softinduct_ros.errors import ConfigurationError, SoftinductError

__all__ = ["ExperimentConfigError", "ExperimentError"]


class ExperimentError(SoftinductError, RuntimeError):
    """An experiment could not run to the end (e.g. a calibration sweep gave no usable data)."""


class ExperimentConfigError(ConfigurationError):
    """An experiment option or parameter file is invalid; the message names it and the fix."""
