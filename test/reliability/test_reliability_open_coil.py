"""Open coil and frequency out of range in the running reader node, down to the controller.

No plant: the simulated reader takes ``sim_inductance_h`` (DESIGN.md §3: <= 0 is an open coil);
1 nH puts the sensor frequency (~250 MHz) above the chip's 10 MHz limit. The calibration node marks both
channels invalid, the estimator goes invalid, and the controller (``invalid_input: vent``)
commands 0 Pa with a WARN (real processes).
"""

from __future__ import annotations

import pytest
from reliability_figures import record_figure
from reliability_graph import start_node
from ros_testing import ProcessGroup, probe_messages, wait_for

pytestmark = pytest.mark.ros

TOPICS = ("/actuator_lengths:softinduct_msgs/msg/ActuatorLengthArray:sensor",
          "/joint_estimate:softinduct_msgs/msg/JointEstimate",
          "/pressure_setpoint:softinduct_msgs/msg/PressureArray", "/diagnostics:diagnostic_msgs/msg/DiagnosticArray")


def _statuses(messages: list[dict], name: str) -> list[dict]:
    return [s for m in messages if m["topic"] == "/diagnostics" for s in m["msg"]["status"] if s["name"] == name]


def _value(status: dict, key: str) -> str | None:
    return next((kv["value"] for kv in status["values"] if kv["key"] == key), None)


def test_open_coil_and_out_of_range_frequency_make_the_controller_vent(processes: ProcessGroup) -> None:
    nodes = [start_node(processes, "ldc1614_reader", "sim_inductance_h:=[0.0, 1.0e-9]"),
             start_node(processes, "calibration"),
             start_node(processes, "joint_estimator", "compensate:=false"),
             start_node(processes, "controller", "on_stale:=fallback", "invalid_input:=vent"),
             start_node(processes, "reference")]
    assert wait_for(lambda: all("[INFO]" in processes.log(n) for n in nodes), 60), [processes.log(n) for n in nodes]
    messages = probe_messages(processes, 6.0, *TOPICS)
    lengths = [m["msg"] for m in messages if m["topic"] == "/actuator_lengths"]
    estimates = [m["msg"] for m in messages if m["topic"] == "/joint_estimate"]
    setpoints = [m["msg"]["pressure_pa"] for m in messages if m["topic"] == "/pressure_setpoint"]
    assert lengths and not any(any(m["valid"]) for m in lengths)
    assert estimates and not any(any(m["valid"]) for m in estimates)
    assert setpoints and all(p == [0.0, 0.0] for p in setpoints)
    reader = _statuses(messages, "ldc1614_reader: channel muscle_1") + _statuses(messages, "ldc1614_reader: channel muscle_2")
    assert reader and all(s["level"][0] >= 1 for s in reader), reader[:2]
    assert any("open coil" in s["message"] for s in reader)
    assert any("muscle_2: over-range" in s["message"] for s in reader)
    calibration = [s for s in _statuses(messages, "calibration: muscle_1") if _value(s, "scans") != "0"]
    assert calibration and all(s["level"][0] == 1 and "sensor_error" in s["message"] for s in calibration)
    assert any(s["level"][0] == 1 for s in _statuses(messages, "controller: control"))
    assert all(n.poll() is None for n in nodes)
    record_figure("open coil + sensor frequency above range (running reader node)", "reader flags both channels (WARN); "
                  "calibration: lengths invalid; estimate invalid; controller (invalid_input: vent) commands 0 Pa, WARN",
                  f"{len(setpoints)} set-points in 3 s, all 0 Pa", "sensor")
