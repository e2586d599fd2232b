"""ADS1115 pressure input against a fake i2c-dev kernel: config word, polling, conversion read."""

from __future__ import annotations

import errno

import numpy as np
import pytest
from hardware_i2c_fake import FakeI2cKernel, install
from i2c_rdwr import I2C_M_RD

from softinduct_ros.hardware.errors import HardwareConfigError, HardwareError
from softinduct_ros.hardware.pressure_sensors import (
    Ads1115PressureInput,
    ads1115_config_word,
)
from softinduct_ros.hardware.scaling import PressureVoltageScale

# A 0.5-4.5 V transducer for 0-1 MPa.
SCALE = PressureVoltageScale(full_scale_pressure_pa=1.0e6, full_scale_voltage_v=4.5, zero_voltage_v=0.5)


class FakeAds1115:
    """Answers config reads with OS=1 after ``busy_polls`` busy reads; conversions per MUX."""

    def __init__(self, conversions: dict[int, bytes], busy_polls: int = 0) -> None:
        self.conversions = conversions
        self.busy_polls = busy_polls
        self.config = 0

    def __call__(self, written: bytes, length: int) -> bytes:
        if written[0] == 0x01:
            if self.busy_polls:
                self.busy_polls -= 1
                return bytes([(self.config >> 8) & 0x7F, self.config & 0xFF])
            return bytes([(self.config >> 8) | 0x80, self.config & 0xFF])
        return self.conversions[(self.config >> 12) & 0b11]

    def record(self, kernel: FakeI2cKernel) -> None:
        """Track config writes (3-byte write messages to register 1)."""
        for transaction in kernel.transactions:
            for _, flags, data in transaction:
                if not flags & I2C_M_RD and len(data) == 3 and data[0] == 0x01:
                    self.config = (data[1] << 8) | data[2]


def make(monkeypatch: pytest.MonkeyPatch, device: FakeAds1115) -> FakeI2cKernel:
    holder: list[FakeI2cKernel] = []

    def respond(written: bytes, length: int) -> bytes:
        device.record(holder[0])
        return device(written, length)

    holder.append(install(monkeypatch, respond))
    return holder[0]


def test_config_word_layout_for_ain1_4v096_860sps() -> None:
    # OS 1 | MUX 101 | PGA 001 | MODE 1 | DR 111 | COMP 000 | QUE 11 (datasheet Table 8).
    assert ads1115_config_word(1, 4.096, 860) == 0b1_101_001_1_111_000_11


def test_scan_writes_config_polls_and_reads_conversion_msb_first(monkeypatch: pytest.MonkeyPatch) -> None:
    device = FakeAds1115({0: bytes([0x40, 0x00]), 2: bytes([0x10, 0x00])})
    kernel = make(monkeypatch, device)
    scale = PressureVoltageScale(full_scale_pressure_pa=1.0e6, full_scale_voltage_v=4.0)
    adc = Ads1115PressureInput(3, [0, 2], scale, full_scale_range_v=4.096, sleep=lambda s: None)
    pressures = adc.read()
    # 0x4000 = 16384 LSB * 4.096 V / 32768 = 2.048 V at 4 V/MPa; 0x1000 -> 0.512 V.
    assert pressures == pytest.approx([0.512e6, 0.128e6])
    first = kernel.transactions[:3]
    assert first[0] == [(0x48, 0, bytes([0x01, 0xC3, 0xE3]))]
    assert first[1] == [(0x48, 0, b"\x01"), (0x48, I2C_M_RD, bytes([0xC3, 0xE3]))]
    assert first[2] == [(0x48, 0, b"\x00"), (0x48, I2C_M_RD, bytes([0x40, 0x00]))]


def test_negative_conversion_is_twos_complement(monkeypatch: pytest.MonkeyPatch) -> None:
    make(monkeypatch, FakeAds1115({0: bytes([0xFF, 0xFF])}))
    adc = Ads1115PressureInput(3, [0], SCALE, sleep=lambda s: None)
    assert adc.read() == pytest.approx([(-6.144 / 32768 - 0.5) / 4.0 * 1e6])


def test_busy_converter_is_polled_then_read(monkeypatch: pytest.MonkeyPatch) -> None:
    sleeps: list[float] = []
    make(monkeypatch, FakeAds1115({3: bytes([0x20, 0x00])}, busy_polls=2))
    adc = Ads1115PressureInput(3, [3], SCALE, data_rate_sps=475, sleep=sleeps.append)
    assert np.isfinite(adc.read()).all()
    assert sleeps == [pytest.approx(1 / 475)] * 3


def test_converter_never_ready_times_out(monkeypatch: pytest.MonkeyPatch) -> None:
    make(monkeypatch, FakeAds1115({0: b"\x00\x00"}, busy_polls=100))
    adc = Ads1115PressureInput(3, [0], SCALE, max_polls=3, sleep=lambda s: None)
    with pytest.raises(HardwareError, match="not ready after 3 polls") as info:
        adc.read()
    assert info.value.errno == errno.ETIMEDOUT


@pytest.mark.parametrize("kwargs, match", [
    ({"channels": [4]}, "channel = 4"),
    ({"full_scale_range_v": 3.0}, "full_scale_range_v = 3.0"),
    ({"full_scale_range_v": 2.048}, "below the transducer"),
    ({"data_rate_sps": 100}, "data_rate_sps = 100"),
    ({"channels": []}, "needs >= 1 channel"),
])
def test_invalid_settings_are_rejected(monkeypatch: pytest.MonkeyPatch, kwargs: dict, match: str) -> None:
    make(monkeypatch, FakeAds1115({}))
    settings = {"bus": 3, "channels": [0], "scale": SCALE} | kwargs
    with pytest.raises(HardwareConfigError, match=match):
        Ads1115PressureInput(**settings)
