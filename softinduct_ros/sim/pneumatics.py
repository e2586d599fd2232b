"""Pneumatic supply -> proportional pressure regulator -> actuator chamber, per actuator.

Valve flow follows ISO 6358-1 (sonic conductance ``C`` and critical pressure ratio ``b``)::

    m_dot = C rho0 p_up sqrt(T0 / T)                                     r = p_down / p_up <= b
    m_dot = C rho0 p_up sqrt(T0 / T) sqrt(1 - ((r - b) / (1 - b))^2)     b < r <= 1

and the chamber is a polytropic control volume whose volume follows the actuator geometry::

    dp/dt = n (R T m_dot - p dV/dt) / V        (absolute pressure)

The regulator (the seed's Enfield LS-V05s valve with a pressure loop, §4.2.1, §5.2.4; Enfield TR
regulators in Ch VI) opens its spool in proportion to the pressure error, saturating at full
opening, with a first-order spool lag. Full opening connects the chamber to the supply (filling)
or to the atmosphere (exhausting). Limits: the setpoint is clipped to ``[0, max_pressure_pa]``,
the chamber can never exceed the supply, and an ideal relief valve caps it at
``relief_pressure_pa``. The default conductance (1.2e-9 m^3/(s Pa)) reproduces the flow limit the
seed reports (§4.2.3.2): a 4 Hz, 0.013-0.33 MPa sinusoidal command only swings the muscle
pressure by about 0.06 MPa.

Measured pressures come from a transducer model (WIKA A-10, 0.41 MPa range, §5.2.4): white noise
and saturation at the range ends. All pressures in the public API are gauge Pa.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.models.mckibben import SEED_MAX_PRESSURE_PA
from softinduct_ros.sim.checks import require_in_range, require_positive
from softinduct_ros.sim.errors import SimConfigError

__all__ = [
    "AIR_GAS_CONSTANT_J_PER_KG_K",
    "ATMOSPHERE_PA",
    "ISO6358_REFERENCE_DENSITY_KG_PER_M3",
    "ISO6358_REFERENCE_TEMPERATURE_K",
    "PneumaticChannels",
    "PneumaticConfig",
    "chamber_pressure_rate_pa_per_s",
    "iso6358_mass_flow_kg_per_s",
    "measure_pressure_pa",
]

FloatArray = NDArray[np.float64]

ATMOSPHERE_PA: float = 101_325.0
AIR_GAS_CONSTANT_J_PER_KG_K: float = 287.05
#: ISO 6358 standard reference atmosphere (ANR): 20 degC, 100 kPa, 65 % RH.
ISO6358_REFERENCE_DENSITY_KG_PER_M3: float = 1.185
ISO6358_REFERENCE_TEMPERATURE_K: float = 293.15


def iso6358_mass_flow_kg_per_s(
    p_from_abs_pa: ArrayLike,
    p_to_abs_pa: ArrayLike,
    conductance_m3_per_s_pa: ArrayLike,
    critical_ratio: float,
    temperature_k: float = ISO6358_REFERENCE_TEMPERATURE_K,
) -> FloatArray:
    """Mass flow (kg/s) through an orifice from ``p_from`` to ``p_to`` (ISO 6358-1).

    Vectorised; the flow is negative when ``p_to > p_from`` (it runs backwards).

    Args:
        p_from_abs_pa, p_to_abs_pa: absolute pressures on both sides (Pa), > 0.
        conductance_m3_per_s_pa: sonic conductance C (m^3/(s Pa)), >= 0.
        critical_ratio: critical pressure ratio b, 0 <= b < 1.
        temperature_k: upstream temperature (K).
    """
    p_from = np.asarray(p_from_abs_pa, dtype=float)
    p_to = np.asarray(p_to_abs_pa, dtype=float)
    upstream = np.maximum(p_from, p_to)
    excess = np.maximum(np.minimum(p_from, p_to) / upstream - critical_ratio, 0.0) / (1.0 - critical_ratio)
    factor = np.sqrt(np.maximum(1.0 - excess * excess, 0.0))
    scale = ISO6358_REFERENCE_DENSITY_KG_PER_M3 * math.sqrt(ISO6358_REFERENCE_TEMPERATURE_K / temperature_k)
    return np.sign(p_from - p_to) * (scale * upstream * factor) * conductance_m3_per_s_pa


def chamber_pressure_rate_pa_per_s(
    p_abs_pa: ArrayLike,
    volume_m3: ArrayLike,
    volume_rate_m3_per_s: ArrayLike,
    mass_flow_kg_per_s: ArrayLike,
    polytropic_index: float,
    temperature_k: float = ISO6358_REFERENCE_TEMPERATURE_K,
) -> FloatArray:
    """``dp/dt = n (R T m_dot - p dV/dt) / V`` (Pa/s) of a polytropic control volume."""
    inflow = (AIR_GAS_CONSTANT_J_PER_KG_K * temperature_k) * np.asarray(mass_flow_kg_per_s, dtype=float)
    work = np.asarray(p_abs_pa, dtype=float) * volume_rate_m3_per_s
    return polytropic_index * (inflow - work) / volume_m3


def measure_pressure_pa(
    pressure_pa: ArrayLike, noise_rms_pa: float, range_pa: float, rng: np.random.Generator
) -> FloatArray:
    """Transducer reading (gauge Pa): white noise, saturated to ``[0, range_pa]``."""
    pressure = np.asarray(pressure_pa, dtype=float)
    noisy = pressure + noise_rms_pa * rng.standard_normal(pressure.shape)
    return np.minimum(np.maximum(noisy, 0.0), range_pa)


@dataclass(frozen=True)
class PneumaticConfig:
    """One regulator + chamber per actuator (identical channels).

    Attributes:
        supply_pressure_pa: supply (gauge) behind every regulator.
        max_pressure_pa: highest accepted setpoint (gauge); the seed's 0.31 MPa by default.
        relief_pressure_pa: ideal relief valve (gauge), >= ``max_pressure_pa``.
        sonic_conductance_m3_per_s_pa: ISO 6358 C of the fully open valve.
        critical_pressure_ratio: ISO 6358 b.
        full_opening_error_pa: pressure error at which the regulator's spool is fully open.
        valve_time_constant_s: first-order spool lag.
        dead_volume_m3: tubing and fitting volume added to each chamber.
        polytropic_index: n of the chamber process (1 isothermal ... 1.4 adiabatic).
        temperature_k: air temperature.
        transducer_range_pa: full scale of the pressure transducer (WIKA A-10: 0.41 MPa).
        transducer_noise_rms_pa: transducer white noise.
    """

    supply_pressure_pa: float = 0.62e6
    max_pressure_pa: float = SEED_MAX_PRESSURE_PA
    relief_pressure_pa: float = SEED_MAX_PRESSURE_PA + 10e3
    sonic_conductance_m3_per_s_pa: float = 1.2e-9
    critical_pressure_ratio: float = 0.3
    full_opening_error_pa: float = 20e3
    valve_time_constant_s: float = 0.004
    dead_volume_m3: float = 10e-6
    polytropic_index: float = 1.2
    temperature_k: float = ISO6358_REFERENCE_TEMPERATURE_K
    transducer_range_pa: float = 0.41e6
    transducer_noise_rms_pa: float = 200.0

    def __post_init__(self) -> None:
        owner = "PneumaticConfig"
        require_positive(
            owner, supply_pressure_pa=self.supply_pressure_pa, max_pressure_pa=self.max_pressure_pa,
            sonic_conductance_m3_per_s_pa=self.sonic_conductance_m3_per_s_pa,
            full_opening_error_pa=self.full_opening_error_pa, valve_time_constant_s=self.valve_time_constant_s,
            dead_volume_m3=self.dead_volume_m3, temperature_k=self.temperature_k,
            transducer_range_pa=self.transducer_range_pa,
        )
        require_in_range(owner, "critical_pressure_ratio", self.critical_pressure_ratio, 0.0, 0.99)
        require_in_range(owner, "polytropic_index", self.polytropic_index, 1.0, 1.4)
        require_in_range(owner, "transducer_noise_rms_pa", self.transducer_noise_rms_pa, 0.0, 0.05e6)
        if not self.max_pressure_pa <= self.relief_pressure_pa < self.supply_pressure_pa:
            raise SimConfigError(
                f"PneumaticConfig needs max_pressure_pa ({self.max_pressure_pa:g}) <= relief_pressure_pa "
                f"({self.relief_pressure_pa:g}) < supply_pressure_pa ({self.supply_pressure_pa:g}) Pa: "
                "raise the supply or lower the limits"
            )


def _orifice_flow_kg_per_s(p_from_abs_pa: float, p_to_abs_pa: float, conductance_m3_per_s_pa: float,
                           critical_ratio: float, scale: float) -> float:
    """Scalar :func:`iso6358_mass_flow_kg_per_s` for the per-step path (same operations, same result).

    ``scale`` is ``rho0 sqrt(T0 / T)`` (kg/m^3), hoisted by the caller.
    """
    upstream = max(p_from_abs_pa, p_to_abs_pa)
    excess = max(min(p_from_abs_pa, p_to_abs_pa) / upstream - critical_ratio, 0.0) / (1.0 - critical_ratio)
    magnitude = scale * upstream * math.sqrt(max(1.0 - excess * excess, 0.0)) * conductance_m3_per_s_pa
    if p_from_abs_pa > p_to_abs_pa:
        return magnitude
    return -magnitude if p_from_abs_pa < p_to_abs_pa else 0.0


class PneumaticChannels:
    """State (chamber pressure, spool opening) of ``n`` regulator + chamber channels.

    The state is kept as Python floats and stepped with scalar math: with 2-4 channels, numpy's
    per-call overhead would dominate the step (the vectorised :func:`iso6358_mass_flow_kg_per_s`
    and :func:`chamber_pressure_rate_pa_per_s` are the reference the scalar path is tested against).

    Args:
        config: the pneumatic parameters.
        n_channels: number of actuators.
    """

    def __init__(self, config: PneumaticConfig, n_channels: int) -> None:
        self.config = config
        self.n_channels = n_channels
        self._pressure_pa = [0.0] * n_channels
        self._opening = [0.0] * n_channels
        self._supply_abs_pa = config.supply_pressure_pa + ATMOSPHERE_PA
        self._ceiling_pa = min(config.relief_pressure_pa, config.supply_pressure_pa)
        self._flow_scale = ISO6358_REFERENCE_DENSITY_KG_PER_M3 * math.sqrt(
            ISO6358_REFERENCE_TEMPERATURE_K / config.temperature_k)
        self._gas_rt = AIR_GAS_CONSTANT_J_PER_KG_K * config.temperature_k

    @property
    def pressure_pa(self) -> FloatArray:
        """Chamber gauge pressures (Pa), a copy, ``(n,)``."""
        return np.array(self._pressure_pa)

    @property
    def opening(self) -> FloatArray:
        """Spool openings in [-1, 1] (negative: exhausting), a copy, ``(n,)``."""
        return np.array(self._opening)

    def reset(self) -> None:
        """Vent every chamber and close every valve."""
        self._pressure_pa = [0.0] * self.n_channels
        self._opening = [0.0] * self.n_channels

    def clip_command(self, command_pa: Sequence[float]) -> list[float]:
        """Setpoints limited to ``[0, max_pressure_pa]``; non-finite entries vent (0 Pa)."""
        high = self.config.max_pressure_pa
        return [min(max(c, 0.0), high) if math.isfinite(c) else 0.0 for c in command_pa]

    def step(self, setpoint_pa: Sequence[float], volume_m3: Sequence[float],
             volume_rate_m3_per_s: Sequence[float], dt_s: float) -> list[float]:
        """Advance ``dt_s`` (explicit Euler) toward the clipped setpoints; return the pressures (Pa).

        Per channel: spool lag toward the demanded opening, ISO 6358 flow from the supply (or to the
        atmosphere), polytropic chamber (module docstring), relief and vacuum limits.
        """
        cfg = self.config
        lag = min(dt_s / cfg.valve_time_constant_s, 1.0)
        pressures, openings = self._pressure_pa, self._opening
        for i in range(self.n_channels):
            p = pressures[i]
            demand = max(min((setpoint_pa[i] - p) / cfg.full_opening_error_pa, 1.0), -1.0)
            opening = openings[i] + (demand - openings[i]) * lag
            chamber_abs = p + ATMOSPHERE_PA
            source = self._supply_abs_pa if opening > 0.0 else ATMOSPHERE_PA
            flow = _orifice_flow_kg_per_s(source, chamber_abs, cfg.sonic_conductance_m3_per_s_pa * abs(opening),
                                          cfg.critical_pressure_ratio, self._flow_scale)
            rate = cfg.polytropic_index * (self._gas_rt * flow - chamber_abs * volume_rate_m3_per_s[i]) / (
                volume_m3[i] + cfg.dead_volume_m3)
            pressures[i] = max(min(p + rate * dt_s, self._ceiling_pa), -0.5 * ATMOSPHERE_PA)
            openings[i] = opening
        return list(pressures)

    def measure(self, rng: np.random.Generator) -> FloatArray:
        """Transducer readings of the current chamber pressures (gauge Pa)."""
        cfg = self.config
        return measure_pressure_pa(self._pressure_pa, cfg.transducer_noise_rms_pa, cfg.transducer_range_pa, rng)
