"""The pneumatics cycle is periodic work, not an executor timer: alone in its process the watchdog
runs on a thread of its own, so a stalled executor does not delay the safe state."""

from __future__ import annotations

import time

from rclpy.context import Context
from rclpy.parameter import Parameter

from softinduct_msgs.msg import PressureArray
from softinduct_ros.control.safety import SafetyEvent, SafetyMode
from softinduct_ros.nodes.pneumatics import PneumaticsNode


def _wait_for_mode(node: PneumaticsNode, mode: SafetyMode, timeout_s: float = 10.0) -> SafetyMode:
    deadline = time.monotonic() + timeout_s
    while node._safety.state.mode is not mode and time.monotonic() < deadline:
        time.sleep(0.005)
    return node._safety.state.mode


def _values(status: object) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


def test_a_stalled_cycle_is_reported_on_the_cycle_status(ros_context: Context) -> None:
    node = PneumaticsNode(context=ros_context)  # 250 Hz, watchdog 0.5 s: late after 50 ms
    try:
        time.sleep(0.1)
        assert node._cycle_status().level == b"\x00"  # on time
        with node._lock:  # what a publish blocked with the GIL held does to the cycle
            time.sleep(0.3)
        time.sleep(0.05)
        stalled = node._cycle_status()
        values = _values(stalled)
        assert stalled.level == b"\x01" and stalled.message.startswith("stalled"), (stalled.message, values)
        assert float(values["longest_gap_s"]) >= 0.29 and values["late_cycles"] == "1", values
        assert float(values["late_after_s"]) == 0.05
        time.sleep(0.05)
        after = node._cycle_status()
        assert after.level == b"\x00" and _values(after)["late_cycles"] == "1", after.message  # counted once
    finally:
        node.close()
        node.destroy_node()


def test_the_watchdog_vents_while_nothing_spins_the_executor(ros_context: Context) -> None:
    node = PneumaticsNode(context=ros_context, parameter_overrides=[
        Parameter("command_timeout_s", value=0.2), Parameter("slew_rate_pa_per_s", value=1.0e9),
        Parameter("max_stamp_age_s", value=0.0)])
    try:
        setpoint = PressureArray(names=["muscle_1", "muscle_2"], pressure_pa=[100e3, 50e3])
        setpoint.header.stamp = node.get_clock().now().to_msg()
        node._on_setpoint(setpoint)  # as the executor would deliver it; then the executor stalls
        modes = [_wait_for_mode(node, SafetyMode.ACTIVE), _wait_for_mode(node, SafetyMode.TIMED_OUT)]
        assert modes == [SafetyMode.ACTIVE, SafetyMode.TIMED_OUT]  # the set-point applied, then timed out
        time.sleep(0.05)  # a few more cycles: the vent needs one at the slew rate
        summary = node._safety.summary(time.monotonic())
        assert summary.mode is SafetyMode.TIMED_OUT, summary
        assert summary.counts[SafetyEvent.WATCHDOG_TIMEOUT.value] == 1
        assert list(summary.output_pa) == [0.0, 0.0]  # vented, by the node's own thread
    finally:
        node.close()
        node.destroy_node()
    assert not node._cycle.running  # close() stopped the cycle before venting
