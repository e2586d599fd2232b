"""The seed's closed-loop step protocols, run in-process on the simulated beds (§5.2.4, §5.3.4, §6.4.3).

The chain is the ROS graph's, with the same pure cores, on the simulated clock::

    bed coils -> emulated LDC1614 + driver (1 kHz revolute, 250 Hz continuum/bellows)
      -> lengths (Eq 4.2, calibration node) -> JointEstimator (joint_estimator node)
      -> controller (250 Hz; bellows 15 ms; controller node) -> PressureSafety at 250 Hz
      (pneumatics node) -> valve command -> bed

The reference is the frozen step protocol (:mod:`softinduct_ros.control.reference`): 21 steps
of 10 s in +/-30 deg (revolute, continuum) or ten (u, v) steps per load case (bellows), after
``vented_s`` with the controller not yet running (valves vented, sensing and estimation on: the
graph's plant runs while the other nodes start) and ``settle_s`` at the zero reference (neither
is part of the metrics). Reference and ground truth are
sampled every 4 ms from the protocol start; the metrics are
:func:`~softinduct_ros.experiments.metrics.tracking_report` of exactly the samples a recorded bag
holds (same stamps), so ``softinduct report`` gives the same numbers. Example::

    calibration = read_parameters("config/experiments/revolute.yaml", BedKind.REVOLUTE)
    result = run_experiment(ExperimentConfig(ControllerMode.REVOLUTE_PID), calibration)
    math.degrees(result.report.steady_mean_rad)
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from softinduct_ros.control.configuration import ControlInput, ControllerMode, build_controller, control_step
from softinduct_ros.control.reference import (
    PROTOCOL_STEP_DURATION_S,
    BellowsLoadCase,
    ReferenceSequence,
    bellows_protocol_sequence,
    revolute_protocol_sequence,
)
from softinduct_ros.control.safety import PressureSafety
from softinduct_ros.estimation.configuration import config_from_parameters
from softinduct_ros.estimation.joint import JointEstimator, JointOutput
from softinduct_ros.estimation.lengths import LengthEstimate, lengths_from_scan
from softinduct_ros.experiments.beds import (
    CONTROL_PERIOD_S,
    FEEDBACK_TRUTH,
    METRIC_TRUTH,
    FeedbackKind,
    bed_of,
    controller_values,
    estimator_values,
    safety_config,
)
from softinduct_ros.experiments.calibrate_bed import BedCalibration
from softinduct_ros.experiments.errors import ExperimentConfigError
from softinduct_ros.experiments.loop_bag import LoopBagRecorder
from softinduct_ros.experiments.metrics import TrackingReport, tracking_report
from softinduct_ros.experiments.sensing import CHANNEL_NAMES, EmulatedLdc
from softinduct_ros.ldc1614.driver import Scan
from softinduct_ros.sim.plant import Observation, PlantModel
from softinduct_ros.sim.protocols import BedKind
from softinduct_ros.sim.recording import RecordingConfig
from softinduct_ros.sim.runner import RunOptions, build_bed, recording_config_for, run

__all__ = [
    "ClosedLoop", "ExperimentConfig", "ExperimentResult", "error_budget", "reference_for", "run_experiment",
    "sensing_config",
]

FloatArray = NDArray[np.float64]
#: Period of the reference / ground-truth samples (and of the plant topics of a bag), s.
RECORD_PERIOD_S = 0.004
#: Period of the pressure safety (pneumatics node ``rate_hz`` 250), s.
SAFETY_PERIOD_S = 0.004
_EPS_S = 1e-9


@dataclass(frozen=True)
class ExperimentConfig:
    """One closed-loop trial.

    Attributes:
        mode: controller (its bed is the trial's bed).
        feedback: sensor estimate, or the bed's instrument (encoder, camera, IMU).
        steps: reference steps (None: the whole protocol, 21 or 10; more repeat it).
        step_duration_s: hold time of each step (10 s in the seed).
        load_torque_n_m: revolute load torque (0, +/-0.65 N m in the seed).
        end_mass_kg: bellows end mass (0 or 9 kg in §6.4.3; selects steps and ``k_d``).
        coil_play_rad: bellows coils' play, a sensor hysteresis (rad; ``BellowsConfig.coil_play_rad``;
            0: none). Calibrate on a bed with the same play.
        seed: noise seed of the bed and the LDC1614.
        settle_s: time at the zero reference before the protocol (not measured).
        vented_s: time before the controller starts, valves vented (not measured).
        sensing_rate_hz: LDC1614 scan rate (None: the seed's, 1 kHz revolute, 250 Hz otherwise);
            the estimator's ``sample_rate_hz`` follows unless ``estimator_parameters`` set it.
        control_period_s: controller period (None: the seed's, 4 ms revolute/continuum, 15 ms
            bellows; 0: one cycle per scan, as the controller node with ``rate_hz: 0``).
        controller_parameters: controller node parameter overrides (``revolute.kp``, ...).
        estimator_parameters: joint_estimator node parameter overrides (``fault_detection``, ...).
    """

    mode: ControllerMode
    feedback: FeedbackKind = FeedbackKind.ESTIMATE
    steps: int | None = None
    step_duration_s: float = PROTOCOL_STEP_DURATION_S
    load_torque_n_m: float = 0.0
    end_mass_kg: float = 0.0
    coil_play_rad: float = 0.0
    seed: int = 0
    settle_s: float = 5.0
    vented_s: float = 0.0
    sensing_rate_hz: float | None = None
    control_period_s: float | None = None
    controller_parameters: Mapping[str, Any] = field(default_factory=dict)
    estimator_parameters: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.steps is not None and self.steps < 1:
            raise ExperimentConfigError(f"steps = {self.steps} must be >= 1 (default: the whole protocol)")
        if not self.step_duration_s >= 4 * RECORD_PERIOD_S:
            raise ExperimentConfigError(f"step_duration_s = {self.step_duration_s} must be >= "
                                        f"{4 * RECORD_PERIOD_S} s (seed: 10 s)")
        if self.control_period_s is not None and not 0.0 <= self.control_period_s <= 1.0:
            raise ExperimentConfigError(f"control_period_s = {self.control_period_s} must be in [0, 1] s "
                                        "(0: one cycle per scan; seed: 0.004)")
        for name in ("settle_s", "vented_s"):
            if not 0.0 <= getattr(self, name) <= 600.0:
                raise ExperimentConfigError(f"{name} = {getattr(self, name)} must be in [0, 600] s")
        if not abs(self.load_torque_n_m) <= 5.0:
            raise ExperimentConfigError(f"load_torque_n_m = {self.load_torque_n_m} must be within +/-5 N m "
                                        "(seed: 0, +/-0.65)")
        if not 0.0 <= self.end_mass_kg <= 9.0:
            raise ExperimentConfigError(f"end_mass_kg = {self.end_mass_kg} must be in [0, 9] kg (seed: 0 or 9)")
        if not 0.0 <= self.coil_play_rad <= 0.2:
            raise ExperimentConfigError(f"coil_play_rad = {self.coil_play_rad} must be in [0, 0.2] rad (0: no play)")
        if self.coil_play_rad and self.kind is not BedKind.BELLOWS:
            raise ExperimentConfigError(f"coil_play_rad applies to the bellows bed, not {self.kind.value}")

    @property
    def kind(self) -> BedKind:
        """The bed."""
        return bed_of(self.mode)


def reference_for(config: ExperimentConfig) -> ReferenceSequence:
    """The protocol's reference, named by the truth columns it is compared with (:data:`METRIC_TRUTH`)."""
    if config.kind is BedKind.BELLOWS:
        load = BellowsLoadCase.LOAD_9KG if config.end_mass_kg > 4.5 else BellowsLoadCase.NO_LOAD_0KG
        base = bellows_protocol_sequence(load, config.step_duration_s)
    else:
        base = revolute_protocol_sequence(config.step_duration_s)
    n = config.steps or len(base.values)
    full = base.repeated(math.ceil(n / len(base.values)))
    return ReferenceSequence(full.values[:n], full.durations_s[:n], METRIC_TRUTH[config.kind])


def sensing_config(config: ExperimentConfig) -> RecordingConfig:
    """The bed's seed tank and sensing rate, with the trial's ``sensing_rate_hz`` if set."""
    seed = recording_config_for(config.kind)
    return seed if config.sensing_rate_hz is None else replace(seed, sensing_rate_hz=config.sensing_rate_hz)


class _Timer:
    """Fires every ``period_s`` from ``start_s`` (simulated time)."""

    def __init__(self, start_s: float, period_s: float) -> None:
        self.next_s, self.period_s = start_s, period_s

    def due(self, time_s: float) -> bool:
        if time_s + _EPS_S < self.next_s:
            return False
        self.next_s += self.period_s
        return True


class _Series:
    """The samples the metrics use (and the bag holds), from the protocol start."""

    def __init__(self) -> None:
        self.time_ns: list[int] = []
        self.reference: list[FloatArray] = []
        self.truth: list[FloatArray] = []
        self.estimate: list[FloatArray] = []
        self.true_preload_n: list[float] = []
        self.valve_pa: list[FloatArray] = []
        self.setpoint_pa: list[FloatArray] = []
        self.estimate_preload_n: list[float] = []

    def times_s(self) -> FloatArray:
        """Stamps as ``softinduct report`` decodes them (sec + nanosec 1e-9)."""
        return np.array([ns // 10**9 + (ns % 10**9) * 1e-9 for ns in self.time_ns])


def _stamped(time_s: float) -> int:
    return round(time_s * 1e9)


class ClosedLoop:
    """The chain of the module docstring as a ``controller(observation) -> valve command`` hook.

    Args:
        config: the trial.
        calibration: the bed's calibration (from its calibration sweep).
        bed: the simulated bed (at the trial's start state).
        recorder: optional bag of the run (written from the protocol start).
    """

    def __init__(self, config: ExperimentConfig, calibration: BedCalibration, bed: PlantModel,
                 recorder: LoopBagRecorder | None = None) -> None:
        kind = config.kind
        self.config, self.calibration, self.recorder = config, calibration, recorder
        self.reference = reference_for(config)
        self.start_s = bed.time_s + config.vented_s + config.settle_s
        self._sensor = EmulatedLdc(kind, bed, config.seed, sensing_config(config))
        rate = {"sample_rate_hz": self._sensor.config.sensing_rate_hz} if config.sensing_rate_hz else {}
        self._estimator_config = config_from_parameters(estimator_values(calibration,
                                                                         rate | dict(config.estimator_parameters)))
        self._estimator = JointEstimator(self._estimator_config)
        self.controller_values = controller_values(config.mode, config.feedback, calibration,
                                                   config.controller_parameters, config.end_mass_kg)
        self._controller = build_controller(config.mode, self.controller_values)
        self._safety = PressureSafety(safety_config(kind), active=True)
        t0 = bed.time_s
        self._timers = {name: _Timer(t0, period) for name, period in (
            ("scan", self._sensor.period_s), ("control", self._control_period_s()), ("safety", SAFETY_PERIOD_S),
            ("record", RECORD_PERIOD_S))}
        self._timers["record"].next_s = self.start_s
        self._timers["control"].next_s = t0 + config.vented_s
        self._lengths: LengthEstimate | None = None
        self._estimate: JointOutput | None = None
        self._setpoint: FloatArray | None = None
        self._last_control_s: float | None = None
        self._valve = np.zeros(len(bed.actuator_names))
        self.series = _Series()

    def _control_period_s(self) -> float:
        period = self.config.control_period_s
        if period is None:
            return CONTROL_PERIOD_S[self.config.kind]
        return period or self._sensor.period_s

    @property
    def duration_s(self) -> float:
        """Vented, settling and protocol time (s)."""
        return self.config.vented_s + self.config.settle_s + self.reference.total_duration_s

    def __call__(self, observation: Observation) -> FloatArray:
        t = observation.time_s
        recording = t + _EPS_S >= self.start_s
        if self._timers["scan"].due(t):
            self._scan(observation, recording)
        if self._timers["control"].due(t):
            self._control(observation, recording)
        if self._timers["safety"].due(t):
            self._valve, _ = self._safety.step(t, self._setpoint)
            self._setpoint = None
        if self._timers["record"].due(t) and recording:
            self._record(observation)
        return self._valve

    def _reference_at(self, time_s: float) -> FloatArray:
        if time_s + _EPS_S < self.start_s:
            return np.zeros(len(self.reference.names))
        return self.reference.sample(time_s - self.start_s)

    def _scan(self, observation: Observation, recording: bool) -> None:
        t, names = observation.time_s, CHANNEL_NAMES[self.config.kind]
        scan = self._sensor.scan(observation)
        lengths = self.calibration.lengths
        self._lengths = lengths_from_scan(lengths, names, scan.inductance_h, scan.error_flags) if lengths else None
        self._estimate = self._estimator.step(t, self._estimator_inputs(scan), observation.pressure_pa[:2])
        if recording:
            self._record_scan(scan, t)

    def _estimator_inputs(self, scan: Scan) -> FloatArray:
        if self.config.kind is BedKind.REVOLUTE:
            assert self._lengths is not None
            return self._lengths.length_m
        return np.where(np.asarray(scan.error_flags) == 0, scan.inductance_h, math.nan)

    def _feedback(self, observation: Observation) -> ControlInput:
        estimate = self._estimate
        lengths = self._lengths.length_m if self._lengths is not None else None
        forces = estimate.actuator_force_n if estimate is not None else None
        if self.config.feedback is FeedbackKind.GROUND_TRUTH:
            position = np.array([observation.truth(n) for n in FEEDBACK_TRUTH[self.config.kind]])
            return ControlInput(position, True, lengths, forces)
        if estimate is None:
            return ControlInput(np.full(len(self.reference.names), math.nan), False, lengths, forces)
        return ControlInput(estimate.position, bool(np.all(estimate.valid)), lengths, forces)

    def _control(self, observation: Observation, recording: bool) -> None:
        t = observation.time_s
        dt_s = 0.0 if self._last_control_s is None else t - self._last_control_s
        self._last_control_s = t
        command = control_step(self.config.mode, self._controller, self._reference_at(t),
                               self._feedback(observation), dt_s)
        self._setpoint = np.asarray(command.pressure_pa, dtype=float)
        if recording:
            self.series.setpoint_pa.append(self._setpoint)
            if self.recorder is not None:
                self.recorder.write_setpoint(observation.actuator_names, self._setpoint, t)

    def _record_scan(self, scan: Scan, time_s: float) -> None:
        estimate = self._estimate
        assert estimate is not None
        forces = np.asarray(estimate.actuator_force_n, dtype=float)
        if forces.size and np.isfinite(forces).any():
            self.series.estimate_preload_n.append(float(np.nanmin(forces)))
        if self.recorder is None:
            return
        names = CHANNEL_NAMES[self.config.kind]
        self.recorder.write_scan(scan, names, time_s)
        if self._lengths is not None:
            self.recorder.write_lengths(names, self._lengths, time_s)
        joints = ["u", "v"] if self.config.kind is BedKind.BELLOWS else ["position"]
        self.recorder.write_estimate(self._estimator_config.mode.value, joints, names, estimate, time_s)

    def _record(self, observation: Observation) -> None:
        t, series = observation.time_s, self.series
        reference = self._reference_at(t)
        series.time_ns.append(_stamped(t))
        series.reference.append(reference)
        series.truth.append(np.array([observation.truth(n) for n in METRIC_TRUTH[self.config.kind]]))
        estimate = self._estimate
        series.estimate.append(np.full(len(reference), math.nan) if estimate is None else estimate.position.copy())
        series.valve_pa.append(self._valve.copy())
        if self.config.kind is BedKind.REVOLUTE:
            series.true_preload_n.append(min(observation.truth("cable_tension_1"), observation.truth("cable_tension_2")))
        if self.recorder is not None:
            self.recorder.record(observation, self._valve)
            self.recorder.write_reference(self.reference.names, reference, t)


class ExperimentResult(NamedTuple):
    """Outcome of :func:`run_experiment`.

    Attributes:
        config: the trial.
        report: per-step transient / steady RMS of reference - truth (rad).
        extras: ``max_valve_pressure_pa`` and, with forces (revolute), ``preload_mean_n`` /
            ``preload_max_n`` over all estimates (as ``softinduct report`` computes them), plus
            ``max_setpoint_pa``, the steady-state error budget of :func:`error_budget` and the
            per-step preload statistics of :func:`preload_statistics`.
        wall_time_s: wall-clock time of the run.
        bag_dir: the recorded bag, if any.
    """

    config: ExperimentConfig
    report: TrackingReport
    extras: dict[str, float]
    wall_time_s: float
    bag_dir: Path | None


def _steady_means(report: TrackingReport, times_s: FloatArray, values: FloatArray) -> FloatArray:
    """Mean of ``values`` over the steady half of each step."""
    means = []
    for step in report.steps:
        inside = (times_s >= 0.5 * (step.start_s + step.end_s)) & (times_s < step.end_s)
        means.append(float(np.mean(values[inside])) if np.any(inside) else math.nan)
    return np.array(means)


def preload_statistics(report: TrackingReport, series: _Series, preload_n: float) -> dict[str, float]:
    """§5.2.4's preload measure: the true preload ``min(T1, T2)`` averaged over each step's last half.

    Returns ``steady_preload_mean_n`` (mean over steps), ``steady_preload_max_n`` and
    ``steady_preload_abs_error_n`` (mean over steps of ``|preload - F_pre|``).
    """
    means = _steady_means(report, series.times_s(), np.asarray(series.true_preload_n))
    return {"steady_preload_mean_n": float(np.nanmean(means)), "steady_preload_max_n": float(np.nanmax(means)),
            "steady_preload_abs_error_n": float(np.nanmean(np.abs(means - preload_n)))}


def error_budget(report: TrackingReport, time_s: FloatArray, reference: FloatArray, truth: FloatArray,
                 estimate: FloatArray) -> dict[str, float]:
    """Split the steady-state error (reference - truth) into estimation and control (rad).

    Over the steady half of each of ``report``'s steps, with the metric's windows and RMS
    (:func:`~softinduct_ros.experiments.metrics.tracking_report`), averaged over steps:

    - ``steady_estimation_rms_rad``: estimate - truth (the sensor estimate's error, e.g. Eq 5.11's);
    - ``steady_control_rms_rad``: reference - estimate (what the loop leaves of its own error).

    Per sample the two errors add up to reference - truth, so ``report.steady_mean_rad`` is at
    most their sum (Minkowski). With ground-truth feedback the estimate still runs but is not
    fed back: the split is then of the estimate, not of the feedback.

    Args:
        report: the trial's metrics (its step windows are used).
        time_s: sample stamps, (N,), s.
        reference, truth, estimate: samples at ``time_s``, (N, J), rad (NaN estimates: none yet).
    """
    windows = [(step.start_s, step.end_s) for step in report.steps]
    estimation = tracking_report(time_s, estimate, time_s, truth, windows)
    control = tracking_report(time_s, reference, time_s, estimate, windows)
    return {"steady_estimation_rms_rad": _finite_steady_mean(estimation),
            "steady_control_rms_rad": _finite_steady_mean(control)}


def _finite_steady_mean(report: TrackingReport) -> float:
    """Mean of the finite per-step steady RMS values; NaN (no warning) if there is none (rad)."""
    values = [step.steady_rms_rad for step in report.steps if math.isfinite(step.steady_rms_rad)]
    return float(np.mean(values)) if values else math.nan


def _extras(config: ExperimentConfig, report: TrackingReport, series: _Series) -> dict[str, float]:
    extras = {"max_valve_pressure_pa": float(np.nanmax([np.max(v) for v in series.valve_pa])),
              "max_setpoint_pa": float(np.max(series.setpoint_pa)) if series.setpoint_pa else math.nan,
              **error_budget(report, series.times_s(), np.array(series.reference), np.array(series.truth),
                             np.array(series.estimate))}
    if series.estimate_preload_n:
        minima = np.array(series.estimate_preload_n)
        extras |= {"preload_mean_n": float(minima.mean()), "preload_max_n": float(minima.max())}
    if config.kind is BedKind.REVOLUTE:
        extras |= preload_statistics(report, series, float(config.controller_parameters.get("revolute.preload_n", 10.0)))
    return extras


def _prepare_bed(config: ExperimentConfig) -> PlantModel:
    bed = build_bed(config.kind, config.seed, coil_play_rad=config.coil_play_rad)
    if config.kind is BedKind.REVOLUTE:
        bed.set_load(load_torque_n_m=config.load_torque_n_m)
    elif config.kind is BedKind.BELLOWS:
        bed.set_load(end_mass_kg=config.end_mass_kg)
    return bed


def run_experiment(config: ExperimentConfig, calibration: BedCalibration,
                   record_dir: Path | None = None) -> ExperimentResult:
    """Run one trial (module docstring); with ``record_dir`` also write its bag there.

    Raises:
        ExperimentConfigError: the calibration is of another bed, or a parameter is invalid.
    """
    if calibration.kind is not config.kind:
        raise ExperimentConfigError(f"a {calibration.kind.value} calibration cannot run the {config.kind.value} "
                                    f"controller {config.mode.value}")
    bed = _prepare_bed(config)
    recorder = None
    if record_dir is not None:
        recorder = LoopBagRecorder(record_dir, bed, sensing_config(config), config.seed)
    loop = ClosedLoop(config, calibration, bed, recorder)
    try:
        outcome = run(bed, None, RunOptions(trace_period_s=1.0, duration_s=loop.duration_s), controller=loop)
    finally:
        if recorder is not None:
            recorder.close()
    series = loop.series
    report = tracking_report(series.times_s(), np.array(series.reference), series.times_s(), np.array(series.truth))
    return ExperimentResult(config, report, _extras(config, report, series), outcome.wall_time_s,
                            recorder.path if recorder is not None else None)
