"""Streaming filters of the estimators: the seed's Butterworth low-pass and a Kalman filter.

- :class:`StreamingButterworth`: the revolute joint filtered its inductances with a 3rd-order
  10 Hz low-pass Butterworth filter (Ch V §5.2.4). Second-order sections (``scipy.signal``) with
  per-channel state, so feeding samples one at a time gives exactly ``sosfilt`` of the batch.
- :class:`AngleRateKalman`: constant-velocity Kalman filter of a joint angle and its rate, using
  filterpy's pure ``predict``/``update``. The seed differentiates with windowed estimators
  (:mod:`softinduct_ros.control.derivatives`); this is the optional alternative.

Kalman tuning (documented defaults, see :class:`KalmanTuning`): the measurement noise is the
angle estimate's error, dominated by calibration residuals rather than the 0.24 nH sensor noise
(§5.2.4; 0.24 nH x 13.47 mm/uH / 25.4 mm = 0.007 deg): the seed's length residual of 0.48 mm
(§4.3) over the 25.4 mm pulley is ~1.1 deg, of which the noise-like part is taken as 0.5 deg
(8.7e-3 rad). The process noise is white joint acceleration of spectral density
``q = 10 (rad/s^2)^2 / Hz``, tuned on 30 deg sinusoids at 0.5-1 Hz (the seed's joints settle a
30 deg step in ~1 s, Fig 5.7) measured at 250 Hz with 0.5 deg noise: rate RMSE 0.23-0.33 rad/s
against 0.15-0.47 rad/s for q = 1 and 0.40-0.42 rad/s for q = 50, and half the error of the
seed's 5-point moving-average derivative (test_estimation_filters.py).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from filterpy.kalman import predict, update
from numpy.typing import ArrayLike, NDArray
from scipy import signal

from softinduct_ros.estimation.errors import EstimationConfigError

__all__ = [
    "AngleRateKalman",
    "KalmanState",
    "KalmanTuning",
    "StreamingButterworth",
    "butterworth_sos",
    "constant_velocity_model",
]

FloatArray = NDArray[np.float64]


def butterworth_sos(order: int, cutoff_hz: float, sample_rate_hz: float) -> FloatArray:
    """Second-order sections of a digital low-pass Butterworth filter (seed: 3rd order, 10 Hz).

    Raises:
        EstimationConfigError: order < 1, or the cutoff not strictly inside (0, Nyquist).
    """
    if order < 1:
        raise EstimationConfigError(f"Butterworth order must be >= 1, got {order}")
    if not (0.0 < cutoff_hz < sample_rate_hz / 2.0):
        raise EstimationConfigError(
            f"Butterworth cutoff {cutoff_hz} Hz must lie in (0, {sample_rate_hz / 2.0}) Hz, the "
            f"Nyquist band of the {sample_rate_hz} Hz sample rate; lower the cutoff")
    return signal.butter(order, cutoff_hz, btype="low", output="sos", fs=sample_rate_hz)


class StreamingButterworth:
    """Causal sample-by-sample SOS low-pass over ``channels`` parallel signals.

    Args:
        sos: second-order sections (:func:`butterworth_sos`), shape (n_sections, 6).
        channels: number of parallel signals.
        settle_on_first: start each channel in steady state at its first finite sample (no
            start-up transient) instead of from rest (then output equals ``sosfilt`` exactly).

    A non-finite sample of a channel leaves its state untouched and gives NaN for that channel;
    the next finite sample continues from the held state.

    Each sample runs scipy's transposed direct form II recursion (``_sosfilt``) on Python floats,
    in its operation order, so the output is bitwise ``sosfilt`` with the held state: numpy and
    scipy's per-call overhead on a few channels cost ~90 us per scan.
    """

    def __init__(self, sos: ArrayLike, channels: int, *, settle_on_first: bool = True) -> None:
        sections = np.asarray(sos, dtype=float)
        if channels < 1:
            raise EstimationConfigError(f"StreamingButterworth needs >= 1 channel, got {channels}")
        self._settle = settle_on_first
        self._sections = [tuple(float(c) for c in (row[0], row[1], row[2], row[4], row[5])) for row in sections]
        self._zi_unit = [(float(z0), float(z1)) for z0, z1 in signal.sosfilt_zi(sections)]
        self._state = [[[0.0, 0.0] for _ in self._sections] for _ in range(channels)]
        self._started = [False] * channels

    @property
    def channels(self) -> int:
        """Number of parallel signals."""
        return len(self._started)

    def update(self, sample: ArrayLike) -> FloatArray:
        """Filter one sample per channel, shape (channels,); returns the filtered values."""
        x = np.asarray(sample, dtype=float).reshape(self.channels)
        return np.array(self.filter_values(x.tolist()))

    def filter_values(self, sample: Sequence[float]) -> list[float]:
        """:meth:`update` on Python floats, one per channel (the per-scan path of the estimator)."""
        return [self._filter(k, float(v)) for k, v in enumerate(sample)]

    def _filter(self, channel: int, x: float) -> float:
        if not math.isfinite(x):
            return math.nan
        state = self._state[channel]
        if not self._started[channel]:
            self._started[channel] = True
            if self._settle:
                for z, (u0, u1) in zip(state, self._zi_unit):
                    z[0], z[1] = u0 * x, u1 * x
        for z, (b0, b1, b2, a1, a2) in zip(state, self._sections):
            y = b0 * x + z[0]
            z[0] = b1 * x - a1 * y + z[1]
            z[1] = b2 * x - a2 * y
            x = y
        return x

    def reset(self) -> None:
        """Forget the state (the next sample restarts the filter)."""
        for state in self._state:
            for z in state:
                z[0] = z[1] = 0.0
        self._started = [False] * len(self._started)


@dataclass(frozen=True)
class KalmanTuning:
    """Noise of the constant-velocity angle/rate model (defaults: module docstring).

    Attributes:
        measurement_std_rad: standard deviation of the angle measurement (rad).
        acceleration_psd: spectral density of the white acceleration ((rad/s^2)^2/Hz).
        initial_rate_std_rad_per_s: initial rate uncertainty (rad/s).
        max_dt_s: a gap longer than this restarts the filter at the next measurement (s).
    """

    measurement_std_rad: float = math.radians(0.5)
    acceleration_psd: float = 10.0
    initial_rate_std_rad_per_s: float = 1.0
    max_dt_s: float = 0.5

    def __post_init__(self) -> None:
        for name in ("measurement_std_rad", "acceleration_psd", "initial_rate_std_rad_per_s", "max_dt_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise EstimationConfigError(f"KalmanTuning.{name} must be finite and > 0, got {value}")


def constant_velocity_model(dt_s: float, acceleration_psd: float) -> tuple[FloatArray, FloatArray]:
    """Transition ``F`` and process noise ``Q`` of the discretised white-acceleration model."""
    f = np.array([[1.0, dt_s], [0.0, 1.0]])
    q = acceleration_psd * np.array([[dt_s**3 / 3.0, dt_s**2 / 2.0], [dt_s**2 / 2.0, dt_s]])
    return f, q


class KalmanState(NamedTuple):
    """Angle (rad), rate (rad/s), their covariance (2, 2) and the time of the state (s)."""

    angle_rad: float
    rate_rad_per_s: float
    covariance: FloatArray
    time_s: float


class AngleRateKalman:
    """Kalman filter of a joint angle and its rate from angle measurements at varying intervals."""

    _H = np.array([[1.0, 0.0]])

    def __init__(self, tuning: KalmanTuning = KalmanTuning()) -> None:
        self._tuning = tuning
        self._state: KalmanState | None = None

    @property
    def state(self) -> KalmanState | None:
        """The latest state, or None before the first measurement."""
        return self._state

    def _start(self, time_s: float, angle_rad: float) -> KalmanState:
        covariance = np.diag([self._tuning.measurement_std_rad**2,
                              self._tuning.initial_rate_std_rad_per_s**2])
        return KalmanState(angle_rad, 0.0, covariance, time_s)

    def update(self, time_s: float, angle_rad: float) -> KalmanState:
        """Predict to ``time_s`` and correct with the measurement (a NaN one only predicts).

        A measurement older than the state, or after a gap above ``max_dt_s``, restarts the filter.
        """
        previous = self._state
        if previous is None or not (0.0 <= time_s - previous.time_s <= self._tuning.max_dt_s):
            if not math.isfinite(angle_rad):
                self._state = None
                return KalmanState(math.nan, math.nan, np.full((2, 2), np.nan), time_s)
            self._state = self._start(time_s, angle_rad)
            return self._state
        f, q = constant_velocity_model(time_s - previous.time_s, self._tuning.acceleration_psd)
        x, p = predict(np.array([previous.angle_rad, previous.rate_rad_per_s]), previous.covariance, f, q)
        if math.isfinite(angle_rad):
            x, p = update(x, p, np.array([angle_rad]), self._tuning.measurement_std_rad**2, self._H)
        self._state = KalmanState(float(x[0]), float(x[1]), p, time_s)
        return self._state

    def reset(self) -> None:
        """Forget the state."""
        self._state = None
