"""Node ``ldc1614_reader``: LDC1614 scans -> ``/inductance`` (softinduct_msgs/InductanceArray).

The same driver runs against a real chip on ``/dev/i2c-N`` (``backend: i2c``) or against the
register-level emulator (``backend: sim``), whose coils take their inductances from
``/sim/coil_inductance`` (published by ``plant_sim``, matched by channel name) or, with no plant,
from the parameter ``sim_inductance_h`` (a value <= 0 or NaN is an open coil).

Chip timing settings that are not given (0) are derived from ``sample_rate_hz`` and the number
of channels: the highest resolution that still meets the rate; an unreachable rate or an
impossible setting is refused at start-up with the datasheet limit it breaks. Bus faults are
retried with backoff and re-initialisation (:mod:`softinduct_ros.ldc1614.reader`), reported on
``/diagnostics``, and never end the node. At shutdown the chip is put back to sleep.

Acquisition polls on a monotonic-clock schedule, not in an executor timer: the executor's
per-callback cost (DESIGN.md §4) and its jitter at 1 kHz made the node drop 10-20 % of the
scans on a loaded 2-core machine. Alone in its process the node polls from its own thread
(publishing from it is safe in rclpy); in the composed executable the spinning thread polls
between executor events (:mod:`softinduct_ros.nodes.periodic`), so an in-process chain runs
from the scan to the valve command in the poll's call. The executor keeps the coil-inductance
subscription, parameter services and diagnostics.

Per-scan work is kept to what changes: the stamp is read with ``clock_now_ns`` (the same rcl call
as ``Clock.now()``, without building an ``rclpy.time.Time``), and one
``InductanceArray`` is new per scan (in the composed executable an in-process subscriber
receives the message object itself, so a published message is never modified), with the
channel names list shared.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from builtin_interfaces.msg import Time
from rclpy.qos import qos_profile_sensor_data
from std_msgs.msg import Header

from softinduct_msgs.msg import InductanceArray
from softinduct_ros.errors import ConfigurationError
from softinduct_ros.ldc1614 import (
    ChannelError,
    Deglitch,
    EmulatedBus,
    I2CBus,
    Ldc1614,
    Ldc1614Config,
    Ldc1614Emulator,
    LDCConfigError,
    ReferenceClock,
    Scan,
    SensorSpec,
    SMBusI2CBus,
    derive_config,
)
from softinduct_ros.ldc1614.reader import POLLS_PER_SCAN, ReaderHealth, ResilientReader
from softinduct_ros.nodes.base import SoftinductNode
from softinduct_ros.nodes.diagnostics import Level
from softinduct_ros.nodes.msg_builder import builder_for
from softinduct_ros.nodes.parameters import ParameterSpec
from softinduct_ros.nodes.runtime import main_for

__all__ = ["PARAMETERS", "Ldc1614ReaderNode", "main"]

_time, _header, _inductance_array = builder_for(Time), builder_for(Header), builder_for(InductanceArray)

_DEGLITCH = {"auto": None, "1MHz": Deglitch.MHZ_1_0, "3.3MHz": Deglitch.MHZ_3_3,
             "10MHz": Deglitch.MHZ_10, "33MHz": Deglitch.MHZ_33}
_FLAG_NAMES = {ChannelError.UNDER_RANGE: "under-range", ChannelError.OVER_RANGE: "over-range (open coil?)",
               ChannelError.WATCHDOG: "watchdog timeout", ChannelError.AMPLITUDE: "amplitude error"}
# Chip settings that may be given explicitly; 0 (or -1 for idrive) means "derive".
_OVERRIDES = ("rcount", "settlecount", "fin_divider", "fref_divider")

PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec("backend", str, "sim", "bus backend: real I2C or the emulated chip", choices=("sim", "i2c"),
                  read_only=True),
    ParameterSpec("i2c_bus", int, 1, "Linux I2C bus number (/dev/i2c-N)", min_value=0, max_value=255,
                  read_only=True),
    ParameterSpec("i2c_address", int, 0x2A, "7-bit chip address: 42 (0x2A, ADDR low) or 43 (0x2B)",
                  min_value=0x2A, max_value=0x2B, read_only=True),
    ParameterSpec("i2c_timeout_s", float, 0.05, "kernel timeout of one I2C transfer", unit="s",
                  min_value=0.001, max_value=5.0, read_only=True),
    ParameterSpec("channel_names", str, ["muscle_1", "muscle_2"], "one name per active channel (ch0..chN-1)",
                  array=True, min_length=1, read_only=True),
    ParameterSpec("tank_capacitance_f", float, [390e-12, 390e-12], "tank capacitor per channel", unit="F",
                  array=True, min_value=1e-12, max_value=1e-6, min_length=1, read_only=True),
    ParameterSpec("parasitic_capacitance_f", float, 4e-12, "capacitance added to each tank (sensor pin, wiring)",
                  unit="F", min_value=0.0, max_value=1e-9, read_only=True),
    ParameterSpec("inductance_min_h", float, [2.0e-6, 2.0e-6], "lowest expected coil inductance per channel",
                  unit="H", array=True, min_value=1e-9, max_value=1.0, min_length=1, read_only=True),
    ParameterSpec("inductance_max_h", float, [8.0e-6, 8.0e-6], "highest expected coil inductance per channel",
                  unit="H", array=True, min_value=1e-9, max_value=1.0, min_length=1, read_only=True),
    ParameterSpec("quality_factor", float, 100.0, "tank quality factor (Eq 3.7); sets the minimum SETTLECOUNT",
                  min_value=1.0, max_value=10000.0, read_only=True),
    ParameterSpec("sample_rate_hz", float, 1000.0, "scan rate (all channels); the seed sensed at 1 kHz",
                  unit="Hz", min_value=1.0, max_value=4080.0, read_only=True),
    ParameterSpec("rcount", int, 0, "RCOUNT (9..65535); 0 = highest meeting sample_rate_hz", min_value=0,
                  max_value=65535, read_only=True),
    ParameterSpec("settlecount", int, 0, "SETTLECOUNT; 0 = minimum for quality_factor", min_value=0,
                  max_value=65535, read_only=True),
    ParameterSpec("fin_divider", int, 0, "FIN_DIVIDER (1..15); 0 = derived", min_value=0, max_value=15,
                  read_only=True),
    ParameterSpec("fref_divider", int, 0, "FREF_DIVIDER (1..1023); 0 = derived", min_value=0, max_value=1023,
                  read_only=True),
    ParameterSpec("idrive", int, -1, "fixed IDRIVE code (0..31); -1 = chip auto-calibration (INIT_IDRIVE)",
                  min_value=-1, max_value=31, read_only=True),
    ParameterSpec("reference_clock", str, "internal", "reference clock source", choices=("internal", "external"),
                  read_only=True),
    ParameterSpec("reference_clock_hz", float, 43.4e6, "reference clock frequency (internal: 43.4 MHz typ.)",
                  unit="Hz", min_value=1e6, max_value=60e6, read_only=True),
    ParameterSpec("deglitch", str, "auto", "input deglitch filter bandwidth", choices=tuple(_DEGLITCH),
                  read_only=True),
    ParameterSpec("frame_id", str, "ldc1614", "header.frame_id of published scans"),
    ParameterSpec("sim_inductance_h", float, [], "sim backend without a plant: fixed coil inductance per "
                  "channel (<= 0 or NaN = open coil; empty = mid-range)", unit="H", array=True),
    ParameterSpec("sim_noise_rms_h", float, 0.24e-9, "sim backend: white inductance noise (seed: 0.24 nH)",
                  unit="H", min_value=0.0, max_value=1e-6, read_only=True),
    ParameterSpec("sim_series_resistance_ohm", float, 0.3, "sim backend: coil resistance (seed braid: 0.3)",
                  unit="ohm", min_value=0.0, max_value=1000.0, read_only=True),
    ParameterSpec("sim_seed", int, 0, "sim backend: noise generator seed", read_only=True),
    ParameterSpec("diagnostics_period_s", float, 1.0, "period of /diagnostics reports", unit="s",
                  min_value=0.05, max_value=60.0),
    ParameterSpec("retry_max_s", float, 1.0, "longest backoff between retries after a bus fault", unit="s",
                  min_value=0.001, max_value=60.0, read_only=True),
)


def _same_lengths(values: Mapping[str, Any]) -> str | None:
    n = len(values["channel_names"])
    if n > 4:
        return f"channel_names has {n} entries; the LDC1614 has 4 channels"
    for name in ("tank_capacitance_f", "inductance_min_h", "inductance_max_h"):
        if len(values[name]) != n:
            return f"{name} has {len(values[name])} entries for {n} channel_names"
    if values["backend"] == "sim" and values["sim_inductance_h"] and len(values["sim_inductance_h"]) != n:
        return f"sim_inductance_h has {len(values['sim_inductance_h'])} entries for {n} channel_names"
    for low, high in zip(values["inductance_min_h"], values["inductance_max_h"], strict=True):
        if low > high:
            return f"inductance_min_h {low} is above inductance_max_h {high}"
    return None


def chip_config(values: Mapping[str, Any]) -> Ldc1614Config:
    """Build and validate the chip configuration from the node's parameter values."""
    sensors = [
        SensorSpec(tank_capacitance_f=c, inductance_range_h=(low, high), quality_factor=values["quality_factor"],
                   parasitic_capacitance_f=values["parasitic_capacitance_f"])
        for c, low, high in zip(values["tank_capacitance_f"], values["inductance_min_h"],
                                values["inductance_max_h"], strict=True)
    ]
    overrides: dict[str, int | None] = {k: values[k] for k in _OVERRIDES if values[k] > 0}
    if values["idrive"] >= 0:
        overrides["idrive"] = values["idrive"]
    clock = ReferenceClock.INTERNAL if values["reference_clock"] == "internal" else ReferenceClock.EXTERNAL
    return derive_config(sensors, values["sample_rate_hz"], reference_clock=clock,
                         reference_clock_hz=values["reference_clock_hz"], channel_overrides=overrides,
                         deglitch=_DEGLITCH[values["deglitch"]], address=values["i2c_address"])


