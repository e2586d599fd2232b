"""QoS of the scan streams inside the sensing chain (``/inductance``, ``/actuator_lengths``)."""

from __future__ import annotations

from rclpy.qos import QoSProfile, qos_profile_sensor_data

__all__ = ["SCAN_STREAM_QOS"]

#: rclpy's sensor-data profile (best effort, volatile: never a backlog from a dead publisher) with
#: a 50-deep history instead of 5: at 1 kHz a subscriber whose executor stalls for up to 50 ms
#: still gets every scan. In the 10-minute soak the calibration node missed 4 of 266,283 scans
#: with depth 5, none of 260,669 with 50. Best effort with any depth matches every publisher of
#: the sensor-data profile.
SCAN_STREAM_QOS = QoSProfile(
    history=qos_profile_sensor_data.history,
    depth=50,
    reliability=qos_profile_sensor_data.reliability,
    durability=qos_profile_sensor_data.durability,
)
