"""EmulatedBus routing, transfer counting and the I2C wire-time estimate."""

import errno

import pytest

from softinduct_ros.ldc1614.bus import EmulatedBus, I2CBus, i2c_read_time_s
from softinduct_ros.ldc1614.emulator import Ldc1614Emulator, SimulatedClock
from softinduct_ros.ldc1614.errors import BusError


def two_chip_bus() -> EmulatedBus:
    clock = SimulatedClock()
    return EmulatedBus([Ldc1614Emulator(address=0x2A, clock=clock), Ldc1614Emulator(address=0x2B, clock=clock)])


def test_routes_by_address_and_counts_transfers() -> None:
    bus = two_chip_bus()
    bus.write_register(0x2B, 0x08, 0x0100)
    assert (bus.read_register(0x2A, 0x08), bus.read_register(0x2B, 0x08)) == (0x0080, 0x0100)
    assert bus.transfer_count == 3
    assert isinstance(bus, I2CBus)


def test_unknown_address_is_a_nack() -> None:
    bus = two_chip_bus()
    with pytest.raises(BusError, match=r"no ACK from address 0x50") as info:
        bus.read_register(0x50, 0x00)
    assert info.value.errno == errno.EREMOTEIO and bus.transfer_count == 1


def test_duplicate_addresses_rejected() -> None:
    with pytest.raises(ValueError, match="two emulated devices at address 0x2a"):
        EmulatedBus([Ldc1614Emulator(clock=SimulatedClock()), Ldc1614Emulator(clock=SimulatedClock())])


def test_value_wider_than_16_bits_rejected() -> None:
    with pytest.raises(ValueError, match="does not fit 16 bits"):
        two_chip_bus().write_register(0x2A, 0x08, 0x10000)


def test_wire_time_of_a_four_channel_scan_at_400_khz() -> None:
    # 9 register reads x 47 SCL periods / 400 kHz.
    assert i2c_read_time_s(9) == pytest.approx(9 * 47 / 400e3)
