"""plant_sim in a real process: publishes its topics at rate and follows /valve_command."""

from __future__ import annotations

import json
import subprocess
import time
from pathlib import Path

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from ros_testing import PYTHON, ProcessGroup, wait_for

from softinduct_msgs.msg import PressureArray
from softinduct_ros.errors import ConfigurationError
from softinduct_ros.nodes.plant_sim import PARAMETERS, PlantSimNode, build_bed_from_parameters
from softinduct_ros.sim.bellows_joint import BellowsJoint

LISTENER = '''
import json, sys, time
import rclpy
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import JointState
from softinduct_msgs.msg import ActuatorLengthArray, InductanceArray, PressureArray

rclpy.init()
node = rclpy.create_node("plant_sim_probe")
counts = {"/sim/coil_inductance": 0, "/pressures": 0, "/sim/ground_truth": 0, "/sim/actuator_lengths": 0}
last = {}
def keep(topic):
    def callback(msg):
        counts[topic] += 1
        last[topic] = msg
    return callback
for topic, kind in (("/sim/coil_inductance", InductanceArray), ("/pressures", PressureArray),
                    ("/sim/ground_truth", JointState), ("/sim/actuator_lengths", ActuatorLengthArray)):
    node.create_subscription(kind, topic, keep(topic), qos_profile_sensor_data)
command = node.create_publisher(PressureArray, "/valve_command", 10)
deadline = time.monotonic() + 20.0
while time.monotonic() < deadline and counts["/sim/ground_truth"] == 0:
    rclpy.spin_once(node, timeout_sec=0.05)
counts = dict.fromkeys(counts, 0)
start = time.monotonic()
first_alpha = list(last["/sim/ground_truth"].position)[0] if last else None
while time.monotonic() - start < 3.0:
    msg = PressureArray(names=["muscle_1", "muscle_2"], pressure_pa=[0.15e6, 0.05e6])
    msg.header.stamp = node.get_clock().now().to_msg()  # plant_sim rejects stale / unset stamps
    command.publish(msg)
    end = time.monotonic() + 0.05
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.01)
elapsed = time.monotonic() - start
truth = last["/sim/ground_truth"]
print(json.dumps({"rates": {k: v / elapsed for k, v in counts.items()}, "first_alpha": first_alpha,
                  "alpha": list(truth.position)[0], "names": list(truth.name),
                  "pressures": list(last["/pressures"].pressure_pa)}))
rclpy.try_shutdown()
'''


def test_plant_sim_publishes_at_rate_and_follows_the_valve_command(processes: ProcessGroup, tmp_path: Path) -> None:
    plant = processes.start([PYTHON, "-m", "softinduct_ros.nodes.plant_sim", "--ros-args", "-p", "model:=continuum",
                             "-p", "publish_rate_hz:=100.0"], "plant_sim")
    script = tmp_path / "probe.py"
    script.write_text(LISTENER)
    probe = subprocess.run([PYTHON, str(script)], capture_output=True, text=True, timeout=60, env=processes.env,
                           check=False)
    assert probe.returncode == 0, probe.stderr + processes.log(plant)
    report = json.loads(probe.stdout.strip().splitlines()[-1])
    assert all(rate > 50.0 for rate in report["rates"].values()), report
    assert report["names"] == ["alpha", "alpha_camera"]
    assert report["alpha"] > report["first_alpha"] + 0.1
    assert report["pressures"][0] > 0.1e6
    assert processes.stop(plant) == 0, processes.log(plant)
    assert wait_for(lambda: plant.poll() is not None, timeout_s=5)


def test_stale_valve_commands_are_not_applied_and_warned(ros_context: Context) -> None:
    plant = PlantSimNode(context=ros_context, parameter_overrides=[Parameter("publish_rate_hz", value=100.0)])
    probe = rclpy.create_node("plant_sim_stamp_probe", context=ros_context)
    pressures: list[list[float]] = []
    stamps: list[DiagnosticStatus] = []
    probe.create_subscription(PressureArray, "/pressures", lambda m: pressures.append(list(m.pressure_pa)),
                              qos_profile_sensor_data)
    probe.create_subscription(DiagnosticArray, "/diagnostics", lambda m: stamps.extend(
        s for s in m.status if s.name == "plant_sim: stamps" and s.level == bytes([1])), 10)
    command = probe.create_publisher(PressureArray, "/valve_command", qos_profile_sensor_data)
    executor = SingleThreadedExecutor(context=ros_context)
    for node in (plant, probe):
        executor.add_node(node)
    deadline = time.monotonic() + 20.0
    try:
        while time.monotonic() < deadline and not stamps:
            msg = PressureArray(names=["muscle_1", "muscle_2"], pressure_pa=[0.3e6, 0.3e6])
            msg.header.stamp.sec = int(time.time()) - 10  # 10 s old
            command.publish(msg)
            executor.spin_once(timeout_sec=0.01)
    finally:
        executor.shutdown()
        plant.destroy_node()
        probe.destroy_node()
    assert stamps and "stale" in stamps[0].message
    assert pressures and max(max(p) for p in pressures) < 0.05e6  # transducer noise around 0 Pa only


def test_a_negative_coil_play_is_refused_at_start(ros_context: Context) -> None:
    with pytest.raises(ConfigurationError, match="coil_play_rad.*out of range Min: 0.0.*-0.01"):
        PlantSimNode(context=ros_context, parameter_overrides=[
            Parameter("model", value="bellows"), Parameter("coil_play_rad", value=-0.01)])


def test_coil_play_reaches_the_bellows_bed() -> None:
    params = {spec.name: spec.default for spec in PARAMETERS} | {
        "model": "bellows", "table_grid_points": 16, "coil_play_rad": 0.02}
    bed = build_bed_from_parameters(params)
    assert isinstance(bed, BellowsJoint) and bed.config.coil_play_rad == 0.02
