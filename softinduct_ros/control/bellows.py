"""Orientation controller of the bellows continuum joint (Ch VI §6.4.3).

Four bellows at 90° spacing share a base pressure; ``ΔP2`` drives the rotation component
``u`` and ``ΔP3`` drives ``v``, each with a positive sign (Eq 6.14):

    [P1, P2, P3, P4] = P_base + [-ΔP3, ΔP2, ΔP3, -ΔP2]

so a positive ``u`` error raises ``P2`` and lowers ``P4``; a positive ``v`` error raises ``P3``
and lowers ``P1``. The rate law (Eqs 6.15-6.16) is
``dΔP2/dt = a_p (k_p e_u + k_d ė_u)``, ``dΔP3/dt = a_p (k_p e_v + k_d ė_v)`` with ``ė`` the
least-squares slope over the last 10 errors, integrated with ``|ΔP| <= min(P_max - P_base,
P_base)`` so all four pressures stay in ``[0, P_max]``.

Seed values (SI here): ``a_p = 0.084 MPa/rad = 8.4e4 Pa/rad``; ``k_p = 2 s⁻¹``; ``k_d = 0``
(0 kg) or ``0.1`` (9 kg); ``P_base = 0.2 MPa``; ``P_max = 0.41 MPa``; 15 ms loop. The neutral
command (``InvalidInputPolicy.NEUTRAL``) is ``P_base`` on all four bellows (straight joint).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.control.checks import (
    require_int_at_least,
    require_non_negative,
    require_ordered,
    require_positive,
)
from softinduct_ros.control.loop import InvalidInputPolicy, require_hold_limit
from softinduct_ros.control.rate import RateCommand, RateController, RateGains

__all__ = [
    "BELLOWS_0KG",
    "BELLOWS_9KG",
    "BellowsConfig",
    "BellowsRateController",
    "bellows_pressures_pa",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class BellowsConfig:
    """Bellows orientation controller parameters (seed defaults, SI units).

    Attributes:
        pressure_per_angle_pa_per_rad: ``a_p``, Pa/rad (0.084 MPa/rad).
        kp_per_s: ``k_p``, 1/s (2 s⁻¹).
        kd: ``k_d``, dimensionless (0 for 0 kg, 0.1 for 9 kg).
        derivative_window: Samples in the ``ė`` regression (10).
        base_pressure_pa: ``P_base``, Pa (0.2 MPa).
        max_pressure_pa: Pressure clip, Pa (0.41 MPa).
        invalid_input: Fallback on invalid inputs.
        hold_limit_s: Longest ``HOLD`` of invalid inputs in a row, then the neutral command, s.
    """

    pressure_per_angle_pa_per_rad: float = 0.084e6
    kp_per_s: float = 2.0
    kd: float = 0.0
    derivative_window: int = 10
    base_pressure_pa: float = 0.2e6
    max_pressure_pa: float = 0.41e6
    invalid_input: InvalidInputPolicy = InvalidInputPolicy.HOLD
    hold_limit_s: float = math.inf

    def __post_init__(self) -> None:
        require_hold_limit("BellowsConfig", self.hold_limit_s)
        require_positive(
            "BellowsConfig", "pressure_per_angle_pa_per_rad", self.pressure_per_angle_pa_per_rad
        )
        require_non_negative("BellowsConfig", "kp_per_s", self.kp_per_s)
        require_non_negative("BellowsConfig", "kd", self.kd)
        require_positive("BellowsConfig", "base_pressure_pa", self.base_pressure_pa)
        require_positive("BellowsConfig", "max_pressure_pa", self.max_pressure_pa)
        require_ordered(
            "BellowsConfig", "base_pressure_pa", self.base_pressure_pa,
            "max_pressure_pa", self.max_pressure_pa,
        )  # fmt: skip
        require_int_at_least("BellowsConfig", "derivative_window", self.derivative_window, 2)

    @property
    def delta_limit_pa(self) -> float:
        """Largest ``|ΔP|`` keeping all four pressures in ``[0, P_max]``, Pa."""
        return min(self.max_pressure_pa - self.base_pressure_pa, self.base_pressure_pa)


#: 0 kg load case (k_d = 0).
BELLOWS_0KG = BellowsConfig(kd=0.0)
#: 9 kg load case (k_d = 0.1).
BELLOWS_9KG = BellowsConfig(kd=0.1)


def bellows_pressures_pa(config: BellowsConfig, delta_pressure_pa: ArrayLike) -> FloatArray:
    """``[P1, P2, P3, P4]`` from ``(ΔP2, ΔP3)`` (Eq 6.14), clipped to ``[0, P_max]``, Pa."""
    dp2, dp3 = np.asarray(delta_pressure_pa, dtype=float)
    pressures = config.base_pressure_pa + np.array([-dp3, dp2, dp3, -dp2])
    return np.clip(pressures, 0.0, config.max_pressure_pa)


class BellowsRateController(RateController):
    """Rate feedback of the rotation components ``(u, v)`` (Eqs 6.14-6.16).

    Args:
        config: Parameters (seed defaults; :data:`BELLOWS_0KG` / :data:`BELLOWS_9KG`).
    """

    def __init__(self, config: BellowsConfig = BELLOWS_0KG) -> None:
        self._config = config
        gains = RateGains(
            config.pressure_per_angle_pa_per_rad, config.kp_per_s, config.kd, config.delta_limit_pa
        )
        super().__init__(2, 4, gains, config.derivative_window, config.invalid_input,
                         config.hold_limit_s)

    @property
    def config(self) -> BellowsConfig:
        """The parameters."""
        return self._config

    def _pressures(self, delta_pa: FloatArray) -> FloatArray:
        return bellows_pressures_pa(self._config, delta_pa)

    def _pressure_values(self, delta_pa: list[float]) -> list[float]:
        base, top, (dp2, dp3) = self._config.base_pressure_pa, self._config.max_pressure_pa, delta_pa
        return [min(max(base + d, 0.0), top) for d in (-dp3, dp2, dp3, -dp2)]  # Eq 6.14, clipped

    def update(
        self, reference_uv_rad: ArrayLike, estimate_uv_rad: ArrayLike, dt_s: float,
        valid: bool | Sequence[bool] = True,
    ) -> RateCommand:  # fmt: skip
        """One cycle: reference and estimated ``(u, v)``, rad; ``dt_s`` in s (15 ms in the seed)."""
        return self._update(reference_uv_rad, estimate_uv_rad, dt_s, valid)
