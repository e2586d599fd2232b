"""Per-bed wiring of the closed loop: which estimator, controller, safety limits and truth columns.

The same core objects, configured as the ROS nodes configure them
(``nodes/joint_estimator.py``, ``nodes/controller.py``, ``nodes/pneumatics.py`` and their
``config/*.yaml``):

- estimator (:class:`~softinduct_ros.estimation.joint.JointEstimator`): revolute from lengths and
  measured pressures with the 3rd-order 10 Hz Butterworth and the 5-point moving-average rate
  (§5.2.4); continuum from both inductances (Eq 5.11); bellows from the four circuits (Table 6.3)
  with the 10-sample regression rate (§6.4.3);
- controller: Table 5.3 gains per feedback type (``revolute_joint``: :data:`JOINT_GAIN_SCALE` times
  them, tuned) with the calibrated geometry and the inverse of the *calibrated* Eq 5.5 (revolute); ``k_c = 5 s^-1`` with the calibrated ``a_cp, b_cp``
  (continuum); ``a_p = 0.084 MPa/rad``, ``k_p = 2 s^-1``, ``k_d = 0`` (0 kg) / ``0.1`` (9 kg)
  (bellows). Any value can be overridden with the controller node's parameter names
  (``revolute.kp``, ``bellows.kd``, ...) from a params file;
- safety (:class:`~softinduct_ros.control.safety.PressureSafety`): the pneumatics node's
  defaults (2 MPa/s slew, 0.5 s watchdog, vent, reject over-limit) at the bed's pressure limit.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable, Mapping
from dataclasses import fields, replace
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from softinduct_ros.control.bellows import BellowsConfig, BellowsRateController
from softinduct_ros.control.continuum import ContinuumConfig, ContinuumFeedforwardController, ContinuumRateController
from softinduct_ros.control.pid import PidConfig
from softinduct_ros.control.revolute import (
    PRELOAD_PID,
    FeedbackSource,
    RevoluteGeometry,
    RevoluteJointConfig,
    RevoluteJointController,
    RevolutePidConfig,
    RevolutePidController,
    table_5_3_pid,
)
from softinduct_ros.control.safety import SafetyConfig
from softinduct_ros.estimation.joint import JointEstimatorConfig, JointMode, RateMethod
from softinduct_ros.experiments.calibrate_bed import BedCalibration
from softinduct_ros.experiments.errors import ExperimentConfigError
from softinduct_ros.experiments.sensing import CHANNEL_NAMES
from softinduct_ros.models.mckibben import pressure_for_force_pa
from softinduct_ros.sim.protocols import BedKind

__all__ = [
    "CONTROL_PERIOD_S",
    "FEEDBACK_TRUTH",
    "JOINT_GAIN_SCALE",
    "METRIC_TRUTH",
    "SEED_CONTROLLER",
    "FeedbackKind",
    "LoopFeedback",
    "LoopMode",
    "bellows_gains",
    "build_controller",
    "estimator_config",
    "loop_parameters",
    "safety_config",
]

FloatArray = NDArray[np.float64]


class LoopMode(enum.Enum):
    """Controller of the loop (the controller node's ``mode`` values)."""

    REVOLUTE_PID = "revolute_pid"
    REVOLUTE_JOINT = "revolute_joint"
    CONTINUUM_RATE = "continuum_rate"
    CONTINUUM_FEEDFORWARD = "continuum_feedforward"
    BELLOWS_RATE = "bellows_rate"

    @property
    def bed(self) -> BedKind:
        """The bed this controller drives."""
        return BedKind(self.value.split("_", 1)[0])


class FeedbackKind(enum.Enum):
    """Feedback source (the controller node's ``feedback``): the sensor estimate or an instrument."""

    ESTIMATE = "estimate"
    GROUND_TRUTH = "ground_truth"


#: The seed's controller per bed (Eq 5.8; Eqs 5.14-5.16; Eqs 6.15-6.16).
SEED_CONTROLLER: dict[BedKind, LoopMode] = {
    BedKind.REVOLUTE: LoopMode.REVOLUTE_PID, BedKind.CONTINUUM: LoopMode.CONTINUUM_RATE,
    BedKind.BELLOWS: LoopMode.BELLOWS_RATE,
}
#: Instrument used as ``ground_truth`` feedback: encoder (Eq 5.9), camera, IMU.
FEEDBACK_TRUTH: dict[BedKind, tuple[str, ...]] = {
    BedKind.REVOLUTE: ("alpha_encoder",), BedKind.CONTINUUM: ("alpha_camera",), BedKind.BELLOWS: ("u_imu", "v_imu"),
}
#: Truth the metrics compare the reference with (the seed's: encoder, camera, IMU; here the exact
#: angle where the simulator has it, the IMU for the bellows joint as in §6.4.3).
METRIC_TRUTH: dict[BedKind, tuple[str, ...]] = {
    BedKind.REVOLUTE: ("alpha",), BedKind.CONTINUUM: ("alpha",), BedKind.BELLOWS: ("u_imu", "v_imu"),
}
#: Controller periods: 250 Hz (§5.2.4, §5.3.4), 15 ms (§6.4.3).
CONTROL_PERIOD_S: dict[BedKind, float] = {BedKind.REVOLUTE: 0.004, BedKind.CONTINUUM: 0.004, BedKind.BELLOWS: 0.015}
_MAX_PRESSURE_PA = {BedKind.REVOLUTE: 0.31e6, BedKind.CONTINUUM: 0.20e6, BedKind.BELLOWS: 0.41e6}


class LoopFeedback(NamedTuple):
    """What the controller sees in one cycle.

    Attributes:
        position: joint position(s) (rad), ``(J,)``: the estimate or the instrument.
        valid: the estimate is valid (always True for an instrument).
        lengths_m: revolute: actuator lengths of the latest scan (m), ``(2,)``.
        forces_n: revolute: Eq 5.5 forces of the estimate (N), ``(2,)``.
    """

    position: FloatArray
    valid: bool
    lengths_m: FloatArray | None = None
    forces_n: FloatArray | None = None


#: ``step(reference (J,), feedback, dt_s) -> command`` with ``.pressure_pa`` and ``.status``.
ControllerStep = Callable[[FloatArray, LoopFeedback, float], Any]


def estimator_config(calibration: BedCalibration) -> JointEstimatorConfig:
    """The joint_estimator node's configuration for the bed (module docstring)."""
    kind = calibration.kind
    names = CHANNEL_NAMES[kind]
    if kind is BedKind.REVOLUTE:
        assert calibration.revolute is not None
        return JointEstimatorConfig(JointMode.REVOLUTE, names, revolute=calibration.revolute, butterworth=True,
                                    sample_rate_hz=1000.0)
    if kind is BedKind.CONTINUUM:
        assert calibration.continuum_model is not None
        return JointEstimatorConfig(JointMode.CONTINUUM_INDUCTANCE, names, continuum_model=calibration.continuum_model,
                                    sample_rate_hz=250.0)
    return JointEstimatorConfig(JointMode.BELLOWS, names, bellows=calibration.bellows, sample_rate_hz=250.0,
                                rate_method=RateMethod.REGRESSION, rate_window=10)


def safety_config(kind: BedKind) -> SafetyConfig:
    """The pneumatics node's defaults at the bed's pressure limit."""
    return SafetyConfig(max_pressure_pa=(_MAX_PRESSURE_PA[kind],) * len(CHANNEL_NAMES[kind]))


def _overridden(config: Any, values: Mapping[str, Any], prefix: str) -> Any:
    """``config`` with every field named ``<prefix>.<field>`` in ``values`` replaced."""
    changes = {f.name: values[f"{prefix}.{f.name}"] for f in fields(config) if f"{prefix}.{f.name}" in values}
    try:
        return replace(config, **changes)
    except (TypeError, ValueError) as err:
        raise ExperimentConfigError(f"controller parameters {sorted(changes)}: {err}") from err


#: Tuned (the seed gives no gains for its proposed joint-level controller): 0.7 x Table 5.3. The
#: joint controller applies ``2u`` while the co-contraction stays at ``F_c``, so where Eq 5.8
#: would drive one muscle to 0 N its differential force gain is twice Eq 5.8's; with Table 5.3's
#: gains the simulated joint limit-cycles (+/-10 deg at ~1.2 Hz near +25 deg); 0.7 is stable.
JOINT_GAIN_SCALE = 0.7


def _revolute_pid(values: Mapping[str, Any], feedback: FeedbackSource, mode: LoopMode) -> PidConfig:
    pid = table_5_3_pid(feedback)
    if mode is LoopMode.REVOLUTE_JOINT:
        pid = pid.replace(kp=pid.kp * JOINT_GAIN_SCALE, ki=pid.ki * JOINT_GAIN_SCALE, kd=pid.kd * JOINT_GAIN_SCALE)
    limit = float(values.get("revolute.integral_limit_n", pid.integral_max))
    return pid.replace(kp=float(values.get("revolute.kp", pid.kp)), ki=float(values.get("revolute.ki", pid.ki)),
                       kd=float(values.get("revolute.kd", pid.kd)), integral_min=-limit, integral_max=limit)


def _force_to_pressure(calibration: BedCalibration, max_pressure_pa: float) -> Callable[[int, float, float], float]:
    """Inverse of the calibrated Eq 5.5 (the controller node uses Table 5.2's polynomials)."""
    assert calibration.revolute is not None
    polys = calibration.revolute.force_polynomials

    def invert(index: int, force_n: float, length_m: float) -> float:
        return float(pressure_for_force_pa(polys[index], force_n, length_m, max_pressure_pa=max_pressure_pa).pressure_pa)
    return invert


def _revolute_controller(mode: LoopMode, calibration: BedCalibration, values: Mapping[str, Any],
                         feedback: FeedbackKind) -> ControllerStep:
    assert calibration.revolute is not None
    rev = calibration.revolute
    source = FeedbackSource.ENCODER if feedback is FeedbackKind.GROUND_TRUTH else FeedbackSource.SMART_BRAID
    geometry = RevoluteGeometry(rev.neutral_lengths_m, rev.pulley_radius_m,
                                tuple(c.compliance_m_per_n for c in rev.calibrations))  # type: ignore[arg-type]
    common = {"geometry": geometry, "feedback": source, "preload_n": float(values.get("revolute.preload_n", 10.0)),
              "max_pressure_pa": float(values.get("revolute.max_pressure_pa", _MAX_PRESSURE_PA[BedKind.REVOLUTE]))}
    to_pressure = _force_to_pressure(calibration, common["max_pressure_pa"])
    pid = _revolute_pid(values, source, mode)
    if mode is LoopMode.REVOLUTE_PID:
        controller: Any = RevolutePidController(RevolutePidConfig(pid=pid, **common), to_pressure)
    else:
        limit = float(values.get("revolute.preload_integral_limit_n", PRELOAD_PID.integral_max))
        preload = PRELOAD_PID.replace(ki=float(values.get("revolute.preload_ki", PRELOAD_PID.ki)),
                                      integral_min=-limit, integral_max=limit)
        controller = RevoluteJointController(RevoluteJointConfig(joint_pid=pid, preload_pid=preload, **common),
                                             to_pressure)

    def step(reference: FloatArray, fb: LoopFeedback, dt_s: float) -> Any:
        lengths = fb.lengths_m if fb.lengths_m is not None else np.full(2, math.nan)
        forces = fb.forces_n if fb.forces_n is not None else np.full(2, math.nan)
        valid = fb.valid and bool(np.all(np.isfinite(lengths)) and np.all(np.isfinite(forces)))
        return controller.update(float(reference[0]), np.nan_to_num(lengths), np.nan_to_num(forces), dt_s, valid,
                                 float(fb.position[0]))
    return step


def _continuum_controller(mode: LoopMode, calibration: BedCalibration, values: Mapping[str, Any]) -> ControllerStep:
    assert calibration.feedforward is not None
    a_cp, b_cp = calibration.feedforward
    config = _overridden(ContinuumConfig(angle_per_pressure_rad_per_pa=a_cp, angle_offset_rad=b_cp), values,
                         "continuum")
    if mode is LoopMode.CONTINUUM_FEEDFORWARD:
        feedforward = ContinuumFeedforwardController(config)
        return lambda reference, fb, dt_s: feedforward.update(float(reference[0]))
    rate = ContinuumRateController(config)
    return lambda reference, fb, dt_s: rate.update(float(reference[0]), float(fb.position[0]), dt_s, fb.valid)


def bellows_gains(end_mass_kg: float) -> BellowsConfig:
    """§6.4.3: ``k_d = 0`` for the 0 kg case, ``0.1`` for 9 kg (the nearer case for other masses)."""
    return BellowsConfig(kd=0.1 if end_mass_kg > 4.5 else 0.0)


def build_controller(mode: LoopMode, calibration: BedCalibration, values: Mapping[str, Any],
                     feedback: FeedbackKind, end_mass_kg: float = 0.0) -> ControllerStep:
    """The controller core of ``mode`` behind a uniform ``step(reference, feedback, dt_s)``.

    Args:
        mode: which controller.
        calibration: the bed's calibration (geometry, Eq 5.5, Eq 5.13).
        values: controller node parameters overriding the defaults (flat names, e.g. ``bellows.kd``).
        feedback: estimate or instrument (revolute: selects Table 5.3's gains and Eq 5.9).
        end_mass_kg: bellows load case (selects ``k_d``).

    Raises:
        ExperimentConfigError: the mode does not drive the calibrated bed, or a value is invalid.
    """
    if mode.bed is not calibration.kind:
        raise ExperimentConfigError(f"controller {mode.value} does not drive the {calibration.kind.value} bed; "
                                    f"use {SEED_CONTROLLER[calibration.kind].value}")
    if mode.bed is BedKind.REVOLUTE:
        return _revolute_controller(mode, calibration, values, feedback)
    if mode.bed is BedKind.CONTINUUM:
        return _continuum_controller(mode, calibration, values)
    controller = BellowsRateController(_overridden(bellows_gains(end_mass_kg), values, "bellows"))
    return lambda reference, fb, dt_s: controller.update(reference, fb.position, dt_s, fb.valid)


def loop_parameters(kind: BedKind) -> dict[str, dict[str, Any]]:
    """The nodes' non-calibration settings of this loop, for a params file (node -> flat values)."""
    names = list(CHANNEL_NAMES[kind])
    estimator: dict[str, Any] = {"joint_names": ["u", "v"] if kind is BedKind.BELLOWS else []}
    controller: dict[str, Any] = {"mode": SEED_CONTROLLER[kind].value, "rate_hz": 1.0 / CONTROL_PERIOD_S[kind]}
    if kind is BedKind.REVOLUTE:
        estimator |= {"butterworth": True, "sample_rate_hz": 1000.0, "rate_method": "moving_average", "rate_window": 5}
        controller |= {"revolute.integral_limit_n": table_5_3_pid(FeedbackSource.SMART_BRAID).integral_max,
                       "revolute.preload_n": 10.0, "revolute.preload_ki": PRELOAD_PID.ki,
                       "revolute.preload_integral_limit_n": PRELOAD_PID.integral_max}
    elif kind is BedKind.CONTINUUM:
        estimator |= {"sample_rate_hz": 250.0}
        controller |= {"continuum.rate_gain_per_s": ContinuumConfig().rate_gain_per_s}
    else:
        seed = BellowsConfig()
        estimator |= {"sample_rate_hz": 250.0, "rate_method": "regression", "rate_window": 10}
        controller |= {"actuator_names": [f"bellows_{i}" for i in range(1, 5)],
                       "bellows.pressure_per_angle_pa_per_rad": seed.pressure_per_angle_pa_per_rad,
                       "bellows.kp_per_s": seed.kp_per_s}
    pneumatics = {"actuator_names": controller.get("actuator_names", names),
                  "max_pressure_pa": list(safety_config(kind).max_pressure_pa), "rate_hz": 1.0 / 0.004}
    return {"joint_estimator": estimator, "controller": controller, "pneumatics": pneumatics}
