"""Linux ``/dev/i2c-N`` bus for the LDC1614, on smbus2's ``i2c_rdwr`` (I2C_RDWR ioctl).

Byte order: the LDC1614 sends and expects the MSB first. SMBus word transfers
(``read_word_data``/``write_word_data``) put the low byte first and would swap every register,
so this module uses plain I2C messages instead:

- read:  ``[reg]`` (write message) + repeated start + 2-byte read message -> ``(b0 << 8) | b1``;
- write: one write message ``[reg, value >> 8, value & 0xFF]``.

Bounding a silent or stuck bus: at open the adapter's timeout is set with the ``I2C_TIMEOUT``
ioctl (units of 10 ms) and its arbitration-loss retries with ``I2C_RETRIES`` (default 0), so a
transfer that gets no progress returns ``ETIMEDOUT`` (or the adapter's NACK/EIO errno) after at
most about ``timeout_s * (retries + 1)``. The bound is enforced by the kernel adapter driver
(every mainstream one honours ``adapter->timeout``); note these settings apply to the whole
adapter, not only this file descriptor. Retrying failed transfers is left to the caller.
"""

from __future__ import annotations

import fcntl
import math
from typing import TYPE_CHECKING

from smbus2 import I2cFunc, SMBus, i2c_msg

from softinduct_ros.ldc1614.bus import check_register_value
from softinduct_ros.ldc1614.errors import BusError

if TYPE_CHECKING:
    from typing import Self  # Python >= 3.11; annotations are not evaluated at runtime

__all__ = ["I2C_RETRIES", "I2C_TIMEOUT", "SMBusI2CBus"]

I2C_RETRIES = 0x0701  # linux/i2c-dev.h: number of times a device address is polled when not acknowledging
I2C_TIMEOUT = 0x0702  # linux/i2c-dev.h: adapter timeout in units of 10 ms
_TIMEOUT_UNIT_S = 0.01


class SMBusI2CBus:
    """A Linux I2C adapter (``/dev/i2c-N``) carrying 16-bit big-endian register transfers.

    Args:
        bus: Adapter number (``1`` -> ``/dev/i2c-1``) or a device path.
        timeout_s: Adapter timeout per transfer, s (rounded up to 10 ms; > 0).
        retries: Adapter retries after arbitration loss (>= 0).

    Raises:
        BusError: If the adapter cannot be opened, lacks plain I2C transfers, or rejects the
            timeout/retry settings (errno from the kernel).
        ValueError: If ``timeout_s`` or ``retries`` is out of range.
    """

    def __init__(self, bus: int | str, *, timeout_s: float = 0.05, retries: int = 0) -> None:
        if not (math.isfinite(timeout_s) and timeout_s > 0):
            raise ValueError(f"timeout_s = {timeout_s!r} must be a positive number of seconds")
        if retries < 0:
            raise ValueError(f"retries = {retries!r} must be >= 0")
        self.name = f"/dev/i2c-{bus}" if isinstance(bus, int) else str(bus)
        self.transfer_count = 0
        self.timeout_s = math.ceil(timeout_s / _TIMEOUT_UNIT_S - 1e-9) * _TIMEOUT_UNIT_S
        try:
            self._smbus = SMBus(bus)
        except OSError as err:
            raise BusError(f"cannot open I2C adapter {self.name}: {err.strerror or err}", err.errno) from err
        self._configure_adapter(retries)

    def _configure_adapter(self, retries: int) -> None:
        if not self._smbus.funcs & I2cFunc.I2C:
            self.close()
            raise BusError(f"{self.name} supports only SMBus transfers; the LDC1614 needs plain I2C (I2C_RDWR)")
        try:
            fcntl.ioctl(self._smbus.fd, I2C_TIMEOUT, round(self.timeout_s / _TIMEOUT_UNIT_S))
            fcntl.ioctl(self._smbus.fd, I2C_RETRIES, retries)
        except OSError as err:
            self.close()
            raise BusError(f"{self.name}: cannot set the adapter timeout/retries: {err.strerror or err}",
                           err.errno) from err

    def _transfer(self, kind: str, address: int, register: int, *messages: i2c_msg) -> None:
        """One I2C_RDWR transfer; the error text (``kind`` "read" / "write") is formatted only on failure."""
        self.transfer_count += 1
        if self._smbus.fd is None:
            raise BusError(f"{self.name}: {kind} of register {register:#04x} at {address:#x} on a closed bus")
        try:
            self._smbus.i2c_rdwr(*messages)
        except OSError as err:
            raise BusError(f"{self.name}: {kind} of register {register:#04x} at {address:#x} failed: "
                           f"{err.strerror or err}", err.errno) from err

    def read_register(self, address: int, register: int) -> int:
        """Read one 16-bit register, MSB first."""
        check_register_value(register, 0)
        pointer = i2c_msg.write(address, [register])
        reply = i2c_msg.read(address, 2)
        self._transfer("read", address, register, pointer, reply)
        msb, lsb = bytes(reply)
        return (msb << 8) | lsb

    def write_register(self, address: int, register: int, value: int) -> None:
        """Write one 16-bit register, MSB first."""
        check_register_value(register, value)
        message = i2c_msg.write(address, [register, (value >> 8) & 0xFF, value & 0xFF])
        self._transfer("write", address, register, message)

    def close(self) -> None:
        """Close the adapter file descriptor (idempotent)."""
        self._smbus.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
