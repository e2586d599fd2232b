"""``controller``: pressure set-points from a joint reference and a joint estimate (Ch V-VI).

Subscribes ``/joint_reference`` (sensor_msgs/JointState) and the feedback: with
``feedback = estimate`` ``/joint_estimate`` (softinduct_msgs/JointEstimate, or ``/joint_states``
JointState when ``estimate_message = joint_state``); with ``feedback = ground_truth``
``/sim/ground_truth`` (JointState; the revolute modes then use it as an encoder, Eq 5.9).
Publishes ``/pressure_setpoint`` (softinduct_msgs/PressureArray) every ``1 / rate_hz`` (or on
each feedback message when ``rate_hz = 0``), stamped with the feedback message's stamp
(``continuum_feedforward`` is open loop: it needs only the reference and is stamped now).

Modes (``mode``), each the pure core's controller:

- ``revolute_pid`` (:class:`~softinduct_ros.control.revolute.RevolutePidController`, Eq 5.8) and
  ``revolute_joint`` (:class:`~softinduct_ros.control.revolute.RevoluteJointController`): need the
  actuator lengths (``lengths_topic``) and forces, taken from the estimate's
  ``actuator_force_n`` when finite, else from ``/pressures`` and the lengths with Eq 5.5; forces
  become pressures with the inverse of Eq 5.5 (:func:`~softinduct_ros.models.mckibben.pressure_for_force_pa`).
- ``continuum_rate`` / ``continuum_feedforward`` (Eqs 5.12-5.16).
- ``bellows_rate`` (Eqs 6.14-6.16), on the two components ``(u, v)``.

Gains and limits are runtime parameters. Every set request is validated by building the core's
configs (``RevolutePidConfig``/``RevoluteJointConfig``/``ContinuumConfig``/``BellowsConfig``)
from the would-be values: an invalid value is refused with the core's reason and nothing
changes; an accepted one rebuilds the controller, effective on the next output (the rate
controllers keep their integrated ΔP; the revolute controllers restart their PIDs).

Feedback older than ``stale_after_s`` (by arrival time) is invalid: with ``on_stale = fallback``
the core's ``invalid_input`` policy (hold / neutral / vent) is published; with ``silence``
nothing is published, so the pneumatics watchdog applies its safe state. Either is a WARN.
"""

from __future__ import annotations

import enum
import math
import time
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import JointState

from softinduct_msgs.msg import ActuatorLengthArray, JointEstimate, PressureArray
from softinduct_ros.control.bellows import BellowsConfig, BellowsRateController
from softinduct_ros.control.continuum import (
    ContinuumConfig,
    ContinuumFeedforwardController,
    ContinuumRateController,
)
from softinduct_ros.control.errors import ControlConfigError
from softinduct_ros.control.loop import ControllerStatus, InvalidInputPolicy
from softinduct_ros.control.pid import PidConfig
from softinduct_ros.control.revolute import (
    FeedbackSource,
    RevoluteGeometry,
    RevoluteJointConfig,
    RevoluteJointController,
    RevolutePidConfig,
    RevolutePidController,
)
from softinduct_ros.models.mckibben import (
    ACTUATOR_1_FORCE_POLYNOMIAL,
    ACTUATOR_2_FORCE_POLYNOMIAL,
    polynomial_force_n,
    pressure_for_force_pa,
)
from softinduct_ros.nodes.base import SoftinductNode
from softinduct_ros.nodes.diagnostics import Level
from softinduct_ros.nodes.parameters import ParameterSpec
from softinduct_ros.nodes.runtime import main_for

__all__ = ["PARAMETERS", "ControllerMode", "ControllerNode", "build_controller", "controller_configs", "main"]

FloatArray = NDArray[np.float64]
_POLYNOMIALS = (ACTUATOR_1_FORCE_POLYNOMIAL, ACTUATOR_2_FORCE_POLYNOMIAL)


class ControllerMode(enum.Enum):
    """Which core controller runs."""

    REVOLUTE_PID = "revolute_pid"
    REVOLUTE_JOINT = "revolute_joint"
    CONTINUUM_RATE = "continuum_rate"
    CONTINUUM_FEEDFORWARD = "continuum_feedforward"
    BELLOWS_RATE = "bellows_rate"


