"""Calibrating a simulated bed from its calibration sweep, as the seed did (never from the plant model).

:func:`collect_sweep` runs a scripted protocol (:func:`~softinduct_ros.sim.protocols.schedule_for`)
and samples the emulated LDC1614 (:class:`~softinduct_ros.experiments.sensing.EmulatedLdc`), the
measured pressures and the bed's instruments. :func:`calibrate` fits, per bed:

- revolute (§5.2.2): per muscle ``l = a L + b`` (Eq 4.2 / 5.2) against the true length, on the
  §5.2.2 pressure grid only (the seed's stroke; :func:`calibrate`); the
  neutral lengths and connection compliances of Eq 5.3 from the encoder angle and the cable
  tension (``l1 + r alpha = l1,n - F1/k1``, ``l2 - r alpha = l2,n - F2/k2``, quasi-static taut
  samples); the Eq 5.5 force polynomial per muscle from the measured pressure and the *estimated*
  length against the cable tension;
- continuum (§5.3.2): lengths as above, Eq 5.11 (tip angle from both inductances) and the
  feed-forward line Eq 5.13 (angle on the measured pressure difference) against the camera;
- bellows (§6.4.1): the two-sensor 4th-order polynomials of Table 6.3 against the IMU, with
  ``u_a = u_b = u_imu / 2`` as in the seed, and ``a_p`` (Pa/rad: ``Delta P_2`` on ``u``, 0 kg part).

:func:`verify` runs the verification protocol and scores the calibration against the truth.
:func:`write_parameters` / :func:`read_parameters` store the result as one ROS params file with a
``calibration``, ``joint_estimator`` and ``controller`` section (the nodes' parameter names).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from softinduct_ros.estimation.bellows import BellowsCalibration, estimate_bellows, fit_bellows_calibration
from softinduct_ros.estimation.configuration import (
    continuum_model,
    estimator_parameters,
    force_parameters,
    revolute_config,
    revolute_parameters,
)
from softinduct_ros.estimation.continuum import angle_from_inductances
from softinduct_ros.estimation.fits import (
    CalibrationModel,
    ModelKind,
    fit_model,
    force_polynomial_from_model,
    read_ros_parameters,
)
from softinduct_ros.estimation.halves import HalfTargets, calibration_halves
from softinduct_ros.estimation.lengths import LengthCalibration, lengths_from_scan
from softinduct_ros.estimation.revolute import RevoluteConfig, estimate_revolute
from softinduct_ros.experiments.errors import ExperimentConfigError, ExperimentError
from softinduct_ros.experiments.sensing import CHANNEL_NAMES, EmulatedLdc
from softinduct_ros.models.mckibben import (
    ACTUATOR_1_CALIBRATION,
    ACTUATOR_2_CALIBRATION,
    PULLEY_RADIUS_M,
    SEED_ACTIVE_LENGTH_M,
)
from softinduct_ros.paramfile import dump_parameters, nest_parameters
from softinduct_ros.sim.plant import Observation, PlantModel
from softinduct_ros.sim.protocols import BedKind, ProtocolKind, Schedule, operator_for, schedule_for
from softinduct_ros.sim.runner import Controller, RunOptions, build_bed, run

__all__ = [
    "REVOLUTE_GRID_S",
    "BedCalibration",
    "CoilBias",
    "SweepData",
    "calibrate",
    "calibration_parameters",
    "collect_schedule",
    "collect_sweep",
    "fit_lengths",
    "read_parameters",
    "rows_from",
    "verify",
    "write_parameters",
]

FloatArray = NDArray[np.float64]
CoilBias = Callable[[float], FloatArray]
"""Inductance (H, one per channel) added to the coils the chip reads, as a function of sweep time (s)."""
#: Quasi-static samples for the Eq 5.3 / 5.5 fits: joint rate below this (rad/s), tension above (N).
_STATIC_RATE_RAD_PER_S = 0.05
_TAUT_TENSION_N = 2.0
#: Bellows calibration: the first segment of the protocol is the 0 kg one (a_p is fitted on it).
_BELLOWS_SEGMENT_S = 660.0
#: Revolute calibration: the §5.2.2 pressure grid starts here (Eq 5.2 is fitted on it, as in the seed).
REVOLUTE_GRID_S: float = 610.0


class SweepData(NamedTuple):
    """Samples of a sweep; time along axis 0.

    Attributes:
        time_s: (N,). inductance_h: emulated LDC1614 scan, (N, C), NaN where flagged.
        error_flags: (N, C). channel_names: (C,). pressure_pa: measured, (N, A).
        truth: the bed's truth positions, (N, T); truth_rate: their rates; truth_names: (T,).
        length_m: true actuator lengths, (N, A).
    """

    time_s: FloatArray
    inductance_h: FloatArray
    error_flags: NDArray[np.uint8]
    channel_names: tuple[str, ...]
    pressure_pa: FloatArray
    truth: FloatArray
    truth_rate: FloatArray
    truth_names: tuple[str, ...]
    length_m: FloatArray

    def column(self, name: str) -> FloatArray:
        """One truth column by name."""
        return self.truth[:, self.truth_names.index(name)]


class _SweepSampler:
    """Closed-loop hook that replays a schedule and samples the sensors every ``period_s``.

    ``operator`` (optional) replaces the schedule's valve commands (a protocol's human part,
    :func:`~softinduct_ros.sim.protocols.operator_for`); ``coil_bias`` (optional) changes the
    coil inductances the chip sees (the observation's ``coil_inductance_h``; e.g. metal next to a
    coil), never the recorded truth.
    """

    def __init__(self, sensor: EmulatedLdc, schedule: Schedule, start_s: float, period_s: float,
                 operator: Controller | None = None, coil_bias: CoilBias | None = None) -> None:
        self.sensor, self.schedule, self.start_s, self.period_s = sensor, schedule, start_s, period_s
        self.operator, self.coil_bias = operator, coil_bias
        self.rows: list[tuple[Observation, Any]] = []
        self._next_s = start_s

    def __call__(self, observation: Observation) -> FloatArray:
        if observation.time_s + 1e-12 >= self._next_s:
            sensed = observation if self.coil_bias is None else observation._replace(
                coil_inductance_h=observation.coil_inductance_h + self.coil_bias(observation.time_s - self.start_s))
            self.rows.append((observation, self.sensor.scan(sensed)))
            self._next_s += self.period_s
        if self.operator is not None:
            return np.asarray(self.operator(observation), dtype=float)
        return self.schedule.command_at(observation.time_s - self.start_s)

    def data(self) -> SweepData:
        obs = [o for o, _ in self.rows]
        return SweepData(
            np.array([o.time_s for o in obs]) - self.start_s, np.array([s.inductance_h for _, s in self.rows]),
            np.array([s.error_flags for _, s in self.rows]), self.sensor.channel_names,
            np.array([o.pressure_pa for o in obs]), np.array([o.truth_position for o in obs]),
            np.array([o.truth_velocity for o in obs]), obs[0].truth_names, np.array([o.actuator_length_m for o in obs]))


def collect_sweep(kind: BedKind, protocol: ProtocolKind, seed: int = 0, sample_period_s: float = 0.02,
                  duration_s: float | None = None, *, coil_play_rad: float = 0.0) -> SweepData:
    """Run ``protocol`` on a fresh bed and sample it (see :class:`SweepData`).

    ``coil_play_rad``: the bellows coils' play (:func:`~softinduct_ros.sim.runner.build_bed`).

    Raises:
        ExperimentError: the sweep gave fewer than 100 samples.
        SimConfigError: ``coil_play_rad`` for another bed, or out of range.
    """
    bed = build_bed(kind, seed, coil_play_rad=coil_play_rad)
    schedule = schedule_for(kind, protocol, bed.max_pressure_pa)
    return collect_schedule(kind, bed, schedule, seed, sample_period_s, duration_s,
                            operator=operator_for(kind, protocol), label=f"{kind.value} {protocol.value}")


def collect_schedule(kind: BedKind, bed: PlantModel, schedule: Schedule, seed: int = 0, sample_period_s: float = 0.02,
                     duration_s: float | None = None, *, operator: Controller | None = None,
                     coil_bias: CoilBias | None = None, label: str = "schedule") -> SweepData:
    """Run ``schedule`` on ``bed`` (from its current state) and sample it (see :class:`SweepData`).

    Args:
        kind: the bed's kind (channel names, chip configuration).
        bed: the plant, e.g. from :func:`~softinduct_ros.sim.runner.build_bed`.
        schedule: valve commands and load events; ``operator`` (if given) commands the valves instead.
        seed: the emulated chip's noise seed.
        sample_period_s: sampling period (s).
        duration_s: simulated time (s); None = the schedule's duration.
        operator: closed-loop valve commands (e.g. the §6.4.2 levelling operator).
        coil_bias: ``time_s -> (C,)`` inductance added to the coils the chip reads (H).
        label: names the run in errors.

    Raises:
        ExperimentError: the run gave fewer than 100 samples.
    """
    sampler = _SweepSampler(EmulatedLdc(kind, bed, seed), schedule, bed.time_s, sample_period_s, operator, coil_bias)
    run(bed, schedule, RunOptions(duration_s=duration_s or schedule.duration_s), controller=sampler)
    if len(sampler.rows) < 100:
        raise ExperimentError(f"{label} sweep gave {len(sampler.rows)} samples; run >= 100 "
                              f"sample periods ({100 * sample_period_s:g} s)")
    return sampler.data()


@dataclass(frozen=True)
class BedCalibration:
    """What the closed loop needs from a calibration (the seed's fitted quantities).

    Attributes:
        kind: the bed.
        lengths: Eq 4.2 per muscle (revolute, continuum), else None.
        revolute: estimator parameters: neutral lengths, compliances (Eq 5.3), Eq 5.5 polynomials.
        continuum_model: Eq 5.11 (continuum).
        feedforward: Eq 5.13 ``(a_cp rad/Pa, b_cp rad)`` (continuum).
        bellows: Table 6.3 models (bellows).
        pressure_per_angle_pa_per_rad: bellows ``a_p`` fitted on the 0 kg data (NaN if not fitted).
        scores: fit figures (name -> value, SI units) for the report.
    """

    kind: BedKind
    lengths: LengthCalibration | None = None
    revolute: RevoluteConfig | None = None
    continuum_model: CalibrationModel | None = None
    feedforward: tuple[float, float] | None = None
    bellows: BellowsCalibration | None = None
    pressure_per_angle_pa_per_rad: float = math.nan
    scores: Mapping[str, float] | None = None


def _finite_rows(*arrays: FloatArray) -> NDArray[np.bool_]:
    keep = np.ones(len(arrays[0]), dtype=bool)
    for array in arrays:
        keep &= np.all(np.isfinite(array.reshape(len(array), -1)), axis=1)
    return keep


def _linear(x: FloatArray, y: FloatArray, name: str, units: tuple[str, str]) -> CalibrationModel:
    keep = _finite_rows(x, y)
    return fit_model(ModelKind.LINEAR, x[keep], y[keep], input_names=(name,), target_name=f"{name}_fit",
                     input_units=(units[0],), target_unit=units[1])


def fit_lengths(data: SweepData, range_data: SweepData | None = None) -> LengthCalibration:
    """Eq 4.2 per muscle: true length on the scanned inductance (the ``muscle-length`` preset).

    Args:
        data: the samples the line is fitted on.
        range_data: the samples whose inductance span becomes the calibrated input range
            (default ``data``). :func:`calibrate` fits the revolute muscles on the seed's pressure
            grid but gives them the whole sweep's span, vented muscle included, as Ch IV's
            calibration ran from the relaxed 290 mm to 232.5 mm: with the grid's span alone a
            vented muscle reads out of range and the closed loop can never start.
    """
    models = []
    for i, channel in enumerate(data.channel_names):
        keep = _finite_rows(data.inductance_h[:, i], data.length_m[:, i]) & (data.error_flags[:, i] == 0)
        model = fit_model(ModelKind.LINEAR, data.inductance_h[keep, i], data.length_m[keep, i],
                          input_names=(channel,), target_name=f"length_{channel}", input_units=("H",),
                          target_unit="m")
        if range_data is not None:
            span = range_data.inductance_h[(range_data.error_flags[:, i] == 0)
                                           & np.isfinite(range_data.inductance_h[:, i]), i]
            model = replace(model, input_min=(float(min(span.min(), model.input_min[0])),),
                            input_max=(float(max(span.max(), model.input_max[0])),))
        models.append(model)
    return LengthCalibration.from_models(data.channel_names, models)


def _estimated_lengths(lengths: LengthCalibration, data: SweepData) -> FloatArray:
    return np.array([lengths_from_scan(lengths, data.channel_names, h, f).length_m
                     for h, f in zip(data.inductance_h, data.error_flags)])


def _fit_revolute(data: SweepData, lengths: LengthCalibration) -> tuple[RevoluteConfig, dict[str, float]]:
    """Eq 5.3 neutral lengths and compliances, Eq 5.5 polynomials (module docstring)."""
    est = _estimated_lengths(lengths, data)
    alpha, rate = data.column("alpha_encoder"), data.truth_rate[:, data.truth_names.index("alpha")]
    static = np.abs(rate) < _STATIC_RATE_RAD_PER_S
    neutral, compliance, polys, scores = [], [], [], {}
    for i, sign in enumerate((1.0, -1.0)):
        tension = data.column(f"cable_tension_{i + 1}")
        keep = static & (tension > _TAUT_TENSION_N)
        line = _linear(tension[keep], est[keep, i] + sign * PULLEY_RADIUS_M * alpha[keep], "force", ("N", "m"))
        if not -line.coefficients[0] > 0.0:
            raise ExperimentError(
                f"connection compliance of muscle {i + 1} fitted as {-line.coefficients[0]:.3g} m/N (must be > 0): "
                "the sweep lacks tension changes at fixed angles; run the whole calibration protocol (load steps)")
        neutral.append(line.coefficients[1])
        compliance.append(-line.coefficients[0])
        eps = (SEED_ACTIVE_LENGTH_M - est[keep, i]) / SEED_ACTIVE_LENGTH_M
        inputs = np.column_stack([data.pressure_pa[keep, i], eps])
        ok = _finite_rows(inputs, tension[keep])
        force = fit_model(ModelKind.FORCE, inputs[ok], tension[keep][ok], input_names=("pressure", "epsilon"),
                          target_name=f"force_{i + 1}", input_units=("Pa", "1"), target_unit="N")
        polys.append(force_polynomial_from_model(force, SEED_ACTIVE_LENGTH_M))
        scores |= {f"force_{i + 1}_rms_n": force.residual_rms, f"force_{i + 1}_r_squared": force.r_squared,
                   f"stretch_{i + 1}_rms_m": line.residual_rms}
    calibrations = (replace(ACTUATOR_1_CALIBRATION, compliance_m_per_n=compliance[0]),
                    replace(ACTUATOR_2_CALIBRATION, compliance_m_per_n=compliance[1]))
    return RevoluteConfig(tuple(neutral), calibrations, tuple(polys)), scores  # type: ignore[arg-type]


def _fit_continuum(data: SweepData) -> tuple[CalibrationModel, tuple[float, float], dict[str, float]]:
    """Eq 5.11 on both inductances and Eq 5.13 on the measured pressure difference, vs the camera."""
    camera = data.column("alpha_camera")
    keep = _finite_rows(data.inductance_h, camera)
    model = fit_model(ModelKind.LINEAR2, data.inductance_h[keep], camera[keep], input_names=data.channel_names,
                      target_name="alpha", input_units=("H", "H"), target_unit="rad")
    line = _linear(data.pressure_pa[:, 0] - data.pressure_pa[:, 1], camera, "delta_pressure", ("Pa", "rad"))
    scores = {"eq_5_11_rms_rad": model.residual_rms, "eq_5_11_r_squared": model.r_squared,
              "eq_5_13_rms_rad": line.residual_rms, "eq_5_13_r_squared": line.r_squared}
    return model, (line.coefficients[0], line.coefficients[1]), scores


def _fit_bellows(data: SweepData) -> tuple[BellowsCalibration, float, dict[str, float]]:
    """Table 6.3 two-sensor models on per-half targets from the IMU and motion-capture tip pose
    (:func:`~softinduct_ros.estimation.halves.calibration_halves`, as ``softinduct calibrate``'s
    default ``--halves pose``); ``a_p`` on the 0 kg segment."""
    u, v = data.column("u_imu"), data.column("v_imu")
    plate = np.column_stack([data.column(name) for name in ("x_mocap", "y_mocap", "z_mocap")])
    targets = calibration_halves(HalfTargets.POSE, u, v, plate)
    keep = _finite_rows(data.inductance_h, *targets.values())
    channels = {name: data.inductance_h[keep, i] for i, name in enumerate(data.channel_names)}
    calibration = fit_bellows_calibration(channels, {k: t[keep] for k, t in targets.items()}, sensors=2)
    zero_kg = data.time_s < _BELLOWS_SEGMENT_S
    delta_2 = (data.pressure_pa[:, 1] - data.pressure_pa[:, 3]) / 2.0
    line = _linear(u[zero_kg], delta_2[zero_kg], "u", ("rad", "Pa"))
    scores = {f"{t}_rms_rad": m.residual_rms for t, m in calibration.models.items()}
    return calibration, line.coefficients[0], scores


def rows_from(data: SweepData, start_s: float) -> SweepData:
    """The samples of ``data`` at or after ``start_s`` (sweep time, s)."""
    keep = data.time_s >= start_s
    return data._replace(**{name: value[keep] for name, value in data._asdict().items()
                            if isinstance(value, np.ndarray)})


def _length_rows(kind: BedKind, data: SweepData, length_start_s: float | None) -> SweepData:
    """The part of the sweep Eq 4.2 / 5.2 is fitted on (:func:`calibrate`)."""
    start = (REVOLUTE_GRID_S if kind is BedKind.REVOLUTE else 0.0) if length_start_s is None else length_start_s
    part = rows_from(data, start)
    if len(part.time_s) < 100:
        raise ExperimentError(f"{kind.value} sweep has {len(part.time_s)} samples after {start:g} s for the Eq 5.2 "
                              "length fit (>= 100 needed); run the whole calibration protocol or pass length_start_s")
    return part


def calibrate(kind: BedKind, data: SweepData, length_start_s: float | None = None) -> BedCalibration:
    """Fit the bed's calibration from its sweep (module docstring).

    Args:
        kind: the bed.
        data: its calibration sweep.
        length_start_s: Eq 4.2 / 5.2 are fitted on the samples from this sweep time on (s).
            None: the revolute joint's §5.2.2 pressure grid (from 610 s of its calibration
            protocol), where the seed identified Table 5.1's Eq 5.2 ("the data from these
            experiments", 0.1-0.31 MPa: about 54 mm of stroke, 232-286 mm, against Ch IV's
            57 mm, 290 -> 232.5 mm, §4.2.2); the whole sweep for the continuum.

    Raises:
        CalibrationFitError: the sweep does not cover what a fit needs.
        ExperimentError: fewer than 100 samples for the length fit.
    """
    if kind is BedKind.BELLOWS:
        bellows, a_p, scores = _fit_bellows(data)
        return BedCalibration(kind, bellows=bellows, pressure_per_angle_pa_per_rad=a_p, scores=scores)
    lengths = fit_lengths(_length_rows(kind, data, length_start_s), range_data=data)
    if kind is BedKind.REVOLUTE:
        revolute, scores = _fit_revolute(data, lengths)
        return BedCalibration(kind, lengths=lengths, revolute=revolute, scores=scores)
    model, feedforward, scores = _fit_continuum(data)
    return BedCalibration(kind, lengths=lengths, continuum_model=model, feedforward=feedforward, scores=scores)


def _rms(error: FloatArray) -> float:
    rows = np.asarray(error, dtype=float).reshape(len(error), -1)
    rows = rows[np.all(np.isfinite(rows), axis=1)]
    return float(np.sqrt(np.mean(np.sum(rows**2, axis=1)))) if rows.size else math.nan


def _revolute_estimates(calibration: BedCalibration, data: SweepData) -> tuple[FloatArray, FloatArray]:
    assert calibration.lengths is not None and calibration.revolute is not None
    est = _estimated_lengths(calibration.lengths, data)
    out = [estimate_revolute(calibration.revolute, l, p) for l, p in zip(est, data.pressure_pa)]
    return np.array([o.angle_rad for o in out]), np.array([o.force_n for o in out])


def verify(calibration: BedCalibration, data: SweepData) -> dict[str, float]:
    """Errors of the calibration on held-out (verification) data: RMS, SI units."""
    kind = calibration.kind
    if kind is BedKind.BELLOWS:
        assert calibration.bellows is not None
        tips = [estimate_bellows(calibration.bellows, data.channel_names, h) for h in data.inductance_h]
        tip = np.array([(e.tip_u, e.tip_v) for e in tips])
        truth = np.column_stack([data.column("u_imu"), data.column("v_imu")])
        return {"tip_orientation_rms_rad": _rms(tip - truth), "invalid_fraction": float(np.mean(~np.isfinite(tip[:, 0])))}
    assert calibration.lengths is not None
    scores = {"length_rms_m": _rms(_estimated_lengths(calibration.lengths, data) - data.length_m)}
    if kind is BedKind.REVOLUTE:
        angle, force = _revolute_estimates(calibration, data)
        tension = np.column_stack([data.column("cable_tension_1"), data.column("cable_tension_2")])
        return scores | {"angle_rms_rad": _rms(angle - data.column("alpha")),
                         "force_rms_n": _rms((force - tension)[np.all(tension > _TAUT_TENSION_N, axis=1)])}
    assert calibration.continuum_model is not None
    angle = np.array([angle_from_inductances(calibration.continuum_model, h).angle_rad for h in data.inductance_h])
    return scores | {"angle_rms_rad": _rms(angle - data.column("alpha"))}


# --- parameter files -------------------------------------------------------------------------


def _estimator_parameters(calibration: BedCalibration) -> dict[str, Any]:
    kind = calibration.kind
    if kind is BedKind.BELLOWS:
        assert calibration.bellows is not None
        return {"mode": "bellows", "input_names": list(CHANNEL_NAMES[kind]), **calibration.bellows.to_parameters()}
    if kind is BedKind.CONTINUUM:
        model = calibration.continuum_model
        assert model is not None
        return {"mode": "continuum_inductance", "input_names": list(model.input_names),
                "continuum_coefficients": list(model.coefficients),
                "continuum_min_inductance_h": list(model.input_min), "continuum_max_inductance_h": list(model.input_max)}
    rev = calibration.revolute
    assert rev is not None
    return {"mode": "revolute", **revolute_parameters(rev)}


def _controller_parameters(calibration: BedCalibration) -> dict[str, Any]:
    if calibration.revolute is not None:
        rev = calibration.revolute
        return {"revolute.neutral_length_m": list(rev.neutral_lengths_m),
                "revolute.compliance_m_per_n": [c.compliance_m_per_n for c in rev.calibrations],
                **force_parameters(rev.force_polynomials)}
    if calibration.feedforward is not None:
        return {"continuum.angle_per_pressure_rad_per_pa": calibration.feedforward[0],
                "continuum.angle_offset_rad": calibration.feedforward[1]}
    return {}


def calibration_parameters(calibration: BedCalibration) -> dict[str, dict[str, Any]]:
    """Flat parameters per node: ``calibration`` (lengths), ``joint_estimator``, ``controller``."""
    nodes = {"joint_estimator": _estimator_parameters(calibration), "controller": _controller_parameters(calibration)}
    if calibration.lengths is not None:
        nodes["calibration"] = calibration.lengths.to_parameters()
    return nodes


def write_parameters(path: Path | str, nodes: Mapping[str, Mapping[str, Any]], header: str = "") -> None:
    """Write several nodes' flat parameters as one ROS params file (``node: ros__parameters:``)."""
    document = {node: {"ros__parameters": nest_parameters(values)} for node, values in nodes.items()}
    comment = "".join(f"# {line}\n" for line in header.splitlines())
    Path(path).write_text(comment + dump_parameters(document), encoding="utf-8")


def read_parameters(path: Path | str, kind: BedKind) -> BedCalibration:
    """The calibration stored by :func:`write_parameters` for ``kind``.

    Raises:
        ExperimentConfigError: the file lacks a section or value the bed needs.
    """
    try:
        estimator = read_ros_parameters(path, "joint_estimator")
        if kind is BedKind.BELLOWS:
            return BedCalibration(kind, bellows=BellowsCalibration.from_parameters(estimator))
        lengths = LengthCalibration.from_parameters(read_ros_parameters(path, "calibration"))
        if kind is BedKind.REVOLUTE:
            return BedCalibration(kind, lengths=lengths, revolute=revolute_config(estimator_parameters(estimator)))
        controller = read_ros_parameters(path, "controller")
        feedforward = (float(controller["continuum.angle_per_pressure_rad_per_pa"]),
                       float(controller["continuum.angle_offset_rad"]))
        return BedCalibration(kind, lengths=lengths, continuum_model=continuum_model(estimator_parameters(estimator)),
                              feedforward=feedforward)
    except (KeyError, ValueError) as err:
        raise ExperimentConfigError(f"{path}: not a {kind.value} calibration ({err}); write one with "
                                    f"'softinduct simulate {kind.value} --calibrate-to FILE'") from err
