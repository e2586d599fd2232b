"""Per-bed wiring of the closed loop: which estimator, controller, safety limits and truth columns.

The in-process loop configures the pure cores exactly as the ROS nodes do, through the same
functions and parameter names: :func:`estimator_values` -> :func:`~softinduct_ros.estimation.
configuration.config_from_parameters` (``joint_estimator``) and :func:`controller_values` ->
:func:`~softinduct_ros.control.configuration.build_controller` (``controller``). The values are
the nodes' defaults, then :func:`loop_parameters` (the bed's settings that
``softinduct simulate --calibrate-to`` writes with the calibration), then the calibration
(:func:`~softinduct_ros.experiments.calibrate_bed.calibration_parameters`), then the trial's
mode, feedback and overrides. So:

- estimator: revolute from lengths and measured pressures with the 3rd-order 10 Hz Butterworth
  and the 5-point moving-average rate (§5.2.4), redundancy check with its pressure gate;
  continuum from both inductances (Eq 5.11); bellows from the four circuits (Table 6.3) with the
  10-sample regression rate (§6.4.3);
- controller: Table 5.3 gains per feedback type (``revolute_joint``: ``revolute.joint_gain_scale``
  times them) with the calibrated geometry and the inverse of the calibrated Eq 5.5 (revolute);
  ``k_c = 5 s^-1`` with the calibrated ``a_cp, b_cp`` (continuum); ``a_p = 0.084 MPa/rad``,
  ``k_p = 2 s^-1``, ``k_d = 0`` (0 kg) / ``0.1`` (9 kg) (bellows). Any value can be overridden
  with the controller node's parameter names (``revolute.kp``, ``bellows.kd``, ...);
- safety (:class:`~softinduct_ros.control.safety.PressureSafety`): the pneumatics node's
  defaults (2 MPa/s slew, 0.5 s watchdog, vent, reject over-limit) at the bed's pressure limit.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

from softinduct_ros.control.bellows import BellowsConfig
from softinduct_ros.control.configuration import CONTROLLER_DEFAULTS, ControllerMode, controller_parameters
from softinduct_ros.control.continuum import ContinuumConfig
from softinduct_ros.control.revolute import PRELOAD_PID, FeedbackSource, table_5_3_pid
from softinduct_ros.control.safety import SafetyConfig
from softinduct_ros.errors import SoftinductError
from softinduct_ros.estimation.configuration import estimator_parameters
from softinduct_ros.experiments.calibrate_bed import BedCalibration, calibration_parameters
from softinduct_ros.experiments.errors import ExperimentConfigError
from softinduct_ros.experiments.sensing import CHANNEL_NAMES
from softinduct_ros.sim.protocols import BedKind

__all__ = [
    "CONTROL_PERIOD_S",
    "FEEDBACK_TRUTH",
    "METRIC_TRUTH",
    "SEED_CONTROLLER",
    "FeedbackKind",
    "bed_of",
    "bellows_gains",
    "controller_values",
    "estimator_values",
    "loop_parameters",
    "safety_config",
]


def bed_of(mode: ControllerMode) -> BedKind:
    """The bed ``mode`` drives."""
    return BedKind(mode.family)


class FeedbackKind(enum.Enum):
    """Feedback source (the controller node's ``feedback``): the sensor estimate or an instrument."""

    ESTIMATE = "estimate"
    GROUND_TRUTH = "ground_truth"


#: The seed's controller per bed (Eq 5.8; Eqs 5.14-5.16; Eqs 6.15-6.16).
SEED_CONTROLLER: dict[BedKind, ControllerMode] = {
    BedKind.REVOLUTE: ControllerMode.REVOLUTE_PID, BedKind.CONTINUUM: ControllerMode.CONTINUUM_RATE,
    BedKind.BELLOWS: ControllerMode.BELLOWS_RATE,
}
#: Instrument used as ``ground_truth`` feedback: encoder (Eq 5.9), camera, IMU (the controller
#: node's ``feedback_names`` on ``/sim/ground_truth``).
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


def safety_config(kind: BedKind) -> SafetyConfig:
    """The pneumatics node's defaults at the bed's pressure limit."""
    return SafetyConfig(max_pressure_pa=(_MAX_PRESSURE_PA[kind],) * len(CHANNEL_NAMES[kind]))


def estimator_values(calibration: BedCalibration,
                     overrides: Mapping[str, Any] = MappingProxyType({})) -> dict[str, Any]:
    """The joint_estimator node's parameter values for the calibrated bed (module docstring).

    Raises:
        ExperimentConfigError: an override is not a joint_estimator parameter.
    """
    layers = loop_parameters(calibration.kind)["joint_estimator"] | calibration_parameters(calibration)["joint_estimator"]
    try:
        return estimator_parameters(layers | dict(overrides))
    except SoftinductError as err:
        raise ExperimentConfigError(f"joint_estimator parameters: {err}") from err


def bellows_gains(end_mass_kg: float) -> BellowsConfig:
    """§6.4.3: ``k_d = 0`` for the 0 kg case, ``0.1`` for 9 kg (the nearer case for other masses)."""
    return BellowsConfig(kd=0.1 if end_mass_kg > 4.5 else 0.0)


def controller_values(mode: ControllerMode, feedback: FeedbackKind, calibration: BedCalibration,
                      overrides: Mapping[str, Any] = MappingProxyType({}), end_mass_kg: float = 0.0) -> dict[str, Any]:
    """The controller node's parameter values for this trial (module docstring).

    Args:
        mode: which controller.
        feedback: estimate or instrument (revolute: selects Table 5.3's gains and Eq 5.9).
        calibration: the bed's calibration (geometry, Eq 5.5, Eq 5.13).
        overrides: controller node parameters (flat names, e.g. ``bellows.kd``), applied last.
        end_mass_kg: bellows load case (selects ``k_d`` unless overridden).

    Raises:
        ExperimentConfigError: the mode does not drive the calibrated bed, or a name is unknown.
    """
    if bed_of(mode) is not calibration.kind:
        raise ExperimentConfigError(f"controller {mode.value} does not drive the {calibration.kind.value} bed; "
                                    f"use {SEED_CONTROLLER[calibration.kind].value}")
    loop = {k: v for k, v in loop_parameters(calibration.kind)["controller"].items() if k in CONTROLLER_DEFAULTS}
    layers = loop | calibration_parameters(calibration)["controller"] | {"mode": mode.value, "feedback": feedback.value}
    if calibration.kind is BedKind.BELLOWS:
        layers["bellows.kd"] = bellows_gains(end_mass_kg).kd
    try:
        return controller_parameters(layers | dict(overrides))
    except SoftinductError as err:
        raise ExperimentConfigError(f"controller parameters: {err}") from err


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
