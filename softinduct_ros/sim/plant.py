"""What every simulated test bed offers: the observation it returns and the plant protocol.

A bed is stepped with valve commands (pressure setpoints, gauge Pa, one per actuator) and returns
an :class:`Observation`. Actuator ``i`` is inductance channel ``i``: the coil (Smart Braid or
bellows circuit) on actuator ``i`` is ``coil_inductance_h[i]``, in the order of ``actuator_names``,
and its reader channel is called ``channel_names[i]``.
"""

from __future__ import annotations

import enum
from typing import NamedTuple, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["Observation", "PlantModel", "SimStatus", "as_command"]

FloatArray = NDArray[np.float64]


class SimStatus(enum.IntFlag):
    """Conditions of the last step (a status, never an exception, inside the loop)."""

    OK = 0
    #: a command was outside [0, max_pressure_pa] or not finite and was clipped (or vented).
    COMMAND_CLIPPED = 1
    #: a cable went slack (revolute joint: a muscle cannot push).
    CABLE_SLACK = 2
    #: the joint ran into its motion limit.
    JOINT_LIMIT = 4
    #: a coil inductance left its precomputed table (NaN reported).
    OUT_OF_TABLE = 8


class Observation(NamedTuple):
    """One step's output of a bed.

    Attributes:
        time_s: simulated time at the end of the step.
        actuator_names: actuator (= inductance channel) names.
        coil_inductance_h: true coil inductance per actuator (H), ``(n,)``.
        pressure_pa: measured (transducer) gauge pressure per actuator (Pa), ``(n,)``.
        true_pressure_pa: true chamber gauge pressure (Pa), ``(n,)``.
        actuator_length_m: true actuator length (m), ``(n,)`` (bellows: the sensed half).
        truth_names: names of the ground-truth quantities: true joint coordinates first, then
            instrument readings (encoder, camera, IMU, motion capture) and bed extras.
        truth_position: their values (rad, m or N as the name says), ``(k,)``.
        truth_velocity: rates of the true coordinates; NaN for instrument readings, ``(k,)``.
        status: :class:`SimStatus` flags of the step.
    """

    time_s: float
    actuator_names: tuple[str, ...]
    coil_inductance_h: FloatArray
    pressure_pa: FloatArray
    true_pressure_pa: FloatArray
    actuator_length_m: FloatArray
    truth_names: tuple[str, ...]
    truth_position: FloatArray
    truth_velocity: FloatArray
    status: SimStatus

    def truth(self, name: str) -> float:
        """The ground-truth value called ``name``."""
        return float(self.truth_position[self.truth_names.index(name)])


class PlantModel(Protocol):
    """The interface the runner, the ROS node and closed-loop controllers use."""

    actuator_names: tuple[str, ...]
    #: coil (reader channel) name of each actuator, e.g. the bellows circuits ``L_1a`` ... ``L_4b``.
    channel_names: tuple[str, ...]
    truth_names: tuple[str, ...]

    @property
    def time_s(self) -> float:
        """Simulated time (s)."""

    @property
    def max_pressure_pa(self) -> float:
        """Highest accepted valve command (gauge Pa)."""

    @property
    def inductance_range_h(self) -> tuple[float, float]:
        """(min, max) coil inductance the bed can produce (H), for configuring a reader."""

    def step(self, valve_command_pa: ArrayLike, dt_s: float) -> Observation:
        """Advance ``dt_s`` with the valve commands held; return the observation."""

    def observe(self) -> Observation:
        """The observation of the current state (no time advance)."""

    def set_load(self, **load: float) -> None:
        """Change the bed's external load (names and units per bed)."""


def as_command(value: ArrayLike, n: int) -> FloatArray:
    """Valve command as a float vector of ``n`` entries (a scalar is broadcast)."""
    return np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
