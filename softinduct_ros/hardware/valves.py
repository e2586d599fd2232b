"""Valve outputs: the :class:`ValveOutput` protocol, the MCP4728 DAC and the simulation topic.

The pneumatics node writes every safety-checked valve command to each of its outputs. In
simulation the only output is the ``/valve_command`` topic (:class:`TopicValveOutput`, given
the node's publish function), which the plant subscribes to; on a robot an
:class:`Mcp4728ValveOutput` also drives analog proportional pressure regulators.

MCP4728 (Microchip DS22187E): quad 12-bit DAC, I2C address ``0x60 | A2A1A0``.

- Multi-Write (§5.6.2), used once at start to set each channel's reference and gain: per
  channel three bytes ``0b01000 DAC1 DAC0 /UDAC``, ``VREF PD1 PD0 Gx D11..D8``, ``D7..D0``.
- Fast Write (§5.6.1), every cycle: for channels A..D in order two bytes
  ``0 0 PD1 PD0 D11..D8``, ``D7..D0`` (8 bytes; updates the outputs at the stop bit with
  /LDAC tied low). The reference and gain stay as set by Multi-Write.
- ``V_out = V_ref * code / 4096 * gain`` with the internal 2.048 V reference (gain 1 or 2), or
  ``VDD * code / 4096`` with VDD as the reference.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable, Sequence
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.hardware.errors import HardwareConfigError
from softinduct_ros.hardware.i2c import I2cDevice
from softinduct_ros.hardware.scaling import PressureVoltageScale

__all__ = [
    "MCP4728_CHANNELS",
    "MCP4728_DEFAULT_ADDRESS",
    "MCP4728_INTERNAL_REFERENCE_V",
    "DacReference",
    "Mcp4728ValveOutput",
    "TopicValveOutput",
    "ValveOutput",
    "mcp4728_codes",
    "mcp4728_fast_write_bytes",
    "mcp4728_multi_write_bytes",
]

MCP4728_DEFAULT_ADDRESS = 0x60
MCP4728_CHANNELS = 4
MCP4728_INTERNAL_REFERENCE_V = 2.048
_FULL_SCALE_CODE = 4095
_MULTI_WRITE = 0b01000 << 3
_POWER_NORMAL = 0b00


class ValveOutput(Protocol):
    """Something that applies valve commands (gauge Pa, one per actuator)."""

    def write(self, pressure_pa: NDArray[np.float64]) -> None:
        """Apply the command; raise :class:`~softinduct_ros.hardware.errors.HardwareError` on failure."""

    def close(self) -> None:
        """Release the device (after the caller wrote a vent command)."""


class TopicValveOutput:
    """The simulation output: hands each command to a publish function (``/valve_command``).

    Args:
        publish: Called with each command, shape (n,), Pa.
    """

    def __init__(self, publish: Callable[[NDArray[np.float64]], None]) -> None:
        self._publish = publish

    def write(self, pressure_pa: NDArray[np.float64]) -> None:
        """Publish the command."""
        self._publish(pressure_pa)

    def close(self) -> None:
        """Nothing to release."""


class DacReference(enum.Enum):
    """MCP4728 voltage reference: internal 2.048 V (gain 1 or 2) or the supply VDD."""

    INTERNAL = "internal"
    VDD = "vdd"


def mcp4728_codes(voltage_v: ArrayLike, full_scale_v: float) -> NDArray[np.int64]:
    """12-bit codes for output voltages, rounded and clipped to ``0..4095`` (NaN -> 0)."""
    volts = np.nan_to_num(np.asarray(voltage_v, dtype=float), nan=0.0)
    return np.clip(np.rint(volts / full_scale_v * 4096.0), 0, _FULL_SCALE_CODE).astype(np.int64)


def mcp4728_fast_write_bytes(codes: Sequence[int]) -> list[int]:
    """Fast Write of four channels A..D (normal power mode): 8 bytes."""
    if len(codes) != MCP4728_CHANNELS:
        raise HardwareConfigError(f"MCP4728 Fast Write needs 4 codes, got {len(codes)}")
    data: list[int] = []
    for code in codes:
        data += [(_POWER_NORMAL << 4) | ((int(code) >> 8) & 0x0F), int(code) & 0xFF]
    return data


def mcp4728_multi_write_bytes(
    codes: Sequence[int], reference: DacReference, gain: int
) -> list[int]:
    """Multi-Write of channels 0..len-1 with one reference and gain, /UDAC = 0: 3 bytes each."""
    vref_bit = 1 if reference is DacReference.INTERNAL else 0
    gain_bit = 1 if gain == 2 else 0
    data: list[int] = []
    for channel, code in enumerate(codes):
        data += [
            _MULTI_WRITE | (channel << 1),
            (vref_bit << 7) | (_POWER_NORMAL << 5) | (gain_bit << 4) | ((int(code) >> 8) & 0x0F),
            int(code) & 0xFF,
        ]
    return data


def _full_scale_v(reference: DacReference, gain: int, vdd_v: float) -> float:
    if gain not in (1, 2):
        raise HardwareConfigError(f"MCP4728 gain = {gain!r} must be 1 or 2")
    if not (math.isfinite(vdd_v) and 2.7 <= vdd_v <= 5.5):
        raise HardwareConfigError(f"MCP4728 vdd_v = {vdd_v!r} V must be within 2.7-5.5 V")
    if reference is DacReference.VDD:
        return vdd_v
    return min(MCP4728_INTERNAL_REFERENCE_V * gain, vdd_v)


class Mcp4728ValveOutput:
    """Actuator ``i`` -> MCP4728 channel ``i`` -> an analog pressure regulator.

    Args:
        bus: I2C adapter number or path.
        n_actuators: Number of actuators (1-4); unused channels are held at code 0.
        scale: Regulator command voltage per pressure (the DAC output, or after an amplifier:
            give the voltage at the DAC pin).
        address: 7-bit address (0x60 + A2A1A0).
        reference: Voltage reference.
        gain: 1 or 2 (internal reference only).
        vdd_v: Supply voltage, V (full scale with the VDD reference; caps the internal x2 range).

    Raises:
        HardwareConfigError: A setting is out of range.
        HardwareError: The adapter cannot be opened or the initial Multi-Write fails.
    """

    def __init__(
        self,
        bus: int | str,
        n_actuators: int,
        scale: PressureVoltageScale,
        address: int = MCP4728_DEFAULT_ADDRESS,
        reference: DacReference = DacReference.INTERNAL,
        gain: int = 2,
        vdd_v: float = 5.0,
    ) -> None:
        if not 1 <= n_actuators <= MCP4728_CHANNELS:
            raise HardwareConfigError(
                f"MCP4728 drives 1-4 actuators, got {n_actuators}; use a second DAC for more"
            )
        self.full_scale_v = _full_scale_v(reference, gain, vdd_v)
        self.n_actuators = n_actuators
        self.scale = scale
        self._device = I2cDevice(bus, address)
        self.name = self._device.name
        try:
            self._device.write(mcp4728_multi_write_bytes([0] * MCP4728_CHANNELS, reference, gain))
        except OSError:
            self._device.close()
            raise

    def codes(self, pressure_pa: ArrayLike) -> NDArray[np.int64]:
        """The four channel codes for a command of ``n_actuators`` pressures, Pa."""
        codes = np.zeros(MCP4728_CHANNELS, dtype=np.int64)
        volts = self.scale.voltage_v(np.asarray(pressure_pa, dtype=float)[: self.n_actuators])
        codes[: self.n_actuators] = mcp4728_codes(volts, self.full_scale_v)
        return codes

    def write(self, pressure_pa: NDArray[np.float64]) -> None:
        """Fast Write the command (raises HardwareError on a failed transfer)."""
        self._device.write(mcp4728_fast_write_bytes(list(self.codes(pressure_pa))))

    def close(self) -> None:
        """Close the adapter (the outputs keep their last value: write 0 Pa first)."""
        self._device.close()
