"""Node ``joint_estimator``: actuator lengths / inductances -> ``/joint_states`` + ``/joint_estimate``.

``mode`` selects the joint (:class:`~softinduct_ros.estimation.joint.JointMode`):

- ``revolute``: ``/actuator_lengths`` + ``/pressures`` -> compliance-compensated angle (Eqs 5.1-5.5);
  with ``compensate`` on, a scan without a ``/pressures`` message younger than
  ``pressure_timeout_s`` gives an invalid estimate (the stretch cannot be removed);
- ``continuum``: ``/actuator_lengths`` -> tip angle (Eq 5.10);
- ``continuum_inductance``: ``/inductance`` -> tip angle (Eq 5.11);
- ``bellows``: ``/inductance`` -> half bends, tip orientation ``(u, v)`` and lateral offset (Eq 6.2),
  with the calibration YAML of ``softinduct calibrate --preset bellows-orientation``.

Both outputs keep the stamp of the scan they were computed from. Redundant-sensor faults (two
muscles disagreeing, seed §7.2) are flagged in ``actuator_healthy`` and on ``/diagnostics``
while the estimate continues from the healthy actuator; revolute scans are judged only while both
measured pressures are at least ``fault_min_pressure_pa`` (slack cables below). Parameters become
the pipeline's config through :func:`softinduct_ros.estimation.configuration.config_from_parameters`,
shared with the in-process experiments; this module translates messages and parameters.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from sensor_msgs.msg import JointState

from softinduct_msgs.msg import ActuatorLengthArray, InductanceArray, JointEstimate, PressureArray
from softinduct_ros.errors import SoftinductError
from softinduct_ros.estimation.bellows import BELLOWS_TARGETS
from softinduct_ros.estimation.configuration import (
    DEFAULT_JOINT_NAMES,
    ESTIMATOR_DEFAULTS,
    FORCE_TERMS,
    MODEL_FIELDS,
    config_from_parameters,
)
from softinduct_ros.estimation.joint import InputPicker, JointEstimator, JointMode, JointOutput, RateMethod
from softinduct_ros.nodes.base import STAMP_PARAMETERS, SoftinductNode
from softinduct_ros.nodes.diagnostics import Level
from softinduct_ros.nodes.msg_builder import builder_for
from softinduct_ros.nodes.parameters import ParameterSpec
from softinduct_ros.nodes.qos import SCAN_STREAM_QOS
from softinduct_ros.nodes.runtime import main_for

__all__ = ["PARAMETERS", "JointEstimatorNode", "config_reason", "main"]

_joint_state, _joint_estimate = builder_for(JointState), builder_for(JointEstimate)

OUTPUT_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
_NAN2 = [math.nan, math.nan]


def _spec(name: str, kind: type, description: str, unit: str = "", **extra: Any) -> ParameterSpec:
    default = ESTIMATOR_DEFAULTS[name]
    return ParameterSpec(name, kind, default, description, unit=unit, array=isinstance(default, list), **extra)


def _model_specs() -> list[ParameterSpec]:
    """``models.<u_a|v_a|u_b|v_b>.<field>``: the bellows calibration (empty unless in bellows mode)."""
    return [ParameterSpec(f"models.{t}.{name}", kind, ESTIMATOR_DEFAULTS[f"models.{t}.{name}"],
                          f"bellows calibration of {t}: {name}", array=array, read_only=True)
            for t in BELLOWS_TARGETS for name, kind, array in MODEL_FIELDS]


PARAMETERS: tuple[ParameterSpec, ...] = (
    _spec("mode", str, "joint type", choices=tuple(m.value for m in JointMode), read_only=True),
    _spec("joint_names", str, "JointState names (default: position; bellows: u, v)"),
    _spec("input_names", str, "actuator (lengths) or channel (inductance) names used, in order "
          "(default: muscle_1, muscle_2; bellows: L_1a, L_2a, L_3b, L_4b)"),
    _spec("pressure_timeout_s", float, "revolute: a pressure older than this is not used", "s",
          min_value=0.001, max_value=10.0),
    _spec("butterworth", bool, "low-pass the inputs (3rd order, 10 Hz in the seed)"),
    _spec("butterworth_order", int, "Butterworth order", min_value=1, max_value=8),
    _spec("butterworth_cutoff_hz", float, "Butterworth cutoff", "Hz", min_value=0.01, max_value=1e4),
    _spec("sample_rate_hz", float, "nominal input rate the filter is designed for", "Hz",
          min_value=1.0, max_value=1e5),
    _spec("rate_method", str, "joint rate estimator", choices=tuple(m.value for m in RateMethod)),
    _spec("rate_window", int, "samples in the rate window (5: Ch V, 10: Ch VI)", min_value=2, max_value=1000),
    _spec("kalman_measurement_std_rad", float, "Kalman angle noise", "rad", min_value=1e-9, max_value=1.0),
    _spec("kalman_acceleration_psd", float, "Kalman white-acceleration PSD", "rad^2/s^3",
          min_value=1e-9, max_value=1e6),
    _spec("fault_detection", bool, "flag redundant sensors that disagree (revolute, continuum)"),
    _spec("fault_threshold_rad", float, "largest tolerated disagreement", "rad", min_value=1e-6, max_value=3.2),
    _spec("fault_persistence_s", float, "disagreement time before flagging", "s", min_value=1e-3, max_value=60.0),
    _spec("fault_recovery_s", float, "agreement time before clearing", "s", min_value=1e-3, max_value=600.0),
    _spec("fault_min_pressure_pa", float, "revolute: judge only while both measured pressures are at least "
          "this (slack cables below; 0: always)", "Pa", min_value=0.0, max_value=1e7),
    _spec("neutral_length_m", float, "revolute: lengths at alpha = 0 (Eq 5.1)",
          "m", min_value=1e-3, max_value=10.0, min_length=2),
    _spec("compliance_m_per_n", float, "revolute: 1/k of Eq 5.3 (Table 5.1)", "m/N",
          min_value=0.0, max_value=1.0, min_length=2),
    _spec("pulley_radius_m", float, "revolute: pulley radius r", "m", min_value=1e-4, max_value=10.0),
    _spec("compensate", bool, "revolute: remove the connection stretch (Eq 5.3)"),
    _spec("extended_length_m", float, "revolute: l_e of Eq 5.4", "m", min_value=1e-3, max_value=10.0, min_length=2),
    *(_spec(f"force_{term}", float, f"revolute: {term} of Eq 5.5 (Table 5.2)", min_length=2)
      for term in FORCE_TERMS),
    _spec("spine_length_m", float, "continuum: spine length s (Eq 5.10)", "m", min_value=1e-3, max_value=10.0),
    _spec("actuator_diameters_m", float, "continuum: D1, D2 (Eq 5.10)", "m",
          min_value=1e-4, max_value=1.0, min_length=2),
    _spec("continuum_coefficients", float,
          "continuum_inductance: a_c1, a_c2 (rad/H), b_c (rad) of Eq 5.11 (Table 5.5)", min_length=3),
    _spec("continuum_min_inductance_h", float, "Eq 5.11 calibrated range", "H", min_length=2),
    _spec("continuum_max_inductance_h", float, "Eq 5.11 calibrated range", "H", min_length=2),
    _spec("cable_length_m", float, "bellows: cable length h", "m", min_value=1e-3, max_value=10.0),
    _spec("range_margin_fraction", float, "bellows/continuum: tolerance outside the calibrated range",
          min_value=0.0, max_value=1.0),
    *_model_specs(),
    *STAMP_PARAMETERS,
)


def config_reason(values: Mapping[str, Any]) -> str | None:
    """Why these values make no consistent estimator (None: they do); also used by ``bag reprocess``."""
    try:
        config = config_from_parameters(values)
    except (SoftinductError, ValueError) as err:
        return str(err)
    if values["joint_names"] and len(values["joint_names"]) != config.joint_count:
        return f"joint_names needs {config.joint_count} name(s) in {config.mode.value} mode, got {values['joint_names']}"
    return None


def _stamp_s(stamp: Any) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


class JointEstimatorNode(SoftinductNode):
    """Estimates the joint state once per input scan."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("joint_estimator", PARAMETERS, consistency=[config_reason], **node_kwargs)
        self._configure()
        self._pressures: tuple[float, list[float]] | None = None
        self._joint_pub = self.create_publisher(JointState, "joint_states", OUTPUT_QOS)
        self._estimate_pub = self.create_publisher(JointEstimate, "joint_estimate", OUTPUT_QOS)
        if self._config.mode in (JointMode.REVOLUTE, JointMode.CONTINUUM):
            self.create_subscription(ActuatorLengthArray, "actuator_lengths", self._on_lengths, SCAN_STREAM_QOS)
            self._pressure_sample = self.sample_input(PressureArray, "pressures", qos_profile_sensor_data,
                                                      self._on_pressures)
        else:
            self.create_subscription(InductanceArray, "inductance", self._on_inductance, SCAN_STREAM_QOS)
        self._invalid = 0
        self._published = 0
        self._last: JointOutput | None = None
        self.create_timer(1.0, self._report)
        self.get_logger().info(f"{self._config.mode.value} mode, inputs {list(self._config.input_names)}")

    def _configure(self) -> None:
        self._config = config_from_parameters(self.params.values())
        self._estimator = JointEstimator(self._config)
        self._joint_names = list(self.params["joint_names"] or DEFAULT_JOINT_NAMES.get(self._config.mode, ["position"]))
        self._actuator_names = list(self._config.input_names)
        self._inputs = InputPicker(self._config.input_names)
        self._pressure_inputs = InputPicker(self._config.input_names)
        self._needs_pressures = self._config.mode is JointMode.REVOLUTE and self._config.revolute.compensate

    def on_parameters_changed(self, names: set[str]) -> None:
        """Rebuild the estimator (its filter and rate state restart)."""
        self._configure()

    def _on_pressures(self, msg: PressureArray, delay_s: float = 0.0) -> None:
        values = self._pressure_inputs.pick(msg.names, msg.pressure_pa)
        self._pressures = (self.clock_now_ns() * 1e-9 - delay_s, values)  # arrival, node clock

    def _fresh_pressures(self) -> list[float]:
        self._pressure_sample.refresh()
        if self._pressures is None:
            return _NAN2
        received_s, values = self._pressures
        age_s = self.clock_now_ns() * 1e-9 - received_s
        return values if age_s <= self.params["pressure_timeout_s"] else _NAN2

    def _on_lengths(self, msg: ActuatorLengthArray) -> None:
        if not self.admit_stamp(msg.header.stamp, "actuator lengths"):
            return
        x = self._inputs.pick(msg.names, msg.length_m, msg.valid)
        pressures = self._fresh_pressures() if self._config.mode is JointMode.REVOLUTE else _NAN2
        if self._needs_pressures and not all(math.isfinite(p) for p in pressures):
            x = _NAN2  # no compensation possible without pressures
        self._publish(msg.header, self._estimator.step(_stamp_s(msg.header.stamp), x, pressures))

    def _on_inductance(self, msg: InductanceArray) -> None:
        if not self.admit_stamp(msg.header.stamp, "inductance scan"):
            return
        valid = [flags == 0 for flags in msg.error_flags]
        x = self._inputs.pick(msg.channel_names, msg.inductance_h, valid)
        self._publish(msg.header, self._estimator.step(_stamp_s(msg.header.stamp), x))

    def _publish(self, header: Any, out: JointOutput) -> None:
        """``/joint_estimate`` first: the controller's input, so the chain does not wait for
        ``/joint_states`` (each publish costs ~50 us per subscribing process; docs/performance.md)."""
        self._estimate_pub.publish(self._estimate_message(header, out))
        self._joint_pub.publish(_joint_state(header=header, name=self._joint_names, position=out.position.tolist(),
                                             velocity=out.velocity.tolist()))
        self._published += 1
        self._invalid += int(not np.all(out.valid))
        self._last = out

    def _estimate_message(self, header: Any, out: JointOutput) -> JointEstimate:
        u_a, v_a, u_b, v_b = (float(v) for v in out.halves)
        offset_x_m, offset_y_m = (float(v) for v in out.lateral_offset_m)
        return _joint_estimate(
            header=header, mode=self._config.mode.value, joint_names=self._joint_names,
            position=out.position.tolist(), velocity=out.velocity.tolist(), valid=out.valid.tolist(),
            actuator_names=self._actuator_names, actuator_position=out.actuator_position.tolist(),
            actuator_force_n=out.actuator_force_n.tolist(), connection_stretch_m=out.connection_stretch_m.tolist(),
            actuator_healthy=out.actuator_healthy.tolist(), u_a=u_a, v_a=v_a, u_b=u_b, v_b=v_b,
            lateral_offset_x_m=offset_x_m, lateral_offset_y_m=offset_y_m, status_message=out.status_message)

    def _report(self) -> None:
        last = self._last
        healthy = last.actuator_healthy.tolist() if last is not None else []
        faulty = [n for n, ok in zip(self._config.input_names, healthy) if not ok]
        level = Level.WARN if faulty or self._invalid else Level.OK
        message = last.status_message if last is not None and last.status_message else \
            ("ok" if self._published else "no input yet")
        self.publish_diagnostics([self.status("estimate", level, message, published=self._published,
                                              invalid=self._invalid, faulty=",".join(faulty)), self.stamp_status()])
        self._published = self._invalid = 0


main = main_for(JointEstimatorNode)

if __name__ == "__main__":
    main()
