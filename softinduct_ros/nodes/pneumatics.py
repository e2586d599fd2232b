"""``pneumatics``: safety-checked valve commands from pressure set-points (the last line of defence).

Subscribes ``/pressure_setpoint`` (softinduct_msgs/PressureArray) and ``/estop`` (std_msgs/Bool,
transient-local); every ``1 / rate_hz`` runs :class:`~softinduct_ros.control.safety.PressureSafety`
(limits, slew, watchdog, e-stop latch, lifecycle) and writes the command to its outputs. With
``publish_on_setpoint`` each set-point runs a cycle at once, and that cycle takes the place of the
next periodic cycle: while set-points come at least at ``rate_hz`` the valves get one command per
set-point (not one more per period), and without set-points (watchdog, safe state, e-stop)
the periodic cycle writes at ``rate_hz``, the first at most ``2 / rate_hz`` after the last set-point.

The periodic cycle is not an executor timer but the node's periodic work
(:mod:`softinduct_ros.nodes.periodic`): alone in its process it runs on a thread of its own, so the
watchdog and the safe state do not wait behind a long callback of the executor; in the composed
executable it runs on the spinning thread between executor events (an rclpy timer under the events
executor costs ~0.1 ms of CPU per call on this VM, docs/performance.md: at 250 Hz mostly to skip a
cycle a set-point had already run). Every use of the safety state holds one lock (the periodic
cycle, the set-point, e-stop, service and diagnostics callbacks).

The outputs: the
``/valve_command`` topic always (what the simulated plant consumes), plus an MCP4728 DAC when
``backend = mcp4728``. With ``pressure_backend = ads1115`` it also publishes measured
``/pressures``.

Lifecycle (STYLE 9): the node commands pressure only while active (``autostart`` or the
``~/activate`` service); inactive it vents (0 Pa at the fall rate); ``close()`` writes 0 Pa at
once before the context ends. The e-stop latches until ``~/reset_estop``, refused while
``/estop`` is still true. A set-point whose names are not a permutation of ``actuator_names``
is rejected like a wrong-length one (counted as ``rejected_names`` and ``rejected_shape``).
Hardware failures are counted, reported on ``/diagnostics`` and retried every
``hardware_retry_s``; they never end the node.

A set-point whose ``header.stamp`` is older than ``max_stamp_age_s`` or more than
``max_future_stamp_s`` ahead of the node clock is never applied: it counts as no command (the
watchdog keeps running), per reason on the ``stamps`` status (WARN) and in a throttled WARN log.
The watchdog figure is measured here, on the monotonic clock: from the arrival of the last
accepted set-point to the write of the first command at the safe state after a watchdog timeout
(``setpoint_to_safe_state_s`` on the ``safety`` status, with the number of the timeout it belongs
to, and one WARN log line per timeout).

The ``cycle`` status reports how late the periodic cycle ran (:mod:`~softinduct_ros.nodes.cycle_gaps`):
the longest gap between two cycles since the last report and the count of late cycles, those
more than ``max(2 / rate_hz, 0.1 * command_timeout_s)`` after the previous one (WARN, and a
throttled WARN log): a late cycle delays the valve commands and the watchdog's safe state alike.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Bool, Header
from std_srvs.srv import Trigger

from softinduct_msgs.msg import PressureArray
from softinduct_ros.control.safety import (
    OverLimitPolicy,
    PressureSafety,
    SafeState,
    SafetyConfig,
    SafetyEvent,
    SafetyMode,
)
from softinduct_ros.errors import ConfigurationError
from softinduct_ros.hardware.link import RetryingDevice
from softinduct_ros.hardware.pressure_sensors import Ads1115PressureInput
from softinduct_ros.hardware.scaling import PressureVoltageScale
from softinduct_ros.hardware.valves import (
    DacReference,
    Mcp4728ValveOutput,
    TopicValveOutput,
)
from softinduct_ros.nodes.base import STAMP_PARAMETERS, SoftinductNode
from softinduct_ros.nodes.cycle_gaps import CycleGaps
from softinduct_ros.nodes.diagnostics import Level
from softinduct_ros.nodes.msg_builder import builder_for
from softinduct_ros.nodes.parameters import ParameterSpec
from softinduct_ros.nodes.runtime import main_for

__all__ = ["ESTOP_QOS", "PARAMETERS", "PneumaticsNode", "main", "safety_config"]

_header, _pressure_array = builder_for(Header), builder_for(PressureArray)

#: /estop is latched: a late subscriber still gets the last value.
ESTOP_QOS = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
_REJECTIONS = (
    SafetyEvent.REJECTED_SHAPE,
    SafetyEvent.REJECTED_NONFINITE,
    SafetyEvent.REJECTED_NEGATIVE,
    SafetyEvent.REJECTED_OVER_LIMIT,
)


def _p(name: str, kind: type, default: Any, description: str, unit: str = "", **kw: Any) -> ParameterSpec:
    return ParameterSpec(name, kind, default, description, unit, read_only=True, **kw)


PARAMETERS: tuple[ParameterSpec, ...] = (
    _p("backend", str, "sim", "valve output: the /valve_command topic only, or also an MCP4728 DAC",
       choices=("sim", "mcp4728")),
    _p("actuator_names", str, ["muscle_1", "muscle_2"], "actuators, in command order",
       array=True, min_length=1),
    _p("max_pressure_pa", float, [0.31e6, 0.31e6],
       "per-actuator pressure limit (seed: 0.31 MPa revolute, 0.20 continuum, 0.41 bellows)", "Pa",
       array=True, min_length=1, min_value=1.0, max_value=1.0e6),
    _p("rate_hz", float, 250.0, "valve command rate (also in the safe state)", "Hz",
       min_value=1.0, max_value=2000.0),
    _p("slew_rate_pa_per_s", float, 2.0e6, "maximum pressure change rate, up and down", "Pa/s",
       min_value=1.0, max_value=1.0e9),
    _p("command_timeout_s", float, 0.5, "watchdog: safe state without a valid set-point", "s",
       min_value=0.001, max_value=60.0),
    _p("safe_state", str, "vent", "target when timed out or a set-point is rejected",
       choices=tuple(s.value for s in SafeState)),
    _p("base_pressure_pa", float, [0.0], "pressure of safe_state base (one value or one per actuator)",
       "Pa", array=True, min_length=1, min_value=0.0, max_value=1.0e6),
    _p("over_limit", str, "reject", "set-points above the limit: reject the cycle or clip",
       choices=tuple(p.value for p in OverLimitPolicy)),
    _p("publish_on_setpoint", bool, False, "run a cycle and publish at once on each set-point (no sampling "
       "delay of up to 1 / rate_hz); it stands in for the next periodic cycle (docs/performance.md)"),
    _p("autostart", bool, True, "activate at start (else wait for ~/activate)"),
    _p("diagnostics_period_s", float, 0.2, "period of /diagnostics", "s", min_value=0.01, max_value=10.0),
    _p("hardware_retry_s", float, 1.0, "wait before re-opening a failed device", "s",
       min_value=0.01, max_value=60.0),
    _p("i2c_bus", int, 1, "I2C adapter number (/dev/i2c-N)", min_value=0, max_value=255),
    _p("dac_address", int, 0x60, "MCP4728 7-bit address", min_value=0x60, max_value=0x67),
    _p("dac_reference", str, "internal", "MCP4728 reference", choices=tuple(r.value for r in DacReference)),
    _p("dac_gain", int, 2, "MCP4728 gain with the internal reference", min_value=1, max_value=2),
    _p("dac_vdd_v", float, 5.0, "MCP4728 supply", "V", min_value=2.7, max_value=5.5),
    _p("valve_full_scale_pressure_pa", float, 0.9e6, "regulator pressure at full-scale voltage", "Pa",
       min_value=1.0, max_value=1.0e7),
    _p("valve_full_scale_voltage_v", float, 4.096, "DAC voltage for the regulator's full scale", "V",
       min_value=0.001, max_value=5.5),
    _p("valve_zero_voltage_v", float, 0.0, "DAC voltage for 0 Pa", "V", min_value=0.0, max_value=5.5),
    _p("pressure_backend", str, "none", "measured pressures: none, or an ADS1115 ADC publishing /pressures",
       choices=("none", "ads1115")),
    _p("adc_address", int, 0x48, "ADS1115 7-bit address", min_value=0x48, max_value=0x4B),
    _p("adc_channels", int, [], "ADS1115 input of each actuator (empty: 0, 1, ...)", array=True,
       min_value=0, max_value=3),
    _p("adc_full_scale_range_v", float, 6.144, "ADS1115 PGA range", "V", min_value=0.256, max_value=6.144),
    _p("sensor_full_scale_pressure_pa", float, 1.0e6, "transducer pressure at full-scale voltage", "Pa",
       min_value=1.0, max_value=1.0e7),
    _p("sensor_full_scale_voltage_v", float, 4.5, "transducer voltage at full scale", "V",
       min_value=0.001, max_value=6.144),
    _p("sensor_zero_voltage_v", float, 0.5, "transducer voltage at 0 Pa", "V", min_value=0.0, max_value=6.144),
    _p("pressure_rate_hz", float, 50.0, "/pressures rate (ADC scan)", "Hz", min_value=0.1, max_value=200.0),
    *(replace(spec, read_only=True) for spec in STAMP_PARAMETERS),  # safety limits: fixed at start
)


def safety_config(values: Mapping[str, Any]) -> SafetyConfig:
    """The core's limits from the node's parameter values (raises ControlConfigError)."""
    return SafetyConfig(
        max_pressure_pa=tuple(values["max_pressure_pa"]),
        rise_rate_pa_per_s=values["slew_rate_pa_per_s"],
        fall_rate_pa_per_s=values["slew_rate_pa_per_s"],
        command_timeout_s=values["command_timeout_s"],
        safe_state=SafeState(values["safe_state"]),
        base_pressure_pa=tuple(values["base_pressure_pa"]),
        over_limit=OverLimitPolicy(values["over_limit"]),
    )


def _valve_scale(values: Mapping[str, Any]) -> PressureVoltageScale:
    return PressureVoltageScale(values["valve_full_scale_pressure_pa"],
                                values["valve_full_scale_voltage_v"], values["valve_zero_voltage_v"])


def _sensor_scale(values: Mapping[str, Any]) -> PressureVoltageScale:
    return PressureVoltageScale(values["sensor_full_scale_pressure_pa"],
                                values["sensor_full_scale_voltage_v"], values["sensor_zero_voltage_v"])


def _check(values: Mapping[str, Any]) -> str | None:
    n = len(values["actuator_names"])
    if len(set(values["actuator_names"])) != n:
        return f"actuator_names {values['actuator_names']} must be unique"
    if len(values["max_pressure_pa"]) != n:
        return f"max_pressure_pa has {len(values['max_pressure_pa'])} values for {n} actuator_names"
    if len(values["base_pressure_pa"]) not in (1, n):
        return f"base_pressure_pa needs 1 or {n} values, got {len(values['base_pressure_pa'])}"
    if values["backend"] == "mcp4728" and n > 4:
        return f"backend mcp4728 drives at most 4 actuators, got {n}"
    if values["pressure_backend"] == "ads1115" and values["adc_channels"] and len(values["adc_channels"]) != n:
        return f"adc_channels needs {n} values (one per actuator), got {len(values['adc_channels'])}"
    try:
        safety_config(values)
        _valve_scale(values)
        _sensor_scale(values)
    except ConfigurationError as err:
        return str(err)
    return None


class PneumaticsNode(SoftinductNode):
    """The pneumatics node (see the module docstring for topics, services and behaviour)."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("pneumatics", PARAMETERS, [_check], **node_kwargs)
        values = self.params.values()
        self._names = tuple(values["actuator_names"])
        self._publish_on_setpoint = values["publish_on_setpoint"]
        self._safety = PressureSafety(safety_config(values))
        self._pending: NDArray[np.float64] | None = None
        self._pending_stamp: Any = None
        self._pending_arrival_s = math.nan
        self._accepted_arrival_s = math.nan
        self._timed_out_unsafe = False  # a watchdog timeout whose safe state is not written yet
        self._safe_after_s = math.nan
        self._safe_after_trip = 0
        self._command_stamp: Any = None
        self._rejected_names = 0
        self._reported_rejections = 0
        self._valve_pub = self.create_publisher(PressureArray, "/valve_command", 10)
        self._topic_output = TopicValveOutput(self._publish_command)
        self._dac = self._make_dac(values)
        self._adc = self._make_adc(values)
        self.create_subscription(PressureArray, "/pressure_setpoint", self._on_setpoint, 10)
        self.create_subscription(Bool, "/estop", self._on_estop, ESTOP_QOS)
        self.create_service(Trigger, "~/activate", self._on_activate)
        self.create_service(Trigger, "~/deactivate", self._on_deactivate)
        self.create_service(Trigger, "~/reset_estop", self._on_reset_estop)
        self._setpoint_cycle_ran = False  # a set-point's cycle ran since the last periodic cycle
        self._cycle_gaps = CycleGaps(max(2.0 / values["rate_hz"], 0.1 * values["command_timeout_s"]))
        self._lock = threading.Lock()  # the safety state and the pending set-point
        self.create_timer(values["diagnostics_period_s"], self._publish_status)
        if values["autostart"]:
            self._safety.activate()
        self._cycle = self.start_periodic_work("pneumatics-cycle", 1.0 / values["rate_hz"], self._on_period)
        self.get_logger().info(
            f"pneumatics: {len(self._names)} actuators {list(self._names)}, limits "
            f"{list(self._safety.config.max_pressure_pa)} Pa, backend {values['backend']}, "
            f"{'active' if values['autostart'] else 'inactive (call ~/activate)'}")

    # --- construction helpers -------------------------------------------------------------

    def _report(self, what: str) -> Any:
        def report(message: str) -> None:
            self.get_logger().error(f"{what}: {message}", throttle_duration_sec=2.0)
        return report

    def _make_dac(self, values: Mapping[str, Any]) -> RetryingDevice[Mcp4728ValveOutput] | None:
        if values["backend"] != "mcp4728":
            return None
        scale = _valve_scale(values)
        return RetryingDevice(lambda: Mcp4728ValveOutput(
            values["i2c_bus"], len(self._names), scale, values["dac_address"],
            DacReference(values["dac_reference"]), values["dac_gain"], values["dac_vdd_v"],
        ), values["hardware_retry_s"], self._report("valve DAC"))

    def _make_adc(self, values: Mapping[str, Any]) -> RetryingDevice[Ads1115PressureInput] | None:
        if values["pressure_backend"] != "ads1115":
            return None
        channels = values["adc_channels"] or list(range(len(self._names)))
        scale = _sensor_scale(values)
        link = RetryingDevice(lambda: Ads1115PressureInput(
            values["i2c_bus"], channels, scale, values["adc_address"], values["adc_full_scale_range_v"],
        ), values["hardware_retry_s"], self._report("pressure ADC"))
        publisher = self.create_publisher(PressureArray, "/pressures", 10)
        self.create_timer(1.0 / values["pressure_rate_hz"], lambda: self._read_pressures(link, publisher))
        return link

    # --- callbacks ---------------------------------------------------------------------------

    def _on_setpoint(self, msg: PressureArray) -> None:
        if not self.admit_stamp(msg.header.stamp, "pressure set-point"):
            return  # never applied: counts as no command for the watchdog
        names = tuple(msg.names)
        values = np.asarray(msg.pressure_pa, dtype=float)
        if names != self._names:
            if sorted(names) != sorted(self._names) or len(values) != len(names):
                self._rejected_names += 1
                values = np.empty(0)  # rejected by the core as a shape error
            else:
                values = values[[names.index(name) for name in self._names]]
        with self._lock:
            self._pending, self._pending_stamp = values, msg.header.stamp
            self._pending_arrival_s = time.monotonic()
            if self._publish_on_setpoint:
                self._tick()
                self._setpoint_cycle_ran = True

    def _on_period(self) -> None:
        """The fixed-rate cycle; with ``publish_on_setpoint`` a set-point's cycle since the last
        periodic cycle stands in for it (no second command for the same set-point)."""
        called_s = time.monotonic()
        with self._lock:
            late_s = self._cycle_gaps.tick(called_s)
            if self._setpoint_cycle_ran:
                self._setpoint_cycle_ran = False
            else:
                self._tick()
        if late_s is not None:  # logged after the cycle, outside the lock: a log is a /rosout publish
            self.get_logger().warning(
                f"valve cycle ran {late_s * 1e3:.0f} ms after the previous one (period "
                f"{self._cycle.period_s * 1e3:.1f} ms): valve commands and the watchdog were as late",
                throttle_duration_sec=2.0)

    def _on_estop(self, msg: Bool) -> None:
        with self._lock:
            self._safety.set_estop(bool(msg.data))
        if msg.data:
            self.get_logger().warning("e-stop engaged: venting; latched until ~/reset_estop")

    def _on_activate(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        with self._lock:
            self._safety.activate()
        response.success, response.message = True, "active: waiting for a valid set-point"
        return response

    def _on_deactivate(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        with self._lock:
            self._safety.deactivate()
        response.success, response.message = True, "inactive: venting"
        return response

    def _on_reset_estop(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        with self._lock:
            response.success = self._safety.reset_estop()
        response.message = ("e-stop reset: waiting for a fresh set-point" if response.success
                            else "refused: /estop is still engaged; release it first")
        return response

    def _tick(self) -> None:
        """One safety cycle and its write (the caller holds the lock)."""
        setpoint, stamp = self._pending, self._pending_stamp
        self._pending = None
        output, events = self._safety.step(time.monotonic(), setpoint)
        if setpoint is not None and not any(e in _REJECTIONS for e in events):
            self._command_stamp = stamp
            self._accepted_arrival_s = self._pending_arrival_s
        if self._safety.state.mode is not SafetyMode.ACTIVE:
            self._command_stamp = None
        self._write(output)
        self._measure_watchdog(events)

    def _measure_watchdog(self, events: tuple[SafetyEvent, ...]) -> None:
        """After a watchdog timeout, time the first written command at the safe state (no slew left)."""
        if SafetyEvent.WATCHDOG_TIMEOUT in events:
            self._timed_out_unsafe = True
        if not self._timed_out_unsafe:
            return
        if self._safety.state.mode is not SafetyMode.TIMED_OUT:
            self._timed_out_unsafe = False  # restored (or e-stop, deactivated) before reaching it
        elif SafetyEvent.SLEW_LIMITED not in events:
            self._timed_out_unsafe = False
            self._safe_after_s = time.monotonic() - self._accepted_arrival_s
            self._safe_after_trip = self._safety.state.count(SafetyEvent.WATCHDOG_TIMEOUT)
            self.get_logger().warning(
                f"watchdog: no valid set-point within command_timeout_s "
                f"{self._safety.config.command_timeout_s} s; safe state ({self._safety.config.safe_state.value}) "
                f"written {self._safe_after_s * 1e3:.1f} ms after the last accepted set-point arrived")

    def _write(self, output: NDArray[np.float64]) -> None:
        """The valves first, then the topic: a publish can block (up to 1 s on a locked Fast DDS
        shared-memory port, docs/performance.md run Z) and must not hold back the regulators' command."""
        if self._dac is not None:
            self._dac.use(time.monotonic(), lambda dac: dac.write(output))
        self._topic_output.write(output)

    def _publish_command(self, output: NDArray[np.float64]) -> None:
        stamp = self._command_stamp or self.get_clock().now().to_msg()
        self._valve_pub.publish(_pressure_array(header=_header(stamp=stamp), names=list(self._names),
                                                pressure_pa=[float(v) for v in output]))

    def _read_pressures(self, link: RetryingDevice[Ads1115PressureInput], publisher: Any) -> None:
        pressures = link.use(time.monotonic(), lambda adc: adc.read())
        if pressures is None:
            return
        publisher.publish(_pressure_array(header=_header(stamp=self.get_clock().now().to_msg()), names=list(self._names),
                                          pressure_pa=[float(v) for v in pressures]))

    # --- diagnostics -------------------------------------------------------------------------

    def _safety_status(self) -> Any:
        with self._lock:
            summary = self._safety.summary(time.monotonic())
        rejections = sum(summary.counts[e.value] for e in _REJECTIONS)
        new_rejections, self._reported_rejections = rejections - self._reported_rejections, rejections
        if summary.estop_latched:
            level, message = Level.ERROR, "e-stop latched: vented"
        elif new_rejections:
            level, message = Level.WARN, f"{new_rejections} set-point(s) rejected"
        elif summary.mode is SafetyMode.TIMED_OUT:
            level, message = Level.WARN, "no valid set-point within command_timeout_s: safe state"
            if self._safe_after_trip:
                message += f" (written {self._safe_after_s * 1e3:.1f} ms after the last accepted set-point)"
        else:
            level, message = Level.OK, summary.mode.value
        return self.status(
            "safety", level, message, mode=summary.mode.value, estop_input=summary.estop_input,
            estop_latched=summary.estop_latched,
            time_since_last_command_s=summary.time_since_valid_command_s,
            interventions=rejections + summary.counts[SafetyEvent.WATCHDOG_TIMEOUT.value],
            rejected_names=self._rejected_names, output_pa=list(summary.output_pa),
            setpoint_to_safe_state_s=self._safe_after_s, setpoint_to_safe_state_trip=self._safe_after_trip,
            **{f"count_{event}": n for event, n in summary.counts.items()})

    def _cycle_status(self) -> Any:
        with self._lock:
            longest_s, late_cycles = self._cycle_gaps.take_longest(), self._cycle_gaps.late_cycles
        late = longest_s > self._cycle_gaps.late_after_s
        message = f"stalled {longest_s * 1e3:.0f} ms" if late else "on time"
        return self.status("cycle", Level.WARN if late else Level.OK, message, longest_gap_s=longest_s,
                           late_cycles=late_cycles, late_after_s=self._cycle_gaps.late_after_s,
                           period_s=self._cycle.period_s)

    def _device_status(self, component: str, link: RetryingDevice[Any]) -> Any:
        level = Level.OK if link.healthy else Level.ERROR
        message = "ok" if link.healthy else (link.last_error or "not open")
        return self.status(component, level, message, failures=link.failures,
                           consecutive_failures=link.consecutive_failures)

    def _publish_status(self) -> None:
        statuses = [self._safety_status(), self._cycle_status(), self.stamp_status()]
        for component, link in (("valve_dac", self._dac), ("pressure_adc", self._adc)):
            if link is not None:
                statuses.append(self._device_status(component, link))
        self.publish_diagnostics(statuses)

    def close(self) -> None:
        """Stop the periodic cycle, vent at once (0 Pa on every output, no slew) and release the hardware."""
        self._cycle.stop()
        with self._lock:
            self._safety.deactivate()
            self._command_stamp = None
            self._write(np.zeros(len(self._names)))
        for link in (self._dac, self._adc):
            if link is not None:
                link.close()
        self.get_logger().info("pneumatics closed: vented")


main = main_for(PneumaticsNode)

if __name__ == "__main__":
    main()
