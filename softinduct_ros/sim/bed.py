"""Shared stepping of the pneumatic test beds: command limits, fixed sub-steps, time and noise.

A bed subclasses :class:`PneumaticBed` and implements ``_substep(setpoint_pa, h)`` (advance the
pneumatics and mechanics by ``h``; the setpoints come as a list of floats, and the beds step their
few state variables with scalar math: numpy's per-call overhead on 2-4 element arrays would cost
more than the physics) and ``_observation(status)``. :meth:`PneumaticBed.step`
clips the commands, splits ``dt_s`` into equal sub-steps no longer than the bed's integration
step and never raises on data (bad commands vent and are flagged in the status).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from softinduct_ros.sim.plant import Observation, SimStatus, as_command
from softinduct_ros.sim.pneumatics import PneumaticChannels, PneumaticConfig

__all__ = ["PneumaticBed"]

_COMMAND_CLIPPED = SimStatus.COMMAND_CLIPPED.value


class PneumaticBed:
    """Base of the simulated beds (see the module docstring).

    Args:
        pneumatics: the regulator and chamber parameters.
        actuator_names: actuator names (valve commands and pressures).
        integration_step_s: longest internal integration step (s).
        seed: seed of the bed's numpy Generator (noise of every sensor).
        channel_names: name of the coil on each actuator, as its reader channel and the
            calibrations call it (default: the actuator names).
    """

    actuator_names: tuple[str, ...]
    channel_names: tuple[str, ...]
    truth_names: tuple[str, ...]

    def __init__(self, pneumatics: PneumaticConfig, actuator_names: tuple[str, ...], integration_step_s: float,
                 seed: int | None, channel_names: tuple[str, ...] | None = None) -> None:
        self.actuator_names = actuator_names
        self.channel_names = channel_names or actuator_names
        self.pneumatics = PneumaticChannels(pneumatics, len(actuator_names))
        self.integration_step_s = integration_step_s
        self.rng = np.random.default_rng(seed)
        self._time_s = 0.0
        #: :class:`SimStatus` bits of the current step, as an int (IntFlag arithmetic is slow).
        self._flags = 0

    @property
    def time_s(self) -> float:
        """Simulated time (s)."""
        return self._time_s

    @property
    def max_pressure_pa(self) -> float:
        """Highest accepted valve command (gauge Pa)."""
        return self.pneumatics.config.max_pressure_pa

    def step(self, valve_command_pa: ArrayLike, dt_s: float) -> Observation:
        """Advance ``dt_s`` (s) with the commands (gauge Pa, one per actuator) held.

        Commands outside ``[0, max_pressure_pa]`` are clipped, non-finite ones vent; both set
        :attr:`SimStatus.COMMAND_CLIPPED`. A non-positive or non-finite ``dt_s`` advances nothing.
        """
        command = _command_values(valve_command_pa, len(self.actuator_names))
        setpoint = self.pneumatics.clip_command(command)
        self._flags = 0 if setpoint == command else _COMMAND_CLIPPED
        if math.isfinite(dt_s) and dt_s > 0.0:
            n_sub = max(1, math.ceil(dt_s / self.integration_step_s - 1e-9))
            for _ in range(n_sub):
                self._substep(setpoint, dt_s / n_sub)
            self._time_s += dt_s
        return self._observation(SimStatus(self._flags))

    def observe(self) -> Observation:
        """The observation of the current state (samples the sensors; no time advance)."""
        return self._observation(SimStatus.OK)

    def _flag(self, flag: SimStatus) -> None:
        """Report ``flag`` in this step's status."""
        self._flags |= flag.value

    def _reset_pneumatics(self) -> None:
        """Vent every chamber, close the valves and restart the clock at 0 s."""
        self.pneumatics.reset()
        self._time_s = 0.0

    def _observation_of(self, status: SimStatus, coil_inductance_h: np.ndarray, actuator_length_m: np.ndarray,
                        truth_position: np.ndarray, truth_velocity: np.ndarray) -> Observation:
        """Assemble an observation at the current time (samples the pressure transducers)."""
        return Observation(
            time_s=self._time_s,
            actuator_names=self.actuator_names,
            coil_inductance_h=coil_inductance_h,
            pressure_pa=self.pneumatics.measure(self.rng),
            true_pressure_pa=self.pneumatics.pressure_pa,
            actuator_length_m=actuator_length_m,
            truth_names=self.truth_names,
            truth_position=truth_position,
            truth_velocity=truth_velocity,
            status=status,
        )

    def _substep(self, setpoint_pa: list[float], h_s: float) -> None:
        raise NotImplementedError

    def _observation(self, status: SimStatus) -> Observation:
        raise NotImplementedError


def _command_values(value: ArrayLike, n: int) -> list[float]:
    """The valve commands as ``n`` Python floats (a scalar is broadcast)."""
    array = np.asarray(value, dtype=float)
    return array.tolist() if array.shape == (n,) else as_command(array, n).tolist()
