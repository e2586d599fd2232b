"""Shared core of the integrating differential-pressure controllers (continuum, bellows).

Both seed controllers command the *rate* of a pressure difference and integrate it:

    dΔP/dt = g (k_p e + k_d e_dot),   ΔP <- clip(ΔP + dΔP/dt · dt, -ΔP_max, ΔP_max)

(continuum: ``g = 1/a_cp``, ``k_p = k_c``, ``k_d = 0``, Eqs 5.15-5.16; bellows: ``g = a_p``,
Eq 6.16). ``e_dot`` is the least-squares slope over the last ``derivative_window`` errors
(Ch VI §6.4.3). ``ΔP_max`` is the largest difference the pressure mapping can realise, so the
integrator cannot wind beyond what the clipped pressures express (the seed does not say how it
bounded ΔP; without a bound it would wind up against the pressure clip).
"""

from __future__ import annotations

import abc
import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.control.derivatives import DerivativeMethod, WindowedDerivative
from softinduct_ros.control.errors import ControlError
from softinduct_ros.control.loop import (
    ControllerStatus,
    DtKind,
    HoldTimer,
    InvalidInputPolicy,
    all_finite,
    classify_dt,
    fallback_command,
)

__all__ = ["RateCommand", "RateController", "RateGains", "delta_pressure_step"]

FloatArray = NDArray[np.float64]


class RateGains(NamedTuple):
    """``dΔP/dt = pressure_per_rad · (kp_per_s · e + kd · e_dot)`` and the ΔP bound."""

    pressure_per_rad: float  #: g, Pa/rad
    kp_per_s: float  #: k_p, 1/s
    kd: float  #: k_d, dimensionless
    delta_limit_pa: float  #: ΔP_max, Pa


class RateCommand(NamedTuple):
    """Output of a differential-pressure controller.

    Attributes:
        pressure_pa: Actuator pressure set-points, Pa (2 continuum, 4 bellows).
        delta_pressure_pa: Commanded differences (``ΔP``, or ``(ΔP2, ΔP3)``), Pa.
        error_rad: Errors (``e``, or ``(e_u, e_v)``), rad (NaN for feed-forward).
        status: What the controller did.
    """

    pressure_pa: FloatArray
    delta_pressure_pa: FloatArray
    error_rad: FloatArray
    status: ControllerStatus


def delta_pressure_step(
    delta_pa: ArrayLike,
    error_rad: ArrayLike,
    error_rate_rad_s: ArrayLike,
    dt_s: float,
    gains: RateGains,
) -> FloatArray:
    """Integrate the commanded difference one step (pure; Eqs 5.15-5.16, 6.16)."""
    rate = gains.pressure_per_rad * (
        gains.kp_per_s * np.asarray(error_rad, dtype=float)
        + gains.kd * np.asarray(error_rate_rad_s)
    )
    limit = gains.delta_limit_pa
    return np.clip(np.asarray(delta_pa, dtype=float) + rate * dt_s, -limit, limit)


