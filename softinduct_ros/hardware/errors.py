"""Errors of the pneumatic hardware drivers (DAC valve outputs, ADC pressure inputs)."""

from __future__ import annotations

from softinduct_ros.errors import ConfigurationError, SoftinductError

__all__ = ["HardwareConfigError", "HardwareError"]


class HardwareError(SoftinductError, OSError):
    """An I2C transfer or device open failed; ``errno`` is the kernel's (callers may retry).

    Args:
        message: What failed, on which device.
        error_number: The kernel errno, or None.
    """

    def __init__(self, message: str, error_number: int | None = None) -> None:
        if error_number is None:
            super().__init__(message)
        else:
            super().__init__(error_number, message)


class HardwareConfigError(ConfigurationError):
    """A driver setting is out of range (named, with its limit and the fix)."""
