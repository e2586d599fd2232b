"""Construction-time checks shared by the simulator configs (raise :class:`SimConfigError`)."""

from __future__ import annotations

import math

from softinduct_ros.sim.errors import SimConfigError

__all__ = ["require_in_range", "require_non_negative", "require_positive"]


def require_positive(owner: str, **values: float) -> None:
    """Raise unless every value is finite and > 0."""
    for name, value in values.items():
        if not (math.isfinite(value) and value > 0.0):
            raise SimConfigError(f"{owner}.{name} = {value!r} must be a finite number > 0")


def require_non_negative(owner: str, **values: float) -> None:
    """Raise unless every value is finite and >= 0."""
    for name, value in values.items():
        if not (math.isfinite(value) and value >= 0.0):
            raise SimConfigError(f"{owner}.{name} = {value!r} must be a finite number >= 0")


def require_in_range(owner: str, name: str, value: float, low: float, high: float) -> None:
    """Raise unless ``low <= value <= high``."""
    if not (math.isfinite(value) and low <= value <= high):
        raise SimConfigError(f"{owner}.{name} = {value!r} must lie in [{low:g}, {high:g}]")