class RateController(abc.ABC):
    """Stateful loop around :func:`delta_pressure_step`: dt rules, validity, fallback.

    Args:
        n_components: Number of controlled angles (1 continuum, 2 bellows).
        n_actuators: Number of pressures (2 continuum, 4 bellows); 0 Pa each before the first
            valid cycle (what ``HOLD`` repeats until then).
        gains: Rate law and bound.
        derivative_window: Samples in the ``e_dot`` regression (>= 2).
        invalid_input: Fallback on invalid inputs.
        hold_limit_s: Longest ``HOLD`` of invalid inputs in a row before the neutral command, s.
    """

    def __init__(
        self,
        n_components: int,
        n_actuators: int,
        gains: RateGains,
        derivative_window: int,
        invalid_input: InvalidInputPolicy,
        hold_limit_s: float = math.inf,
    ) -> None:
        self._gains = gains
        self._invalid_input = invalid_input
        self._hold_limit_s = hold_limit_s
        self._held = HoldTimer()
        self._derivative = WindowedDerivative(derivative_window, DerivativeMethod.REGRESSION)
        self._time_s = 0.0
        self._delta = np.zeros(n_components)
        self._last = RateCommand(
            np.zeros(n_actuators), self._delta.copy(), np.zeros(n_components), ControllerStatus.OK
        )

    @abc.abstractmethod
    def _pressures(self, delta_pa: FloatArray) -> FloatArray:
        """Actuator pressures for the commanded differences, clipped to the limits, Pa."""

    @property
    def delta_pressure_pa(self) -> FloatArray:
        """Current integrator state ``ΔP``, Pa."""
        return self._delta.copy()

    def reset(self, delta_pressure_pa: ArrayLike | None = None) -> None:
        """Restart the integrator at ``delta_pressure_pa`` (default 0) and clear ``e_dot``."""
        start = (
            np.zeros_like(self._delta)
            if delta_pressure_pa is None
            else np.asarray(delta_pressure_pa, float)
        )
        if start.shape != self._delta.shape or not all_finite(start):
            raise ControlError(
                f"reset: delta_pressure_pa must be {self._delta.shape} finite values, got {start!r}"
            )
        limit = self._gains.delta_limit_pa
        self._delta = np.clip(start, -limit, limit)
        self._derivative.reset()

    def _fallback(self, dt_s: float) -> RateCommand:
        neutral = self._pressures(np.zeros_like(self._delta))
        pressure, status = fallback_command(self._invalid_input, self._last.pressure_pa, neutral,
                                            self._held.invalid(dt_s), self._hold_limit_s)
        self._derivative.reset()
        self._last = self._last._replace(pressure_pa=pressure, status=status)
        return self._last

    def _update(
        self,
        reference_rad: ArrayLike,
        estimate_rad: ArrayLike,
        dt_s: float,
        valid: bool | Sequence[bool],
    ) -> RateCommand:
        kind = classify_dt(dt_s)
        n = self._delta.size
        reference, estimate = _floats(reference_rad, n), _floats(estimate_rad, n)
        if reference is None or estimate is None:
            raise ControlError(
                f"reference {np.shape(reference_rad)} and estimate {np.shape(estimate_rad)} must have shape "
                f"{self._delta.shape}"
            )
        if kind is DtKind.ZERO:
            return self._last._replace(status=ControllerStatus.ZERO_DT)
        all_valid = valid if isinstance(valid, bool) else bool(np.all(valid))
        if kind is DtKind.NONFINITE or not all(math.isfinite(v) for v in (*reference, *estimate)) or not all_valid:
            return self._fallback(dt_s)
        self._held.valid()
        self._time_s += dt_s
        error = [r - e for r, e in zip(reference, estimate)]
        rate = self._derivative.update_values(self._time_s, error)
        # delta_pressure_step on floats, in its operation order
        g, kp, kd, limit = self._gains
        delta = [min(max(d + g * (kp * e + kd * de) * dt_s, -limit), limit)
                 for d, e, de in zip(self._delta.tolist(), error, rate)]
        self._delta = np.array(delta)
        self._last = RateCommand(np.array(self._pressure_values(delta)), np.array(delta), np.array(error),
                                 ControllerStatus.OK)
        return self._last

    def _pressure_values(self, delta_pa: list[float]) -> list[float]:
        """:meth:`_pressures` on floats (subclasses override it with a numpy-free version)."""
        return self._pressures(np.array(delta_pa)).tolist()


def _floats(values: ArrayLike, n: int) -> list[float] | None:
    """``n`` Python floats from a sequence or array of shape (n,) (None for any other shape)."""
    if isinstance(values, (list, tuple)) and len(values) == n and all(isinstance(v, (int, float)) for v in values):
        return [float(v) for v in values]
    array = np.asarray(values, dtype=float)
    return array.tolist() if array.shape == (n,) else None
