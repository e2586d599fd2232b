"""The estimation results of issue 6, measured on the plant simulators (seed §4.3, §5.2, §6.4, §7.2).

Every check runs a plant (:mod:`softinduct_ros.sim`), samples it through the emulated LDC1614
(:func:`~softinduct_ros.experiments.calibrate_bed.collect_schedule`), and estimates with a
calibration *fitted from a simulated sweep* (:func:`~softinduct_ros.experiments.calibrate_bed.calibrate`),
never with the simulator's model. The joint estimator is built from the calibration's parameters
through the node's own wiring (:func:`~softinduct_ros.estimation.configuration.config_from_parameters`).

- :func:`length_fit_check`: Eq 4.2 / 5.2 fit quality (seed §4.3: R^2 0.9996, residual SD 0.48 mm).
- :func:`loaded_length_check`: mean length error with a 5 kg load (seed §4.3: -1.05 mm).
- :func:`load_torque_check`: angle error under +/-0.65 N m with and without the Eq 5.3
  compensation (seed §5.2.5: < 2 deg compensated, ~3 deg / ~6 deg uncompensated).
- :func:`bellows_orientation_check`: Table 6.3 verification RMSE (1.11 deg two-sensor, 1.76 one).
- :func:`lateral_check`: the §6.4.2 14 mm lateral offset (split-joint error 1.27 mm, IMU 14.1 mm);
  the per-half calibration targets are pose-derived by default (:func:`bellows_targets`).
- :func:`fault_check`: a bias on one coil (§7.2): detection delay and the degraded estimate.

Schedules: :func:`pressure_grid_schedule` (the §5.2.2 calibration grid, held levels) and
:func:`pressure_step_schedule` (the seed's pseudo-random step protocol on the revolute joint).
Shorter schedules than the seed's are accepted everywhere (the tests use them); the figures of
the full protocols are in the module's report (issue 6).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from softinduct_ros.estimation.bellows import (
    BellowsCalibration,
    estimate_bellows,
    fit_bellows_calibration,
    orientation_error_rad,
)
from softinduct_ros.estimation.configuration import config_from_parameters, estimator_parameters
from softinduct_ros.estimation.fits import score
from softinduct_ros.estimation.halves import HalfTargets, calibration_halves, imu_split_halves
from softinduct_ros.estimation.joint import JointEstimator, JointOutput
from softinduct_ros.estimation.lateral import constant_curvature_offset_m, split_joint_offset_m
from softinduct_ros.estimation.lengths import LengthCalibration, lengths_from_scan
from softinduct_ros.experiments.calibrate_bed import (
    REVOLUTE_GRID_S,
    BedCalibration,
    SweepData,
    calibrate,
    calibration_parameters,
    collect_schedule,
    rows_from,
)
from softinduct_ros.experiments.errors import ExperimentConfigError
from softinduct_ros.models.mckibben import PULLEY_RADIUS_M
from softinduct_ros.sim.protocols import (
    LATERAL_TRIAL_S,
    BedKind,
    LoadEvent,
    ProtocolKind,
    Schedule,
    lateral_levelled_times_s,
    schedule_for,
    step_sequence,
)
from softinduct_ros.sim.runner import build_bed

__all__ = [
    "BELLOWS_MOCAP_COLUMNS",
    "SEED_GRID_LEVELS_PA",
    "STANDARD_GRAVITY_M_S2",
    "BellowsOrientationCheck",
    "FaultCheck",
    "LateralCheck",
    "LengthFitCheck",
    "LoadTorqueCheck",
    "LoadedLengthCheck",
    "bellows_orientation_check",
    "bellows_targets",
    "calibrate_revolute",
    "fault_check",
    "fit_bellows",
    "lateral_check",
    "length_fit_check",
    "load_torque_check",
    "loaded_length_check",
    "pressure_grid_schedule",
    "pressure_step_schedule",
    "revolute_estimates",
    "time_scaled",
]

FloatArray = NDArray[np.float64]

#: §5.2.2: actuator pressures 0.1-0.31 MPa in 0.035 MPa increments.
SEED_GRID_LEVELS_PA: tuple[float, ...] = tuple(0.1e6 + 0.035e6 * k for k in range(7))
STANDARD_GRAVITY_M_S2 = 9.80665
#: Quasi-static, taut samples of the revolute joint (same thresholds as the calibration).
_STATIC_RATE_RAD_PER_S = 0.05
_TAUT_TENSION_N = 2.0


# --- schedules -------------------------------------------------------------------------------


def _held_schedule(levels_pa: FloatArray, hold_s: float, load_torque_n_m: float) -> Schedule:
    """Each row of ``levels_pa`` held ``hold_s`` (1 ms transitions), constant load torque."""
    if hold_s <= 0.0 or levels_pa.ndim != 2 or len(levels_pa) < 1:
        raise ExperimentConfigError(f"held levels need hold_s > 0 ({hold_s}) and >= 1 row of pressures")
    starts = np.arange(len(levels_pa)) * hold_s
    times = np.ravel(np.column_stack([starts + 1e-3, starts + hold_s]))
    times[0] = 0.0
    return Schedule(times, np.repeat(levels_pa, 2, axis=0), (LoadEvent(0.0, {"load_torque_n_m": load_torque_n_m}),))


def pressure_grid_schedule(levels_pa: Sequence[float] = SEED_GRID_LEVELS_PA, hold_s: float = 10.0,
                           load_torque_n_m: float = 0.0) -> Schedule:
    """§5.2.2 calibration grid: every (P1, P2) pair of ``levels_pa`` held ``hold_s`` (Pa, s, N m).

    Raises:
        ExperimentConfigError: no levels or a non-positive hold.
    """
    grid = np.array([(a, b) for a in levels_pa for b in levels_pa], dtype=float).reshape(-1, 2)
    return _held_schedule(grid, hold_s, load_torque_n_m)


def pressure_step_schedule(n_steps: int = 21, hold_s: float = 10.0, load_torque_n_m: float = 0.0,
                           mean_pa: float = 0.2e6, swing_pa: float = 0.08e6) -> Schedule:
    """The seed's pseudo-random step protocol on the revolute joint (antagonistic pressure steps).

    Pressure differences from :func:`~softinduct_ros.sim.protocols.step_sequence` in
    ``+/-swing_pa`` around ``mean_pa`` (as the revolute verification protocol), one load torque.

    Raises:
        ExperimentConfigError: fewer than one step or a non-positive hold.
    """
    if n_steps < 1:
        raise ExperimentConfigError(f"n_steps must be >= 1, got {n_steps}")
    delta = step_sequence(n_steps, -swing_pa, swing_pa)
    return _held_schedule(np.column_stack([mean_pa + delta, mean_pa - delta]), hold_s, load_torque_n_m)


def time_scaled(schedule: Schedule, factor: float) -> Schedule:
    """``schedule`` with every knot and load event at ``factor`` times its time (a shorter protocol).

    Raises:
        ExperimentConfigError: ``factor`` not > 0.
    """
    if not factor > 0.0:
        raise ExperimentConfigError(f"time scale factor must be > 0, got {factor}")
    loads = tuple(LoadEvent(event.time_s * factor, event.load) for event in schedule.loads)
    return Schedule(schedule.times_s * factor, schedule.commands_pa, loads)


def _steady(time_s: FloatArray, hold_s: float) -> NDArray[np.bool_]:
    """Last half of every hold (the seed's steady-state window: last 5 s of 10 s)."""
    return (time_s % hold_s) >= hold_s / 2.0


# --- revolute joint ------------------------------------------------------------------------


def _revolute_sweep(schedule: Schedule, seed: int, sample_period_s: float, **kwargs: Any) -> SweepData:
    return collect_schedule(BedKind.REVOLUTE, build_bed(BedKind.REVOLUTE, seed), schedule, seed, sample_period_s,
                            label="revolute check", **kwargs)


def calibrate_revolute(schedule: Schedule | None = None, seed: int = 0, sample_period_s: float = 0.02,
                       length_start_s: float = 0.0) -> tuple[BedCalibration, SweepData]:
    """Calibrate the revolute joint from a sweep (default: its whole calibration protocol).

    The full protocol's Eq 5.2 uses its §5.2.2 grid part (:func:`calibrate`). With a custom
    ``schedule`` (e.g. a short :func:`pressure_grid_schedule`), Eq 5.2 is fitted on the samples
    from ``length_start_s`` on (e.g. one hold: the first one starts from vented muscles, outside
    the seed's 0.1-0.31 MPa grid), Eqs 5.3 / 5.5 on all quasi-static taut samples.

    Returns:
        The calibration and the sweep Eq 5.2 was fitted on.
    """
    if schedule is None:
        bed = build_bed(BedKind.REVOLUTE, seed)
        schedule = schedule_for(BedKind.REVOLUTE, ProtocolKind.CALIBRATION, bed.max_pressure_pa)
        data = collect_schedule(BedKind.REVOLUTE, bed, schedule, seed, sample_period_s, label="revolute calibration")
        return calibrate(BedKind.REVOLUTE, data), rows_from(data, REVOLUTE_GRID_S)
    data = _revolute_sweep(schedule, seed, sample_period_s)
    return calibrate(BedKind.REVOLUTE, data, length_start_s=length_start_s), rows_from(data, length_start_s)


def _lengths(calibration: LengthCalibration, data: SweepData) -> FloatArray:
    return np.array([lengths_from_scan(calibration, data.channel_names, h, f).length_m
                     for h, f in zip(data.inductance_h, data.error_flags)])


class LengthFitCheck(NamedTuple):
    """Eq 4.2 / 5.2 per muscle on the data it was fitted on (seed §4.3).

    Attributes:
        r_squared: per muscle. residual_rms_m: per muscle (m). stroke_m: true length range covered (m).
        shortest_m, longest_m: the true length range (m). n_samples: per muscle.
    """

    r_squared: tuple[float, ...]
    residual_rms_m: tuple[float, ...]
    stroke_m: tuple[float, ...]
    shortest_m: tuple[float, ...]
    longest_m: tuple[float, ...]
    n_samples: tuple[int, ...]


def length_fit_check(calibration: LengthCalibration, data: SweepData) -> LengthFitCheck:
    """R^2 and residual RMS of the length calibration on ``data`` (its fit data: the residual of §4.3)."""
    estimated = _lengths(calibration, data)
    scores = [score(estimated[:, i], data.length_m[:, i]) for i in range(estimated.shape[1])]
    covered = [data.length_m[np.isfinite(estimated[:, i]), i] for i in range(estimated.shape[1])]
    return LengthFitCheck(tuple(s.r_squared for s in scores), tuple(s.residual_rms for s in scores),
                          tuple(float(np.ptp(c)) for c in covered), tuple(float(c.min()) for c in covered),
                          tuple(float(c.max()) for c in covered), tuple(s.n_samples for s in scores))


def revolute_estimates(calibration: BedCalibration, data: SweepData, **overrides: Any) -> list[JointOutput]:
    """The joint estimator's output for every sample (lengths from Eq 4.2, then the node's estimator).

    Args:
        calibration: a revolute calibration.
        data: the samples.
        overrides: ``joint_estimator`` parameters on top of the calibration's (e.g. ``compensate=False``).
    """
    if calibration.lengths is None or calibration.revolute is None:
        raise ExperimentConfigError(f"a revolute calibration is needed, got a {calibration.kind.value} one")
    parameters = estimator_parameters(calibration_parameters(calibration)["joint_estimator"] | overrides)
    estimator = JointEstimator(config_from_parameters(parameters))
    lengths = _lengths(calibration.lengths, data)
    return [estimator.step(t, length, p) for t, length, p in zip(data.time_s, lengths, data.pressure_pa)]


class LoadedLengthCheck(NamedTuple):
    """Muscle 1 carrying an extra ``mass_kg`` g through the pulley (seed §4.3's 5 kg end load).

    Attributes:
        mass_kg: the load. mean_error_m: mean (estimated - true) muscle-1 length (m), as §4.3's
            per-condition mean. sd_error_m: its standard deviation (m).
        joint_mean_error_m: mean error of the muscle-1 contraction against the joint side,
            ``x1 = l1,n - l1`` vs ``r alpha`` (quasi-static taut samples, no compensation: what
            the seed's carriage-side string potentiometer saw). compensated_joint_mean_error_m:
            the same after removing the Eq 5.3 stretch ``F1/k1`` (Eq 5.5 force).
        n_samples: valid muscle-1 samples.
    """

    mass_kg: float
    mean_error_m: float
    sd_error_m: float
    joint_mean_error_m: float
    compensated_joint_mean_error_m: float
    n_samples: int


def loaded_length_check(calibration: BedCalibration, mass_kg: float = 5.0, schedule: Schedule | None = None,
                        seed: int = 1, sample_period_s: float = 0.02) -> LoadedLengthCheck:
    """Length error with muscle 1 loaded by ``mass_kg`` (torque ``-m g r`` on the joint).

    The seed's stand hung the mass on the muscle's carriage and drove "the same pressure sequence
    used in the calibration" (§4.2.3.1); here the mass acts through the pulley of the revolute joint
    (so muscle 1 carries ``m g`` more than muscle 2) and ``schedule`` (default: the §5.2.2 grid with
    muscle 1 at the upper levels, 5 s holds) drives the muscles.
    """
    torque = -mass_kg * STANDARD_GRAVITY_M_S2 * PULLEY_RADIUS_M
    if schedule is None:
        schedule = pressure_grid_schedule(SEED_GRID_LEVELS_PA[2:], 5.0, torque)
    else:
        schedule = Schedule(schedule.times_s, schedule.commands_pa, (LoadEvent(0.0, {"load_torque_n_m": torque}),))
    data = _revolute_sweep(schedule, seed, sample_period_s)
    outputs = revolute_estimates(calibration, data)
    assert calibration.lengths is not None and calibration.revolute is not None
    length_1 = _lengths(calibration.lengths, data)[:, 0]
    error = length_1 - data.length_m[:, 0]
    quiet = _quiet_taut(data)
    x1 = calibration.revolute.neutral_lengths_m[0] - length_1  # Eq 5.1
    joint = (x1 - PULLEY_RADIUS_M * data.column("alpha"))[quiet]
    stretch = np.array([o.connection_stretch_m[0] for o in outputs])[quiet]
    finite = np.isfinite(error)
    return LoadedLengthCheck(mass_kg, float(np.mean(error[finite])), float(np.std(error[finite])),
                             float(np.nanmean(joint)), float(np.nanmean(joint - stretch)), int(finite.sum()))


def _quiet_taut(data: SweepData) -> NDArray[np.bool_]:
    rate = data.truth_rate[:, data.truth_names.index("alpha")]
    tension = np.column_stack([data.column("cable_tension_1"), data.column("cable_tension_2")])
    return (np.abs(rate) < _STATIC_RATE_RAD_PER_S) & np.all(tension > _TAUT_TENSION_N, axis=1)


class LoadTorqueCheck(NamedTuple):
    """Steady-state angle errors under one load torque (rad; RMS over the last half of each hold).

    Attributes:
        load_torque_n_m: the load.
        compensated_rms_rad: fused estimate with the Eq 5.3 compensation (the estimator's default).
        uncompensated_rms_rad: fused ``alpha = mean(x_i) / r``.
        actuator_uncompensated_mean_rad: per actuator ``x_i / r - alpha``, mean (rad), (2,).
        actuator_compensated_mean_rad: per actuator, compensated, mean (rad), (2,).
    """

    load_torque_n_m: float
    compensated_rms_rad: float
    uncompensated_rms_rad: float
    actuator_uncompensated_mean_rad: tuple[float, float]
    actuator_compensated_mean_rad: tuple[float, float]


def _rms(values: FloatArray) -> float:
    finite = values[np.isfinite(values)]
    return float(np.sqrt(np.mean(finite**2))) if finite.size else math.nan


def load_torque_check(calibration: BedCalibration, load_torque_n_m: float, n_steps: int = 21, hold_s: float = 10.0,
                      seed: int = 1, sample_period_s: float = 0.02) -> LoadTorqueCheck:
    """The step protocol under ``load_torque_n_m``; estimate errors with and without Eq 5.3 (seed §5.2.5)."""
    hold = float(hold_s)
    data = _revolute_sweep(pressure_step_schedule(n_steps, hold, load_torque_n_m), seed, sample_period_s)
    steady = _steady(data.time_s, hold)
    alpha = data.column("alpha")[steady]
    # without compensation the two muscles' angles disagree by more than the fault threshold: judge
    # both estimates without fault detection (it would drop the actuators it blames)
    runs = {flag: [o for o, keep in zip(revolute_estimates(calibration, data, compensate=flag,
                                                           fault_detection=False), steady) if keep]
            for flag in (True, False)}

    def fused(flag: bool) -> FloatArray:
        return np.array([o.position[0] for o in runs[flag]]) - alpha

    def per_actuator(flag: bool) -> tuple[float, float]:
        errors = np.array([o.actuator_position for o in runs[flag]]) - alpha[:, None]
        return float(np.nanmean(errors[:, 0])), float(np.nanmean(errors[:, 1]))

    return LoadTorqueCheck(load_torque_n_m, _rms(fused(True)), _rms(fused(False)), per_actuator(False),
                           per_actuator(True))


class FaultCheck(NamedTuple):
    """A bias on one coil during the step protocol (§7.2).

    Attributes:
        bias_h: inductance added to the biased coil (H). biased_channel: its index.
        onset_s: when the bias appears (sweep time, s).
        detection_delay_s: from the onset to the first scan that flags the biased channel (NaN: never).
        other_flagged: True if the monitor ever flagged a healthy channel in the biased run.
        healthy_rms_rad: fused estimate of the unbiased run, steady samples after the detection.
        faulty_rms_rad: fused estimate of the biased run (from the remaining sensor), same samples.
        remaining_healthy_rms_rad: the remaining sensor's own angle (Eq 5.3) in the unbiased run, same samples.
        unprotected_rms_rad: the biased run without fault detection (the bias enters the fused angle).
    """

    bias_h: float
    biased_channel: int
    onset_s: float
    detection_delay_s: float
    other_flagged: bool
    healthy_rms_rad: float
    faulty_rms_rad: float
    remaining_healthy_rms_rad: float
    unprotected_rms_rad: float


def fault_check(calibration: BedCalibration, bias_h: float = 0.3e-6, biased_channel: int = 0, n_steps: int = 6,
                hold_s: float = 5.0, onset_s: float | None = None, seed: int = 2,
                sample_period_s: float = 0.005) -> FaultCheck:
    """Bias one coil from ``onset_s`` (default: in the steady part of the second step) and judge.

    The bias is added to the inductance the emulated chip reads (metal next to a coil shifts its
    inductance); the plant's truth is untouched. The same schedule is run twice with the same
    seeds, healthy and biased (the open-loop plant moves identically), so that the healthy and
    faulty errors are taken over the same samples: the steady parts after the detection.
    """
    onset = 1.75 * hold_s if onset_s is None else onset_s
    bias = np.zeros(2)
    bias[biased_channel] = bias_h
    schedule = pressure_step_schedule(n_steps, hold_s)
    healthy_data = _revolute_sweep(schedule, seed, sample_period_s)
    data = _revolute_sweep(schedule, seed, sample_period_s, coil_bias=lambda t: bias if t >= onset else np.zeros(2))
    protected = revolute_estimates(calibration, data)
    # flagged by the monitor (a NaN input is unhealthy too, but not a detection)
    flags = np.array([~o.actuator_healthy & np.isfinite(o.actuator_position) for o in protected])
    detected = np.flatnonzero(flags[:, biased_channel] & (data.time_s >= onset))
    delay = float(data.time_s[detected[0]] - onset) if detected.size else math.nan
    after = _steady(data.time_s, hold_s) & (data.time_s >= onset + (delay if math.isfinite(delay) else 0.0))
    alpha = data.column("alpha")

    def error(outputs: list[JointOutput], column: int | None = None) -> float:
        angle = [o.position[0] if column is None else o.actuator_position[column] for o in outputs]
        return _rms(np.array(angle)[after] - alpha[after])

    healthy = revolute_estimates(calibration, healthy_data)
    return FaultCheck(bias_h, biased_channel, onset, delay, bool(np.any(np.delete(flags, biased_channel, axis=1))),
                      error(healthy), error(protected), error(healthy, 1 - biased_channel),
                      error(revolute_estimates(calibration, data, fault_detection=False)))


# --- bellows joint -------------------------------------------------------------------------


#: The plate position columns of the bellows bed's motion capture (§6.4.2's Optitrack).
BELLOWS_MOCAP_COLUMNS: tuple[str, str, str] = ("x_mocap", "y_mocap", "z_mocap")


def bellows_targets(data: SweepData, halves: HalfTargets = HalfTargets.POSE) -> dict[str, FloatArray]:
    """Per-half calibration targets ``u_a, v_a, u_b, v_b`` (rad, (N,)) from the sweep's instruments.

    ``halves`` picks the derivation (:func:`~softinduct_ros.estimation.halves.calibration_halves`):
    the seed's IMU split (§6.4.1) or the IMU orientation plus the motion-capture plate position
    (``x_mocap, y_mocap, z_mocap``), solved as two constant-curvature halves (Eq 6.2). The true
    half angles the simulator also records are never used.
    """
    position = np.column_stack([data.column(c) for c in BELLOWS_MOCAP_COLUMNS]) if halves is HalfTargets.POSE else None
    return calibration_halves(halves, data.column("u_imu"), data.column("v_imu"), position)


def fit_bellows(data: SweepData, sensors: int, halves: HalfTargets = HalfTargets.POSE) -> BellowsCalibration:
    """Table 6.3 models (``sensors`` 2 or 1 per component) on a bellows calibration sweep.

    Args:
        data: the calibration sweep.
        sensors: 2 (two-sensor) or 1 (single-sensor) polynomials.
        halves: the calibration targets (:func:`bellows_targets`); the pose-derived ones by default.
            Measured on the full protocols (three §6.4.2 trials, two-sensor): lateral error
            -0.02/0.03/0.01 mm with them, 2.09/2.15/2.12 mm with the IMU split (its targets are off
            the true halves by 1.23 deg RMS where the loaded arm bends the proximal half ~10 %
            less); Table 6.3 RMSE 0.071 vs 0.193 deg (one-sensor 0.175 vs 0.219 deg).
    """
    targets = bellows_targets(data, halves)
    keep = np.all(np.isfinite(data.inductance_h), axis=1) & np.all(
        np.isfinite(np.column_stack(list(targets.values()))), axis=1)
    channels = {name: data.inductance_h[keep, i] for i, name in enumerate(data.channel_names)}
    return fit_bellows_calibration(channels, {k: v[keep] for k, v in targets.items()}, sensors=sensors)


def _bellows_outputs(calibration: BellowsCalibration, data: SweepData) -> FloatArray:
    """``(N, 4)`` halves ``u_a, v_a, u_b, v_b`` estimated per sample (NaN where invalid)."""
    rows = [estimate_bellows(calibration, data.channel_names, h) for h in data.inductance_h]
    return np.array([(e.u_a, e.v_a, e.u_b, e.v_b) for e in rows])


class BellowsOrientationCheck(NamedTuple):
    """Table 6.3 verification: tip-orientation error against the IMU (inner product of tip axes).

    Attributes:
        sensors: 2 (two-sensor) or 1 (single-sensor) polynomials.
        rmse_rad: RMS of the angle between estimated and IMU tip axes.
        invalid_fraction: samples outside the calibrated inductance range.
        n_samples: valid verification samples.
    """

    sensors: int
    rmse_rad: float
    invalid_fraction: float
    n_samples: int


def bellows_orientation_check(calibration_data: SweepData, verification_data: SweepData, sensors: int = 2,
                              halves: HalfTargets = HalfTargets.POSE) -> BellowsOrientationCheck:
    """Fit on ``calibration_data`` (targets ``halves``), score on ``verification_data`` as Table 6.3 does (§6.4.1).

    The reference is the IMU's tip axis whatever the targets (the IMU split composes to exactly
    the IMU's rotation: both halves turn about the same axis).
    """
    calibration = fit_bellows(calibration_data, sensors, halves)
    estimated = _bellows_outputs(calibration, verification_data)
    true_halves = imu_split_halves(verification_data.column("u_imu"), verification_data.column("v_imu"))
    valid = np.all(np.isfinite(estimated), axis=1)
    errors = orientation_error_rad(estimated[valid], true_halves[valid], calibration.cable_length_m)
    return BellowsOrientationCheck(sensors, _rms(errors), float(np.mean(~valid)), int(valid.sum()))


class LateralCheck(NamedTuple):
    """§6.4.2 final condition (levelled, displaced), averaged over the last ``window_s`` of each trial.

    Attributes:
        true_offset_m: motion-capture x per trial (m).
        split_joint_error_m: split-joint estimate (two halves, Eq 6.2) minus truth, per trial (m).
        imu_error_m: constant-curvature estimate from the IMU orientation minus truth (the seed's "IMU"
            estimate), per trial (m).
        orientation_only_error_m: the same from the inductance tip orientation alone (m).
        v_error_rad: inductance tip ``v`` minus IMU ``v``, per trial (rad).
    """

    true_offset_m: tuple[float, ...]
    split_joint_error_m: tuple[float, ...]
    imu_error_m: tuple[float, ...]
    orientation_only_error_m: tuple[float, ...]
    v_error_rad: tuple[float, ...]


def lateral_check(calibration: BellowsCalibration, data: SweepData, window_s: float = 2.0) -> LateralCheck:
    """Score the lateral estimates of a lateral sweep (``collect_sweep(BedKind.BELLOWS, ProtocolKind.LATERAL)``)."""
    halves = _bellows_outputs(calibration, data)
    h = calibration.cable_length_m
    split = split_joint_offset_m(*halves.T, cable_length_m=h)[:, 0]
    tips = [estimate_bellows(calibration, data.channel_names, x) for x in data.inductance_h]
    tip_u, tip_v = np.array([e.tip_u for e in tips]), np.array([e.tip_v for e in tips])
    orientation_only = constant_curvature_offset_m(tip_u, tip_v, h)[:, 0]
    imu = constant_curvature_offset_m(data.column("u_imu"), data.column("v_imu"), h)[:, 0]
    truth, v_imu = data.column("x_mocap"), data.column("v_imu")
    rows = []
    for end in lateral_levelled_times_s():
        keep = (data.time_s > end - window_s) & (data.time_s <= end)
        if np.count_nonzero(keep) == 0:
            continue
        true = float(np.mean(truth[keep]))
        rows.append((true, float(np.nanmean(split[keep])) - true, float(np.mean(imu[keep])) - true,
                     float(np.nanmean(orientation_only[keep])) - true, float(np.nanmean(tip_v[keep] - v_imu[keep]))))
    if not rows:
        raise ExperimentConfigError(f"the lateral sweep ({data.time_s[-1]:.1f} s) ends before the first levelled "
                                    f"condition; run at least {LATERAL_TRIAL_S:g} s")
    return LateralCheck(*(tuple(column) for column in zip(*rows)))
