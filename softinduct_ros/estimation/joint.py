"""Joint estimation pipeline: input filter -> mode estimator -> fault detection -> rates.

One :class:`JointEstimator` per node, fed one scan at a time (pure, no rclpy):

1. optional 3rd-order 10 Hz Butterworth low-pass on the measured inputs (Ch V §5.2.4). The
   inputs are inductances (continuum Eq 5.11, bellows) or lengths (revolute, continuum Eq 5.10);
   lengths are an affine map of inductance (Eq 4.2), so filtering them equals filtering the
   inductance;
2. the mode's estimator (:mod:`revolute`, :mod:`continuum`, :mod:`bellows`);
3. redundant-sensor fault detection on the per-actuator estimates where two actuators estimate
   the same angle (revolute, continuum from lengths); flagged actuators leave the fused angle.
   Revolute scans are judged only with both muscles pressurised (the pressure gate of
   :mod:`faults`: slack cables make the angles disagree without a faulty sensor);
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
from softinduct_ros.estimation.bellows import BellowsCalibration, BellowsEstimator
from softinduct_ros.estimation.continuum import SEED_EQ_5_11, SpineGeometry, angle_from_inductances
from softinduct_ros.estimation.errors import EstimationConfigError
from softinduct_ros.estimation.faults import FaultConfig, RedundancyMonitor, taut
from softinduct_ros.estimation.filters import AngleRateKalman, KalmanTuning, StreamingButterworth, butterworth_sos
from softinduct_ros.estimation.fits import CalibrationModel
from softinduct_ros.estimation.revolute import RevoluteConfig, ScalarRevolute

__all__ = ["InputPicker", "JointEstimator", "JointEstimatorConfig", "JointMode", "JointOutput", "RateMethod"]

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


def _floats(values: ArrayLike, n: int) -> list[float]:
    """``values`` as ``n`` Python floats (shape (n,); raises like ``reshape`` otherwise)."""
    if isinstance(values, (list, tuple)) and len(values) == n:
        return [float(v) for v in values]
    return np.asarray(values, dtype=float).reshape(n).tolist()


def _mean(values: list[float]) -> float:
    """``np.mean`` of up to 7 values (numpy sums fewer than 8 items sequentially); NaN if none."""
    if not values:
        return math.nan
    total = values[0]
    for value in values[1:]:
        total += value
    return total / len(values)


class _Rates:
    """Rate estimator per joint component."""

    def __init__(self, config: JointEstimatorConfig) -> None:
        n = config.joint_count
        self._kalman = [AngleRateKalman(config.kalman) for _ in range(n)] \
            if config.rate_method is RateMethod.KALMAN else None
        method = DerivativeMethod.REGRESSION if config.rate_method is RateMethod.REGRESSION \
            else DerivativeMethod.MOVING_AVERAGE
        self._window = WindowedDerivative(config.rate_window, method)

    def update(self, time_s: float, position: list[float]) -> tuple[list[float], list[float]]:
        """Return (position, rate); the Kalman filter also smooths the position."""
        if self._kalman is not None:
            states = [k.update(time_s, p) for k, p in zip(self._kalman, position)]
            return [s.angle_rad for s in states], [s.rate_rad_per_s for s in states]
        if not all(math.isfinite(p) for p in position):
            self._window.reset()
            return position, [math.nan] * len(position)
        return position, self._window.update_values(time_s, position)


class JointEstimator:
    """Stateful pipeline of the module docstring.

    A scan is processed on Python floats (numpy's per-call cost on two to four values was most
    of the step); the output is built as arrays once at the end.
    """

    def __init__(self, config: JointEstimatorConfig) -> None:
        self.config = config
        n = len(config.input_names)
        self._n = n
        self._filter = StreamingButterworth(
            butterworth_sos(config.butterworth_order, config.butterworth_cutoff_hz, config.sample_rate_hz), n) \
            if config.butterworth else None
        self._monitor = RedundancyMonitor(2, config.faults) if config.redundant and config.faults else None
        self._rates = _Rates(config)
        self._revolute = ScalarRevolute(config.revolute) if config.mode is JointMode.REVOLUTE else None
        self._bellows_estimator = BellowsEstimator(config.bellows, config.input_names) \
            if config.mode is JointMode.BELLOWS and config.bellows is not None else None
        self._nan_n = [math.nan] * n

    def step(self, time_s: float, inputs: ArrayLike, pressures_pa: ArrayLike = _NAN2) -> JointOutput:
        """Estimate from one scan.

        Args:
            time_s: the scan's stamp (s).
            inputs: lengths (m) or inductances (H) in ``config.input_names`` order, NaN where invalid.
            pressures_pa: revolute mode: measured pressures of both actuators (Pa).
        """
        x = _floats(inputs, self._n)
        if self._filter is not None:
            x = self._filter.filter_values(x)
        mode = self.config.mode
        if mode is JointMode.BELLOWS:
            return self._bellows(time_s, x)
        if mode is JointMode.CONTINUUM_INDUCTANCE:
            estimate = angle_from_inductances(self.config.continuum_model, x)
            return self._finish(time_s, [estimate.angle_rad], estimate.actuator_angle_rad.tolist(),
                                [math.isfinite(v) for v in x])
        return self._redundant(time_s, x, pressures_pa)

    def _actuator_angles(self, x: list[float], pressures_pa: ArrayLike) -> tuple[list[float], list[float] | None,
                                                                                 list[float] | None]:
        if self._revolute is not None:
            return self._revolute.actuators(x, _floats(pressures_pa, 2))
        spine = self.config.spine
        s, (d1, d2) = spine.spine_length_m, spine.diameters_m
        return [2.0 * (s - x[0]) / d1, 2.0 * (x[1] - s) / d2], None, None  # Eq 5.10 (angle_from_lengths)

    def _redundant(self, time_s: float, x: list[float], pressures_pa: ArrayLike) -> JointOutput:
        raw, forces, stretches = self._actuator_angles(x, pressures_pa)
        # No joint here turns beyond +-pi (the revolute stroke, 57 mm on r = 25.4 mm, is +-2.2 rad):
        # a larger angle comes from a faulty input (e.g. a "valid" 1e300 m length) -> invalid, not wrong.
        angles = [a if abs(a) <= _MAX_ANGLE_RAD else math.nan for a in raw]
        healthy = [math.isfinite(a) for a in angles]
        message = ""
        if self._monitor is not None:
            judge = self._revolute is None or taut(pressures_pa, self._monitor.config)
            ok, _, spread = self._monitor.judge(time_s, angles, judge)
            if not all(ok):
                names = [n for n, good in zip(self.config.input_names, ok) if not good]
                message = f"redundant sensors disagree by {math.degrees(spread):.1f} deg: {names} flagged"
            healthy = [h and good for h, good in zip(healthy, ok)]
        fused = _mean([a for a, h in zip(angles, healthy) if h])
        return self._finish(time_s, [fused], angles, healthy, forces, stretches, message=message)

    def _bellows(self, time_s: float, x: list[float]) -> JointOutput:
        assert self._bellows_estimator is not None
        estimate = self._bellows_estimator.estimate(x)
        message = f"components outside calibration or missing: {list(estimate.invalid_components)}" \
            if estimate.invalid_components else ""
        halves = (estimate.u_a, estimate.v_a, estimate.u_b, estimate.v_b)
        offset = (estimate.lateral_offset_x_m, estimate.lateral_offset_y_m)
        return self._finish(time_s, [estimate.tip_u, estimate.tip_v], self._nan_n, [math.isfinite(v) for v in x],
                            halves=halves, offset=offset, message=message)

    def _finish(self, time_s: float, position: list[float], actuator_position: list[float], healthy: list[bool],
                forces: list[float] | None = None, stretches: list[float] | None = None,
                halves: tuple = (math.nan,) * 4, offset: tuple = _NAN2, message: str = "") -> JointOutput:
        position, velocity = self._rates.update(time_s, position)
        valid = [math.isfinite(p) for p in position]
        if not all(valid) and not message:
            message = "no valid estimate: inputs invalid or outside the calibrated range"
        nan = self._nan_n if len(actuator_position) == self._n else [math.nan] * len(actuator_position)
        return JointOutput(np.array(position), np.array(velocity), np.array(valid, dtype=bool),
                           np.array(actuator_position), np.array(nan if forces is None else forces),
                           np.array(nan if stretches is None else stretches), np.array(healthy, dtype=bool),
                           halves, offset, message)

    @staticmethod
    def input_vector(names: Sequence[str], values: Sequence[float], valid: Sequence[bool],
                     wanted: Sequence[str]) -> FloatArray:
        """Pick ``wanted`` from a message's parallel names/values/valid arrays (NaN if absent/invalid)."""
        table = {n: (v if ok else math.nan) for n, v, ok in zip(names, values, valid)}
        return np.array([table.get(n, math.nan) for n in wanted], dtype=float)


class InputPicker:
    """:meth:`JointEstimator.input_vector` with the name lookup cached per incoming names tuple.

    A stream's messages carry the same names in the same order, so the positions of ``wanted``
    are found once per distinct names tuple instead of building a table per message.

    Args:
        wanted: the names to pick, in order (``config.input_names``).
    """

    def __init__(self, wanted: Sequence[str]) -> None:
        self._wanted = tuple(wanted)
        self._key: tuple[tuple[str, ...], int] | None = None
        self._index: list[int] = []

    def pick(self, names: Sequence[str], values: Sequence[float], valid: Sequence[bool] | None = None) -> list[float]:
        """``wanted`` from parallel names/values(/valid) arrays: floats, NaN where absent or invalid."""
        size = min(len(names), len(values), len(names) if valid is None else len(valid))
        key = (tuple(names), size)
        if key != self._key:
            table = {name: i for i, name in enumerate(key[0][:size])}  # as input_vector: the last duplicate wins
            self._key, self._index = key, [table.get(n, -1) for n in self._wanted]
        return [math.nan if i < 0 or (valid is not None and not valid[i]) else float(values[i]) for i in self._index]
