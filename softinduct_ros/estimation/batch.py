"""Block-wise joint estimation: :class:`~softinduct_ros.estimation.joint.JointEstimator` over arrays.

``bag reprocess`` feeds whole blocks of scans (e.g. 100 k) instead of one scan at a time. Two
estimators share one interface, ``run(time_s, inputs, pressures_pa) -> BlockOutput``, with the
state carried from one block to the next, so the blocks of a recording give the outputs of one
``JointEstimator`` fed every scan in turn:

- :class:`BatchJointEstimator`, vectorised, for the configurations :func:`batch_reason` accepts:
  revolute (Eqs 5.1, 5.3-5.5) and continuum from lengths (Eq 5.10); optional Butterworth input
  filter (Ch V §5.2.4: ``scipy.signal.sosfilt`` over each channel's finite samples with the
  state carried, exactly what the streaming filter computes); the 5-point moving-average rate
  (Ch V) for windows of up to :data:`MAX_BATCH_WINDOW` samples (the window's differences summed
  in the same order as the per-step path). The redundant-sensor fault monitor (§7.2) is a state
  machine whose flags change at data-dependent instants: it is not vectorised but run as the real
  :class:`~softinduct_ros.estimation.faults.RedundancyMonitor` on the vectorised angles, called
  for every scan where its flags may change and skipped where its rules repeat the state
  (:class:`_MonitorRuns`), so its transitions are the per-step path's by construction.
- :class:`StepwiseJointEstimator`: every other configuration (continuum from inductances, bellows,
  regression and Kalman rates, longer windows) runs ``JointEstimator.step`` scan by scan.

Equality with the per-step path is tested on data with invalid samples, gaps, pressure timeouts
and fault transitions (``test/estimation/test_batch_estimation.py``).
"""

from __future__ import annotations

import itertools
import math
from typing import NamedTuple, Protocol

import numpy as np
from numpy.typing import NDArray
from scipy import signal

from softinduct_ros.estimation.errors import EstimationConfigError
from softinduct_ros.estimation.faults import RedundancyMonitor
from softinduct_ros.estimation.filters import butterworth_sos
from softinduct_ros.estimation.joint import JointEstimator, JointEstimatorConfig, JointMode, RateMethod
from softinduct_ros.estimation.revolute import EQ_5_1_SIGNS

