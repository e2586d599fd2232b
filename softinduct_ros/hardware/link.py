"""A hardware device that may fail: opened lazily, closed and re-opened after failures.

A node's loop must never crash on a bus error: :meth:`RetryingDevice.use` runs an action on the
device and returns ``None`` when the device is not open or the action failed; a failure closes
the device, is counted and reported, and the next attempt to open it comes ``retry_s`` later.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Generic, Protocol, TypeVar

from softinduct_ros.hardware.errors import HardwareError

__all__ = ["Closable", "RetryingDevice"]


class Closable(Protocol):
    """A device with a ``close()``."""

    def close(self) -> None:
        """Release the device."""


D = TypeVar("D", bound=Closable)
R = TypeVar("R")


class RetryingDevice(Generic[D]):
    """Opens ``opener()`` on demand and retries it after failures.

    Args:
        opener: Creates the device (may raise :class:`HardwareError`).
        retry_s: Wait after a failure before the next open attempt, s.
        report: Called with each failure's message (e.g. a throttled logger).

    Attributes:
        failures: Failed opens and actions so far.
        consecutive_failures: Failures since the last success.
        last_error: Message of the last failure ("" if none).
    """

    def __init__(self, opener: Callable[[], D], retry_s: float, report: Callable[[str], None]) -> None:
        self._opener = opener
        self._retry_s = retry_s
        self._report = report
        self._next_open_s = float("-inf")
        self.device: D | None = None
        self.failures = 0
        self.consecutive_failures = 0
        self.last_error = ""

    @property
    def healthy(self) -> bool:
        """True while the device is open and the last action succeeded."""
        return self.device is not None and self.consecutive_failures == 0

    def _failed(self, now_s: float, err: OSError) -> None:
        self.failures += 1
        self.consecutive_failures += 1
        self.last_error = str(err)
        self._next_open_s = now_s + self._retry_s
        self._report(self.last_error)
        self.close()

    def _open(self, now_s: float) -> D | None:
        if self.device is None and now_s >= self._next_open_s:
            try:
                self.device = self._opener()
            except HardwareError as err:
                self._failed(now_s, err)
        return self.device

    def use(self, now_s: float, action: Callable[[D], R]) -> R | None:
        """Run ``action(device)``; ``None`` when the device is unavailable or the action failed."""
        device = self._open(now_s)
        if device is None:
            return None
        try:
            result = action(device)
        except HardwareError as err:
            self._failed(now_s, err)
            return None
        self.consecutive_failures = 0
        return result

    def close(self) -> None:
        """Close the device if open (errors while closing are ignored: it is being dropped)."""
        device, self.device = self.device, None
        if device is not None:
            try:
                device.close()
            except OSError:
                pass
