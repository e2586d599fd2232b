"""``plant_sim``: one simulated test bed (revolute, continuum or bellows) in real time.

Integrates the bed of :mod:`softinduct_ros.sim` at ``integration_rate_hz`` (>= 1 kHz) from a
wall-clock timer: each tick runs as many fixed steps as the (scaled) wall time asks for, up to
``max_catch_up_steps``; beyond that the bed cannot keep real time, the backlog is dropped and
``/diagnostics`` reports it (WARN). Subscribes ``/valve_command``; a command older than
``command_timeout_s`` vents the actuators. Publishes at ``publish_rate_hz`` (sensor-data QoS):
``/sim/coil_inductance`` (true inductances), ``/pressures`` (measured), ``/sim/ground_truth``
(JointState of the bed's truth names) and ``/sim/actuator_lengths``; optionally ``/clock`` with
the simulated time (``publish_clock``, advancing ``real_time_factor`` times as fast as the wall).
Header stamps are simulated time when ``/clock`` is published, else the node clock. A
``/valve_command`` whose stamp is older than ``max_stamp_age_s`` or more than
``max_future_stamp_s`` ahead of that same time base is not applied (the last command is kept and
``command_timeout_s`` keeps running), counted on the ``stamps`` status (WARN).

Integration ticks on a monotonic-clock schedule (period ``min(1 ms, 1 / publish_rate_hz)``, as
the executor timer had), not in an executor timer: at 1 kHz the default executor's per-callback
cost (DESIGN.md §4) was about a third of the node's CPU. Alone in its process the node ticks in
its own thread; in the composed executable the spinning thread ticks between executor events
(:mod:`softinduct_ros.nodes.periodic`).
The executor keeps ``/valve_command`` (handed over as one ``(command, wall time)`` tuple), the
parameter services and ``/diagnostics``; a lock keeps load changes and the report's counters
between ticks. Every tick publishes new messages (in the composed executable an in-process
subscriber receives the message object itself, so a published message is never modified);
the constant fields are built once and shared.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import replace

import numpy as np
from builtin_interfaces.msg import Time
from rclpy.qos import qos_profile_sensor_data
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

from softinduct_msgs.msg import ActuatorLengthArray, InductanceArray, PressureArray
from softinduct_ros.nodes.base import STAMP_PARAMETERS, SoftinductNode
from softinduct_ros.nodes.diagnostics import Level
from softinduct_ros.nodes.msg_builder import builder_for
from softinduct_ros.nodes.parameters import ParameterSpec
from softinduct_ros.nodes.runtime import main_for
from softinduct_ros.sim.bellows_joint import BellowsConfig, BellowsJoint
from softinduct_ros.sim.continuum import ContinuumConfig, ContinuumManipulator
from softinduct_ros.sim.plant import Observation, PlantModel
from softinduct_ros.sim.pneumatics import PneumaticConfig
from softinduct_ros.sim.protocols import BedKind
from softinduct_ros.sim.revolute import RevoluteConfig, RevoluteJoint

__all__ = ["PARAMETERS", "PlantSimNode", "main"]

_time, _header, _clock = builder_for(Time), builder_for(Header), builder_for(Clock)
_inductance_array, _pressure_array = builder_for(InductanceArray), builder_for(PressureArray)
_joint_state, _actuator_length_array = builder_for(JointState), builder_for(ActuatorLengthArray)

PARAMETERS = (
    ParameterSpec("model", str, "revolute", "simulated test bed", read_only=True,
                  choices=tuple(k.value for k in BedKind)),
    ParameterSpec("seed", int, 0, "noise seed", read_only=True, min_value=0, max_value=2**31 - 1),
    ParameterSpec("integration_rate_hz", float, 1000.0, "fixed integration step rate", "Hz", read_only=True,
                  min_value=1000.0, max_value=10000.0),
    ParameterSpec("publish_rate_hz", float, 1000.0, "rate of the published topics", "Hz", read_only=True,
                  min_value=1.0, max_value=2000.0),
    ParameterSpec("real_time_factor", float, 1.0, "simulated seconds per wall second", read_only=True,
                  min_value=0.01, max_value=100.0),
    ParameterSpec("publish_clock", bool, False, "publish /clock with the simulated time", read_only=True),
    ParameterSpec("max_catch_up_steps", int, 50, "most integration steps per timer tick", read_only=True,
                  min_value=1, max_value=10000),
    ParameterSpec("command_timeout_s", float, 0.5, "vent when /valve_command is older than this (0: never)", "s",
                  min_value=0.0, max_value=60.0),
    ParameterSpec("max_pressure_pa", float, 0.0, "regulator limit (0: the bed's seed value)", "Pa",
                  read_only=True, min_value=0.0, max_value=0.6e6),
    ParameterSpec("transducer_noise_rms_pa", float, 200.0, "pressure transducer noise", "Pa", read_only=True,
                  min_value=0.0, max_value=20e3),
    ParameterSpec("sonic_conductance_m3_per_s_pa", float, 0.0, "valve ISO 6358 C (0: the bed's default)",
                  "m^3/(s Pa)", read_only=True, min_value=0.0, max_value=1e-7),
    ParameterSpec("inertia_kg_m2", float, 2e-3, "revolute: load inertia I", "kg m^2", read_only=True,
                  min_value=1e-5, max_value=1.0),
    ParameterSpec("damping_n_m_s", float, 1.2e-3, "revolute: viscous joint friction b", "N m s", read_only=True,
                  min_value=0.0, max_value=10.0),
    ParameterSpec("load_torque_n_m", float, 0.0, "revolute: external load torque", "N m",
                  min_value=-5.0, max_value=5.0),
    ParameterSpec("friction_coefficient", float, 0.2, "continuum: braid/spine friction over tension moment",
                  read_only=True, min_value=0.0, max_value=1.0),
    ParameterSpec("end_mass_kg", float, 0.0, "bellows: mass at the end of the arm", "kg",
                  min_value=0.0, max_value=20.0),
    ParameterSpec("lateral_force_n", float, 0.0, "bellows: force on the distal plate towards bellows 1", "N",
                  min_value=-200.0, max_value=200.0),
    ParameterSpec("table_grid_points", int, 41, "bellows: inductance table points per axis", read_only=True,
                  min_value=8, max_value=101),
    ParameterSpec("coil_play_rad", float, 0.0, "bellows: play between each half's bend and the bend its coils see "
                  "(sensor hysteresis; 0: none)", "rad", read_only=True, min_value=0.0, max_value=0.2),
    *STAMP_PARAMETERS,
)


def _pneumatics(default: PneumaticConfig, params: dict) -> PneumaticConfig:
    changes = {"transducer_noise_rms_pa": params["transducer_noise_rms_pa"]}
    if params["max_pressure_pa"] > 0.0:
        changes |= {"max_pressure_pa": params["max_pressure_pa"],
                    "relief_pressure_pa": params["max_pressure_pa"] + 10e3}
    if params["sonic_conductance_m3_per_s_pa"] > 0.0:
        changes["sonic_conductance_m3_per_s_pa"] = params["sonic_conductance_m3_per_s_pa"]
    return replace(default, **changes)


def build_bed_from_parameters(params: dict) -> PlantModel:
    """The bed of ``params['model']`` with the node's physical parameters applied."""
    kind = BedKind(params["model"])
    if kind is BedKind.REVOLUTE:
        base = RevoluteConfig()
        config = replace(base, inertia_kg_m2=params["inertia_kg_m2"], damping_n_m_s=params["damping_n_m_s"],
                         load_torque_n_m=params["load_torque_n_m"], pneumatics=_pneumatics(base.pneumatics, params))
        return RevoluteJoint(config, seed=params["seed"])
    if kind is BedKind.CONTINUUM:
        base = ContinuumConfig()
        config = replace(base, friction_coefficient=params["friction_coefficient"],
                         pneumatics=_pneumatics(base.pneumatics, params))
        return ContinuumManipulator(config, seed=params["seed"])
    base = BellowsConfig()
    config = replace(base, end_mass_kg=params["end_mass_kg"], lateral_force_n=params["lateral_force_n"],
                     table_grid_points=params["table_grid_points"], coil_play_rad=params["coil_play_rad"],
                     pneumatics=_pneumatics(base.pneumatics, params))
    return BellowsJoint(config, seed=params["seed"])


