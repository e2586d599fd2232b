"""Scripted valve-command sequences of the seed's calibration and verification experiments.

A :class:`Schedule` is a piecewise-linear valve command per actuator plus load changes at given
times. :func:`schedule_for` returns the sequence of one bed and protocol:

- revolute, calibration: both muscles ramped to 0.18 MPa in 10 s, then the §4.2.2-style sweep
  (each muscle up by 0.08 MPa and back, antagonistically, over 200 s) repeated at the load
  torques 0, +0.65 and -0.65 N m (the §4.2.3 load steps, Fig 5.3), then the §5.2.2 grid:
  muscle-1 pressures 0.1-0.31 MPa in 0.035 MPa steps against muscle-2 pressures on the same
  levels (which set the cable tension), 10 s each.
- revolute, verification: 21 pseudo-random pressure differences around 0.2 MPa held 10 s each
  (the seed's step protocol), 7 each at 0, +0.65 and -0.65 N m.
- continuum, calibration: Delta P ramped linearly between -0.1 and +0.1 MPa five times in ten
  minutes (§5.3.2), mapped to the muscles with Eq 5.12 (P_base = 0.05 MPa).
- continuum, verification: the seed's open-loop feed-forward trial: 21 pseudo-random angles in
  +/-30 deg, 10 s each, commanded through the inverse of Eq 5.13 with Table 5.4's a_cp, b_cp.
- bellows, calibration: an 11-minute, well-distributed sequence of (Delta P_2, Delta P_3)
  (two incommensurate slow sinusoids, Fig 6.8b) for each end mass 0, 2.3, 4.5, 6.8, 9 kg
  (§6.4.1), mapped with Eq 6.14 (P_base = 0.2 MPa); the amplitude grows with the mass so that
  every mass sweeps a similar range of angles inside the joint's table.
- bellows, verification: the same kind of sequence with other frequencies and phases, at
  9, 4.5 and 0 kg, five minutes each.
- bellows, lateral (§6.4.2, Fig 6.10): a string on the distal plate pulls towards bellows 1 (+x)
  and the operator levels the end by adjusting the bellows pressures until the IMU reads level,
  three times. The schedule ramps the string force (``lateral_force_n`` load events) up over 10 s,
  holds it 40 s and releases it, with 20 s of rest after each trial; the valves stay at P_base
  (Delta P = 0) and the operator (:class:`LevellingOperator`, returned by
  :func:`operator_for`) adds the levelling Delta P_3 by watching the IMU, like the seed's. The
  string force :data:`LATERAL_FORCE_N` leaves the levelled joint about 14 mm to the side (the
  seed's displacement), which an IMU reading taken as one constant-curvature bend cannot see.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from softinduct_ros.sim.bellows_joint import SEED_ARM_MASSES_KG, SEED_BELLOWS_BASE_PRESSURE_PA
from softinduct_ros.sim.errors import SimConfigError
from softinduct_ros.sim.plant import Observation
from softinduct_ros.sim.revolute import SEED_LOAD_TORQUE_N_M

__all__ = [
    "CONTINUUM_BASE_PRESSURE_PA",
    "CONTINUUM_FEEDFORWARD_DEG_PER_PA",
    "CONTINUUM_FEEDFORWARD_OFFSET_DEG",
    "LATERAL_FORCE_N",
    "LATERAL_TRIAL_S",
    "BedKind",
    "LevellingOperator",
    "LoadEvent",
    "ProtocolKind",
    "Schedule",
    "bellows_pressures_pa",
    "continuum_pressures_pa",
    "lateral_levelled_times_s",
    "operator_for",
    "protocols_of",
    "schedule_for",
    "step_sequence",
]

FloatArray = NDArray[np.float64]

#: Eq 5.12 base pressure and Table 5.4's feed-forward line (Eq 5.13).
CONTINUUM_BASE_PRESSURE_PA: float = 0.05e6
CONTINUUM_FEEDFORWARD_DEG_PER_PA: float = 597.0 / 1e6
CONTINUUM_FEEDFORWARD_OFFSET_DEG: float = 3.45
#: §6.4.2 string force (N, towards bellows 1) and the phases of one lateral trial (s).
LATERAL_FORCE_N: float = 130.0
_LATERAL_RAMP_S, _LATERAL_HOLD_S, _LATERAL_REST_S, _LATERAL_TRIALS = 10.0, 40.0, 20.0, 3
#: Duration of one lateral trial; the plate is level and displaced at its ``_LATERAL_RAMP_S + _LATERAL_HOLD_S``.
LATERAL_TRIAL_S: float = _LATERAL_RAMP_S + _LATERAL_HOLD_S + _LATERAL_REST_S
_STEP_HOLD_S = 10.0
_N_STEPS = 21
_SEQUENCE_SEED = 20170101


class BedKind(enum.Enum):
    """The three simulated test beds."""

    REVOLUTE = "revolute"
    CONTINUUM = "continuum"
    BELLOWS = "bellows"


class ProtocolKind(enum.Enum):
    """Scripted experiments."""

    CALIBRATION = "calibration"
    VERIFICATION = "verification"
    #: the bellows joint's lateral-displacement test (§6.4.2).
    LATERAL = "lateral"


@dataclass(frozen=True)
class LoadEvent:
    """At ``time_s``, call the bed's ``set_load(**load)``."""

    time_s: float
    load: Mapping[str, float]


