"""Pressure inputs: the :class:`PressureInput` protocol and the ADS1115 ADC driver.

ADS1115 (TI SBAS444): 16-bit delta-sigma ADC, four single-ended inputs, I2C address 0x48-0x4B,
16-bit registers sent MSB first: conversion 0x00 (signed, LSB = FSR / 32768), config 0x01:

====== ============ ===============================================================
bits   field        value used here
====== ============ ===============================================================
15     OS           write 1: start a single conversion; read 1: idle (result ready)
14:12  MUX          100 + channel: AINx against GND
11:9   PGA          full-scale range, :data:`PGA_CODES`
8      MODE         1: single-shot
7:5    DR           data rate, :data:`DATA_RATE_CODES`
4:2    COMP_*       0
1:0    COMP_QUE     11: comparator disabled
====== ============ ===============================================================

A scan converts each configured channel in turn: write the config (starting a conversion),
wait one conversion time, poll OS until idle (bounded), read the conversion register.
"""

from __future__ import annotations

import errno
import time
from collections.abc import Callable, Sequence
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from softinduct_ros.hardware.errors import HardwareConfigError, HardwareError
from softinduct_ros.hardware.i2c import I2cDevice
from softinduct_ros.hardware.scaling import PressureVoltageScale

__all__ = [
    "ADS1115_DEFAULT_ADDRESS",
    "CONFIG_REGISTER",
    "CONVERSION_REGISTER",
    "DATA_RATE_CODES",
    "PGA_CODES",
    "Ads1115PressureInput",
    "PressureInput",
    "ads1115_config_word",
    "ads1115_volts",
]

ADS1115_DEFAULT_ADDRESS = 0x48
CONVERSION_REGISTER = 0x00
CONFIG_REGISTER = 0x01
#: Full-scale range (V) -> PGA field.
PGA_CODES: dict[float, int] = {6.144: 0, 4.096: 1, 2.048: 2, 1.024: 3, 0.512: 4, 0.256: 5}
#: Data rate (samples/s) -> DR field.
DATA_RATE_CODES: dict[int, int] = {8: 0, 16: 1, 32: 2, 64: 3, 128: 4, 250: 5, 475: 6, 860: 7}
_OS = 1 << 15
_SINGLE_SHOT = 1 << 8
_COMPARATOR_DISABLED = 0b11


class PressureInput(Protocol):
    """Something that measures the actuator pressures (gauge Pa)."""

    def read(self) -> NDArray[np.float64]:
        """One scan, shape (n,), Pa; raise :class:`~softinduct_ros.hardware.errors.HardwareError`."""

    def close(self) -> None:
        """Release the device."""


def ads1115_config_word(channel: int, full_scale_range_v: float, data_rate_sps: int) -> int:
    """Config register value starting a single-shot conversion of AIN``channel`` vs GND."""
    if channel not in range(4):
        raise HardwareConfigError(f"ADS1115 channel = {channel!r} must be 0-3")
    if full_scale_range_v not in PGA_CODES:
        raise HardwareConfigError(
            f"ADS1115 full_scale_range_v = {full_scale_range_v!r} must be one of {sorted(PGA_CODES)} V"
        )
    if data_rate_sps not in DATA_RATE_CODES:
        raise HardwareConfigError(
            f"ADS1115 data_rate_sps = {data_rate_sps!r} must be one of {sorted(DATA_RATE_CODES)}"
        )
    return (
        _OS
        | ((0b100 | channel) << 12)
        | (PGA_CODES[full_scale_range_v] << 9)
        | _SINGLE_SHOT
        | (DATA_RATE_CODES[data_rate_sps] << 5)
        | _COMPARATOR_DISABLED
    )


def ads1115_volts(raw: bytes, full_scale_range_v: float) -> float:
    """Voltage of a conversion register read (2 bytes, MSB first, two's complement), V."""
    return int.from_bytes(raw, "big", signed=True) * full_scale_range_v / 32768.0


class Ads1115PressureInput:
    """Pressure transducers on ADS1115 inputs: actuator ``i`` is on AIN ``channels[i]``.

    Args:
        bus: I2C adapter number or path.
        channels: Input of each actuator (0-3), in actuator order.
        scale: Transducer output voltage per pressure.
        address: 7-bit address (0x48-0x4B).
        full_scale_range_v: PGA range, V (must cover the transducer's output).
        data_rate_sps: Conversion rate (860 = 1.2 ms per channel).
        max_polls: Bound on OS polls per conversion before giving up.
        sleep: Sleep function (injectable for tests).

    Raises:
        HardwareConfigError: A setting is out of range.
        HardwareError: The adapter cannot be opened.
    """

    def __init__(
        self,
        bus: int | str,
        channels: Sequence[int],
        scale: PressureVoltageScale,
        address: int = ADS1115_DEFAULT_ADDRESS,
        full_scale_range_v: float = 6.144,
        data_rate_sps: int = 860,
        max_polls: int = 10,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        if not channels or max_polls < 1:
            raise HardwareConfigError(
                f"ADS1115 needs >= 1 channel (got {list(channels)}) and max_polls >= 1 (got {max_polls})"
            )
        if full_scale_range_v < scale.full_scale_voltage_v:
            raise HardwareConfigError(
                f"ADS1115 full_scale_range_v = {full_scale_range_v} V is below the transducer's "
                f"full-scale {scale.full_scale_voltage_v} V; choose a larger range"
            )
        self.configs = [ads1115_config_word(c, full_scale_range_v, data_rate_sps) for c in channels]
        self.full_scale_range_v = full_scale_range_v
        self.conversion_time_s = 1.0 / data_rate_sps
        self.scale = scale
        self.max_polls = max_polls
        self._sleep = sleep
        self._device = I2cDevice(bus, address)
        self.name = self._device.name

    def _convert(self, config: int) -> float:
        self._device.write([CONFIG_REGISTER, config >> 8, config & 0xFF])
        for _ in range(self.max_polls):
            self._sleep(self.conversion_time_s)
            status = self._device.write_then_read([CONFIG_REGISTER], 2)
            if status[0] & (_OS >> 8):
                raw = self._device.write_then_read([CONVERSION_REGISTER], 2)
                return ads1115_volts(raw, self.full_scale_range_v)
        raise HardwareError(
            f"{self.name}: conversion not ready after {self.max_polls} polls", errno.ETIMEDOUT
        )

    def read(self) -> NDArray[np.float64]:
        """One scan of every channel, Pa (gauge)."""
        volts = np.array([self._convert(config) for config in self.configs])
        return self.scale.pressure_pa(volts)

    def close(self) -> None:
        """Close the adapter."""
        self._device.close()


