"""The pneumatics node in-process: set-point stamps and the watchdog figure measured in the node."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter

from softinduct_msgs.msg import PressureArray
from softinduct_ros.nodes.pneumatics import PneumaticsNode

NAMES = ["muscle_1", "muscle_2"]
GOOD_PA = [0.1e6, 0.05e6]
STALE_PA = [0.2e6, 0.2e6]  # distinguishable from GOOD_PA: must never reach the valves
TIMEOUT_S = 0.3
NS_PER_S = 10**9


class Run:
    """The node and a probe in one executor; what the probe saw."""

    def __init__(self, context: Context) -> None:
        self.node = PneumaticsNode(context=context, parameter_overrides=[
            Parameter("slew_rate_pa_per_s", value=1.0e9), Parameter("diagnostics_period_s", value=0.05),
            Parameter("command_timeout_s", value=TIMEOUT_S)])
        self.probe = rclpy.create_node("pneumatics_stamp_probe", context=context)
        self.commands: list[list[float]] = []
        self.statuses: list[DiagnosticStatus] = []
        self.probe.create_subscription(PressureArray, "/valve_command",
                                       lambda m: self.commands.append(list(m.pressure_pa)), 100)
        self.probe.create_subscription(DiagnosticArray, "/diagnostics",
                                       lambda m: self.statuses.extend(m.status), 100)
        self.pub = self.probe.create_publisher(PressureArray, "/pressure_setpoint", 10)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.executor.add_node(self.probe)

    def send(self, values: list[float], age_s: float) -> None:
        msg = PressureArray(names=NAMES, pressure_pa=values)
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(time.time_ns() - round(age_s * NS_PER_S), NS_PER_S)
        self.pub.publish(msg)

    def spin(self, until: Callable[[], bool], values: list[float] | None = None, age_s: float = 0.0,
             timeout_s: float = 20.0) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if values is not None:
                self.send(values, age_s)
            self.executor.spin_once(timeout_sec=0.01)
            if until():
                return True
        return False

    def values(self, component: str) -> list[dict[str, str]]:
        return [{kv.key: kv.value for kv in s.values} for s in self.statuses if s.name == f"pneumatics: {component}"]

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.probe.destroy_node()


@pytest.fixture
def run(ros_context: Context) -> Iterator[Run]:
    """Pressurised with fresh set-points, then fed only stale ones until the watchdog vented."""
    run = Run(ros_context)
    try:
        assert run.spin(lambda: run.commands[-5:] == [GOOD_PA] * 5, GOOD_PA), run.commands[-5:]
        assert run.spin(lambda: any(int(v["setpoint_to_safe_state_trip"]) for v in run.values("safety")),
                        STALE_PA, age_s=2.0)
        yield run
    finally:
        run.close()


def test_stale_set_points_are_never_applied_and_the_watchdog_vents(run: Run) -> None:
    assert STALE_PA not in run.commands
    assert run.commands[-1] == [0.0, 0.0]
    assert any(v["count_watchdog_timeout"] == "1" for v in run.values("safety"))
    stamps = [v for v in run.values("stamps") if v["rejected_stale"] != "0"]
    assert stamps and float(stamps[0]["worst_rejected_age_s"]) >= 2.0


def test_the_watchdog_figure_is_measured_from_the_last_accepted_arrival(run: Run) -> None:
    figures = [float(v["setpoint_to_safe_state_s"]) for v in run.values("safety")
               if v["setpoint_to_safe_state_trip"] == "1"]
    assert figures and figures[0] >= TIMEOUT_S  # the core times out no earlier than its timeout
    warned = [s for s in run.statuses if s.name == "pneumatics: safety" and "ms after the last accepted" in s.message]
    assert warned and warned[0].level == bytes([1])
