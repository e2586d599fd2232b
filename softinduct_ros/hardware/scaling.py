"""Linear map between gauge pressure and an analog voltage (regulator command or transducer).

Analog proportional regulators (e.g. 0-10 V for 0-0.9 MPa) and pressure transducers (e.g.
0.5-4.5 V ratiometric) are linear: ``V = V_zero + P (V_full - V_zero) / P_full``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.hardware.errors import HardwareConfigError

__all__ = ["PressureVoltageScale"]


@dataclass(frozen=True)
class PressureVoltageScale:
    """``V = zero_voltage_v + P * (full_scale_voltage_v - zero_voltage_v) / full_scale_pressure_pa``.

    Attributes:
        full_scale_pressure_pa: Gauge pressure at ``full_scale_voltage_v``, Pa (> 0).
        full_scale_voltage_v: Voltage at full-scale pressure, V.
        zero_voltage_v: Voltage at 0 Pa, V (< ``full_scale_voltage_v``).
    """

    full_scale_pressure_pa: float
    full_scale_voltage_v: float
    zero_voltage_v: float = 0.0

    def __post_init__(self) -> None:
        values = (self.full_scale_pressure_pa, self.full_scale_voltage_v, self.zero_voltage_v)
        if not all(math.isfinite(v) for v in values) or self.full_scale_pressure_pa <= 0.0:
            raise HardwareConfigError(
                f"PressureVoltageScale: full_scale_pressure_pa = {self.full_scale_pressure_pa!r} "
                "must be finite and > 0 Pa, voltages finite"
            )
        if not self.zero_voltage_v < self.full_scale_voltage_v:
            raise HardwareConfigError(
                f"PressureVoltageScale: zero_voltage_v = {self.zero_voltage_v} V must be < "
                f"full_scale_voltage_v = {self.full_scale_voltage_v} V"
            )

    @property
    def volts_per_pa(self) -> float:
        """Slope, V/Pa."""
        return (self.full_scale_voltage_v - self.zero_voltage_v) / self.full_scale_pressure_pa

    def voltage_v(self, pressure_pa: ArrayLike) -> NDArray[np.float64]:
        """Voltage for a gauge pressure (any shape), V."""
        return self.zero_voltage_v + np.asarray(pressure_pa, dtype=float) * self.volts_per_pa

    def pressure_pa(self, voltage_v: ArrayLike) -> NDArray[np.float64]:
        """Gauge pressure for a voltage (any shape), Pa."""
        return (np.asarray(voltage_v, dtype=float) - self.zero_voltage_v) / self.volts_per_pa
