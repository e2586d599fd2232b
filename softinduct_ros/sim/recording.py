"""Recording a simulated run as the ROS graph would publish it: a rosbag2 MCAP bag.

Topics (header stamps and log times = simulated time):

- ``/inductance`` (softinduct_msgs/InductanceArray): an emulated LDC1614
  (:class:`~softinduct_ros.ldc1614.Ldc1614Emulator`, seed noise 0.24 nH RMS) reading the bed's
  true coil inductances through the real driver (:class:`~softinduct_ros.ldc1614.Ldc1614`) at the
  bed's sensing rate; channel ``i`` is actuator ``i``.
- ``/pressures`` (PressureArray, measured), ``/valve_command`` (PressureArray),
  ``/sim/actuator_lengths`` (ActuatorLengthArray, true), ``/sim/ground_truth``
  (sensor_msgs/JointState: names, positions and rates of :attr:`Observation.truth_names`), at the
  record rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from softinduct_ros.bags import BagWriter, default_typestore
from softinduct_ros.ldc1614 import EmulatedBus, Ldc1614, Ldc1614Emulator, SensorSpec, SimulatedClock, derive_config
from softinduct_ros.ldc1614.driver import Scan
from softinduct_ros.sim.checks import require_positive
from softinduct_ros.sim.plant import Observation, PlantModel

__all__ = ["RECORDED_TOPICS", "BagRecorder", "RecordingConfig"]

#: Topic -> message type of a recorded run.
RECORDED_TOPICS: dict[str, str] = {
    "/inductance": "softinduct_msgs/msg/InductanceArray",
    "/pressures": "softinduct_msgs/msg/PressureArray",
    "/valve_command": "softinduct_msgs/msg/PressureArray",
    "/sim/actuator_lengths": "softinduct_msgs/msg/ActuatorLengthArray",
    "/sim/ground_truth": "sensor_msgs/msg/JointState",
}


@dataclass(frozen=True)
class RecordingConfig:
    """What a recording samples.

    Attributes:
        sensing_rate_hz: LDC1614 scan rate (seed: 1 kHz revolute, 250 Hz continuum).
        record_rate_hz: rate of the other topics.
        tank_capacitance_f: LC tank capacitor (seed: 390 pF Smart Braids, 100 pF bellows).
        series_resistance_ohm: coil resistance (seed: 0.3 Ohm Smart Braid).
        quality_factor: tank Q for the chip's settling time.
    """

    sensing_rate_hz: float = 1000.0
    record_rate_hz: float = 250.0
    tank_capacitance_f: float = 390e-12
    series_resistance_ohm: float = 0.3
    quality_factor: float = 100.0

    def __post_init__(self) -> None:
        require_positive("RecordingConfig", sensing_rate_hz=self.sensing_rate_hz, record_rate_hz=self.record_rate_hz,
                         tank_capacitance_f=self.tank_capacitance_f, series_resistance_ohm=self.series_resistance_ohm,
                         quality_factor=self.quality_factor)


def _stamp(store: Any, time_s: float) -> Any:
    nanoseconds = round(time_s * 1e9)
    time_type = store.types["builtin_interfaces/msg/Time"]
    header_type = store.types["std_msgs/msg/Header"]
    return header_type(stamp=time_type(sec=nanoseconds // 10**9, nanosec=nanoseconds % 10**9), frame_id="sim")


class BagRecorder:
    """Writes a run to ``bag_dir``; call :meth:`record` after every step, then :meth:`close`.

    Args:
        bag_dir: new (or empty) bag folder.
        bed: the simulated bed (its coils feed the emulated LDC1614).
        config: rates and tank.
        seed: seed of the LDC1614 noise.
    """

    def __init__(self, bag_dir: Path, bed: PlantModel, config: RecordingConfig, seed: int | None = 0) -> None:
        self.config = config
        self._store = default_typestore()
        self._writer = BagWriter(Path(bag_dir), typestore=self._store)
        for topic, msgtype in RECORDED_TOPICS.items():
            self._writer.add_topic(topic, msgtype)
        self._names = list(bed.actuator_names)
        self._channels = list(bed.channel_names)
        self._latest_h = np.full(len(self._names), math.nan)
        self._clock = SimulatedClock(bed.time_s)
        self._chip = self._build_chip(bed, seed)
        self._next_scan_s = bed.time_s
        self._next_record_s = bed.time_s
        self._sequence = 0

    def _build_chip(self, bed: PlantModel, seed: int | None) -> Ldc1614:
        cfg = self.config
        spec = SensorSpec(tank_capacitance_f=cfg.tank_capacitance_f, inductance_range_h=bed.inductance_range_h,
                          quality_factor=cfg.quality_factor)
        chip_config = derive_config([spec] * len(self._names), sample_rate_hz=cfg.sensing_rate_hz)
        emulator = Ldc1614Emulator(clock=self._clock, tank_capacitance_f=cfg.tank_capacitance_f,
                                   series_resistance_ohm=cfg.series_resistance_ohm, rng=seed)
        emulator.set_inductance_source(lambda channel, _t: float(self._latest_h[channel]))
        chip = Ldc1614(EmulatedBus([emulator]), chip_config, clock=self._clock)
        chip.configure()
        return chip

    @property
    def path(self) -> Path:
        """The bag folder."""
        return self._writer.path

    def record(self, observation: Observation, command_pa: np.ndarray) -> None:
        """Sample the chip and write the topics that are due at ``observation.time_s``."""
        now = observation.time_s
        self._latest_h[:] = observation.coil_inductance_h
        self._clock.now_s = now
        if now + 1e-12 >= self._next_scan_s:
            self._write_inductance(self._chip.read_scan(), now)
            self._next_scan_s += 1.0 / self.config.sensing_rate_hz
        if now + 1e-12 >= self._next_record_s:
            self._write_state(observation, command_pa)
            self._next_record_s += 1.0 / self.config.record_rate_hz

    def _write(self, topic: str, message: Any, time_s: float) -> None:
        data = self._store.serialize_cdr(message, RECORDED_TOPICS[topic])
        self._writer.write(topic, bytes(data), round(time_s * 1e9))

    def _write_inductance(self, scan: Scan, time_s: float) -> None:
        message = self._store.types[RECORDED_TOPICS["/inductance"]](
            header=_stamp(self._store, time_s), channel_names=self._channels,
            data_codes=np.asarray(scan.codes, dtype=np.uint32), frequency_hz=np.asarray(scan.frequency_hz),
            inductance_h=np.asarray(scan.inductance_h), error_flags=np.asarray(scan.error_flags, dtype=np.uint8),
            sequence=self._sequence % 2**32,
        )
        self._sequence += 1
        self._write("/inductance", message, time_s)

    def _write_state(self, observation: Observation, command_pa: np.ndarray) -> None:
        t = observation.time_s
        header = _stamp(self._store, t)
        pressure_type = self._store.types[RECORDED_TOPICS["/pressures"]]
        self._write("/pressures", pressure_type(header=header, names=self._names,
                                                pressure_pa=np.asarray(observation.pressure_pa, float)), t)
        self._write("/valve_command", pressure_type(header=header, names=self._names,
                                                    pressure_pa=np.asarray(command_pa, float)), t)
        lengths = self._store.types[RECORDED_TOPICS["/sim/actuator_lengths"]](
            header=header, names=self._names, length_m=np.asarray(observation.actuator_length_m, float),
            velocity_m_per_s=np.full(len(self._names), math.nan), valid=np.ones(len(self._names), dtype=bool),
        )
        self._write("/sim/actuator_lengths", lengths, t)
        truth = self._store.types[RECORDED_TOPICS["/sim/ground_truth"]](
            header=header, name=list(observation.truth_names), position=np.asarray(observation.truth_position, float),
            velocity=np.asarray(observation.truth_velocity, float), effort=np.zeros(0),
        )
        self._write("/sim/ground_truth", truth, t)

    def close(self) -> None:
        """Finish the bag (index, metadata.yaml)."""
        self._writer.close()