@dataclass(frozen=True, eq=False)
class Schedule:
    """Piecewise-linear valve commands and load events.

    Attributes:
        times_s: knot times, increasing, from 0, ``(K,)``.
        commands_pa: valve command per knot and actuator (gauge Pa), ``(K, n)``.
        loads: load changes, in time order.
    """

    times_s: FloatArray
    commands_pa: FloatArray
    loads: tuple[LoadEvent, ...] = field(default=())

    def __post_init__(self) -> None:
        if self.times_s.ndim != 1 or self.commands_pa.shape[0] != self.times_s.size or self.times_s.size < 2:
            raise SimConfigError(
                f"schedule needs >= 2 knots with one command row each, got times {self.times_s.shape} "
                f"and commands {self.commands_pa.shape}"
            )
        if np.any(np.diff(self.times_s) <= 0.0):
            raise SimConfigError("schedule knot times must increase strictly")

    @property
    def duration_s(self) -> float:
        """Time of the last knot (s)."""
        return float(self.times_s[-1])

    def command_at(self, time_s: float) -> FloatArray:
        """Valve commands (Pa) at ``time_s``, held beyond the ends, ``(n,)``."""
        index = int(np.clip(np.searchsorted(self.times_s, time_s, side="right") - 1, 0, self.times_s.size - 2))
        t0, t1 = self.times_s[index], self.times_s[index + 1]
        weight = min(max((time_s - t0) / (t1 - t0), 0.0), 1.0)
        return self.commands_pa[index] + (self.commands_pa[index + 1] - self.commands_pa[index]) * weight


def continuum_pressures_pa(delta_pa: FloatArray, base_pa: float = CONTINUUM_BASE_PRESSURE_PA) -> FloatArray:
    """Eq 5.12: ``(P1, P2)`` from the pressure difference, ``(..., 2)``."""
    delta = np.asarray(delta_pa, dtype=float)
    return np.stack([base_pa + np.maximum(delta, 0.0), base_pa + np.maximum(-delta, 0.0)], axis=-1)


def bellows_pressures_pa(delta_2_pa: FloatArray, delta_3_pa: FloatArray,
                         base_pa: float = SEED_BELLOWS_BASE_PRESSURE_PA) -> FloatArray:
    """Eq 6.14: ``P = P_base + [-dP3, dP2, dP3, -dP2]``, ``(..., 4)``."""
    d2, d3 = np.asarray(delta_2_pa, dtype=float), np.asarray(delta_3_pa, dtype=float)
    return base_pa + np.stack([-d3, d2, d3, -d2], axis=-1)


def step_sequence(n_steps: int, low: float, high: float, seed: int = _SEQUENCE_SEED) -> FloatArray:
    """A fixed pseudo-random sequence of ``n_steps`` levels in ``[low, high]`` (the seed's protocol)."""
    return np.random.default_rng(seed).uniform(low, high, n_steps)


def _held(levels: FloatArray, hold_s: float) -> tuple[FloatArray, FloatArray]:
    """Knots holding each row of ``levels`` for ``hold_s`` (1 ms transitions)."""
    starts = np.arange(levels.shape[0]) * hold_s
    times = np.concatenate([[t + 1e-3, t + hold_s] for t in starts])
    times[0] = 0.0
    return times, np.repeat(levels, 2, axis=0)


def _triangle(t: FloatArray, period_s: float) -> FloatArray:
    """Triangle wave in [-1, 1] starting at 0 and rising."""
    return 2.0 * np.abs(2.0 * ((t / period_s + 0.75) % 1.0) - 1.0) - 1.0