__all__ = [
    "MAX_BATCH_WINDOW",
    "NO_VALID_ESTIMATE",
    "BatchJointEstimator",
    "BlockEstimator",
    "BlockOutput",
    "StepwiseJointEstimator",
    "batch_reason",
    "block_estimator",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: Longest moving-average window summed sequentially by the per-step path (numpy sums 8 or more
#: differences pairwise); longer windows run step by step.
MAX_BATCH_WINDOW = 8
#: ``JointEstimate.status_message`` of an estimate without a valid component (as ``JointEstimator``).
NO_VALID_ESTIMATE = "no valid estimate: inputs invalid or outside the calibrated range"
_MAX_ANGLE_RAD = math.pi  # as JointEstimator: a larger angle comes from a faulty input


class BlockOutput(NamedTuple):
    """The :class:`~softinduct_ros.estimation.joint.JointOutput` fields of N scans, row i = scan i.

    Attributes:
        position, velocity: joint components (rad or m; per s), shape (N, J).
        valid: finite position, shape (N, J).
        actuator_position: per-actuator angle (rad), shape (N, n); NaN where the mode has none.
        actuator_force_n, connection_stretch_m: revolute Eq 5.5 force (N) and stretch (m), (N, n).
        actuator_healthy: (N, n).
        halves, lateral_offset_m: bellows quantities, (N, 4) and (N, 2) (m); NaN otherwise.
        status: index of each scan's ``status_message`` in ``messages``, shape (N,).
        messages: the distinct status messages of the block ('' = none).
    """

    position: FloatArray
    velocity: FloatArray
    valid: BoolArray
    actuator_position: FloatArray
    actuator_force_n: FloatArray
    connection_stretch_m: FloatArray
    actuator_healthy: BoolArray
    halves: FloatArray
    lateral_offset_m: FloatArray
    status: NDArray[np.int32]
    messages: list[str]


class BlockEstimator(Protocol):
    """What ``bag reprocess`` calls: one block of scans in, its outputs out, state kept."""

    def run(self, time_s: FloatArray, inputs: FloatArray, pressures_pa: FloatArray) -> BlockOutput:
        """Estimate N scans: stamps (s, (N,)), inputs ((N, n), NaN invalid), pressures (Pa, (N, 2))."""
        ...


def batch_reason(config: JointEstimatorConfig) -> str | None:
    """Why ``config`` needs the per-step path (None: :class:`BatchJointEstimator` computes it)."""
    if config.mode not in (JointMode.REVOLUTE, JointMode.CONTINUUM):
        return f"{config.mode.value} mode is computed step by step"
    if config.rate_method is not RateMethod.MOVING_AVERAGE:
        return f"{config.rate_method.value} rates are computed step by step"
    if config.rate_window > MAX_BATCH_WINDOW:
        return f"a moving-average window of {config.rate_window} > {MAX_BATCH_WINDOW} samples is summed pairwise"
    return None


def block_estimator(config: JointEstimatorConfig) -> BatchJointEstimator | StepwiseJointEstimator:
    """The vectorised estimator where :func:`batch_reason` allows it, else the per-step one."""
    return StepwiseJointEstimator(config) if batch_reason(config) else BatchJointEstimator(config)


class _Messages:
    """Interns status messages: index per distinct text."""

    def __init__(self) -> None:
        self.texts: list[str] = [""]
        self._index = {"": 0}

    def code(self, text: str) -> int:
        index = self._index.get(text)
        if index is None:
            index = self._index[text] = len(self.texts)
            self.texts.append(text)
        return index


class StepwiseJointEstimator:
    """``JointEstimator.step`` scan by scan, outputs stacked as a :class:`BlockOutput`."""

    def __init__(self, config: JointEstimatorConfig) -> None:
        self.config = config
        self._estimator = JointEstimator(config)

    def run(self, time_s: FloatArray, inputs: FloatArray, pressures_pa: FloatArray) -> BlockOutput:
        """See :class:`BlockEstimator`."""
        messages = _Messages()
        outputs = [self._estimator.step(t, x, p)
                   for t, x, p in zip(time_s.tolist(), inputs.tolist(), pressures_pa.tolist())]
        n, j = len(self.config.input_names), self.config.joint_count
        if not outputs:
            return _empty(n, j)
        fields = [np.array([getattr(o, name) for o in outputs]) for name in BlockOutput._fields[:9]]
        status = np.array([messages.code(o.status_message) for o in outputs], dtype=np.int32)
        return BlockOutput(*fields, status, messages.texts)


def _empty(n: int, j: int) -> BlockOutput:
    def nan(width: int) -> FloatArray:
        return np.zeros((0, width))
    return BlockOutput(nan(j), nan(j), np.zeros((0, j), bool), nan(n), nan(n), nan(n), np.zeros((0, n), bool),
                       nan(4), nan(2), np.zeros(0, np.int32), [""])


class _BlockButterworth:
    """:class:`~softinduct_ros.estimation.filters.StreamingButterworth` over blocks (settle on first).

    Per channel, the finite samples are filtered with ``sosfilt`` from the held state; a
    non-finite sample gives NaN and leaves the state, as the streaming filter does.
    """

    def __init__(self, sos: FloatArray, channels: int) -> None:
        self._sos = sos
        self._zi_unit = signal.sosfilt_zi(sos)
        self._state: list[FloatArray | None] = [None] * channels

    def run(self, x: FloatArray) -> FloatArray:
        y = np.full_like(x, np.nan)
        for k in range(x.shape[1]):
            finite = np.isfinite(x[:, k])
            samples = x[finite, k]
            if not samples.size:
                continue
            state = self._state[k]
            if state is None:
                state = self._zi_unit * samples[0]
            y[finite, k], self._state[k] = signal.sosfilt(self._sos, samples, zi=state)
        return y


def _revolute_actuators(config: JointEstimatorConfig, x: FloatArray, pressures_pa: FloatArray
                        ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Per-actuator angle, force, stretch ((N, 2) each), as ``ScalarRevolute.actuators`` (Eqs 5.1-5.5)."""
    rev = config.revolute
    angles, forces, stretches = (np.empty_like(x) for _ in range(3))
    for k, (sign, neutral, poly, cal) in enumerate(zip(EQ_5_1_SIGNS, rev.neutral_lengths_m, rev.force_polynomials,
                                                       rev.calibrations)):
        length, pressure = x[:, k], pressures_pa[:, k]
        contraction = float(sign) * (length - float(neutral))  # Eq 5.1
        epsilon = (poly.extended_length_m - length) / poly.extended_length_m
        force = (poly.p00_n + (poly.p01_n + poly.p02_n * epsilon) * epsilon) + \
            (poly.p10_n_per_pa + poly.p11_n_per_pa * epsilon) * pressure  # Eq 5.5
        force = np.where(force < 0.0, 0.0, force)  # a muscle cannot push; NaN stays NaN
        stretch = (cal.stretch_sign * cal.compliance_m_per_n) * (force if rev.compensate else np.zeros_like(force))
        angles[:, k] = (contraction - stretch) / rev.pulley_radius_m  # Eq 5.3
        forces[:, k], stretches[:, k] = force, stretch
    return angles, forces, stretches


def _continuum_angles(config: JointEstimatorConfig, x: FloatArray) -> FloatArray:
    """Eq 5.10 per actuator, shape (N, 2)."""
    s, (d1, d2) = config.spine.spine_length_m, config.spine.diameters_m
    return np.stack([2.0 * (s - x[:, 0]) / d1, 2.0 * (x[:, 1] - s) / d2], axis=1)


def _fused(angles: FloatArray, healthy: BoolArray) -> FloatArray:
    """Mean of the healthy angles per row (NaN if none), summed in the per-step order."""
    both = healthy[:, 0] & healthy[:, 1]
    fused = np.where(healthy[:, 0], angles[:, 0], np.where(healthy[:, 1], angles[:, 1], np.nan))
    fused[both] = (angles[both, 0] + angles[both, 1]) / 2.0
    return fused


class _BlockMovingAverage:
    """``WindowedDerivative`` (moving average of the window's differences) over blocks of one component.

    Sample k's window holds the samples k - window + 1 .. k after the last non-finite sample
    (which resets the window and has a NaN rate); the rate is the sequential sum of the window's
    differences with a positive time step divided by their count (0 when there are none).
    """

    def __init__(self, window: int) -> None:
        self._window = window
        self._tail_t = np.zeros(0)
        self._tail_v = np.zeros(0)

    def run(self, time_s: FloatArray, values: FloatArray) -> FloatArray:
        t = np.concatenate([self._tail_t, time_s])
        v = np.concatenate([self._tail_v, values])
        m, size = self._tail_t.size, t.size
        index = np.arange(size)
        gap = ~np.isfinite(v)
        start = np.maximum(np.maximum.accumulate(np.where(gap, index, -1)) + 1, index - self._window + 1)
        dt = np.diff(t, prepend=np.nan)
        with np.errstate(invalid="ignore", divide="ignore"):
            difference = np.diff(v, prepend=np.nan) / dt
        keep = dt > 0.0
        total, count = np.zeros(size), np.zeros(size)
        for lag in range(self._window - 2, -1, -1):  # oldest difference first, as the per-step sum
            j = index - lag
            use = (j > start) & keep[np.maximum(j, 0)]
            total = total + np.where(use, difference[np.maximum(j, 0)], 0.0)
            count += use
        with np.errstate(invalid="ignore", divide="ignore"):
            rate = np.where(count > 0, total / count, 0.0)
        rate[gap] = np.nan
        first = start[-1] if size and not gap[-1] else size
        self._tail_t, self._tail_v = t[max(first, size - self._window + 1):], v[max(first, size - self._window + 1):]
        return rate[m:]


class BatchJointEstimator:
    """The vectorised pipeline of the module docstring (revolute, continuum from lengths).

    Raises:
        EstimationConfigError: ``config`` is one :func:`batch_reason` refuses.
    """

    def __init__(self, config: JointEstimatorConfig) -> None:
        if reason := batch_reason(config):
            raise EstimationConfigError(f"{reason}: use StepwiseJointEstimator")
        self.config = config
        n = len(config.input_names)
        self._filter = _BlockButterworth(
            butterworth_sos(config.butterworth_order, config.butterworth_cutoff_hz, config.sample_rate_hz), n) \
            if config.butterworth else None
        self._monitor = RedundancyMonitor(2, config.faults) if config.faults is not None else None
        self._faulty = [False, False]  # the monitor's flags after the last scan judged
        self._rates = _BlockMovingAverage(config.rate_window)

    def run(self, time_s: FloatArray, inputs: FloatArray, pressures_pa: FloatArray) -> BlockOutput:
        """See :class:`BlockEstimator`."""
        x = np.asarray(inputs, dtype=float)
        if self._filter is not None:
            x = self._filter.run(x)
        nan = np.full_like(x, np.nan)
        if self.config.mode is JointMode.REVOLUTE:
            raw, forces, stretches = _revolute_actuators(self.config, x, pressures_pa)
        else:
            raw, forces, stretches = _continuum_angles(self.config, x), nan, nan
        with np.errstate(invalid="ignore"):
            angles = np.where(np.abs(raw) <= _MAX_ANGLE_RAD, raw, np.nan)
        messages = _Messages()
        healthy, status = self._judge(time_s, angles, pressures_pa, messages)
        position = _fused(angles, healthy)
        velocity = self._rates.run(time_s, position)
        valid = np.isfinite(position)
        status = np.where((status == 0) & ~valid, messages.code(NO_VALID_ESTIMATE), status).astype(np.int32)
        rows = len(position)
        return BlockOutput(position[:, None], velocity[:, None], valid[:, None], angles, forces, stretches, healthy,
                           np.full((rows, 4), np.nan), np.full((rows, 2), np.nan), status, messages.texts)

    def _judge(self, time_s: FloatArray, angles: FloatArray, pressures_pa: FloatArray,
               messages: _Messages) -> tuple[BoolArray, NDArray[np.int32]]:
        """Fault monitor per scan (see the module docstring): healthy (N, 2), status codes."""
        healthy = np.isfinite(angles)
        status = np.zeros(len(angles), np.int32)
        if self._monitor is None:
            return healthy, status
        low = self._monitor.config.min_pressure_pa
        with np.errstate(invalid="ignore"):  # taut(): a NaN pressure does not close the gate
            judged = ~np.any(pressures_pa < low, axis=1) if self.config.mode is JointMode.REVOLUTE \
                else np.ones(len(angles), bool)
        ok = _MonitorRuns(self._monitor, time_s, angles, judged, self._faulty).ok()
        self._faulty = [not g for g in ok[-1].tolist()] if len(ok) else self._faulty
        spread = np.where(healthy.all(axis=1), np.abs(angles[:, 0] - angles[:, 1]),
                          np.where(healthy.any(axis=1), 0.0, np.nan))
        names = list(self.config.input_names)
        for i in np.flatnonzero(~ok.all(axis=1)).tolist():
            flagged = [n for n, g in zip(names, ok[i].tolist()) if not g]
            status[i] = messages.code(
                f"redundant sensors disagree by {math.degrees(spread[i]):.1f} deg: {flagged} flagged")
        return healthy & ok, status


class _MonitorRuns:
    """The real :class:`RedundancyMonitor` over a block, called only where its state can change.

    Scans fall into runs of one kind: not judged (pressure gate closed), judged without a
    disagreement (the pair within ``threshold`` or fewer than two finite angles), judged with
    one. The monitor's rules make most calls within a run repeat the state of the run's first
    call (the health then stays constant over the run):

    - not judged: the call resets the timers and reference and keeps the flags, every time;
    - no disagreement and no flag set: the flags stay clear; only the reference moves (to the
      latest finite angle of each sensor) and the agreement timer starts at the run's first
      scan, so the run's first scan, the last finite scan of each sensor and the last scan are
      called, in order;
    - disagreement with a flag set: the flags only grow, a single flag stays the only one (the
      flagged sensor keeps the blame), all flags set stay set; the suspicion timers that differ
      from a per-scan run are reset by the next run's kind, so one call suffices, except for
      a run that reaches the end of the block (the next block may continue it): per scan.

    Everything else (a flag clearing in an agreeing run, flags being set in a disagreeing run)
    is called scan by scan until the run reaches one of the cases above.
    """

    def __init__(self, monitor: RedundancyMonitor, time_s: FloatArray, angles: FloatArray, judged: BoolArray,
                 faulty: list[bool]) -> None:
        self._monitor, self._faulty = monitor, list(faulty)
        self._t, self._a, self._judged = time_s.tolist(), angles.tolist(), judged.tolist()
        finite = np.isfinite(angles)
        with np.errstate(invalid="ignore"):
            disagree = finite.all(axis=1) & (np.abs(angles[:, 0] - angles[:, 1]) > monitor.config.threshold)
        self._kind = np.where(judged, np.where(disagree, 2, 1), 0)
        self._finite = finite
        self._ok = np.ones((len(angles), 2), bool)

    def _call(self, i: int) -> list[bool]:
        good, _, _ = self._monitor.judge(self._t[i], self._a[i], self._judged[i])
        self._faulty = [not g for g in good]
        self._ok[i] = good
        return good

    def ok(self) -> BoolArray:
        """Per scan, the monitor's health (False = flagged), shape (N, 2)."""
        n = len(self._t)
        edges = [0, *(np.flatnonzero(np.diff(self._kind)) + 1).tolist(), n] if n else [0]
        for start, end in itertools.pairwise(edges):
            kind = int(self._kind[start])
            if kind == 0:
                self._ok[start:end] = self._call(start)
            elif kind == 1:
                self._agreeing(start, end)
            else:
                self._disagreeing(start, end, end == n)
        return self._ok

    def _agreeing(self, start: int, end: int) -> None:
        i = start
        while i < end and any(self._faulty):
            self._call(i)
            i += 1
        if i >= end:
            return
        last_finite = [i + int(np.flatnonzero(self._finite[i:end, k])[-1]) for k in range(2)
                       if self._finite[i:end, k].any()]
        for j in sorted({i, *last_finite, end - 1}):
            self._call(j)
        self._ok[i:end] = True

    def _disagreeing(self, start: int, end: int, open_end: bool) -> None:
        i = start
        while i < end and (open_end or not any(self._faulty)):
            self._call(i)
            i += 1
        if i < end:
            self._ok[i:end] = self._call(i)
