"""Controllers of the planar McKibben continuum manipulator (Ch V §5.3).

The control variable is the pressure difference ``ΔP`` about a base pressure (Eq 5.12):
``P1 = P_base + max(ΔP, 0)``, ``P2 = P_base + max(-ΔP, 0)``, both clipped to
``[0, P_max]`` (0.20 MPa). A positive ``ΔP`` bends towards positive angles (Eq 5.13,
``α = a_cp ΔP + b_cp`` with ``a_cp > 0``), so a positive error raises ``P1``.

- :class:`ContinuumRateController`: Smart Braid feedback, ``e = α_des - α_est`` (Eq 5.14),
  ``α̇_des = k_c e`` (Eq 5.15), ``dΔP/dt = α̇_des / a_cp`` (Eq 5.16), integrated numerically,
  with ``|ΔP| <= P_max - P_base``.
- :class:`ContinuumFeedforwardController`: open loop, the inverse of Eq 5.13,
  ``ΔP = (α_des - b_cp) / a_cp``.

Seed values (SI here): ``k_c = 5 s⁻¹``; ``a_cp = 597 deg/MPa = 1.0420e-5 rad/Pa``;
``b_cp = 3.45° = 0.0602 rad`` (Table 5.4); ``P_base = 0.05 MPa = 5e4 Pa``; ``P_max = 0.20 MPa``.
The neutral command (``InvalidInputPolicy.NEUTRAL``) is ``P_base`` on both actuators.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from softinduct_ros.control.checks import (
    require_finite,
    require_non_negative,
    require_ordered,
    require_positive,
)
from softinduct_ros.control.loop import (
    ControllerStatus,
    HoldTimer,
    InvalidInputPolicy,
    fallback_command,
    require_hold_limit,
)
from softinduct_ros.control.rate import RateCommand, RateController, RateGains

__all__ = [
    "ContinuumConfig",
    "ContinuumFeedforwardController",
    "ContinuumRateController",
    "continuum_pressures_pa",
    "feedforward_delta_pressure_pa",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ContinuumConfig:
    """Continuum manipulator controller parameters (seed defaults, SI units).

    Attributes:
        rate_gain_per_s: ``k_c``, 1/s (5 s⁻¹, §5.3.4).
        angle_per_pressure_rad_per_pa: ``a_cp``, rad/Pa (597 deg/MPa, Table 5.4).
        angle_offset_rad: ``b_cp``, rad (3.45°, Table 5.4; feed-forward only).
        base_pressure_pa: ``P_base``, Pa (0.05 MPa, §5.3.2).
        max_pressure_pa: Pressure clip, Pa (0.20 MPa, §5.3.4).
        invalid_input: Fallback on invalid inputs.
        hold_limit_s: Longest ``HOLD`` of invalid inputs in a row, then the neutral command, s.
    """

    rate_gain_per_s: float = 5.0
    angle_per_pressure_rad_per_pa: float = math.radians(597.0) / 1.0e6
    angle_offset_rad: float = math.radians(3.45)
    base_pressure_pa: float = 0.05e6
    max_pressure_pa: float = 0.20e6
    invalid_input: InvalidInputPolicy = InvalidInputPolicy.HOLD
    hold_limit_s: float = math.inf

    def __post_init__(self) -> None:
        require_non_negative("ContinuumConfig", "rate_gain_per_s", self.rate_gain_per_s)
        require_hold_limit("ContinuumConfig", self.hold_limit_s)
        require_positive(
            "ContinuumConfig", "angle_per_pressure_rad_per_pa", self.angle_per_pressure_rad_per_pa
        )
        require_finite("ContinuumConfig", "angle_offset_rad", self.angle_offset_rad)
        require_non_negative("ContinuumConfig", "base_pressure_pa", self.base_pressure_pa)
        require_positive("ContinuumConfig", "max_pressure_pa", self.max_pressure_pa)
        require_ordered(
            "ContinuumConfig", "base_pressure_pa", self.base_pressure_pa,
            "max_pressure_pa", self.max_pressure_pa,
        )  # fmt: skip

    @property
    def delta_limit_pa(self) -> float:
        """Largest realisable ``|ΔP|``: ``P_max - P_base``, Pa."""
        return self.max_pressure_pa - self.base_pressure_pa


def continuum_pressures_pa(config: ContinuumConfig, delta_pressure_pa: float) -> FloatArray:
    """``(P1, P2)`` for a pressure difference, clipped to ``[0, P_max]`` (Eq 5.12), Pa."""
    delta = float(delta_pressure_pa)
    pressures = config.base_pressure_pa + np.array([max(delta, 0.0), max(-delta, 0.0)])
    return np.clip(pressures, 0.0, config.max_pressure_pa)


def feedforward_delta_pressure_pa(config: ContinuumConfig, reference_rad: float) -> float:
    """Open-loop ``ΔP = (α_des - b_cp) / a_cp`` (inverse of Eq 5.13), bounded to the limit, Pa."""
    delta = (reference_rad - config.angle_offset_rad) / config.angle_per_pressure_rad_per_pa
    return float(np.clip(delta, -config.delta_limit_pa, config.delta_limit_pa))


class ContinuumRateController(RateController):
    """Smart Braid rate feedback of the tip angle (Eqs 5.12, 5.14-5.16).

    Args:
        config: Parameters (seed defaults).
    """

    def __init__(self, config: ContinuumConfig = ContinuumConfig()) -> None:
        self._config = config
        gains = RateGains(
            1.0 / config.angle_per_pressure_rad_per_pa,
            config.rate_gain_per_s,
            0.0,
            config.delta_limit_pa,
        )
        super().__init__(1, 2, gains, 2, config.invalid_input, config.hold_limit_s)

    @property
    def config(self) -> ContinuumConfig:
        """The parameters."""
        return self._config

    def _pressures(self, delta_pa: FloatArray) -> FloatArray:
        return continuum_pressures_pa(self._config, float(delta_pa[0]))

    def _pressure_values(self, delta_pa: list[float]) -> list[float]:
        base, top, delta = self._config.base_pressure_pa, self._config.max_pressure_pa, delta_pa[0]
        return [min(max(base + max(delta, 0.0), 0.0), top), min(max(base + max(-delta, 0.0), 0.0), top)]

    def update(
        self,
        reference_rad: float,
        angle_rad: float,
        dt_s: float,
        valid: bool | Sequence[bool] = True,
    ) -> RateCommand:
        """One cycle: reference and estimated tip angle (Eq 5.11), rad; ``dt_s`` in s."""
        return self._update([reference_rad], [angle_rad], dt_s, valid)


class ContinuumFeedforwardController:
    """Open-loop pressure feed-forward (inverse of Eq 5.13), the seed's comparison controller.

    Args:
        config: Parameters (``rate_gain_per_s`` unused).
    """

    def __init__(self, config: ContinuumConfig = ContinuumConfig()) -> None:
        self._config = config
        self._last = RateCommand(
            np.zeros(2), np.zeros(1), np.full(1, math.nan), ControllerStatus.OK
        )
        self._hold = HoldTimer()

    @property
    def config(self) -> ContinuumConfig:
        """The parameters."""
        return self._config

    def update(self, reference_rad: float, dt_s: float = math.nan) -> RateCommand:
        """Pressures for a reference angle, rad; a non-finite reference applies the fallback.

        ``dt_s`` (s since the previous call) only times the fallback: a ``HOLD`` lasts at most
        ``hold_limit_s`` of such cycles (a non-finite ``dt_s`` counts nothing).
        """
        if not math.isfinite(reference_rad):
            neutral = continuum_pressures_pa(self._config, 0.0)
            pressure, status = fallback_command(
                self._config.invalid_input, self._last.pressure_pa, neutral,
                self._hold.invalid(dt_s), self._config.hold_limit_s,
            )
            self._last = self._last._replace(pressure_pa=pressure, status=status)
            return self._last
        self._hold.valid()
        delta = feedforward_delta_pressure_pa(self._config, reference_rad)
        self._last = RateCommand(
            continuum_pressures_pa(self._config, delta),
            np.array([delta]),
            np.full(1, math.nan),
            ControllerStatus.OK,
        )
        return self._last