def _revolute_calibration(max_pa: float) -> Schedule:
    mean = min(0.18e6, max_pa / 2.0)
    swing = min(0.08e6, mean - 0.05e6)
    ramp = np.linspace(0.0, 10.0, 11)
    sweep = np.linspace(0.0, 200.0, 201)
    delta = swing * _triangle(sweep, 200.0)
    pieces_t = [ramp] + [sweep[1:] + 10.0 + 200.0 * i for i in range(3)]
    pieces_p = [np.outer(ramp / 10.0, [mean, mean])] + [np.column_stack([mean + delta, mean - delta])[1:]] * 3
    grid_levels = np.arange(0.1e6, max_pa + 1.0, 0.035e6)
    grid = np.array([(a, b) for a in grid_levels for b in grid_levels])
    grid_times, grid_commands = _held(grid, _STEP_HOLD_S)
    times = np.concatenate(pieces_t + [grid_times[1:] + 610.0 + 1e-3])
    commands = np.concatenate(pieces_p + [grid_commands[1:]])
    loads = tuple(LoadEvent(10.0 + 200.0 * i, {"load_torque_n_m": tau})
                  for i, tau in enumerate((0.0, SEED_LOAD_TORQUE_N_M, -SEED_LOAD_TORQUE_N_M, 0.0)))
    return Schedule(times, commands, loads)


def _revolute_verification(max_pa: float) -> Schedule:
    delta = step_sequence(_N_STEPS, -0.08e6, 0.08e6)
    mean = min(0.2e6, max_pa - 0.08e6)
    times, commands = _held(np.column_stack([mean + delta, mean - delta]), _STEP_HOLD_S)
    third = _N_STEPS // 3 * _STEP_HOLD_S
    loads = tuple(LoadEvent(third * i, {"load_torque_n_m": tau})
                  for i, tau in enumerate((0.0, SEED_LOAD_TORQUE_N_M, -SEED_LOAD_TORQUE_N_M)))
    return Schedule(times, np.clip(commands, 0.0, max_pa), loads)


def _continuum_calibration() -> Schedule:
    times = np.linspace(0.0, 600.0, 41)
    return Schedule(times, continuum_pressures_pa(0.1e6 * _triangle(times, 120.0)))


def _continuum_verification() -> Schedule:
    angles = step_sequence(_N_STEPS, -30.0, 30.0)
    delta = (angles - CONTINUUM_FEEDFORWARD_OFFSET_DEG) / CONTINUUM_FEEDFORWARD_DEG_PER_PA
    times, commands = _held(continuum_pressures_pa(delta), _STEP_HOLD_S)
    return Schedule(times, commands)


def _lissajous(masses: tuple[float, ...], segment_s: float, periods_s: tuple[float, float],
               phase_rad: float) -> Schedule:
    local = np.arange(0.0, segment_s, 0.5)
    times, commands, loads = [], [], []
    for i, mass in enumerate(masses):
        amplitude = min(0.19e6, 0.09e6 * (1.0 + 0.28 * mass))
        d2 = amplitude * np.sin(2.0 * math.pi * local / periods_s[0])
        d3 = amplitude * np.sin(2.0 * math.pi * local / periods_s[1] + phase_rad) * np.minimum(local / 20.0, 1.0)
        times.append(local + i * segment_s + (1e-3 if i else 0.0))
        commands.append(bellows_pressures_pa(d2, d3))
        loads.append(LoadEvent(i * segment_s, {"end_mass_kg": mass}))
    return Schedule(np.concatenate(times), np.concatenate(commands), tuple(loads))


def _bellows_lateral() -> Schedule:
    """Three §6.4.2 trials: string force ramped in 0.5 s steps, held, released; valves at P_base."""
    duration = _LATERAL_TRIALS * LATERAL_TRIAL_S
    levels = np.arange(1, round(_LATERAL_RAMP_S / 0.5) + 1) / round(_LATERAL_RAMP_S / 0.5)
    loads = []
    for trial in range(_LATERAL_TRIALS):
        start = trial * LATERAL_TRIAL_S
        loads += [LoadEvent(start + 0.5 * k, {"lateral_force_n": LATERAL_FORCE_N * level})
                  for k, level in enumerate(levels)]
        loads.append(LoadEvent(start + _LATERAL_RAMP_S + _LATERAL_HOLD_S, {"lateral_force_n": 0.0}))
    return Schedule(np.array([0.0, duration]), bellows_pressures_pa(np.zeros(2), np.zeros(2)), tuple(loads))


