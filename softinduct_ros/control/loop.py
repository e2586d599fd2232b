"""Conventions shared by every control loop: ``dt`` rules, step status, invalid-input fallback.

``dt`` rules (the same as ros2_control's ``control_toolbox::Pid``): ``dt > 0`` is a normal step;
``dt == 0`` repeats the previous command without changing any state; ``dt < 0`` is a caller bug
and raises :class:`~softinduct_ros.control.errors.ControlError`; a non-finite ``dt`` is treated
like any other non-finite input (the loop holds and reports it, it does not raise).
"""

from __future__ import annotations

import enum
import math
from collections.abc import Iterable

import numpy as np
from numpy.typing import NDArray

from softinduct_ros.control.errors import ControlConfigError, ControlError

__all__ = [
    "ControllerStatus",
    "DtKind",
    "HoldTimer",
    "InvalidInputPolicy",
    "all_finite",
    "classify_dt",
    "fallback_command",
    "require_hold_limit",
]


class DtKind(enum.Enum):
    """How a loop must treat the time step it was given."""

    STEP = "step"
    ZERO = "zero"
    NONFINITE = "nonfinite"


class ControllerStatus(enum.Enum):
    """What a controller did this cycle (the node reports anything but ``OK`` as a WARN)."""

    OK = "ok"  #: inputs valid, a new command was computed
    ZERO_DT = "zero_dt"  #: dt == 0: previous command repeated, no state change
    HOLD = "hold"  #: invalid input: previous command repeated, loop state frozen
    NEUTRAL = "neutral"  #: invalid input: the controller's neutral command was sent
    VENT = "vent"  #: invalid input: 0 Pa sent on every actuator


class InvalidInputPolicy(enum.Enum):
    """What a controller sends when its estimate inputs are invalid or non-finite.

    ``HOLD`` repeats the last command (0 Pa before the first valid cycle) for at most the
    controller's ``hold_limit_s`` of invalid input in a row, then sends the neutral command (an
    estimate that stays invalid, e.g. a joint driven beyond the calibrated range, must not freeze
    the pressures for good; inf: hold forever); ``NEUTRAL`` sends the
    controller's zero-differential command (revolute: the preload forces at the neutral lengths;
    continuum/bellows: the base pressure on every actuator); ``VENT`` sends 0 Pa. In every case
    the integrators are frozen and the derivative windows restart at the next valid sample.
    """

    HOLD = "hold"
    NEUTRAL = "neutral"
    VENT = "vent"


_FALLBACK_STATUS = {
    InvalidInputPolicy.HOLD: ControllerStatus.HOLD,
    InvalidInputPolicy.NEUTRAL: ControllerStatus.NEUTRAL,
    InvalidInputPolicy.VENT: ControllerStatus.VENT,
}


def classify_dt(dt_s: float) -> DtKind:
    """Classify a loop time step; raise :class:`ControlError` when ``dt_s < 0``."""
    if not math.isfinite(dt_s):
        return DtKind.NONFINITE
    if dt_s < 0.0:
        raise ControlError(
            f"dt = {dt_s!r} s is negative; pass the time elapsed since the previous update (>= 0)"
        )
    return DtKind.ZERO if dt_s == 0.0 else DtKind.STEP


def require_hold_limit(owner: str, value: float) -> None:
    """``hold_limit_s`` must be >= 0 s (inf: hold forever); raise ControlConfigError otherwise."""
    if not (isinstance(value, (int, float)) and value >= 0.0):
        raise ControlConfigError(f"{owner}.hold_limit_s = {value!r} must be >= 0 s (inf: hold forever)")


class HoldTimer:
    """How long a controller's inputs have been invalid in a row, for ``hold_limit_s``."""

    def __init__(self) -> None:
        self.held_s = 0.0

    def invalid(self, dt_s: float) -> float:
        """Count one invalid cycle of ``dt_s`` (a non-finite dt counts nothing); the time held, s."""
        if math.isfinite(dt_s):
            self.held_s += dt_s
        return self.held_s

    def valid(self) -> None:
        """A valid cycle: the count restarts."""
        self.held_s = 0.0


def all_finite(values: Iterable[float] | NDArray[np.float64]) -> bool:
    """True when every value is a finite number."""
    return bool(np.all(np.isfinite(np.asarray(values, dtype=float))))


def fallback_command(
    policy: InvalidInputPolicy,
    last_pa: NDArray[np.float64],
    neutral_pa: NDArray[np.float64],
    held_s: float = 0.0,
    hold_limit_s: float = math.inf,
) -> tuple[NDArray[np.float64], ControllerStatus]:
    """The command and status for a cycle with invalid inputs (see :class:`InvalidInputPolicy`).

    Args:
        policy: The configured fallback.
        last_pa: Last command sent, shape (n,), Pa.
        neutral_pa: The controller's neutral command, shape (n,), Pa.
        held_s: How long the inputs have been invalid in a row, s.
        hold_limit_s: Longest ``HOLD``, s; beyond it the neutral command is sent.
    """
    if policy is InvalidInputPolicy.HOLD and held_s > hold_limit_s:
        policy = InvalidInputPolicy.NEUTRAL
    if policy is InvalidInputPolicy.HOLD:
        pressure = np.array(last_pa, dtype=float)
    elif policy is InvalidInputPolicy.NEUTRAL:
        pressure = np.array(neutral_pa, dtype=float)
    else:
        pressure = np.zeros_like(np.asarray(last_pa, dtype=float))
    return pressure, _FALLBACK_STATUS[policy]
