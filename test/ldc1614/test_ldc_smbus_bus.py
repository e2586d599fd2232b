"""SMBusI2CBus against a fake Linux i2c-dev kernel interface below smbus2 (no hardware).

``os.open``/``os.close`` and ``ioctl`` are replaced; the fake decodes the I2C_RDWR argument from
raw memory using the kernel ABI (``struct i2c_rdwr_ioctl_data { struct i2c_msg *msgs; __u32 nmsgs; }``,
``struct i2c_msg { __u16 addr, flags, len; __u8 *buf; }``), so the test proves the bytes on the wire.
"""

from __future__ import annotations

import ctypes
import errno
import fcntl
import os

import pytest
import smbus2.smbus2 as smbus2_module
from i2c_rdwr import I2C_FUNCS, I2C_M_RD, I2C_RDWR, rdwr_messages
from ldc_testkit import FOUR_CHANNELS, four_channel_config

from softinduct_ros.ldc1614.driver import Ldc1614
from softinduct_ros.ldc1614.emulator import Ldc1614Emulator, SimulatedClock
from softinduct_ros.ldc1614.errors import BusError
from softinduct_ros.ldc1614.registers import Register
from softinduct_ros.ldc1614.smbus_bus import I2C_RETRIES, I2C_TIMEOUT, SMBusI2CBus

I2C_FUNC_I2C = 0x00000001
FAKE_FD = 77


class FakeKernel:
    """/dev/i2c-7 with one device: an LDC1614 emulator, or a scripted errno."""

    def __init__(self, device: Ldc1614Emulator, clock: SimulatedClock, funcs: int = I2C_FUNC_I2C) -> None:
        self.device = device
        self.clock = clock
        self.funcs = funcs
        self.transactions: list[list[tuple[int, int, bytes]]] = []  # (addr, flags, bytes) per ioctl
        self.settings: dict[int, int] = {}
        self.fail_errno: int | None = None
        self.closed = False

    def open(self, path: str, flags: int) -> int:
        assert path == "/dev/i2c-7" and flags & os.O_RDWR
        return FAKE_FD

    def close(self, fd: int) -> None:
        self.closed = fd == FAKE_FD

    def ioctl(self, fd: int, request: int, arg: object) -> int:
        assert fd == FAKE_FD
        if request == I2C_FUNCS:
            arg.value = self.funcs  # type: ignore[attr-defined]
        elif request in (I2C_TIMEOUT, I2C_RETRIES):
            self.settings[request] = int(arg)  # type: ignore[call-overload]
        elif request == I2C_RDWR:
            self._rdwr(arg)
        else:
            raise OSError(errno.ENOTTY, "unexpected ioctl")
        return 0

    def _rdwr(self, arg: object) -> None:
        if self.fail_errno is not None:
            raise OSError(self.fail_errno, os.strerror(self.fail_errno))
        transaction = []
        pointer = None
        for msg in rdwr_messages(arg):
            assert msg.addr == self.device.address
            if msg.is_read:
                value = self.device.read_register(pointer)
                ctypes.memmove(msg.buf, bytes([value >> 8, value & 0xFF]), msg.length)
            else:
                data = msg.data()
                pointer = data[0]
                if msg.length == 3:
                    self.device.write_register(data[0], (data[1] << 8) | data[2])
            transaction.append((msg.addr, msg.flags, msg.data()))
        self.transactions.append(transaction)


@pytest.fixture
def kernel(monkeypatch: pytest.MonkeyPatch) -> FakeKernel:
    clock = SimulatedClock()
    chip = Ldc1614Emulator(clock=clock, tank_capacitance_f=[c for _, c, _ in FOUR_CHANNELS],
                           series_resistance_ohm=[r for _, _, r in FOUR_CHANNELS],
                           inductance_h=[l for l, _, _ in FOUR_CHANNELS])
    fake = FakeKernel(chip, clock)
    monkeypatch.setattr(smbus2_module.os, "open", fake.open)
    monkeypatch.setattr(smbus2_module.os, "close", fake.close)
    monkeypatch.setattr(smbus2_module, "ioctl", fake.ioctl)
    monkeypatch.setattr(fcntl, "ioctl", fake.ioctl)
    return fake


def test_read_is_pointer_write_then_two_byte_read_msb_first(kernel: FakeKernel) -> None:
    bus = SMBusI2CBus(7)
    assert bus.read_register(0x2A, 0x7E) == 0x5449
    assert kernel.transactions == [[(0x2A, 0, b"\x7e"), (0x2A, I2C_M_RD, b"\x54\x49")]]


def test_write_is_one_message_register_msb_lsb(kernel: FakeKernel) -> None:
    bus = SMBusI2CBus(7)
    bus.write_register(0x2A, 0x08, 0x1234)
    assert kernel.transactions == [[(0x2A, 0, b"\x08\x12\x34")]]
    assert kernel.device.peek(0x08) == 0x1234


def test_adapter_timeout_and_retries_are_bounded_at_open(kernel: FakeKernel) -> None:
    SMBusI2CBus("/dev/i2c-7", timeout_s=0.025, retries=0)
    assert kernel.settings == {I2C_TIMEOUT: 3, I2C_RETRIES: 0}  # 10 ms units, rounded up


@pytest.mark.parametrize("code", [errno.EREMOTEIO, errno.EIO, errno.ETIMEDOUT])
def test_kernel_errors_become_bus_errors_with_errno(kernel: FakeKernel, code: int) -> None:
    bus = SMBusI2CBus(7)
    kernel.fail_errno = code
    with pytest.raises(BusError, match=r"/dev/i2c-7: read of register 0x18 at 0x2a failed") as info:
        bus.read_register(0x2A, 0x18)
    assert info.value.errno == code


def test_smbus_only_adapter_is_rejected(kernel: FakeKernel) -> None:
    kernel.funcs = 0x00600000  # SMBus word data only
    with pytest.raises(BusError, match="supports only SMBus transfers"):
        SMBusI2CBus(7)
    assert kernel.closed


def test_driver_configures_and_scans_through_the_kernel_interface(kernel: FakeKernel) -> None:
    config = four_channel_config()
    driver = Ldc1614(SMBusI2CBus(7), config, clock=kernel.clock)
    driver.configure()
    writes = [t[0][2] for t in kernel.transactions if len(t) == 1]
    assert writes[0][0] == writes[-1][0] == Register.CONFIG
    kernel.clock.advance(2 * config.scan_period_s)
    scan = driver.read_scan()
    assert scan.valid.all()
    assert scan.inductance_h == pytest.approx([l for l, _, _ in FOUR_CHANNELS], abs=2e-9)

