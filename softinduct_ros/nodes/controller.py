"""``controller``: pressure set-points from a joint reference and a joint estimate (Ch V-VI).

Subscribes ``/joint_reference`` (sensor_msgs/JointState) and the feedback: with
``feedback = estimate`` ``/joint_estimate`` (softinduct_msgs/JointEstimate, or ``/joint_states``
JointState when ``estimate_message = joint_state``); with ``feedback = ground_truth``
``/sim/ground_truth`` (JointState; the revolute modes then use it as an encoder, Eq 5.9).
``joint_names`` picks the joints of the reference and of the estimate; with ground-truth
feedback ``ground_truth_names`` picks the instrument among the simulator's truth columns
(``[alpha_encoder]``, ``[alpha_camera]``, ``[u_imu, v_imu]``; empty: ``joint_names``).
Publishes ``/pressure_setpoint`` (softinduct_msgs/PressureArray) every ``1 / rate_hz`` (or on
each feedback message when ``rate_hz = 0``), stamped with the feedback message's stamp
(``continuum_feedforward`` is open loop: it needs only the reference and is stamped now).

Modes (``mode``), each the pure core's controller:

- ``revolute_pid`` (:class:`~softinduct_ros.control.revolute.RevolutePidController`, Eq 5.8) and
  ``revolute_joint`` (:class:`~softinduct_ros.control.revolute.RevoluteJointController`): need the
  actuator lengths (``lengths_topic``) and forces, taken from the estimate's
  ``actuator_force_n`` when finite, else from ``/pressures`` and the lengths with Eq 5.5; forces
  become pressures with the inverse of Eq 5.5 with the ``force_<term>`` / ``extended_length_m``
  polynomials (the joint_estimator's names; give both nodes the same fitted values).
- ``continuum_rate`` / ``continuum_feedforward`` (Eqs 5.12-5.16).
- ``bellows_rate`` (Eqs 6.14-6.16), on the two components ``(u, v)``.

The parameter -> config -> controller wiring is the pure core's
(:mod:`softinduct_ros.control.configuration`), shared with the in-process experiments; this
module translates messages and parameters. Gains and limits are runtime parameters. Every set request is validated by building the core's
configs (``RevolutePidConfig``/``RevoluteJointConfig``/``ContinuumConfig``/``BellowsConfig``)
from the would-be values: an invalid value is refused with the core's reason and nothing
changes; an accepted one rebuilds the controller, effective on the next output (the rate
controllers keep their integrated ΔP; the revolute controllers restart their PIDs).

Feedback older than ``stale_after_s`` (by arrival time) is invalid: with ``on_stale = fallback``
the core's ``invalid_input`` policy (hold / neutral / vent) is published; with ``silence``
nothing is published, so the pneumatics watchdog applies its safe state. Either is a WARN.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

from softinduct_msgs.msg import ActuatorLengthArray, JointEstimate, PressureArray
from softinduct_ros.control.configuration import (
    CONTROLLER_DEFAULTS,
    ControlInput,
    ControllerMode,
    build_controller,
    control_step,
    forces_from_pressures_n,
)
from softinduct_ros.control.errors import ControlConfigError
from softinduct_ros.control.loop import ControllerStatus, InvalidInputPolicy
from softinduct_ros.estimation.configuration import FORCE_TERMS, force_polynomials
from softinduct_ros.estimation.joint import InputPicker
from softinduct_ros.nodes.base import STAMP_PARAMETERS, SoftinductNode
from softinduct_ros.nodes.diagnostics import Level
from softinduct_ros.nodes.msg_builder import builder_for
from softinduct_ros.nodes.parameters import ParameterSpec
from softinduct_ros.nodes.runtime import main_for

__all__ = ["PARAMETERS", "ControllerMode", "ControllerNode", "main"]

_header, _pressure_array = builder_for(Header), builder_for(PressureArray)

FloatArray = NDArray[np.float64]

_REVOLUTE = (ControllerMode.REVOLUTE_PID, ControllerMode.REVOLUTE_JOINT)
_DEFAULT_ACTUATORS = {"revolute": ["muscle_1", "muscle_2"], "continuum": ["muscle_1", "muscle_2"],
                      "bellows": ["bellows_1", "bellows_2", "bellows_3", "bellows_4"]}


def _ro(name: str, kind: type, default: Any, description: str, unit: str = "", **kw: Any) -> ParameterSpec:
    return ParameterSpec(name, kind, default, description, unit, read_only=True, **kw)


def _gain(name: str, description: str, unit: str = "", **kw: Any) -> ParameterSpec:
    """A runtime-tunable core value (default from the core); its limits are the core config's."""
    default = CONTROLLER_DEFAULTS[name]
    return ParameterSpec(name, type(default[0]) if isinstance(default, list) else type(default),
                         default, description, unit, array=isinstance(default, list), **kw)


