"""A closed-loop run as the ROS graph records it: the plant topics plus the loop's own topics.

:class:`LoopBagRecorder` extends :class:`~softinduct_ros.sim.recording.BagRecorder` (which
writes ``/pressures``, ``/valve_command``, ``/sim/actuator_lengths`` and ``/sim/ground_truth``)
with what the nodes of a closed loop publish, every message stamped with simulated time:
``/inductance`` (the scan the estimator used, named by channel), ``/actuator_lengths``
(calibration), ``/joint_states`` and ``/joint_estimate`` (joint_estimator), ``/joint_reference``
(reference), ``/pressure_setpoint`` (controller). ``softinduct report`` reads such a bag.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from softinduct_ros.estimation.joint import JointOutput
from softinduct_ros.estimation.lengths import LengthEstimate
from softinduct_ros.ldc1614.driver import Scan
from softinduct_ros.sim.plant import Observation, PlantModel
from softinduct_ros.sim.recording import RECORDED_TOPICS, BagRecorder, RecordingConfig, _stamp

__all__ = ["LOOP_TOPICS", "LoopBagRecorder"]

#: Topics the closed loop adds to :data:`~softinduct_ros.sim.recording.RECORDED_TOPICS`.
LOOP_TOPICS: dict[str, str] = {
    "/actuator_lengths": "softinduct_msgs/msg/ActuatorLengthArray",
    "/joint_states": "sensor_msgs/msg/JointState",
    "/joint_estimate": "softinduct_msgs/msg/JointEstimate",
    "/joint_reference": "sensor_msgs/msg/JointState",
    "/pressure_setpoint": "softinduct_msgs/msg/PressureArray",
}


class LoopBagRecorder(BagRecorder):
    """Bag of a closed-loop run; the loop calls the ``write_*`` methods, then :meth:`close`.

    Args:
        bag_dir: new (or empty) bag folder.
        bed: the simulated bed.
        config: rates and tank of the parent recorder (its own chip is not read: the loop's is).
        seed: seed of the parent's chip.
    """

    def __init__(self, bag_dir: Path, bed: PlantModel, config: RecordingConfig, seed: int | None = 0) -> None:
        super().__init__(bag_dir, bed, config, seed)
        for topic, msgtype in LOOP_TOPICS.items():
            self._writer.add_topic(topic, msgtype)
        self._topics = RECORDED_TOPICS | LOOP_TOPICS
        self._scans = 0

    def _put(self, topic: str, message: object, time_s: float) -> None:
        data = self._store.serialize_cdr(message, self._topics[topic])
        self._writer.write(topic, bytes(data), round(time_s * 1e9))

    def record(self, observation: Observation, command_pa: np.ndarray) -> None:
        """The plant topics at ``observation.time_s`` (call at the record rate)."""
        self._write_state(observation, command_pa)

    def write_scan(self, scan: Scan, channel_names: Sequence[str], time_s: float) -> None:
        """``/inductance``: the scan the estimator used."""
        message = self._store.types[self._topics["/inductance"]](
            header=_stamp(self._store, time_s), channel_names=list(channel_names),
            data_codes=np.asarray(scan.codes, dtype=np.uint32), frequency_hz=np.asarray(scan.frequency_hz),
            inductance_h=np.asarray(scan.inductance_h), error_flags=np.asarray(scan.error_flags, dtype=np.uint8),
            sequence=self._scans % 2**32)
        self._scans += 1
        self._put("/inductance", message, time_s)

    def write_lengths(self, names: Sequence[str], lengths: LengthEstimate, time_s: float) -> None:
        """``/actuator_lengths``: the calibration node's output."""
        message = self._store.types[self._topics["/actuator_lengths"]](
            header=_stamp(self._store, time_s), names=list(names), length_m=np.asarray(lengths.length_m, float),
            velocity_m_per_s=np.full(len(names), np.nan), valid=np.asarray(lengths.valid, dtype=bool))
        self._put("/actuator_lengths", message, time_s)

    def _joint_state(self, topic: str, names: Sequence[str], position: ArrayLike, velocity: ArrayLike,
                     time_s: float) -> None:
        message = self._store.types[self._topics[topic]](
            header=_stamp(self._store, time_s), name=list(names), position=np.asarray(position, float),
            velocity=np.asarray(velocity, float), effort=np.zeros(0))
        self._put(topic, message, time_s)

    def write_reference(self, names: Sequence[str], position: ArrayLike, time_s: float) -> None:
        """``/joint_reference``: the reference node's JointState."""
        self._joint_state("/joint_reference", names, position, np.zeros(len(names)), time_s)

    def write_estimate(self, mode: str, joint_names: Sequence[str], actuator_names: Sequence[str],
                       out: JointOutput, time_s: float) -> None:
        """``/joint_states`` and ``/joint_estimate``, as the joint_estimator node fills them."""
        self._joint_state("/joint_states", joint_names, out.position, out.velocity, time_s)
        message = self._store.types[self._topics["/joint_estimate"]](
            header=_stamp(self._store, time_s), mode=mode, joint_names=list(joint_names),
            position=np.asarray(out.position, float), velocity=np.asarray(out.velocity, float),
            valid=np.asarray(out.valid, dtype=bool), actuator_names=list(actuator_names),
            actuator_position=np.asarray(out.actuator_position, float),
            actuator_force_n=np.asarray(out.actuator_force_n, float),
            connection_stretch_m=np.asarray(out.connection_stretch_m, float),
            actuator_healthy=np.asarray(out.actuator_healthy, dtype=bool),
            u_a=float(out.halves[0]), v_a=float(out.halves[1]), u_b=float(out.halves[2]), v_b=float(out.halves[3]),
            lateral_offset_x_m=float(out.lateral_offset_m[0]), lateral_offset_y_m=float(out.lateral_offset_m[1]),
            status_message=out.status_message)
        self._put("/joint_estimate", message, time_s)

    def write_setpoint(self, names: Sequence[str], pressure_pa: ArrayLike, time_s: float) -> None:
        """``/pressure_setpoint``: the controller's output."""
        message = self._store.types[self._topics["/pressure_setpoint"]](
            header=_stamp(self._store, time_s), names=list(names), pressure_pa=np.asarray(pressure_pa, float))
        self._put("/pressure_setpoint", message, time_s)
