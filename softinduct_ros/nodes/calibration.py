"""Node ``calibration``: ``/inductance`` -> ``/actuator_lengths`` with per-actuator validity.

Each configured actuator maps the inductance of its channel to a length (Eq 4.2,
:mod:`softinduct_ros.estimation.lengths`); the output keeps the scan's ``header.stamp``. A
length is invalid (``valid = false``, ``length_m = NaN``) when its channel has LDC1614 error
flags, is missing from the scan (mismatched channel names), is non-finite, or lies outside the
calibrated range; the reasons are counted and reported on ``/diagnostics`` (WARN). A scan whose
``header.stamp`` is older than ``max_stamp_age_s`` or more than ``max_future_stamp_s`` ahead of
the node clock is dropped (no lengths published: a downstream filter must not integrate a wrong
time step), counted per reason on the ``stamps`` status (WARN) and logged (throttled WARN).
Scans lost on the way from the reader (best-effort sensor QoS) show as gaps in its
``sequence``: each report counts them (``scans_missed``; a backwards jump is a restarted reader,
not a loss).
Replaying a bag: the scans carry their recorded stamps, so run the player with ``clock_rate_hz``
and this node with ``use_sim_time:=true`` (or set ``max_stamp_age_s:=0``). Parameters
come from the YAML that ``softinduct calibrate --preset muscle-length`` writes.
"""

from __future__ import annotations

import math
from collections import Counter
from typing import Any

from rclpy.qos import qos_profile_sensor_data

from softinduct_msgs.msg import ActuatorLengthArray, InductanceArray
from softinduct_ros.errors import SoftinductError
from softinduct_ros.estimation.lengths import LengthCalibration, LengthStatus, lengths_from_scan
from softinduct_ros.nodes.base import STAMP_PARAMETERS, SoftinductNode
from softinduct_ros.nodes.diagnostics import Level
from softinduct_ros.nodes.msg_builder import builder_for
from softinduct_ros.nodes.parameters import ParameterSpec
from softinduct_ros.nodes.qos import SCAN_STREAM_QOS
from softinduct_ros.nodes.runtime import main_for

__all__ = ["PARAMETERS", "CalibrationNode", "calibration_reason", "main"]

_actuator_length_array = builder_for(ActuatorLengthArray)

_FLAGS = tuple(flag for flag in LengthStatus if flag)

_EQ_4_2_SLOPE_M_PER_H = -14.68e6 * 1e-3
PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec("channel_names", str, ["muscle_1", "muscle_2"], "inductance channel of each actuator",
                  array=True, read_only=True, min_length=1),
    ParameterSpec("actuator_names", str, ["muscle_1", "muscle_2"], "actuator name of each channel",
                  array=True, read_only=True, min_length=1),
    ParameterSpec("slope_m_per_h", float, [_EQ_4_2_SLOPE_M_PER_H] * 2, "a of l = a L + b (Eq 4.2)",
                  unit="m/H", array=True, min_length=1),
    ParameterSpec("offset_m", float, [0.333628] * 2, "b of l = a L + b (Eq 4.2)", unit="m", array=True,
                  min_length=1),
    ParameterSpec("min_inductance_h", float, [2.96e-6] * 2, "lower end of the calibrated range", unit="H",
                  array=True, min_length=1),
    ParameterSpec("max_inductance_h", float, [6.88e-6] * 2, "upper end of the calibrated range", unit="H",
                  array=True, min_length=1),
    ParameterSpec("range_margin_fraction", float, 0.02, "tolerance outside the calibrated range, fraction "
                  "of its span", min_value=0.0, max_value=1.0),
    ParameterSpec("diagnostics_period_s", float, 1.0, "period of the /diagnostics report", unit="s",
                  min_value=0.05, max_value=60.0, read_only=True),
    *STAMP_PARAMETERS,
)


def calibration_reason(values: dict[str, Any]) -> str | None:
    """Why these values make no consistent calibration (None: they do); also used by ``bag reprocess``."""
    try:
        LengthCalibration.from_parameters(values)
    except SoftinductError as err:
        return str(err)
    return None


class CalibrationNode(SoftinductNode):
    """Publishes one ActuatorLengthArray per InductanceArray scan."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("calibration", PARAMETERS, consistency=[calibration_reason], **node_kwargs)
        self._set_calibration()
        self._pub = self.create_publisher(ActuatorLengthArray, "actuator_lengths", qos_profile_sensor_data)
        self.create_subscription(InductanceArray, "inductance", self._on_scan, SCAN_STREAM_QOS)
        self._counts: Counter[tuple[str, LengthStatus]] = Counter()
        self._scans = 0
        self._missed = 0
        self._next_sequence: int | None = None
        self._last_channels: list[str] = []
        self.create_timer(self.params["diagnostics_period_s"], self._report)
        self.get_logger().info(f"calibrating {list(self._calibration.channel_names)} -> "
                               f"{list(self._calibration.actuator_names)}")

    def on_parameters_changed(self, names: set[str]) -> None:
        """Apply new coefficients or ranges at once (validated by the parameter table)."""
        self._set_calibration()

    def _set_calibration(self) -> None:
        self._calibration = LengthCalibration.from_parameters(self.params.values())
        self._names = list(self._calibration.actuator_names)
        self._no_velocity = [math.nan] * len(self._names)

    def _on_scan(self, msg: InductanceArray) -> None:
        if not self.admit_stamp(msg.header.stamp, "inductance scan"):
            return
        estimate = lengths_from_scan(self._calibration, msg.channel_names, msg.inductance_h, msg.error_flags)
        self._pub.publish(_actuator_length_array(header=msg.header, names=self._names,
                                                 length_m=estimate.length_m.tolist(),
                                                 velocity_m_per_s=self._no_velocity, valid=estimate.valid.tolist()))
        self._scans += 1
        self._count_gap(msg.sequence)
        self._last_channels = list(msg.channel_names)
        for name, status in zip(self._calibration.actuator_names, estimate.status):
            if status:
                for flag in _FLAGS:
                    if flag in status:
                        self._counts[(name, flag)] += 1

    def _count_gap(self, sequence: int) -> None:
        """Add the scans skipped before ``sequence`` (uint32, wrapping) to ``scans_missed``."""
        if self._next_sequence is not None:
            gap = (sequence - self._next_sequence) & 0xFFFFFFFF
            if gap < 0x80000000:  # else the sequence went back: the reader restarted
                self._missed += gap
        self._next_sequence = (sequence + 1) & 0xFFFFFFFF

    def _report(self) -> None:
        statuses = []
        for name in self._calibration.actuator_names:
            counts = {flag.name.lower(): self._counts[(name, flag)] for flag in LengthStatus if flag}
            bad = sum(counts.values())
            level = Level.WARN if bad or not self._scans else Level.OK
            if not self._scans:
                message = "no inductance scans received since the last report"
            elif bad:
                message = "invalid lengths: " + ", ".join(f"{k} {v}" for k, v in counts.items() if v)
            else:
                message = "ok"
            if counts["missing_channel"]:
                message += f" (scan channels: {self._last_channels})"
            if self._missed:
                message += f"; {self._missed} scans missed (sequence gaps)"
            statuses.append(self.status(name, level, message, scans=self._scans, scans_missed=self._missed,
                                        **counts))
        self.publish_diagnostics([*statuses, self.stamp_status()])
        self._counts.clear()
        self._scans = self._missed = 0


main = main_for(CalibrationNode)

if __name__ == "__main__":
    main()