PARAMETERS: tuple[ParameterSpec, ...] = (
    _ro("mode", str, CONTROLLER_DEFAULTS["mode"], "controller", choices=tuple(m.value for m in ControllerMode)),
    _ro("feedback", str, CONTROLLER_DEFAULTS["feedback"], "feedback source (revolute: selects Table 5.3's gains)",
        choices=("estimate", "ground_truth")),
    _ro("estimate_message", str, "joint_estimate",
        "feedback=estimate: /joint_estimate (JointEstimate) or /joint_states (JointState)",
        choices=("joint_estimate", "joint_state")),
    _ro("actuator_names", str, [], "names in /pressure_setpoint (empty: the mode's defaults)", array=True),
    _ro("joint_names", str, [], "joints to read from /joint_reference and the estimate (empty: first positions)",
        array=True),
    _ro("ground_truth_names", str, [], "feedback=ground_truth: the instrument's joints in /sim/ground_truth, "
        "e.g. [alpha_encoder] or [u_imu, v_imu] (empty: joint_names)", array=True),
    _ro("lengths_topic", str, "/actuator_lengths", "actuator lengths for the revolute modes"),
    _ro("rate_hz", float, 250.0, "control rate (0: one cycle per feedback message)", "Hz",
        min_value=0.0, max_value=2000.0),
    _ro("stale_after_s", float, 0.1, "feedback older than this is invalid", "s",
        min_value=0.001, max_value=10.0),
    _ro("on_stale", str, "fallback", "stale feedback: publish the invalid_input fallback, or nothing",
        choices=("fallback", "silence")),
    _ro("diagnostics_period_s", float, 0.5, "period of /diagnostics", "s", min_value=0.01, max_value=10.0),
    _gain("invalid_input", "command on invalid feedback", choices=tuple(p.value for p in InvalidInputPolicy)),
    _gain("invalid_hold_limit_s", "invalid_input hold: longest hold, then the neutral command (1e9: for good)", "s",
          min_value=0.0),
    _gain("revolute.kp", "PID proportional gain, Smart Braid feedback (Table 5.3)", "N/rad"),
    _gain("revolute.ki", "PID integral gain, Smart Braid feedback (Table 5.3)", "N/(rad s)"),
    _gain("revolute.kd", "PID derivative gain, Smart Braid feedback (Table 5.3)", "N s/rad"),
    _gain("revolute.encoder_kp", "PID proportional gain, encoder feedback (Table 5.3)", "N/rad"),
    _gain("revolute.encoder_ki", "PID integral gain, encoder feedback (Table 5.3)", "N/(rad s)"),
    _gain("revolute.encoder_kd", "PID derivative gain, encoder feedback (Table 5.3)", "N s/rad"),
    _gain("revolute.joint_gain_scale", "revolute_joint: factor on the Table 5.3 gains (tuned)"),
    _gain("revolute.integral_limit_n", "limit of |ki ∫e| (§5.2.4)", "N"),
    _gain("revolute.max_force_n", "PID output limit", "N"),
    _gain("revolute.preload_n", "preload force F_pre", "N"),
    _gain("revolute.preload_ki", "revolute_joint preload loop integral gain", "1/s"),
    _gain("revolute.preload_integral_limit_n", "revolute_joint preload loop integral limit", "N"),
    _gain("revolute.neutral_length_m",
          "actuator lengths at 0 rad (Table 5.1 zero points through Eq 4.2; match the estimator)", "m"),
    _gain("revolute.pulley_radius_m", "pulley radius r", "m"),
    _gain("revolute.compliance_m_per_n", "connection compliance 1/k (Table 5.1)", "m/N"),
    _gain("revolute.derivative_window", "samples of the error-rate moving average (§5.2.4)"),
    _gain("revolute.max_pressure_pa", "pressure clip (§5.2.4)", "Pa"),
    _gain("extended_length_m", "revolute: l_e of Eq 5.4 (as joint_estimator)", "m", min_length=2),
    *(_gain(f"force_{term}", f"revolute: {term} of Eq 5.5, inverted for the pressures (as joint_estimator; "
            "Table 5.2 by default)", min_length=2) for term in FORCE_TERMS),
    _gain("continuum.rate_gain_per_s", "k_c (§5.3.4)", "1/s"),
    _gain("continuum.angle_per_pressure_rad_per_pa", "a_cp (Table 5.4)", "rad/Pa"),
    _gain("continuum.angle_offset_rad", "b_cp (Table 5.4)", "rad"),
    _gain("continuum.base_pressure_pa", "P_base (§5.3.2)", "Pa"),
    _gain("continuum.max_pressure_pa", "pressure clip (§5.3.4)", "Pa"),
    _gain("bellows.pressure_per_angle_pa_per_rad", "a_p (§6.4.3)", "Pa/rad"),
    _gain("bellows.kp_per_s", "k_p", "1/s"),
    _gain("bellows.kd", "k_d (0 for 0 kg, 0.1 for 9 kg)"),
    _gain("bellows.derivative_window", "samples of the error-rate regression"),
    _gain("bellows.base_pressure_pa", "P_base", "Pa"),
    _gain("bellows.max_pressure_pa", "pressure clip", "Pa"),
    *STAMP_PARAMETERS,
)