_REVOLUTE = (ControllerMode.REVOLUTE_PID, ControllerMode.REVOLUTE_JOINT)
_DEFAULT_ACTUATORS = {"revolute": ["muscle_1", "muscle_2"], "continuum": ["muscle_1", "muscle_2"],
                      "bellows": ["bellows_1", "bellows_2", "bellows_3", "bellows_4"]}


def _family(mode: ControllerMode) -> str:
    return mode.value.split("_", 1)[0]


def _ro(name: str, kind: type, default: Any, description: str, unit: str = "", **kw: Any) -> ParameterSpec:
    return ParameterSpec(name, kind, default, description, unit, read_only=True, **kw)


def _gain(name: str, default: Any, description: str, unit: str = "", **kw: Any) -> ParameterSpec:
    """A runtime-tunable value; its limits are the core config's (no descriptor range)."""
    return ParameterSpec(name, type(default[0]) if isinstance(default, list) else type(default),
                         default, description, unit, array=isinstance(default, list), **kw)


PARAMETERS: tuple[ParameterSpec, ...] = (
    _ro("mode", str, "revolute_joint", "controller", choices=tuple(m.value for m in ControllerMode)),
    _ro("feedback", str, "estimate", "feedback source", choices=("estimate", "ground_truth")),
    _ro("estimate_message", str, "joint_estimate",
        "feedback=estimate: /joint_estimate (JointEstimate) or /joint_states (JointState)",
        choices=("joint_estimate", "joint_state")),
    _ro("actuator_names", str, [], "names in /pressure_setpoint (empty: the mode's defaults)", array=True),
    _ro("joint_names", str, [], "joints to read from reference and feedback (empty: first positions)",
        array=True),
    _ro("lengths_topic", str, "/actuator_lengths", "actuator lengths for the revolute modes"),
    _ro("rate_hz", float, 250.0, "control rate (0: one cycle per feedback message)", "Hz",
        min_value=0.0, max_value=2000.0),
    _ro("stale_after_s", float, 0.1, "feedback older than this is invalid", "s",
        min_value=0.001, max_value=10.0),
    _ro("on_stale", str, "fallback", "stale feedback: publish the invalid_input fallback, or nothing",
        choices=("fallback", "silence")),
    _ro("diagnostics_period_s", float, 0.5, "period of /diagnostics", "s", min_value=0.01, max_value=10.0),
    _gain("invalid_input", "hold", "command on invalid feedback", choices=tuple(p.value for p in InvalidInputPolicy)),
    _gain("revolute.kp", 18.15, "joint/actuator PID proportional gain (Table 5.3)", "N/rad"),
    _gain("revolute.ki", 52.27, "PID integral gain (Table 5.3)", "N/(rad s)"),
    _gain("revolute.kd", 4.16, "PID derivative gain (Table 5.3)", "N s/rad"),
    _gain("revolute.integral_limit_n", 50.0, "limit of |ki ∫e| (§5.2.4)", "N"),
    _gain("revolute.max_force_n", 500.0, "PID output limit", "N"),
    _gain("revolute.preload_n", 10.0, "preload force F_pre", "N"),
    _gain("revolute.preload_ki", 2.0, "revolute_joint preload loop integral gain", "1/s"),
    _gain("revolute.preload_integral_limit_n", 20.0, "revolute_joint preload loop integral limit", "N"),
    _gain("revolute.neutral_length_m", [0.23618, 0.24164],
          "actuator lengths at 0 rad (Table 5.1 zero points through Eq 4.2; match the estimator)", "m"),
    _gain("revolute.pulley_radius_m", 0.0254, "pulley radius r", "m"),
    _gain("revolute.compliance_m_per_n", [0.0547e-3, 0.110e-3], "connection compliance 1/k (Table 5.1)", "m/N"),
    _gain("revolute.derivative_window", 5, "samples of the error-rate moving average (§5.2.4)"),
    _gain("revolute.max_pressure_pa", 0.31e6, "pressure clip (§5.2.4)", "Pa"),
    _gain("continuum.rate_gain_per_s", 5.0, "k_c (§5.3.4)", "1/s"),
    _gain("continuum.angle_per_pressure_rad_per_pa", math.radians(597.0) / 1.0e6, "a_cp (Table 5.4)", "rad/Pa"),
    _gain("continuum.angle_offset_rad", math.radians(3.45), "b_cp (Table 5.4)", "rad"),
    _gain("continuum.base_pressure_pa", 0.05e6, "P_base (§5.3.2)", "Pa"),
    _gain("continuum.max_pressure_pa", 0.20e6, "pressure clip (§5.3.4)", "Pa"),
    _gain("bellows.pressure_per_angle_pa_per_rad", 0.084e6, "a_p (§6.4.3)", "Pa/rad"),
    _gain("bellows.kp_per_s", 2.0, "k_p", "1/s"),
    _gain("bellows.kd", 0.0, "k_d (0 for 0 kg, 0.1 for 9 kg)"),
    _gain("bellows.derivative_window", 10, "samples of the error-rate regression"),
    _gain("bellows.base_pressure_pa", 0.2e6, "P_base", "Pa"),
    _gain("bellows.max_pressure_pa", 0.41e6, "pressure clip", "Pa"),
)


