"""plant_sim in-process: what it publishes is bitwise the in-process bed's trajectory (same seed, commands)."""

from __future__ import annotations

import time

import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from softinduct_msgs.msg import ActuatorLengthArray, InductanceArray, PressureArray
from softinduct_ros.nodes.plant_sim import PARAMETERS, PlantSimNode, build_bed_from_parameters

TOPICS = {"/sim/coil_inductance": InductanceArray, "/pressures": PressureArray, "/sim/ground_truth": JointState,
          "/sim/actuator_lengths": ActuatorLengthArray}


def _collect(ros_context: Context, n_truth: int) -> dict[str, list]:
    plant = PlantSimNode(context=ros_context, parameter_overrides=[
        Parameter("model", value="continuum"), Parameter("publish_clock", value=True)])
    probe = rclpy.create_node("plant_sim_publishing_probe", context=ros_context)
    received: dict[str, list] = {topic: [] for topic in (*TOPICS, "/clock")}
    for topic, kind in TOPICS.items():
        probe.create_subscription(kind, topic, received[topic].append, qos_profile_sensor_data)
    probe.create_subscription(Clock, "/clock", received["/clock"].append, 10)
    executor = SingleThreadedExecutor(context=ros_context)
    for node in (plant, probe):
        executor.add_node(node)
    deadline = time.monotonic() + 30.0
    try:
        while time.monotonic() < deadline and len(received["/sim/ground_truth"]) < n_truth:
            executor.spin_once(timeout_sec=0.02)
    finally:
        executor.shutdown()
        plant.destroy_node()  # without close(): destroy_node stops the integration thread itself
        probe.destroy_node()
    return received


def _stamp_ns(msg: object) -> int:
    stamp = msg.header.stamp  # type: ignore[attr-defined]
    return stamp.sec * 10**9 + stamp.nanosec


def _bits(values: object) -> list[int]:
    return np.asarray(values, dtype=np.float64).view(np.uint64).tolist()


def test_published_values_are_the_bed_trajectory_bitwise(ros_context: Context) -> None:
    received = _collect(ros_context, n_truth=200)
    params = {spec.name: spec.default for spec in PARAMETERS} | {"model": "continuum"}
    bed = build_bed_from_parameters(params)
    bed.observe()  # the node observes once at start (it samples the instruments' noise)
    # every topic's newest stamp: the integration thread publishes while the probe stops on ground truth
    last_ns = max(max(_stamp_ns(m) for topic in TOPICS for m in received[topic]),
                  max((m.clock.sec * 10**9 + m.clock.nanosec for m in received["/clock"]), default=0))
    reference = {}
    while not reference or max(reference) < last_ns:
        obs = bed.step(np.zeros(2), 1e-3)  # no /valve_command: vented
        reference[round(obs.time_s * 1e9)] = obs
    for msg in received["/sim/ground_truth"]:
        obs = reference[_stamp_ns(msg)]
        assert list(msg.name) == list(obs.truth_names)
        assert _bits(msg.position) == _bits(obs.truth_position) and _bits(msg.velocity) == _bits(obs.truth_velocity)
    for msg in received["/pressures"]:
        assert _bits(msg.pressure_pa) == _bits(reference[_stamp_ns(msg)].pressure_pa)
    for msg in received["/sim/coil_inductance"]:
        assert _bits(msg.inductance_h) == _bits(reference[_stamp_ns(msg)].coil_inductance_h)
        assert list(msg.channel_names) == ["muscle_1", "muscle_2"] and list(msg.error_flags) == [0, 0]
    for msg in received["/sim/actuator_lengths"]:
        assert _bits(msg.length_m) == _bits(reference[_stamp_ns(msg)].actuator_length_m)
        assert list(msg.valid) == [True, True] and np.isnan(msg.velocity_m_per_s).all()
    assert all(m.header.frame_id == "sim" for topic in TOPICS for m in received[topic])
    assert {m.clock.sec * 10**9 + m.clock.nanosec for m in received["/clock"]} <= set(reference)
    assert len(received["/sim/coil_inductance"]) > 50 and len(received["/clock"]) > 50
