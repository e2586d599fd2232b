"""Errors of the LDC1614 driver, bus layer and emulator."""

from __future__ import annotations

from softinduct_ros.errors import SoftinductError

__all__ = ["BusError", "LDCConfigError", "LDCError", "LDCIdentityError"]


class LDCError(SoftinductError):
    """Base of every error raised by :mod:`softinduct_ros.ldc1614`."""


class LDCConfigError(LDCError, ValueError):
    """A chip configuration is impossible; the message names the setting, the limit and the margin."""


class LDCIdentityError(LDCError, RuntimeError):
    """The device at an address is not an LDC1612/LDC1614; the message names bus and address."""


class BusError(LDCError, OSError):
    """An I2C transfer failed (NACK, EIO, timeout).

    Args:
        message: What failed, naming the bus, address and register.
        errno_code: The kernel ``errno`` when known (e.g. ``errno.EREMOTEIO`` for a NACK,
            ``errno.ETIMEDOUT`` for a stuck bus), else ``None``.
    """

    def __init__(self, message: str, errno_code: int | None = None) -> None:
        if errno_code is None:
            super().__init__(message)
        else:
            super().__init__(errno_code, message)
        self.message = message

    def __str__(self) -> str:
        if self.errno is None:
            return self.message
        return f"{self.message} [errno {self.errno}]"
