"""The I2C bus interface the driver talks to, and an in-process bus of emulated chips.

A transfer is one 16-bit register access: a read is ``[reg]`` written then 2 bytes read (MSB
first) with a repeated start; a write is ``[reg, msb, lsb]``. The LDC1614 documents no register
auto-increment, so every register costs one transfer. ``transfer_count`` counts attempted
transfers (failed ones included) so benchmarks can compare a scan against the minimum.
"""

from __future__ import annotations

import errno
from collections.abc import Iterable
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from softinduct_ros.ldc1614.errors import BusError

if TYPE_CHECKING:
    from typing import Self  # Python >= 3.11; annotations are not evaluated at runtime

__all__ = ["I2C_BITS_PER_REGISTER_READ", "EmulatedBus", "EmulatedDevice", "I2CBus", "check_register_value", "i2c_read_time_s"]

I2C_BITS_PER_REGISTER_READ = 47
"""SCL periods of one register read: START, address+W, register, repeated START, address+R,
two data bytes and STOP (9 bits per byte with its ACK)."""


def i2c_read_time_s(n_registers: int, scl_hz: float = 400e3) -> float:
    """Minimum wire time to read ``n_registers`` registers at ``scl_hz`` (no host overhead), s."""
    return n_registers * I2C_BITS_PER_REGISTER_READ / scl_hz


@runtime_checkable
class I2CBus(Protocol):
    """A bus carrying 16-bit big-endian register transfers.

    Attributes:
        name: Human-readable bus name used in error messages (e.g. ``/dev/i2c-1``).
        transfer_count: Number of transfers attempted since construction.
    """

    name: str
    transfer_count: int

    def read_register(self, address: int, register: int) -> int:
        """Read one 16-bit register (MSB first). Raises :class:`BusError` on failure."""
        ...

    def write_register(self, address: int, register: int, value: int) -> None:
        """Write one 16-bit register (MSB first). Raises :class:`BusError` on failure."""
        ...

    def close(self) -> None:
        """Release the bus."""
        ...


class EmulatedDevice(Protocol):
    """A device model an :class:`EmulatedBus` can route to (e.g. ``Ldc1614Emulator``)."""

    address: int

    def read_register(self, register: int) -> int:
        """Answer a register read."""
        ...

    def write_register(self, register: int, value: int) -> None:
        """Accept a register write."""
        ...


def check_register_value(register: int, value: int) -> None:
    """Reject register addresses or values that do not fit 8 / 16 bits (programming errors)."""
    if not 0 <= register <= 0xFF:
        raise ValueError(f"register address {register!r} does not fit 8 bits")
    if not 0 <= value <= 0xFFFF:
        raise ValueError(f"register value {value!r} does not fit 16 bits")


class EmulatedBus:
    """An I2C bus whose devices are emulators, routed by address.

    Args:
        devices: The devices on the bus (distinct addresses).
        name: Bus name for messages.

    Raises:
        ValueError: If two devices share an address.
    """

    def __init__(self, devices: Iterable[EmulatedDevice], name: str = "emulated-i2c") -> None:
        self.name = name
        self.transfer_count = 0
        self._devices: dict[int, EmulatedDevice] = {}
        for device in devices:
            if device.address in self._devices:
                raise ValueError(f"two emulated devices at address {device.address:#x}")
            self._devices[device.address] = device

    def _device(self, address: int, kind: str, register: int) -> EmulatedDevice:
        """The device answering this transfer (counted); the message is formatted only on failure."""
        self.transfer_count += 1
        device = self._devices.get(address)
        if device is None:
            raise BusError(f"{self.name}: no ACK from address {address:#x} ({kind} {register:#04x})", errno.EREMOTEIO)
        return device

    def read_register(self, address: int, register: int) -> int:
        """Read one register of the device at ``address``."""
        check_register_value(register, 0)
        return self._device(address, "read", register).read_register(register)

    def write_register(self, address: int, register: int, value: int) -> None:
        """Write one register of the device at ``address``."""
        check_register_value(register, value)
        self._device(address, "write", register).write_register(register, value)

    def close(self) -> None:
        """Nothing to release."""

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