def _revolute_common(values: Mapping[str, Any]) -> dict[str, Any]:
    geometry = RevoluteGeometry(tuple(values["revolute.neutral_length_m"]), values["revolute.pulley_radius_m"],
                                tuple(values["revolute.compliance_m_per_n"]))
    feedback = FeedbackSource.ENCODER if values["feedback"] == "ground_truth" else FeedbackSource.SMART_BRAID
    return {"geometry": geometry, "preload_n": values["revolute.preload_n"], "feedback": feedback,
            "derivative_window": values["revolute.derivative_window"],
            "max_pressure_pa": values["revolute.max_pressure_pa"],
            "invalid_input": InvalidInputPolicy(values["invalid_input"])}


def _revolute_pid(values: Mapping[str, Any]) -> PidConfig:
    limit = values["revolute.integral_limit_n"]
    return PidConfig(kp=values["revolute.kp"], ki=values["revolute.ki"], kd=values["revolute.kd"],
                     integral_min=-limit, integral_max=limit, output_max=values["revolute.max_force_n"])


def controller_configs(values: Mapping[str, Any]) -> dict[ControllerMode, Any]:
    """Every mode's core config from the parameter values (raises ControlConfigError)."""
    common, pid = _revolute_common(values), _revolute_pid(values)
    preload_limit = values["revolute.preload_integral_limit_n"]
    preload = PidConfig(ki=values["revolute.preload_ki"], integral_min=-preload_limit, integral_max=preload_limit)
    continuum = ContinuumConfig(*(values[f"continuum.{name}"] for name in (
        "rate_gain_per_s", "angle_per_pressure_rad_per_pa", "angle_offset_rad", "base_pressure_pa",
        "max_pressure_pa")), invalid_input=InvalidInputPolicy(values["invalid_input"]))
    bellows = BellowsConfig(*(values[f"bellows.{name}"] for name in (
        "pressure_per_angle_pa_per_rad", "kp_per_s", "kd", "derivative_window", "base_pressure_pa",
        "max_pressure_pa")), invalid_input=InvalidInputPolicy(values["invalid_input"]))
    return {
        ControllerMode.REVOLUTE_PID: RevolutePidConfig(pid=pid, **common),
        ControllerMode.REVOLUTE_JOINT: RevoluteJointConfig(joint_pid=pid, preload_pid=preload, **common),
        ControllerMode.CONTINUUM_RATE: continuum,
        ControllerMode.CONTINUUM_FEEDFORWARD: continuum,
        ControllerMode.BELLOWS_RATE: bellows,
    }


def force_to_pressure_pa(max_pressure_pa: float) -> Any:
    """``(index, force_n, length_m) -> pressure_pa``: the inverse of Eq 5.5.

    Unreachable forces saturate at 0 or ``max_pressure_pa``; NaN where no pressure gives a
    force at that length (``dF/dP <= 0``), which the core treats as an invalid cycle.
    """
    def invert(index: int, force_n: float, length_m: float) -> float:
        solution = pressure_for_force_pa(_POLYNOMIALS[index], force_n, length_m, max_pressure_pa=max_pressure_pa)
        return float(solution.pressure_pa)
    return invert


