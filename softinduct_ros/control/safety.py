"""Pressure safety: the pneumatics node's pure core, the last line of defence before the valves.

Every cycle :func:`step` turns the latest pressure set-point (or ``None`` when none arrived)
into the valve command. Whatever the inputs, the output:

- is finite, ``>= 0`` Pa (gauge) and ``<= max_pressure_pa[i]`` for each actuator;
- moves from the previous output by at most ``rise_rate_pa_per_s * dt`` up and
  ``fall_rate_pa_per_s * dt`` down, with ``dt`` the real time since the previous step
  (the slew limit applies to venting too; set a large fall rate for a fast vent).

Target selection, in priority order:

1. INACTIVE (lifecycle inactive): vent, 0 Pa.
2. ESTOP: vent. The e-stop latches when its input engages and stays latched until
   :func:`reset_estop`, which is only accepted while the input is released.
3. TIMED_OUT: no valid command within ``command_timeout_s`` (ros2_controllers use 0.5 s), also
   right after activation or an e-stop reset: the configured :class:`SafeState`.
4. ACTIVE: the last valid command. A cycle whose set-point is rejected uses the safe state's
   target for that cycle only (the previous valid command stays, so the watchdog keeps running).

Set-point checks (each rejection is counted per reason and reported as an event for a WARN):
wrong shape or not numeric, non-finite, negative (rejected, *not* clamped to 0: our controllers
clip at 0 themselves, so a negative value means a faulty upstream) and above the limit
(rejected, or clipped when ``over_limit = OverLimitPolicy.CLIP``).

Time: the first step only starts the clock (``dt = 0``, the output cannot move). A non-finite
``now_s`` is ignored (output held, clock unchanged). A time earlier than the previous step
(clock reset, bag loop) holds the output for that cycle, restarts the clock at ``now_s`` and
expires the stored command, so the watchdog cannot be fooled into keeping a stale command;
that cycle's set-point is dropped.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.control.checks import require_non_negative, require_positive
from softinduct_ros.control.errors import ControlConfigError

__all__ = [
    "OverLimitPolicy",
    "PressureSafety",
    "SafeState",
    "SafetyConfig",
    "SafetyEvent",
    "SafetyMode",
    "SafetyState",
    "SafetySummary",
    "activate",
    "check_setpoint",
    "deactivate",
    "initial_state",
    "reset_estop",
    "set_estop",
    "step",
    "summarize",
]

FloatArray = NDArray[np.float64]


class SafeState(enum.Enum):
    """Target without a fresh valid command: vent (0 Pa), hold the last output, or base pressure."""

    VENT = "vent"
    HOLD = "hold"
    BASE = "base"


class OverLimitPolicy(enum.Enum):
    """What to do with a set-point above ``max_pressure_pa``: reject the cycle or clip it."""

    REJECT = "reject"
    CLIP = "clip"


class SafetyMode(enum.Enum):
    """Mode after the last step (see the module docstring for the priority order)."""

    INACTIVE = "inactive"
    ESTOP = "estop"
    TIMED_OUT = "timed_out"
    ACTIVE = "active"


class SafetyEvent(enum.Enum):
    """Interventions and transitions, each counted in :attr:`SafetyState.counts`."""

    REJECTED_SHAPE = "rejected_shape"
    REJECTED_NONFINITE = "rejected_nonfinite"
    REJECTED_NEGATIVE = "rejected_negative"
    REJECTED_OVER_LIMIT = "rejected_over_limit"
    CLIPPED_OVER_LIMIT = "clipped_over_limit"
    SLEW_LIMITED = "slew_limited"
    WATCHDOG_TIMEOUT = "watchdog_timeout"  #: ACTIVE -> TIMED_OUT
    COMMAND_RESTORED = "command_restored"  #: TIMED_OUT -> ACTIVE (also the first command)
    ESTOP_LATCHED = "estop_latched"
    ESTOP_RESET = "estop_reset"
    ESTOP_RESET_REFUSED = "estop_reset_refused"
    TIME_INVALID = "time_invalid"
    TIME_BACKWARDS = "time_backwards"


_EVENTS = tuple(SafetyEvent)


def _float_tuple(owner: str, name: str, values: ArrayLike) -> tuple[float, ...]:
    array = np.atleast_1d(np.asarray(values, dtype=float))
    if array.ndim != 1 or array.size == 0:
        raise ControlConfigError(
            f"{owner}.{name} must be a non-empty 1-D list, got shape {array.shape}"
        )
    return tuple(float(v) for v in array)


@dataclass(frozen=True)
class SafetyConfig:
    """Read-only limits of the pressure safety core.

    Attributes:
        max_pressure_pa: Per-actuator maximum gauge pressure, Pa (> 0). Its length is the
            number of actuators (seed: 0.31 MPa revolute, 0.20 MPa continuum, 0.41 MPa bellows).
        rise_rate_pa_per_s: Maximum pressure increase rate, Pa/s (> 0, may be ``inf``).
        fall_rate_pa_per_s: Maximum pressure decrease rate, Pa/s (> 0, may be ``inf``).
        command_timeout_s: Watchdog timeout, s (> 0).
        safe_state: Target when no fresh valid command is available.
        base_pressure_pa: Per-actuator (or one for all) pressure for ``SafeState.BASE``, Pa
            (>= 0; clipped to ``max_pressure_pa``).
        over_limit: Set-points above the limit are rejected (default) or clipped.
    """

    max_pressure_pa: tuple[float, ...]
    rise_rate_pa_per_s: float = 2.0e6
    fall_rate_pa_per_s: float = 2.0e6
    command_timeout_s: float = 0.5
    safe_state: SafeState = SafeState.VENT
    base_pressure_pa: tuple[float, ...] | float = 0.0
    over_limit: OverLimitPolicy = OverLimitPolicy.REJECT

    def __post_init__(self) -> None:
        limits = _float_tuple("SafetyConfig", "max_pressure_pa", self.max_pressure_pa)
        for i, limit in enumerate(limits):
            require_positive("SafetyConfig", f"max_pressure_pa[{i}]", limit)
        base = np.broadcast_to(np.asarray(self.base_pressure_pa, dtype=float), (len(limits),))
        for i, value in enumerate(base):
            require_non_negative("SafetyConfig", f"base_pressure_pa[{i}]", float(value))
        require_positive(
            "SafetyConfig", "rise_rate_pa_per_s", self.rise_rate_pa_per_s, allow_inf=True
        )
        require_positive(
            "SafetyConfig", "fall_rate_pa_per_s", self.fall_rate_pa_per_s, allow_inf=True
        )
        require_positive("SafetyConfig", "command_timeout_s", self.command_timeout_s)
        for name, kind in (("safe_state", SafeState), ("over_limit", OverLimitPolicy)):
            if not isinstance(getattr(self, name), kind):
                raise ControlConfigError(
                    f"SafetyConfig.{name} = {getattr(self, name)!r} is not a {kind.__name__}"
                )
        object.__setattr__(self, "max_pressure_pa", limits)
        object.__setattr__(
            self, "base_pressure_pa", tuple(float(v) for v in np.minimum(base, limits))
        )

    @property
    def n_actuators(self) -> int:
        """Number of actuators (length of every command)."""
        return len(self.max_pressure_pa)


@dataclass(frozen=True)
class SafetyState:
    """Immutable state of the safety core after a step (create with :func:`initial_state`).

    Attributes:
        output_pa: Last valve command, Pa.
        mode: Mode after the last step or transition.
        estop_input: Current e-stop input (True = engaged).
        estop_latched: Latched e-stop.
        active: Lifecycle active.
        last_time_s: Time of the last step (None before the first).
        command_pa: Last valid set-point (None = none since activation/reset/expiry).
        command_time_s: When it arrived.
        counts: Occurrences of each :class:`SafetyEvent`, in enum order.
    """

    output_pa: tuple[float, ...]
    mode: SafetyMode = SafetyMode.INACTIVE
    estop_input: bool = False
    estop_latched: bool = False
    active: bool = False
    last_time_s: float | None = None
    command_pa: tuple[float, ...] | None = None
    command_time_s: float | None = None
    counts: tuple[int, ...] = (0,) * len(_EVENTS)

    def count(self, event: SafetyEvent) -> int:
        """How often ``event`` happened."""
        return self.counts[_EVENTS.index(event)]


class SafetySummary(NamedTuple):
    """Diagnostics-ready view of a :class:`SafetyState` (one DiagnosticStatus)."""

    mode: SafetyMode
    estop_input: bool
    estop_latched: bool
    time_since_valid_command_s: float  #: inf when there is no valid command
    counts: dict[str, int]  #: event value -> count
    output_pa: tuple[float, ...]


def initial_state(config: SafetyConfig, active: bool = False) -> SafetyState:
    """Vented state; lifecycle active or not (a node starts inactive and calls :func:`activate`)."""
    state = SafetyState(output_pa=(0.0,) * config.n_actuators)
    return activate(state) if active else state


def _counted(state: SafetyState, events: Sequence[SafetyEvent], **changes: object) -> SafetyState:
    counts = list(state.counts)
    for event in events:
        counts[_EVENTS.index(event)] += 1
    return dataclasses.replace(state, counts=tuple(counts), **changes)  # type: ignore[arg-type]


def _idle_mode(state: SafetyState) -> SafetyMode:
    """Mode while no valid command is stored."""
    if not state.active:
        return SafetyMode.INACTIVE
    return SafetyMode.ESTOP if state.estop_latched else SafetyMode.TIMED_OUT


def activate(state: SafetyState) -> SafetyState:
    """Lifecycle activate: commands are accepted again; a fresh valid command is required."""
    state = dataclasses.replace(state, active=True, command_pa=None, command_time_s=None)
    return dataclasses.replace(state, mode=_idle_mode(state))


def deactivate(state: SafetyState) -> SafetyState:
    """Lifecycle deactivate: the output vents (at the fall rate) and commands are ignored."""
    return dataclasses.replace(
        state, active=False, mode=SafetyMode.INACTIVE, command_pa=None, command_time_s=None
    )


def set_estop(state: SafetyState, engaged: bool) -> SafetyState:
    """Set the e-stop input; engaging it latches the e-stop and drops the stored command."""
    if not engaged:
        return dataclasses.replace(state, estop_input=False)
    if state.estop_latched:
        return dataclasses.replace(state, estop_input=True)
    latched = dataclasses.replace(state, estop_input=True, estop_latched=True)
    return _counted(
        latched,
        [SafetyEvent.ESTOP_LATCHED],
        command_pa=None,
        command_time_s=None,
        mode=_idle_mode(latched),
    )


def reset_estop(state: SafetyState) -> tuple[SafetyState, bool]:
    """Clear a latched e-stop; refused (False) while the e-stop input is still engaged."""
    if not state.estop_latched:
        return state, True
    if state.estop_input:
        return _counted(state, [SafetyEvent.ESTOP_RESET_REFUSED]), False
    cleared = dataclasses.replace(state, estop_latched=False)
    return _counted(cleared, [SafetyEvent.ESTOP_RESET], mode=_idle_mode(cleared)), True


def check_setpoint(
    config: SafetyConfig, setpoint: ArrayLike
) -> tuple[FloatArray | None, SafetyEvent | None]:
    """Validate a set-point: ``(command, None)``, ``(clipped, CLIPPED_OVER_LIMIT)`` or ``(None, reason)``."""
    try:
        command = np.asarray(setpoint, dtype=float)
    except (TypeError, ValueError):
        return None, SafetyEvent.REJECTED_SHAPE
    if command.shape != (config.n_actuators,):
        return None, SafetyEvent.REJECTED_SHAPE
    if not np.isfinite(command).all():  # array methods: the np.all/np.any/np.clip wrappers cost more here
        return None, SafetyEvent.REJECTED_NONFINITE
    if (command < 0.0).any():
        return None, SafetyEvent.REJECTED_NEGATIVE
    limits = np.asarray(config.max_pressure_pa)
    if (command > limits).any():
        if config.over_limit is OverLimitPolicy.REJECT:
            return None, SafetyEvent.REJECTED_OVER_LIMIT
        return np.minimum(command, limits), SafetyEvent.CLIPPED_OVER_LIMIT
    return command, None


def _safe_target(config: SafetyConfig, state: SafetyState) -> FloatArray:
    if config.safe_state is SafeState.HOLD:
        return np.asarray(state.output_pa)
    if config.safe_state is SafeState.BASE:
        return np.asarray(config.base_pressure_pa)
    return np.zeros(config.n_actuators)


def _slew(config: SafetyConfig, previous: FloatArray, target: FloatArray, dt: float) -> FloatArray:
    up = config.rise_rate_pa_per_s * dt if dt > 0.0 else 0.0
    down = config.fall_rate_pa_per_s * dt if dt > 0.0 else 0.0
    moved = previous + (target - previous).clip(-down, up)
    return moved.clip(0.0, np.asarray(config.max_pressure_pa))


def _hold_cycle(
    state: SafetyState, event: SafetyEvent, **changes: object
) -> tuple[SafetyState, FloatArray, tuple[SafetyEvent, ...]]:
    new_state = _counted(state, [event], **changes)
    return new_state, np.asarray(new_state.output_pa), (event,)


def _accept(
    config: SafetyConfig, state: SafetyState, now_s: float, setpoint: ArrayLike | None
) -> tuple[SafetyState, bool, list[SafetyEvent]]:
    """Store a valid set-point; returns (state, rejected_this_cycle, events)."""
    if setpoint is None or not state.active or state.estop_latched:
        return state, False, []
    command, event = check_setpoint(config, setpoint)
    events = [] if event is None else [event]
    if command is None:
        return state, True, events
    stored = tuple(float(v) for v in command)
    return dataclasses.replace(state, command_pa=stored, command_time_s=now_s), False, events


def _mode(config: SafetyConfig, state: SafetyState, now_s: float) -> SafetyMode:
    if state.command_time_s is None or now_s - state.command_time_s > config.command_timeout_s:
        return _idle_mode(state)
    return SafetyMode.ACTIVE if state.active and not state.estop_latched else _idle_mode(state)


def _transition_events(before: SafetyMode, after: SafetyMode) -> list[SafetyEvent]:
    if before is SafetyMode.ACTIVE and after is SafetyMode.TIMED_OUT:
        return [SafetyEvent.WATCHDOG_TIMEOUT]
    if before is SafetyMode.TIMED_OUT and after is SafetyMode.ACTIVE:
        return [SafetyEvent.COMMAND_RESTORED]
    return []


def _target(
    config: SafetyConfig, state: SafetyState, mode: SafetyMode, rejected: bool
) -> FloatArray:
    if mode in (SafetyMode.INACTIVE, SafetyMode.ESTOP):
        return np.zeros(config.n_actuators)
    if mode is SafetyMode.TIMED_OUT or rejected or state.command_pa is None:
        return _safe_target(config, state)
    return np.asarray(state.command_pa)


def step(
    state: SafetyState, config: SafetyConfig, now_s: float, setpoint: ArrayLike | None
) -> tuple[SafetyState, FloatArray, tuple[SafetyEvent, ...]]:
    """One safety cycle (pure).

    Args:
        state: State after the previous step.
        config: Limits.
        now_s: Current time, s (node clock or sim time).
        setpoint: Pressure set-point received since the last step, shape (n,), Pa; or None.

    Returns:
        ``(new_state, output_pa, events)``: the valve command, shape (n,), Pa, and the events of
        this cycle (empty when nothing happened).
    """
    if not math.isfinite(now_s):
        return _hold_cycle(state, SafetyEvent.TIME_INVALID)
    if state.last_time_s is not None and now_s < state.last_time_s:
        expired = dataclasses.replace(state, command_pa=None, command_time_s=None)
        return _hold_cycle(
            expired, SafetyEvent.TIME_BACKWARDS, last_time_s=now_s, mode=_idle_mode(expired)
        )
    dt = 0.0 if state.last_time_s is None else now_s - state.last_time_s
    accepted, rejected, events = _accept(config, state, now_s, setpoint)
    mode = _mode(config, accepted, now_s)
    events += _transition_events(state.mode, mode)
    target = _target(config, accepted, mode, rejected)
    output = _slew(config, np.asarray(state.output_pa), target, dt)
    if not np.array_equal(output, target.clip(0.0, np.asarray(config.max_pressure_pa))):
        events.append(SafetyEvent.SLEW_LIMITED)
    new_state = _counted(
        accepted, events, output_pa=tuple(float(v) for v in output), mode=mode, last_time_s=now_s
    )
    return new_state, output, tuple(events)


def summarize(state: SafetyState, now_s: float) -> SafetySummary:
    """Diagnostics view: mode, e-stop, time since the last valid command, counters, output."""
    age = math.inf if state.command_time_s is None else now_s - state.command_time_s
    counts = {event.value: n for event, n in zip(_EVENTS, state.counts, strict=True)}
    return SafetySummary(
        state.mode, state.estop_input, state.estop_latched, age, counts, state.output_pa
    )


class PressureSafety:
    """Stateful wrapper of the safety functions (what the pneumatics node holds).

    Args:
        config: Limits (read-only afterwards).
        active: Start lifecycle-active (default: inactive, vented).
    """

    def __init__(self, config: SafetyConfig, active: bool = False) -> None:
        self._config = config
        self._state = initial_state(config, active)

    @property
    def config(self) -> SafetyConfig:
        """The read-only limits."""
        return self._config

    @property
    def state(self) -> SafetyState:
        """State after the last call."""
        return self._state

    def step(
        self, now_s: float, setpoint: ArrayLike | None
    ) -> tuple[FloatArray, tuple[SafetyEvent, ...]]:
        """Run one cycle (see :func:`step`); returns ``(output_pa, events)``."""
        self._state, output, events = step(self._state, self._config, now_s, setpoint)
        return output, events

    def set_estop(self, engaged: bool) -> None:
        """Set the e-stop input (engaging latches)."""
        self._state = set_estop(self._state, engaged)

    def reset_estop(self) -> bool:
        """Try to clear the latch; False while the e-stop input is engaged."""
        self._state, accepted = reset_estop(self._state)
        return accepted

    def activate(self) -> None:
        """Lifecycle activate."""
        self._state = activate(self._state)

    def deactivate(self) -> None:
        """Lifecycle deactivate (vent)."""
        self._state = deactivate(self._state)

    def summary(self, now_s: float) -> SafetySummary:
        """Diagnostics view at ``now_s``."""
        return summarize(self._state, now_s)
