"""MCP4728 valve output against a fake i2c-dev kernel: Multi-Write and Fast Write byte layouts."""

from __future__ import annotations

import errno

import numpy as np
import pytest
from hardware_i2c_fake import FakeI2cKernel, install

from softinduct_ros.hardware.errors import HardwareConfigError, HardwareError
from softinduct_ros.hardware.scaling import PressureVoltageScale
from softinduct_ros.hardware.valves import (
    DacReference,
    Mcp4728ValveOutput,
    TopicValveOutput,
    mcp4728_fast_write_bytes,
)

# 0-0.31 MPa for 0-4.096 V: the internal reference with gain 2 spans exactly that range.
SCALE = PressureVoltageScale(full_scale_pressure_pa=0.31e6, full_scale_voltage_v=4.096)


@pytest.fixture
def kernel(monkeypatch: pytest.MonkeyPatch) -> FakeI2cKernel:
    return install(monkeypatch, lambda written, length: bytes(length))


def test_open_sends_one_multi_write_setting_internal_reference_gain_2_and_zero(kernel: FakeI2cKernel) -> None:
    Mcp4728ValveOutput(3, 2, SCALE)
    # Datasheet §5.6.2: 0b01000 DAC1 DAC0 /UDAC, then VREF PD1 PD0 Gx D11..D8, then D7..D0.
    expected = bytes([0x40, 0x90, 0x00, 0x42, 0x90, 0x00, 0x44, 0x90, 0x00, 0x46, 0x90, 0x00])
    assert kernel.transactions == [[(0x60, 0, expected)]]


def test_vdd_reference_clears_vref_and_gain_bits(kernel: FakeI2cKernel) -> None:
    Mcp4728ValveOutput(3, 1, SCALE, address=0x61, reference=DacReference.VDD, gain=1)
    (addr, _, data), = kernel.transactions[0]
    assert addr == 0x61 and data[1] == 0x00 and data[0] == 0x40


def test_write_is_a_fast_write_of_four_channels_msb_first(kernel: FakeI2cKernel) -> None:
    dac = Mcp4728ValveOutput(3, 2, SCALE)
    dac.write(np.array([0.155e6, 0.31e6]))  # half scale -> 2.048 V -> 2048; full -> 4095
    # Datasheet §5.6.1: per channel 0 0 PD1 PD0 D11..D8, D7..D0; channels A..D.
    assert kernel.transactions[-1] == [(0x60, 0, bytes([0x08, 0x00, 0x0F, 0xFF, 0, 0, 0, 0]))]


def test_fast_write_bytes_of_arbitrary_codes() -> None:
    assert mcp4728_fast_write_bytes([0x123, 0xABC, 0x001, 0x800]) == [
        0x01, 0x23, 0x0A, 0xBC, 0x00, 0x01, 0x08, 0x00]


def test_codes_are_clipped_to_the_dac_range(kernel: FakeI2cKernel) -> None:
    dac = Mcp4728ValveOutput(3, 2, SCALE)
    assert list(dac.codes([-1.0e6, 5.0e6])) == [0, 4095, 0, 0]


def test_failed_transfer_raises_hardware_error_with_errno(kernel: FakeI2cKernel) -> None:
    dac = Mcp4728ValveOutput(3, 2, SCALE)
    kernel.fail_errno = errno.EREMOTEIO
    with pytest.raises(HardwareError, match="write of 8 bytes failed") as info:
        dac.write(np.zeros(2))
    assert info.value.errno == errno.EREMOTEIO


def test_missing_adapter_raises_hardware_error(kernel: FakeI2cKernel) -> None:
    kernel.open_errno = errno.ENOENT
    with pytest.raises(HardwareError, match="cannot open /dev/i2c-3"):
        Mcp4728ValveOutput(3, 2, SCALE)


@pytest.mark.parametrize("kwargs, match", [
    ({"n_actuators": 5}, "1-4 actuators"),
    ({"gain": 3}, "gain = 3"),
    ({"vdd_v": 12.0}, "vdd_v = 12.0"),
    ({"address": 0x80}, "outside 0x03-0x77"),
])
def test_invalid_settings_are_rejected(kernel: FakeI2cKernel, kwargs: dict, match: str) -> None:
    settings = {"bus": 3, "n_actuators": 2, "scale": SCALE} | kwargs
    with pytest.raises(HardwareConfigError, match=match):
        Mcp4728ValveOutput(**settings)


def test_topic_output_hands_the_command_to_the_publisher() -> None:
    sent: list[np.ndarray] = []
    TopicValveOutput(sent.append).write(np.array([1.0, 2.0]))
    assert [list(a) for a in sent] == [[1.0, 2.0]]


def test_scale_rejects_inverted_voltages() -> None:
    with pytest.raises(HardwareConfigError, match="zero_voltage_v = 5"):
        PressureVoltageScale(0.3e6, 1.0, 5.0)