def _core_values(values: Mapping[str, Any]) -> dict[str, Any]:
    return {name: values[name] for name in CONTROLLER_DEFAULTS}


def _check(values: Mapping[str, Any]) -> str | None:
    try:
        build_controller(ControllerMode(values["mode"]), _core_values(values))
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


class _Selector:
    """Values of fixed ``wanted`` names from one message stream, NaN where missing (or invalid).

    The name lookup is :class:`~softinduct_ros.estimation.joint.InputPicker`'s, cached per
    incoming names tuple. With no ``wanted`` names (or ``positional_if_unnamed`` and a message
    without names) the first ``count`` values are taken instead, NaN-padded. A name whose last
    occurrence has no value (a message with fewer values than names) is missing.

    Args:
        wanted: names to pick, in order (empty: by position).
        count: number of values picked by position.
        positional_if_unnamed: a message without names is read by position.
    """

    def __init__(self, wanted: Sequence[str], count: int, positional_if_unnamed: bool = False) -> None:
        self._picker = InputPicker(wanted) if wanted else None
        self._count = count
        self._positional_if_unnamed = positional_if_unnamed

    def __call__(self, names: Sequence[str], values: Sequence[float], valid: Sequence[bool] | None = None) -> FloatArray:
        """The picked values (shape ``(len(wanted),)``, or ``(count,)`` by position); ``valid`` False -> NaN."""
        if self._picker is None or (self._positional_if_unnamed and not names):
            if valid is not None:
                values = [v if ok else math.nan for v, ok in zip(values, valid)]
            picked = [float(v) for v in values[: self._count]]
            return np.array(picked + [math.nan] * (self._count - len(picked)))
        if len(values) < len(names) or (valid is not None and len(valid) < len(names)):
            # Pad to the names so that the last occurrence of a name decides, even without a value.
            values = [*values, *[math.nan] * (len(names) - len(values))]
            valid = None if valid is None else [*valid, *[False] * (len(names) - len(valid))]
        return np.array(self._picker.pick(names, values, valid))