def _describe_flags(flags: int) -> str:
    return ", ".join(text for flag, text in _FLAG_NAMES.items() if flags & flag) or "ok"


class Ldc1614ReaderNode(SoftinductNode):
    """Publishes one InductanceArray per fresh LDC1614 scan, stamped at acquisition."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("ldc1614_reader", PARAMETERS, consistency=[_same_lengths], **node_kwargs)
        self._names = list(self.params["channel_names"])
        try:
            self._config = chip_config(self.params.values())
        except LDCConfigError as err:
            raise ConfigurationError(f"node {self.get_fully_qualified_name()}: {err}") from err
        self._emulator: Ldc1614Emulator | None = None
        bus = self._make_bus()
        self._reader = ResilientReader(Ldc1614(bus, self._config), retry_max_s=self.params["retry_max_s"])
        self._pub = self.create_publisher(InductanceArray, "inductance", qos_profile_sensor_data)
        self._sequence = 0
        self._published_in_window = 0
        self._window_start_ns = self.clock_now_ns()
        self._last_scan: Scan | None = None
        self.create_timer(self.params["diagnostics_period_s"], self._report)
        # POLLS_PER_SCAN polls per scan period, on the executor's thread in a composed process
        self._acquisition = self.start_periodic_work("ldc1614-acquisition",
                                                     1.0 / (POLLS_PER_SCAN * self._config.scan_rate_hz), self._poll)
        self.get_logger().info(
            f"{self.params['backend']} backend, {len(self._names)} channel(s) {self._names}, "
            f"scan limit {self._config.scan_rate_hz:.1f} Hz, RCOUNT {self._config.channels[0].rcount}")

    def _make_bus(self) -> I2CBus:
        if self.params["backend"] == "i2c":
            return SMBusI2CBus(self.params["i2c_bus"], timeout_s=self.params["i2c_timeout_s"])
        self._emulator = Ldc1614Emulator(
            address=self.params["i2c_address"], tank_capacitance_f=self.params["tank_capacitance_f"] + [390e-12]
            * (4 - len(self._names)), parasitic_capacitance_f=self.params["parasitic_capacitance_f"],
            series_resistance_ohm=self.params["sim_series_resistance_ohm"],
            noise_rms_h=self.params["sim_noise_rms_h"], rng=self.params["sim_seed"])
        self._apply_sim_constants()
        self.create_subscription(InductanceArray, "/sim/coil_inductance", self._on_coil_inductance,
                                 qos_profile_sensor_data)
        return EmulatedBus([self._emulator], name="emulated-i2c")

    def _apply_sim_constants(self) -> None:
        assert self._emulator is not None
        given = self.params["sim_inductance_h"]
        if not given:
            given = [0.5 * (lo + hi) for lo, hi in zip(self.params["inductance_min_h"],
                                                      self.params["inductance_max_h"], strict=True)]
        self._emulator.set_inductances([v if math.isfinite(v) else math.nan for v in given])

    def on_parameters_changed(self, names: set[str]) -> None:
        """Apply runtime changes of ``sim_inductance_h`` to the emulated coils (``frame_id`` is read per scan)."""
        if "sim_inductance_h" in names and self._emulator is not None:
            self._apply_sim_constants()

    def _on_coil_inductance(self, msg: InductanceArray) -> None:
        assert self._emulator is not None
        for name, value in zip(msg.channel_names, msg.inductance_h, strict=False):
            if name in self._names:
                self._emulator.set_inductance(self._names.index(name), value)

    def _poll(self) -> None:
        stamp_ns = self.clock_now_ns()
        scan = self._reader.poll(stamp_ns * 1e-9).scan
        if scan is None:
            return
        self._last_scan = scan
        self._pub.publish(self._message(scan, stamp_ns))

    def _message(self, scan: Scan, stamp_ns: int) -> InductanceArray:
        """A new message of ``scan``, stamped ``stamp_ns`` (node clock, ns)."""
        sec, nanosec = divmod(stamp_ns, 1_000_000_000)
        msg = _inductance_array(
            header=_header(stamp=_time(sec=sec, nanosec=nanosec), frame_id=self.params["frame_id"]),
            channel_names=self._names, data_codes=scan.code_values, frequency_hz=scan.frequency_values_hz,
            inductance_h=scan.inductance_values_h, error_flags=scan.error_flag_values, sequence=self._sequence)
        self._sequence = (self._sequence + 1) & 0xFFFFFFFF
        self._published_in_window += 1
        return msg

    def _report(self) -> None:
        now_ns = self.clock_now_ns()
        window_s = max(1e-9, (now_ns - self._window_start_ns) * 1e-9)
        rate_hz = self._published_in_window / window_s
        self._published_in_window, self._window_start_ns = 0, now_ns
        self.publish_diagnostics([self._bus_status(rate_hz), *self._channel_statuses()])

    def _bus_status(self, rate_hz: float) -> Any:
        reader = self._reader
        level = {ReaderHealth.RUNNING: Level.OK, ReaderHealth.STARTING: Level.WARN}.get(reader.health, Level.ERROR)
        if level is Level.OK and rate_hz < 0.9 * self.params["sample_rate_hz"]:
            level = Level.WARN
        counters = reader.counters
        message = reader.last_error or f"{reader.health.value}, {rate_hz:.1f} Hz"
        return self.status(
            "bus", level, message, backend=self.params["backend"], bus=reader.chip.bus.name,
            address=f"{self._config.address:#04x}", achieved_rate_hz=rate_hz,
            requested_rate_hz=self.params["sample_rate_hz"], datasheet_scan_rate_hz=self._config.scan_rate_hz,
            rcount=self._config.channels[0].rcount, scans=counters.scans, bus_errors=counters.bus_errors,
            identity_errors=counters.identity_errors, reinitialisations=counters.reinitialisations,
            resets_detected=counters.resets_detected, stale_polls=counters.stale_polls)

    def _channel_statuses(self) -> list[Any]:
        scan = self._last_scan
        statuses = []
        for index, name in enumerate(self._names):
            if scan is None or self._reader.health is not ReaderHealth.RUNNING:
                statuses.append(self.status(f"channel {name}", Level.STALE, f"{name}: no data"))
                continue
            flags = scan.error_flag_values[index]
            level = Level.ERROR if flags else Level.OK
            statuses.append(self.status(
                f"channel {name}", level, f"{name}: {_describe_flags(flags)}",
                inductance_h=scan.inductance_values_h[index], frequency_hz=scan.frequency_values_hz[index],
                data_code=scan.code_values[index], error_flags=flags))
        return statuses

    def close(self) -> None:
        """Stop acquisition, put the chip back to sleep and release the bus."""
        self._acquisition.stop()
        self._reader.close()
        self._reader.chip.bus.close()


main = main_for(Ldc1614ReaderNode)

if __name__ == "__main__":
    main()
