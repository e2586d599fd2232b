"""Construction-time validation helpers shared by the control configs.

Each helper raises :class:`~softinduct_ros.control.errors.ControlConfigError` with a message
that names the owner and field, the bad value, the limit and the fix.
"""

from __future__ import annotations

import math

from softinduct_ros.control.errors import ControlConfigError

__all__ = [
    "require_finite",
    "require_int_at_least",
    "require_non_negative",
    "require_ordered",
    "require_positive",
]


def require_finite(owner: str, name: str, value: float) -> None:
    """Raise unless ``value`` is a finite real number."""
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
        raise ControlConfigError(f"{owner}.{name} = {value!r} must be a finite number")


def require_non_negative(owner: str, name: str, value: float) -> None:
    """Raise unless ``value`` is finite and >= 0."""
    require_finite(owner, name, value)
    if value < 0.0:
        raise ControlConfigError(
            f"{owner}.{name} = {value!r} must be >= 0; use a non-negative value"
        )


def require_positive(owner: str, name: str, value: float, *, allow_inf: bool = False) -> None:
    """Raise unless ``value`` is > 0 (and finite, unless ``allow_inf``)."""
    if allow_inf and value == math.inf:
        return
    require_finite(owner, name, value)
    if value <= 0.0:
        raise ControlConfigError(f"{owner}.{name} = {value!r} must be > 0; use a positive value")


def require_ordered(owner: str, low_name: str, low: float, high_name: str, high: float) -> None:
    """Raise unless ``low < high`` (either may be infinite, neither NaN)."""
    for name, value in ((low_name, low), (high_name, high)):
        if not isinstance(value, (int, float)) or math.isnan(value):
            raise ControlConfigError(f"{owner}.{name} = {value!r} must be a number (not NaN)")
    if not low < high:
        raise ControlConfigError(
            f"{owner}: {low_name} = {low!r} must be < {high_name} = {high!r}; swap or widen the limits"
        )


def require_int_at_least(owner: str, name: str, value: int, minimum: int) -> None:
    """Raise unless ``value`` is an integer (not a bool) >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ControlConfigError(f"{owner}.{name} = {value!r} must be an integer >= {minimum}")