class ControllerNode(SoftinductNode):
    """The controller node (see the module docstring)."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("controller", PARAMETERS, [_check], **node_kwargs)
        values = self.params.values()
        self._mode = ControllerMode(values["mode"])
        self._names = values["actuator_names"] or _DEFAULT_ACTUATORS[self._mode.family]
        self._count = self._mode.joint_count
        truth = values["ground_truth_names"] if values["feedback"] == "ground_truth" else []
        self._pick_reference = _Selector(values["joint_names"], self._count)
        self._pick_feedback = _Selector(truth or values["joint_names"], self._count)
        self._pick_forces, self._pick_lengths, self._pick_pressures = (
            _Selector(self._names, 2, positional_if_unnamed=True) for _ in range(3))
        self._build(values)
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
            # Only the newest of each is used, at the cycle: sampled, not a callback per message.
            self._samples = (
                self.sample_input(ActuatorLengthArray, values["lengths_topic"], qos_profile_sensor_data,
                                  self._on_lengths),
                self.sample_input(PressureArray, "/pressures", qos_profile_sensor_data, self._on_pressures))

    def on_parameters_changed(self, names: set[str]) -> None:
        """Rebuild the controller from the accepted values (validated by ``_check``)."""
        old = self._controller
        self._build(self.params.values())
        if hasattr(old, "delta_pressure_pa"):
            self._controller.reset(old.delta_pressure_pa)
        self.get_logger().info(f"controller: applied {sorted(names)}")

    def _build(self, values: Mapping[str, Any]) -> None:
        core = _core_values(values)
        self._controller = build_controller(self._mode, core)
        self._polynomials = force_polynomials(core)

    # --- inputs ------------------------------------------------------------------------------

    def _on_reference(self, msg: JointState) -> None:
        self._reference = self._pick_reference(msg.name, msg.position)

    def _received(self, stamp: Any, position: FloatArray, valid: bool, force_n: FloatArray | None) -> None:
        valid = valid and all(map(math.isfinite, position.tolist()))
        self._feedback = Feedback(stamp, time.monotonic(), position, valid, force_n)
        if self.params["rate_hz"] == 0.0:
            self._cycle()

    def _on_estimate(self, msg: JointEstimate) -> None:
        if not self.admit_stamp(msg.header.stamp, "joint estimate"):
            return
        position = self._pick_feedback(msg.joint_names, msg.position)
        forces = self._pick_forces(msg.actuator_names, msg.actuator_force_n)
        finite = all(map(math.isfinite, forces.tolist()))
        self._received(msg.header.stamp, position, all(msg.valid), forces if finite else None)

    def _on_joint_state(self, msg: JointState) -> None:
        if not self.admit_stamp(msg.header.stamp, "ground truth"):
            return
        position = self._pick_feedback(msg.name, msg.position)
        self._received(msg.header.stamp, position, True, None)

    def _on_lengths(self, msg: ActuatorLengthArray, _delay_s: float = 0.0) -> None:
        self._lengths = self._pick_lengths(msg.names, msg.length_m, msg.valid)

    def _on_pressures(self, msg: PressureArray, _delay_s: float = 0.0) -> None:
        self._pressures = self._pick_pressures(msg.names, msg.pressure_pa)

    # --- loop --------------------------------------------------------------------------------

    def _forces(self, feedback: Feedback, lengths: FloatArray) -> FloatArray:
        if feedback.force_n is not None:
            return feedback.force_n
        if self._pressures is None:
            return np.full(2, math.nan)
        return forces_from_pressures_n(self._polynomials, self._pressures, lengths)

    def _update(self, reference: FloatArray, feedback: Feedback, dt_s: float, valid: bool) -> Any:
        lengths = forces = None
        if self._mode in _REVOLUTE:
            for sample in self._samples:
                sample.refresh()
            lengths = self._lengths if self._lengths is not None else np.full(2, math.nan)
            forces = self._forces(feedback, lengths)
        return control_step(self._mode, self._controller, reference,
                            ControlInput(feedback.position, valid, lengths, forces), dt_s)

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
        self._publisher.publish(_pressure_array(header=_header(stamp=feedback.stamp), names=list(self._names),
                                                pressure_pa=[float(v) for v in command.pressure_pa]))

    def _publish_status(self) -> None:
        feedback = self._feedback
        age = math.inf if feedback is None else time.monotonic() - feedback.received_s
        ok = self._last_status in (ControllerStatus.OK.value, ControllerStatus.ZERO_DT.value)
        level = Level.OK if ok else Level.WARN
        self.publish_diagnostics([self.status("control", level, self._last_status, mode=self._mode.value,
                                              feedback_age_s=age, **self._counts), self.stamp_status()])


main = main_for(ControllerNode)

if __name__ == "__main__":
    main()
