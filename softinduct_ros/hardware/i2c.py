"""One I2C device on a Linux adapter, over smbus2's ``i2c_rdwr`` (plain I2C messages).

Every failure becomes a :class:`~softinduct_ros.hardware.errors.HardwareError` carrying the
kernel errno, so a node can count it, report it and retry instead of crashing.
"""

from __future__ import annotations

from collections.abc import Sequence

from smbus2 import SMBus, i2c_msg

from softinduct_ros.hardware.errors import HardwareConfigError, HardwareError

__all__ = ["I2cDevice"]


class I2cDevice:
    """A 7-bit I2C address on ``/dev/i2c-N``.

    Args:
        bus: Adapter number (``1`` -> ``/dev/i2c-1``) or a device path.
        address: 7-bit device address.

    Raises:
        HardwareConfigError: The address is not a 7-bit value.
        HardwareError: The adapter cannot be opened.
    """

    def __init__(self, bus: int | str, address: int) -> None:
        if not 0x03 <= address <= 0x77:
            raise HardwareConfigError(
                f"I2C address {address:#x} is outside 0x03-0x77; use the device's 7-bit address"
            )
        self.name = f"{bus if isinstance(bus, str) else f'/dev/i2c-{bus}'}@{address:#04x}"
        self.address = address
        try:
            self._smbus = SMBus(bus)
        except OSError as err:
            raise HardwareError(f"cannot open {self.name}: {err.strerror or err}", err.errno) from err

    def _transfer(self, action: str, *messages: i2c_msg) -> None:
        if self._smbus.fd is None:
            raise HardwareError(f"{self.name}: {action} on a closed bus")
        try:
            self._smbus.i2c_rdwr(*messages)
        except OSError as err:
            raise HardwareError(f"{self.name}: {action} failed: {err.strerror or err}", err.errno) from err

    def write(self, data: Sequence[int]) -> None:
        """One write message of ``data`` bytes."""
        self._transfer(f"write of {len(data)} bytes", i2c_msg.write(self.address, list(data)))

    def write_then_read(self, data: Sequence[int], length: int) -> bytes:
        """Write ``data`` (a register pointer), repeated start, read ``length`` bytes."""
        reply = i2c_msg.read(self.address, length)
        self._transfer(f"read of {length} bytes", i2c_msg.write(self.address, list(data)), reply)
        return bytes(reply)

    def close(self) -> None:
        """Close the adapter file descriptor (idempotent)."""
        self._smbus.close()
