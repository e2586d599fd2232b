"""Run a simulated bed in-process: scripted or closed-loop valve commands, traces, optional bag.

Closed loops plug in as a ``controller(observation) -> valve_command_pa`` callable, called every
``control_period_s`` with the latest observation (its command is held in between, as a sampled
controller's would be); the schedule's load events still apply. Without a controller the
schedule's commands drive the valves (open loop). Example::

    bed = build_bed(BedKind.CONTINUUM, seed=1)
    schedule = schedule_for(BedKind.CONTINUUM, ProtocolKind.VERIFICATION, bed.max_pressure_pa)
    result = run(bed, schedule, RunOptions(duration_s=60.0), controller=my_controller)
    result.trace.truth_position[:, 0]        # true tip angle every trace period
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.sim.bellows_joint import BellowsConfig, BellowsJoint
from softinduct_ros.sim.checks import require_positive
from softinduct_ros.sim.continuum import ContinuumManipulator
from softinduct_ros.sim.errors import SimConfigError, SimError
from softinduct_ros.sim.plant import Observation, PlantModel, SimStatus
from softinduct_ros.sim.protocols import BedKind, Schedule
from softinduct_ros.sim.recording import BagRecorder, RecordingConfig
from softinduct_ros.sim.revolute import RevoluteJoint

__all__ = ["Controller", "RunOptions", "RunResult", "Trace", "build_bed", "recording_config_for", "run"]

FloatArray = NDArray[np.float64]
Controller = Callable[[Observation], ArrayLike]
"""Closed-loop hook: observation -> valve command (gauge Pa, one per actuator)."""


def build_bed(kind: BedKind, seed: int | None = 0, *, coil_play_rad: float = 0.0) -> PlantModel:
    """A bed with the seed's default configuration.

    Args:
        kind: the bed.
        seed: its noise seed.
        coil_play_rad: bellows only: :attr:`BellowsConfig.coil_play_rad` (sensor hysteresis, rad).

    Raises:
        SimConfigError: ``coil_play_rad`` for another bed, or out of range.
    """
    if kind is BedKind.BELLOWS:
        return BellowsJoint(BellowsConfig(coil_play_rad=coil_play_rad), seed=seed)
    if coil_play_rad != 0.0:
        raise SimConfigError(f"coil_play_rad applies to the bellows bed, not {kind.value}")
    factories = {BedKind.REVOLUTE: RevoluteJoint, BedKind.CONTINUUM: ContinuumManipulator}
    return factories[kind](seed=seed)


def recording_config_for(kind: BedKind) -> RecordingConfig:
    """Sensing rates and tanks of the seed: 1 kHz / 390 pF, 250 Hz / 390 pF, 250 Hz / 100 pF."""
    if kind is BedKind.REVOLUTE:
        return RecordingConfig(sensing_rate_hz=1000.0)
    if kind is BedKind.CONTINUUM:
        return RecordingConfig(sensing_rate_hz=250.0)
    return RecordingConfig(sensing_rate_hz=250.0, tank_capacitance_f=100e-12, series_resistance_ohm=2.0)


@dataclass(frozen=True)
class RunOptions:
    """How to run.

    Attributes:
        step_s: simulation step (the bed sub-steps internally as needed).
        control_period_s: period of controller calls (multiple of ``step_s`` recommended).
        trace_period_s: period of the returned trace samples.
        duration_s: simulated time to run; None = the schedule's duration.
    """

    step_s: float = 1e-3
    control_period_s: float = 1e-3
    trace_period_s: float = 0.02
    duration_s: float | None = None

    def __post_init__(self) -> None:
        require_positive("RunOptions", step_s=self.step_s, control_period_s=self.control_period_s,
                         trace_period_s=self.trace_period_s)
        if self.duration_s is not None:
            require_positive("RunOptions", duration_s=self.duration_s)


class Trace(NamedTuple):
    """Samples every trace period; arrays with time along axis 0."""

    time_s: FloatArray
    command_pa: FloatArray
    pressure_pa: FloatArray
    true_pressure_pa: FloatArray
    actuator_length_m: FloatArray
    coil_inductance_h: FloatArray
    truth_position: FloatArray
    truth_names: tuple[str, ...]


class RunResult(NamedTuple):
    """Outcome of :func:`run`."""

    duration_s: float
    steps: int
    wall_time_s: float
    status_counts: dict[str, int]
    trace: Trace
    final: Observation
    bag_dir: Path | None

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.duration_s / self.wall_time_s if self.wall_time_s > 0.0 else math.inf

    def summary(self) -> dict[str, Any]:
        """Plain-dict figures for the CLI."""
        final = dict(zip(self.final.truth_names, (float(v) for v in self.final.truth_position), strict=True))
        return {
            "duration_s": self.duration_s, "steps": self.steps, "wall_time_s": self.wall_time_s,
            "real_time_factor": self.real_time_factor, "status_counts": self.status_counts,
            "final_truth": final, "final_pressure_pa": [float(p) for p in self.final.pressure_pa],
            "bag": str(self.bag_dir) if self.bag_dir else "",
        }


class _TraceBuffer:
    def __init__(self) -> None:
        self.rows: list[tuple[float, FloatArray, Observation]] = []

    def add(self, observation: Observation, command: FloatArray) -> None:
        self.rows.append((observation.time_s, command.copy(), observation))

    def freeze(self, truth_names: tuple[str, ...]) -> Trace:
        obs = [row[2] for row in self.rows]
        return Trace(
            time_s=np.array([row[0] for row in self.rows]), command_pa=np.array([row[1] for row in self.rows]),
            pressure_pa=np.array([o.pressure_pa for o in obs]), true_pressure_pa=np.array([o.true_pressure_pa for o in obs]),
            actuator_length_m=np.array([o.actuator_length_m for o in obs]),
            coil_inductance_h=np.array([o.coil_inductance_h for o in obs]),
            truth_position=np.array([o.truth_position for o in obs]), truth_names=truth_names,
        )


def _checked_command(value: ArrayLike, n: int) -> FloatArray:
    command = np.asarray(value, dtype=float)
    if command.shape != (n,):
        raise SimError(f"controller returned a command of shape {command.shape}; the bed has {n} actuators")
    return command


def _count(counts: dict[str, int], status: SimStatus) -> None:
    for flag in SimStatus:
        if flag and status & flag:
            counts[flag.name or str(int(flag))] = counts.get(flag.name or str(int(flag)), 0) + 1


def run(
    bed: PlantModel,
    schedule: Schedule | None,
    options: RunOptions = RunOptions(),
    *,
    controller: Controller | None = None,
    recorder: BagRecorder | None = None,
) -> RunResult:
    """Run ``bed`` from its current state for the requested duration.

    Raises:
        SimConfigError: neither a schedule nor a controller, or no duration.
        SimError: the controller returned a command of the wrong shape.
    """
    if schedule is None and controller is None:
        raise SimConfigError("run() needs a schedule, a controller or both")
    duration = options.duration_s if options.duration_s is not None else (schedule.duration_s if schedule else None)
    if duration is None:
        raise SimConfigError("give RunOptions.duration_s when running a controller without a schedule")
    n = len(bed.actuator_names)
    start_s, steps = bed.time_s, round(duration / options.step_s)
    loads = list(schedule.loads) if schedule else []
    observation, trace, counts = bed.observe(), _TraceBuffer(), {}
    command = np.zeros(n)
    next_control_s, next_trace_s = start_s, start_s
    wall_start = time.perf_counter()
    for _ in range(steps):
        local = bed.time_s - start_s
        while loads and loads[0].time_s <= local + 1e-9:
            bed.set_load(**loads.pop(0).load)
        if controller is not None and bed.time_s + 1e-12 >= next_control_s:
            command = _checked_command(controller(observation), n)
            next_control_s += options.control_period_s
        elif controller is None:
            command = schedule.command_at(local)
        observation = bed.step(command, options.step_s)
        _count(counts, observation.status)
        if recorder is not None:
            recorder.record(observation, command)
        if observation.time_s + 1e-12 >= next_trace_s:
            trace.add(observation, command)
            next_trace_s += options.trace_period_s
    wall = time.perf_counter() - wall_start
    return RunResult(steps * options.step_s, steps, wall, counts, trace.freeze(bed.truth_names), observation,
                     recorder.path if recorder is not None else None)
