"""Errors of the estimation core (calibration fits, estimators, their configuration)."""

from __future__ import annotations

from softinduct_ros.errors import ConfigurationError, SoftinductError

__all__ = ["CalibrationFitError", "EstimationConfigError", "EstimationError"]


class EstimationError(SoftinductError, ValueError):
    """Base of the estimation errors."""


class CalibrationFitError(EstimationError):
    """A calibration cannot be fitted: too few points, constant or non-finite data, rank loss."""


class EstimationConfigError(ConfigurationError, EstimationError):
    """An estimator or calibration configuration is invalid (bad size, sign, range, unit)."""