def build_controller(mode: ControllerMode, config: Any) -> Any:
    """The core controller of ``mode``."""
    if mode is ControllerMode.REVOLUTE_PID:
        return RevolutePidController(config, force_to_pressure_pa(config.max_pressure_pa))
    if mode is ControllerMode.REVOLUTE_JOINT:
        return RevoluteJointController(config, force_to_pressure_pa(config.max_pressure_pa))
    if mode is ControllerMode.CONTINUUM_RATE:
        return ContinuumRateController(config)
    if mode is ControllerMode.CONTINUUM_FEEDFORWARD:
        return ContinuumFeedforwardController(config)
    return BellowsRateController(config)


def _check(values: Mapping[str, Any]) -> str | None:
    try:
        controller_configs(values)
    except ControlConfigError as err:
        return str(err)
    return None


class Feedback(NamedTuple):
    """The latest feedback: positions (rad), validity, optional actuator forces (N)."""

    stamp: Any
    received_s: float
    position: FloatArray
    valid: bool
    force_n: FloatArray | None


def _select(names: Sequence[str], values: Sequence[float], wanted: Sequence[str], count: int) -> FloatArray:
    """Values of ``wanted`` names (or the first ``count``), NaN where missing."""
    if wanted:
        index = {name: i for i, name in enumerate(names)}
        return np.array([values[index[n]] if n in index and index[n] < len(values) else math.nan for n in wanted])
    picked = np.full(count, math.nan)
    picked[: min(count, len(values))] = np.asarray(values[:count], dtype=float)
    return picked