class PlantSimNode(SoftinductNode):
    """The simulated plant (see the module docstring)."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__("plant_sim", PARAMETERS, **kwargs)
        self.bed = build_bed_from_parameters(self.params.values())
        self._names = list(self.bed.actuator_names)
        self._step_s = 1.0 / self.params["integration_rate_hz"]
        self._publish_period_s = 1.0 / self.params["publish_rate_hz"]
        self._real_time_factor = self.params["real_time_factor"]
        self._max_catch_up_steps = self.params["max_catch_up_steps"]
        self._vented = np.zeros(len(self._names))
        self._vented.setflags(write=False)
        self._command = (self._vented, -math.inf)  # (valve command Pa, wall time it arrived s), swapped whole
        self._observation = self.bed.observe()
        self._pubs = {
            "inductance": self.create_publisher(InductanceArray, "/sim/coil_inductance", qos_profile_sensor_data),
            "pressures": self.create_publisher(PressureArray, "/pressures", qos_profile_sensor_data),
            "truth": self.create_publisher(JointState, "/sim/ground_truth", qos_profile_sensor_data),
            "lengths": self.create_publisher(ActuatorLengthArray, "/sim/actuator_lengths", qos_profile_sensor_data),
        }
        self._clock_pub = self.create_publisher(Clock, "/clock", 10) if self.params["publish_clock"] else None
        self._constants = self._constant_fields()
        self.create_subscription(PressureArray, "/valve_command", self._on_command, qos_profile_sensor_data)
        self._wall_start_s = time.monotonic()
        self._sim_start_s = self.bed.time_s
        self._next_publish_s = self.bed.time_s
        self._stats = {"steps": 0, "dropped_s": 0.0, "ticks": 0, "late_ticks": 0, "bad_commands": 0}
        self._lock = threading.Lock()
        self.create_timer(1.0, self._report)
        # a tick every min(1 ms, publish period), on the executor's thread in a composed process
        self._integration = self.start_periodic_work("plant_sim-integration", min(1e-3, self._publish_period_s),
                                                     self._locked_tick)

    def _constant_fields(self) -> dict[str, list]:
        """The fields every published message repeats (shared, never modified)."""
        n = len(self._names)
        return {"channel_names": list(self.bed.channel_names), "zeros": [0] * n, "nans": [math.nan] * n,
                "valid": [True] * n}

    def on_parameters_changed(self, names: set[str]) -> None:
        """Apply runtime load changes (between two ticks)."""
        with self._lock:
            if "load_torque_n_m" in names and isinstance(self.bed, RevoluteJoint):
                self.bed.set_load(load_torque_n_m=self.params["load_torque_n_m"])
            if names & {"end_mass_kg", "lateral_force_n"} and isinstance(self.bed, BellowsJoint):
                self.bed.set_load(end_mass_kg=self.params["end_mass_kg"],
                                  lateral_force_n=self.params["lateral_force_n"])

    def stamp_clock_ns(self) -> int:
        """Simulated time when this node publishes ``/clock`` (its stamps' time base), else the node clock."""
        if self._clock_pub is None:
            return super().stamp_clock_ns()
        return round(self.bed.time_s * 1e9)

    def _on_command(self, msg: PressureArray) -> None:
        if not self.admit_stamp(msg.header.stamp, "valve command"):
            return
        values = list(msg.pressure_pa)
        names = list(msg.names) or (self._names if len(values) == len(self._names) else [])
        lookup = dict(zip(names, values)) if len(names) == len(values) else {}
        if not set(self._names) <= set(lookup):  # wrong length or names: keep the last command
            self._stats["bad_commands"] += 1
            return
        self._command = (np.array([lookup[n] for n in self._names], dtype=float), time.monotonic())

    def _current_command(self, wall_s: float) -> np.ndarray:
        command, arrived_s = self._command
        timeout = self.params["command_timeout_s"]
        if timeout > 0.0 and wall_s - arrived_s > timeout:
            return self._vented
        return command

    def _locked_tick(self) -> None:
        with self._lock:
            self._tick()

    def _tick(self) -> None:
        wall = time.monotonic()
        target = self._sim_start_s + (wall - self._wall_start_s) * self._real_time_factor
        due = int((target - self.bed.time_s) / self._step_s)
        stats = self._stats
        stats["ticks"] += 1
        if due > self._max_catch_up_steps:
            stats["late_ticks"] += 1
            stats["dropped_s"] += (due - self._max_catch_up_steps) * self._step_s
            self._sim_start_s -= (due - self._max_catch_up_steps) * self._step_s
            due = self._max_catch_up_steps
        command = self._current_command(wall)
        for _ in range(due):
            self._observation = self.bed.step(command, self._step_s)
            stats["steps"] += 1
            if self.bed.time_s + 1e-12 >= self._next_publish_s:
                self._publish(self._observation)
                self._next_publish_s += self._publish_period_s

    def _stamp(self, sim_time_s: float) -> Time:
        """The header stamp: simulated time with ``/clock``, else the node clock."""
        if self._clock_pub is None:
            nanoseconds = self.clock_now_ns()
        else:
            nanoseconds = round(sim_time_s * 1e9)
        sec, nanosec = divmod(nanoseconds, 10**9)
        return _time(sec=sec, nanosec=nanosec)

    def _publish(self, obs: Observation) -> None:
        stamp, const = self._stamp(obs.time_s), self._constants
        header = _header(stamp=stamp, frame_id="sim")  # shared: published messages are never modified
        pubs = self._pubs
        pubs["inductance"].publish(_inductance_array(
            header=header, channel_names=const["channel_names"], data_codes=const["zeros"],
            frequency_hz=const["nans"], error_flags=const["zeros"], inductance_h=_floats(obs.coil_inductance_h),
            sequence=self._stats["steps"] % 2**32))
        pubs["pressures"].publish(_pressure_array(header=header, names=self._names, pressure_pa=_floats(obs.pressure_pa)))
        pubs["truth"].publish(_joint_state(header=header, name=list(obs.truth_names),
                                           position=_floats(obs.truth_position), velocity=_floats(obs.truth_velocity)))
        pubs["lengths"].publish(_actuator_length_array(
            header=header, names=self._names, length_m=_floats(obs.actuator_length_m),
            velocity_m_per_s=const["nans"], valid=const["valid"]))
        if self._clock_pub is not None:
            self._clock_pub.publish(_clock(clock=stamp))

    def _report(self) -> None:
        with self._lock:
            self._report_and_reset()

    def _report_and_reset(self) -> None:
        stats = self._stats
        behind = stats["late_ticks"] > 0
        level = Level.WARN if behind or stats["bad_commands"] else Level.OK
        message = "cannot keep real time: dropped simulated time" if behind else "running in real time"
        status = self.status("simulation", level, message, model=self.params["model"],
                             sim_time_s=self.bed.time_s, steps=stats["steps"], ticks=stats["ticks"],
                             late_ticks=stats["late_ticks"], dropped_sim_s=stats["dropped_s"],
                             rejected_commands=stats["bad_commands"], last_status=int(self._observation.status))
        self.publish_diagnostics([status, self.stamp_status()])
        stats.update(steps=0, ticks=0, late_ticks=0, dropped_s=0.0, bad_commands=0)

    def close(self) -> None:
        """Stop integrating (nothing to put in a safe state: the plant is simulated).

        Also safe on a node whose construction failed (e.g. a parameter out of range).
        """
        integration = getattr(self, "_integration", None)
        if integration is not None:
            integration.stop()

    def destroy_node(self) -> None:
        """Stop integrating first, also when :meth:`close` was not called."""
        self.close()
        super().destroy_node()


def _floats(values: object) -> list[float]:
    """``values`` (array or sequence) as a list of Python floats, bitwise the same values."""
    return np.asarray(values, dtype=float).tolist()


main = main_for(PlantSimNode)

if __name__ == "__main__":
    main()