class LevellingOperator:
    """The §6.4.2 operator: keeps the distal plate level by watching the IMU (Delta P_3 of Eq 6.14).

    Every ``period_s`` the operator reads ``v_imu`` and changes Delta P_3 by ``-gain v_imu``
    (integral action, like a person adjusting a regulator); Delta P_2 stays 0.

    Args:
        gain_pa_per_rad: correction per look (default: 0.7 of the seed's a_p = 0.084 MPa/rad, §6.4.3).
        period_s: time between looks (a person's ~4 Hz).
        max_delta_pa: largest |Delta P_3| (P_base keeps every bellows within [0, 2 P_base]).
    """

    def __init__(self, gain_pa_per_rad: float = 0.7 * 0.084e6, period_s: float = 0.25,
                 max_delta_pa: float = SEED_BELLOWS_BASE_PRESSURE_PA) -> None:
        if not (gain_pa_per_rad > 0.0 and period_s > 0.0 and max_delta_pa > 0.0):
            raise SimConfigError(f"LevellingOperator needs a positive gain ({gain_pa_per_rad}), period ({period_s}) "
                                 f"and pressure range ({max_delta_pa})")
        self.gain_pa_per_rad, self.period_s, self.max_delta_pa = gain_pa_per_rad, period_s, max_delta_pa
        self.delta_3_pa = 0.0
        self._next_look_s = 0.0
        self._command = bellows_pressures_pa(0.0, 0.0)

    def __call__(self, observation: Observation) -> FloatArray:
        """Valve commands (gauge Pa, 4) for this observation (held between looks)."""
        if observation.time_s + 1e-12 >= self._next_look_s:
            self._next_look_s = observation.time_s + self.period_s
            tilt = observation.truth("v_imu")
            if math.isfinite(tilt):
                limit = self.max_delta_pa
                self.delta_3_pa = min(max(self.delta_3_pa - self.gain_pa_per_rad * tilt, -limit), limit)
                self._command = bellows_pressures_pa(0.0, self.delta_3_pa)
        return self._command


def lateral_levelled_times_s() -> tuple[float, ...]:
    """Times (s) at which each lateral trial is levelled and displaced: 1 s before its release."""
    return tuple(trial * LATERAL_TRIAL_S + _LATERAL_RAMP_S + _LATERAL_HOLD_S - 1.0 for trial in range(_LATERAL_TRIALS))


def protocols_of(bed: BedKind) -> tuple[ProtocolKind, ...]:
    """The protocols ``bed`` has (lateral: the bellows joint only)."""
    if bed is BedKind.BELLOWS:
        return tuple(ProtocolKind)
    return ProtocolKind.CALIBRATION, ProtocolKind.VERIFICATION


def operator_for(bed: BedKind, protocol: ProtocolKind) -> Callable[[Observation], FloatArray] | None:
    """The protocol's human-in-the-loop part, as a runner controller (None: purely scripted)."""
    return LevellingOperator() if bed is BedKind.BELLOWS and protocol is ProtocolKind.LATERAL else None


def schedule_for(bed: BedKind, protocol: ProtocolKind, max_pressure_pa: float) -> Schedule:
    """The scripted sequence of ``protocol`` on ``bed`` (module docstring), limited to the bed's pressure.

    Raises:
        SimConfigError: the bed has no such protocol (:func:`protocols_of`).
    """
    if protocol not in protocols_of(bed):
        raise SimConfigError(f"the {protocol.value} protocol is not defined for the {bed.value} bed; choose one of "
                             + ", ".join(p.value for p in protocols_of(bed)))
    if protocol is ProtocolKind.LATERAL:
        return _bellows_lateral()
    if bed is BedKind.REVOLUTE:
        return (_revolute_calibration if protocol is ProtocolKind.CALIBRATION else _revolute_verification)(
            max_pressure_pa)
    if bed is BedKind.CONTINUUM:
        return _continuum_calibration() if protocol is ProtocolKind.CALIBRATION else _continuum_verification()
    if protocol is ProtocolKind.CALIBRATION:
        return _lissajous(SEED_ARM_MASSES_KG, 660.0, (47.0, 61.0), 0.7)
    return _lissajous((9.0, 4.5, 0.0), 300.0, (53.0, 41.0), 2.1)