class ControllerNode(SoftinductNode):
    """The controller node (see the module docstring)."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("controller", PARAMETERS, [_check], **node_kwargs)
        values = self.params.values()
        self._mode = ControllerMode(values["mode"])
        self._names = values["actuator_names"] or _DEFAULT_ACTUATORS[_family(self._mode)]
        self._count = 2 if self._mode is ControllerMode.BELLOWS_RATE else 1
        self._controller = build_controller(self._mode, controller_configs(values)[self._mode])
        self._reference: FloatArray | None = None
        self._feedback: Feedback | None = None
        self._lengths: FloatArray | None = None
        self._pressures: FloatArray | None = None
        self._last_cycle_s: float | None = None
        self._counts = {"cycles": 0, "stale": 0, "invalid": 0}
        self._last_status = "waiting for reference and feedback"
        self._publisher = self.create_publisher(PressureArray, "/pressure_setpoint", 10)
        self._subscribe(values)
        if values["rate_hz"] > 0.0:
            self.create_timer(1.0 / values["rate_hz"], self._cycle)
        self.create_timer(values["diagnostics_period_s"], self._publish_status)
        self.get_logger().info(f"controller: mode {self._mode.value}, feedback {values['feedback']}, "
                               f"actuators {self._names}")

    def _subscribe(self, values: Mapping[str, Any]) -> None:
        self.create_subscription(JointState, "/joint_reference", self._on_reference, 10)
        if values["feedback"] == "ground_truth":
            self.create_subscription(JointState, "/sim/ground_truth", self._on_joint_state, qos_profile_sensor_data)
        elif values["estimate_message"] == "joint_state":
            self.create_subscription(JointState, "/joint_states", self._on_joint_state, 10)
        else:
            self.create_subscription(JointEstimate, "/joint_estimate", self._on_estimate, 10)
        if self._mode in _REVOLUTE:
            # Sensor streams are published best-effort; a best-effort subscription matches any publisher.
            self.create_subscription(ActuatorLengthArray, values["lengths_topic"], self._on_lengths,
                                     qos_profile_sensor_data)
            self.create_subscription(PressureArray, "/pressures", self._on_pressures, qos_profile_sensor_data)

    def on_parameters_changed(self, names: set[str]) -> None:
        """Rebuild the controller from the accepted values (validated by ``_check``)."""
        old = self._controller
        self._controller = build_controller(self._mode, controller_configs(self.params.values())[self._mode])
        if hasattr(old, "delta_pressure_pa"):
            self._controller.reset(old.delta_pressure_pa)
        self.get_logger().info(f"controller: applied {sorted(names)}")

    # --- inputs ------------------------------------------------------------------------------

    def _on_reference(self, msg: JointState) -> None:
        self._reference = _select(msg.name, msg.position, self.params["joint_names"], self._count)

    def _received(self, stamp: Any, position: FloatArray, valid: bool, force_n: FloatArray | None) -> None:
        valid = valid and bool(np.all(np.isfinite(position)))
        self._feedback = Feedback(stamp, time.monotonic(), position, valid, force_n)
        if self.params["rate_hz"] == 0.0:
            self._cycle()

    def _on_estimate(self, msg: JointEstimate) -> None:
        position = _select(msg.joint_names, msg.position, self.params["joint_names"], self._count)
        forces = _select(msg.actuator_names, msg.actuator_force_n, self._names if msg.actuator_names else [], 2)
        self._received(msg.header.stamp, position, all(msg.valid), forces if np.all(np.isfinite(forces)) else None)

    def _on_joint_state(self, msg: JointState) -> None:
        position = _select(msg.name, msg.position, self.params["joint_names"], self._count)
        self._received(msg.header.stamp, position, True, None)

    def _on_lengths(self, msg: ActuatorLengthArray) -> None:
        lengths = _select(msg.names, msg.length_m, self._names if msg.names else [], 2)
        valid = _select(msg.names, [float(v) for v in msg.valid], self._names if msg.names else [], 2)
        self._lengths = np.where(valid == 1.0, lengths, math.nan)

    def _on_pressures(self, msg: PressureArray) -> None:
        self._pressures = _select(msg.names, msg.pressure_pa, self._names if msg.names else [], 2)

    # --- loop --------------------------------------------------------------------------------

    def _forces(self, feedback: Feedback, lengths: FloatArray) -> FloatArray:
        if feedback.force_n is not None:
            return feedback.force_n
        if self._pressures is None:
            return np.full(2, math.nan)
        return np.array([float(polynomial_force_n(_POLYNOMIALS[i], self._pressures[i], lengths[i]))
                         for i in range(2)])

    def _update(self, reference: FloatArray, feedback: Feedback, dt_s: float, valid: bool) -> Any:
        mode = self._mode
        if mode is ControllerMode.CONTINUUM_FEEDFORWARD:
            return self._controller.update(float(reference[0]))
        if mode is ControllerMode.CONTINUUM_RATE:
            return self._controller.update(float(reference[0]), float(feedback.position[0]), dt_s, valid)
        if mode is ControllerMode.BELLOWS_RATE:
            return self._controller.update(reference, feedback.position, dt_s, valid)
        lengths = self._lengths if self._lengths is not None else np.full(2, math.nan)
        forces = self._forces(feedback, lengths)
        valid = valid and bool(np.all(np.isfinite(lengths)) and np.all(np.isfinite(forces)))
        return self._controller.update(float(reference[0]), np.nan_to_num(lengths), np.nan_to_num(forces), dt_s,
                                       valid, float(feedback.position[0]))

    def _cycle(self) -> None:
        now = time.monotonic()
        feedback, reference = self._feedback, self._reference
        if self._mode is ControllerMode.CONTINUUM_FEEDFORWARD:  # open loop: no feedback needed
            feedback = Feedback(self.get_clock().now().to_msg(), now, np.full(1, math.nan), True, None)
        if feedback is None or reference is None:
            return
        dt_s = 0.0 if self._last_cycle_s is None else now - self._last_cycle_s
        self._last_cycle_s = now
        stale = now - feedback.received_s > self.params["stale_after_s"]
        self._counts["stale"] += stale
        if stale and self.params["on_stale"] == "silence":
            self._last_status = "stale feedback: silent"
            return
        command = self._update(reference, feedback, dt_s, feedback.valid and not stale)
        self._counts["cycles"] += 1
        self._counts["invalid"] += command.status not in (ControllerStatus.OK, ControllerStatus.ZERO_DT)
        self._last_status = "stale feedback" if stale else command.status.value
        msg = PressureArray(names=list(self._names), pressure_pa=[float(v) for v in command.pressure_pa])
        msg.header.stamp = feedback.stamp
        self._publisher.publish(msg)

    def _publish_status(self) -> None:
        feedback = self._feedback
        age = math.inf if feedback is None else time.monotonic() - feedback.received_s
        ok = self._last_status in (ControllerStatus.OK.value, ControllerStatus.ZERO_DT.value)
        level = Level.OK if ok else Level.WARN
        self.publish_diagnostics([self.status("control", level, self._last_status, mode=self._mode.value,
                                              feedback_age_s=age, **self._counts)])


main = main_for(ControllerNode)

if __name__ == "__main__":
    main()
