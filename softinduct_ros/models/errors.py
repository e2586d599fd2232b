"""Errors of the model layer."""

from softinduct_ros.errors import SoftinductError

__all__ = ["InfeasibleDesignError", "ModelError"]


class ModelError(SoftinductError, ValueError):
    """A model input is outside the model's domain (the message names it and the valid range)."""


class InfeasibleDesignError(ModelError):
    """A requested design cannot be realised (the message says which constraint fails)."""
