"""Joint estimation pipeline: input filter -> mode estimator -> fault detection -> rates.

One :class:`JointEstimator` per node, fed one scan at a time (pure, no rclpy):

1. optional 3rd-order 10 Hz Butterworth low-pass on the measured inputs (Ch V §5.2.4). The
   inputs are inductances (continuum Eq 5.11, bellows) or lengths (revolute, continuum Eq 5.10);
   lengths are an affine map of inductance (Eq 4.2), so filtering them equals filtering the
   inductance;
2. the mode's estimator (:mod:`revolute`, :mod:`continuum`, :mod:`bellows`);
3. redundant-sensor fault detection on the per-actuator estimates where two actuators estimate
   the same angle (revolute, continuum from lengths); flagged actuators leave the fused angle;
4. joint rates by the seed's windowed derivatives (5-point moving average, Ch V; 10-sample
   regression, Ch VI) or a Kalman filter (:mod:`filters`).
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.control.derivatives import DerivativeMethod, WindowedDerivative
from softinduct_ros.estimation.bellows import BellowsCalibration, estimate_bellows
from softinduct_ros.estimation.continuum import SEED_EQ_5_11, SpineGeometry, angle_from_inductances, angle_from_lengths
from softinduct_ros.estimation.errors import EstimationConfigError
from softinduct_ros.estimation.faults import FaultConfig, RedundancyMonitor
from softinduct_ros.estimation.filters import AngleRateKalman, KalmanTuning, StreamingButterworth, butterworth_sos
from softinduct_ros.estimation.fits import CalibrationModel
from softinduct_ros.estimation.revolute import RevoluteConfig, estimate_revolute

__all__ = ["JointEstimator", "JointEstimatorConfig", "JointMode", "JointOutput", "RateMethod"]

FloatArray = NDArray[np.float64]


class JointMode(enum.Enum):
    """Which joint is estimated."""

    REVOLUTE = "revolute"
    CONTINUUM = "continuum"
    CONTINUUM_INDUCTANCE = "continuum_inductance"
    BELLOWS = "bellows"


class RateMethod(enum.Enum):
    """How joint rates are estimated."""

    MOVING_AVERAGE = "moving_average"
    REGRESSION = "regression"
    KALMAN = "kalman"


@dataclass(frozen=True)
class JointEstimatorConfig:
    """Everything a :class:`JointEstimator` needs.

    Attributes:
        mode: joint type.
        input_names: actuator names (revolute, continuum) or channel names (continuum
            inductance, bellows) in the order the inputs are passed to :meth:`JointEstimator.step`.
        revolute, spine, continuum_model, bellows: mode parameters (only the mode's is used).
        butterworth: filter the inputs; order, cutoff and nominal input rate below.
        rate_method, rate_window: rate estimator and its window (samples).
        kalman: Kalman tuning (``rate_method`` KALMAN).
        faults: fault detection thresholds, or None to disable it.
    """

    mode: JointMode
    input_names: tuple[str, ...]
    revolute: RevoluteConfig = field(default_factory=RevoluteConfig)
    spine: SpineGeometry = field(default_factory=SpineGeometry)
    continuum_model: CalibrationModel = SEED_EQ_5_11
    bellows: BellowsCalibration | None = None
    butterworth: bool = False
    butterworth_order: int = 3
    butterworth_cutoff_hz: float = 10.0
    sample_rate_hz: float = 1000.0
    rate_method: RateMethod = RateMethod.MOVING_AVERAGE
    rate_window: int = 5
    kalman: KalmanTuning = field(default_factory=KalmanTuning)
    faults: FaultConfig | None = field(default_factory=FaultConfig)

    def __post_init__(self) -> None:
        expected = {JointMode.REVOLUTE: 2, JointMode.CONTINUUM: 2, JointMode.CONTINUUM_INDUCTANCE: 2}
        if self.mode in expected and len(self.input_names) != expected[self.mode]:
            raise EstimationConfigError(
                f"{self.mode.value} mode needs {expected[self.mode]} input names, got {self.input_names}")
        if self.mode is JointMode.BELLOWS and self.bellows is None:
            raise EstimationConfigError("bellows mode needs a bellows calibration; run 'softinduct calibrate'")
        if self.rate_window < 2:
            raise EstimationConfigError(f"rate_window must be >= 2 samples, got {self.rate_window}")

    @property
    def joint_count(self) -> int:
        """Number of joint components: 2 (tip u, v) for the bellows, else 1."""
        return 2 if self.mode is JointMode.BELLOWS else 1

    @property
    def redundant(self) -> bool:
        """True where two actuators estimate the same angle (fault detection applies)."""
        return self.mode in (JointMode.REVOLUTE, JointMode.CONTINUUM) and self.faults is not None


class JointOutput(NamedTuple):
    """One estimate, with the intermediate quantities of ``JointEstimate``."""

    position: FloatArray
    velocity: FloatArray
    valid: NDArray[np.bool_]
    actuator_position: FloatArray
    actuator_force_n: FloatArray
    connection_stretch_m: FloatArray
    actuator_healthy: NDArray[np.bool_]
    halves: tuple[float, float, float, float]
    lateral_offset_m: tuple[float, float]
    status_message: str


_NAN2 = (math.nan, math.nan)
_MAX_ANGLE_RAD = math.pi  # largest plausible joint or actuator angle (see JointEstimator._redundant)


class _Rates:
    """Rate estimator per joint component."""

    def __init__(self, config: JointEstimatorConfig) -> None:
        n = config.joint_count
        self._kalman = [AngleRateKalman(config.kalman) for _ in range(n)] \
            if config.rate_method is RateMethod.KALMAN else None
        method = DerivativeMethod.REGRESSION if config.rate_method is RateMethod.REGRESSION \
            else DerivativeMethod.MOVING_AVERAGE
        self._window = WindowedDerivative(config.rate_window, method)

    def update(self, time_s: float, position: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Return (position, rate); the Kalman filter also smooths the position."""
        if self._kalman is not None:
            states = [k.update(time_s, float(p)) for k, p in zip(self._kalman, position)]
            return np.array([s.angle_rad for s in states]), np.array([s.rate_rad_per_s for s in states])
        if not np.all(np.isfinite(position)):
            self._window.reset()
            return position, np.full(position.size, np.nan)
        return position, np.asarray(self._window.update(time_s, position), dtype=float).reshape(position.size)


class JointEstimator:
    """Stateful pipeline of the module docstring."""

    def __init__(self, config: JointEstimatorConfig) -> None:
        self.config = config
        n = len(config.input_names)
        self._filter = StreamingButterworth(
            butterworth_sos(config.butterworth_order, config.butterworth_cutoff_hz, config.sample_rate_hz), n) \
            if config.butterworth else None
        self._monitor = RedundancyMonitor(2, config.faults) if config.redundant and config.faults else None
        self._rates = _Rates(config)

    def step(self, time_s: float, inputs: ArrayLike, pressures_pa: ArrayLike = _NAN2) -> JointOutput:
        """Estimate from one scan.

        Args:
            time_s: the scan's stamp (s).
            inputs: lengths (m) or inductances (H) in ``config.input_names`` order, NaN where invalid.
            pressures_pa: revolute mode: measured pressures of both actuators (Pa).
        """
        x = np.asarray(inputs, dtype=float).reshape(len(self.config.input_names))
        if self._filter is not None:
            x = self._filter.update(x)
        mode = self.config.mode
        if mode is JointMode.BELLOWS:
            return self._finish(time_s, *self._bellows(x))
        if mode is JointMode.CONTINUUM_INDUCTANCE:
            estimate = angle_from_inductances(self.config.continuum_model, x)
            parts = self._parts(estimate.actuator_angle_rad, np.isfinite(x))
            return self._finish(time_s, np.array([estimate.angle_rad]), parts)
        return self._redundant(time_s, x, pressures_pa)

    @staticmethod
    def _parts(actuator_position: FloatArray, healthy: NDArray[np.bool_]) -> dict[str, object]:
        n = actuator_position.size
        return {"actuator_position": actuator_position, "actuator_force_n": np.full(n, np.nan),
                "connection_stretch_m": np.full(n, np.nan), "actuator_healthy": healthy}

    def _redundant(self, time_s: float, x: FloatArray, pressures_pa: ArrayLike) -> JointOutput:
        if self.config.mode is JointMode.REVOLUTE:
            estimate = estimate_revolute(self.config.revolute, x, pressures_pa)
            extra = {"actuator_force_n": estimate.force_n, "connection_stretch_m": estimate.stretch_m}
        else:
            estimate = angle_from_lengths(self.config.spine, x)
            extra = {}
        # No joint here turns beyond +-pi (the revolute stroke, 57 mm on r = 25.4 mm, is +-2.2 rad):
        # a larger angle comes from a faulty input (e.g. a "valid" 1e300 m length) -> invalid, not wrong.
        angles = np.where(np.abs(estimate.actuator_angle_rad) <= _MAX_ANGLE_RAD, estimate.actuator_angle_rad, np.nan)
        healthy = np.isfinite(angles)
        message = ""
        if self._monitor is not None:
            status = self._monitor.update(time_s, angles)
            if not np.all(status.healthy):
                names = [n for n, ok in zip(self.config.input_names, status.healthy) if not ok]
                message = f"redundant sensors disagree by {math.degrees(status.spread):.1f} deg: {names} flagged"
            healthy &= status.healthy
        fused = float(np.mean(angles[healthy])) if np.any(healthy) else math.nan
        parts = self._parts(angles, healthy) | extra
        return self._finish(time_s, np.array([fused]), parts, message=message)

    def _bellows(self, x: FloatArray) -> tuple[FloatArray, dict[str, object], tuple, tuple, str]:
        assert self.config.bellows is not None
        estimate = estimate_bellows(self.config.bellows, self.config.input_names, x)
        message = f"components outside calibration or missing: {list(estimate.invalid_components)}" \
            if estimate.invalid_components else ""
        parts = self._parts(np.full(x.size, np.nan), np.isfinite(x))
        halves = (estimate.u_a, estimate.v_a, estimate.u_b, estimate.v_b)
        offset = (estimate.lateral_offset_x_m, estimate.lateral_offset_y_m)
        return np.array([estimate.tip_u, estimate.tip_v]), parts, halves, offset, message

    def _finish(self, time_s: float, position: FloatArray, parts: dict[str, object],
                halves: tuple = (math.nan,) * 4, offset: tuple = _NAN2, message: str = "") -> JointOutput:
        position, velocity = self._rates.update(time_s, position)
        valid = np.isfinite(position)
        if not np.all(valid) and not message:
            message = "no valid estimate: inputs invalid or outside the calibrated range"
        return JointOutput(position=position, velocity=velocity, valid=valid, halves=halves,
                           lateral_offset_m=offset, status_message=message, **parts)  # type: ignore[arg-type]

    @staticmethod
    def input_vector(names: Sequence[str], values: Sequence[float], valid: Sequence[bool],
                     wanted: Sequence[str]) -> FloatArray:
        """Pick ``wanted`` from a message's parallel names/values/valid arrays (NaN if absent/invalid)."""
        table = {n: (v if ok else math.nan) for n, v, ok in zip(names, values, valid)}
        return np.array([table.get(n, math.nan) for n in wanted], dtype=float)
