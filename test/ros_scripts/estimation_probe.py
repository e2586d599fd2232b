"""Test probe for the estimation nodes.

``estimation_probe.py publish valid|invalid``: publishes InductanceArray scans (muscle_1,
muscle_2; stamped now, with nanosec = 777 modulo 1000 to mark them) and matching PressureArray at 50 Hz.
``estimation_probe.py listen N [valid]``: once N messages of each of /actuator_lengths,
/joint_states and /joint_estimate arrived (with ``valid``: and a valid /joint_estimate, which
needs the estimator to have matched the /pressures publisher), prints the last N of each as
JSON lines and exits.
"""

import json
import math
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import JointState

from softinduct_msgs.msg import ActuatorLengthArray, InductanceArray, JointEstimate, PressureArray

#: nanosec % 1000 of every scan stamp the probe sends (so outputs can be traced to a scan).
SCAN_STAMP_MARK_NS = 777
SCANS = {
    "valid": ([6.5e-6, 6.5e-6], [0, 0]),
    "invalid": ([9.0e-6, math.nan], [0, InductanceArray.ERROR_OVER_RANGE]),
}


def publish(kind: str) -> None:
    node = rclpy.create_node("estimation_probe_publisher")
    scans = node.create_publisher(InductanceArray, "/inductance", qos_profile_sensor_data)
    pressures = node.create_publisher(PressureArray, "/pressures", qos_profile_sensor_data)
    inductance, flags = SCANS[kind]
    count = [0]

    def tick() -> None:
        seq = count[0]
        p = PressureArray(names=["muscle_1", "muscle_2"], pressure_pa=[2.0e5, 2.0e5])
        p.header.stamp = node.get_clock().now().to_msg()
        pressures.publish(p)
        msg = InductanceArray(channel_names=["muscle_1", "muscle_2"], data_codes=[1, 2],
                              frequency_hz=[3e6, 3e6], inductance_h=inductance, error_flags=flags, sequence=seq)
        msg.header.stamp = node.get_clock().now().to_msg()
        msg.header.stamp.nanosec = msg.header.stamp.nanosec // 1000 * 1000 + SCAN_STAMP_MARK_NS
        scans.publish(msg)
        count[0] += 1

    node.create_timer(0.02, tick)
    rclpy.spin(node)


def _stamp(msg) -> list:
    return [msg.header.stamp.sec, msg.header.stamp.nanosec]


def listen(wanted: int, until_valid: bool) -> None:
    node = rclpy.create_node("estimation_probe_listener")
    got = {"lengths": [], "joint_states": [], "estimate": []}
    node.create_subscription(ActuatorLengthArray, "/actuator_lengths", lambda m: got["lengths"].append(
        {"stamp": _stamp(m), "names": list(m.names), "length_m": list(m.length_m), "valid": list(m.valid)}),
        qos_profile_sensor_data)
    node.create_subscription(JointState, "/joint_states", lambda m: got["joint_states"].append(
        {"stamp": _stamp(m), "name": list(m.name), "position": list(m.position)}), 10)
    node.create_subscription(JointEstimate, "/joint_estimate", lambda m: got["estimate"].append(
        {"stamp": _stamp(m), "valid": list(m.valid), "actuator_force_n": list(m.actuator_force_n),
         "actuator_healthy": list(m.actuator_healthy), "status": m.status_message}), 10)
    def done() -> bool:
        enough = min(len(v) for v in got.values()) >= wanted
        # valid: the newest estimate and the newest joint state (its own topic, may arrive later)
        return enough and (not until_valid or (got["estimate"][-1]["valid"] == [True]
                                               and all(map(math.isfinite, got["joint_states"][-1]["position"]))))

    while rclpy.ok() and not done():
        rclpy.spin_once(node, timeout_sec=0.1)
    for topic, messages in got.items():
        for message in messages[-wanted:]:
            print(json.dumps({"topic": topic, **message}))


def main() -> None:
    rclpy.init()
    try:
        publish(sys.argv[2]) if sys.argv[1] == "publish" else listen(int(sys.argv[2]), "valid" in sys.argv[3:])
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
