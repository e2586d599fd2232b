"""PID controller: a pure ``pid_step`` and a thin stateful :class:`Pid` around it.

Matches and extends ros2_control's ``control_toolbox::Pid`` (DESIGN.md §7):

- ``output = clip(p + i + d + feedforward, output_min, output_max)`` with ``p = kp e``,
  ``i = i_prev + ki e dt`` (stored as the integral *term*, in output units, so a change of ``ki``
  is bumpless) and ``d = kd * rate``;
- the integral term is clamped to ``[integral_min, integral_max]`` (the seed limits
  ``|k_i ∫e| <= 50 N`` for the revolute joint, Ch V §5.2.4);
- anti-windup strategies, see :class:`AntiWindup`;
- derivative on error or on measurement (no derivative kick on set-point steps), an optional
  caller-supplied error rate (like ``compute_command(error, error_dot, dt)``), and a first-order
  low-pass filter ``tau * d' + d = d_raw`` (backward Euler) on the rate;
- ``dt == 0`` returns the last output with no state change, ``dt < 0`` raises
  :class:`~softinduct_ros.control.errors.ControlError`, a non-finite error, measurement,
  feed-forward, error rate or ``dt`` holds the last output with no state change and reports
  :attr:`PidStatus.NONFINITE_INPUT`;
- :meth:`Pid.set_gains` validates and raises on invalid gains, keeping the old ones
  (control_toolbox silently ignores them).

Before the first step (and after :meth:`Pid.reset`) there is no previous sample, so the
first internal derivative is zero.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from dataclasses import dataclass

from softinduct_ros.control.checks import (
    require_non_negative,
    require_ordered,
    require_positive,
)
from softinduct_ros.control.errors import ControlConfigError, ControlError
from softinduct_ros.control.loop import DtKind, classify_dt

__all__ = [
    "AntiWindup",
    "DerivativeSource",
    "Pid",
    "PidConfig",
    "PidState",
    "PidStatus",
    "cutoff_to_time_constant_s",
    "pid_step",
]


class AntiWindup(enum.Enum):
    """How the integral term is kept from winding up while the output saturates.

    - ``NONE``: integrate always (only the integral clamp applies).
    - ``CLAMP``: conditional clamping: skip this step's integration when the output, with the
      new integral, is beyond a limit *and* the integration pushes further beyond it. This is
      what control_toolbox calls ``CONDITIONAL_INTEGRATION`` (theirs tests the sign of the
      output, ours the side of the violated limit, which also holds for limits not around 0).
    - ``BACK_CALCULATION``: ``i += ki e dt + (u_sat - u) * min(dt / T_t, 1)``, with tracking
      time constant ``T_t`` (control_toolbox's default when not given:
      ``sqrt(kd / ki)`` if ``kd > 0`` else ``kp / ki``).
    - ``CONDITIONAL_INTEGRATION``: classical conditional integration: integrate only while the
      output (with the previous integral) is inside the limits, whatever the error's sign.
    """

    NONE = "none"
    CLAMP = "clamp"
    BACK_CALCULATION = "back_calculation"
    CONDITIONAL_INTEGRATION = "conditional_integration"


class DerivativeSource(enum.Enum):
    """Signal the derivative acts on: the error, or minus the measurement (no set-point kick)."""

    ERROR = "error"
    MEASUREMENT = "measurement"


class PidStatus(enum.Enum):
    """Outcome of one :func:`pid_step`."""

    OK = "ok"
    SATURATED = "saturated"  #: output clipped to a limit
    ZERO_DT = "zero_dt"  #: dt == 0: last output returned, no state change
    NONFINITE_INPUT = "nonfinite_input"  #: last output held, no state change


def cutoff_to_time_constant_s(cutoff_hz: float) -> float:
    """Derivative-filter time constant ``1 / (2 pi f_c)`` for a cutoff frequency in Hz."""
    require_positive("cutoff_to_time_constant_s", "cutoff_hz", cutoff_hz)
    return 1.0 / (2.0 * math.pi * cutoff_hz)


@dataclass(frozen=True)
class PidConfig:
    """Validated PID gains and limits (units: output per error unit, per error·s, per error/s).

    Attributes:
        kp: Proportional gain (>= 0).
        ki: Integral gain (>= 0), per second.
        kd: Derivative gain (>= 0), seconds.
        output_min: Lower output limit (may be ``-inf``).
        output_max: Upper output limit (> ``output_min``, may be ``inf``).
        integral_min: Lower limit of the integral term ``ki ∫e`` (output units).
        integral_max: Upper limit of the integral term (> ``integral_min``).
        antiwindup: Anti-windup strategy.
        tracking_time_constant_s: Back-calculation ``T_t`` (> 0); ``None`` = control_toolbox's
            default (see :class:`AntiWindup`).
        derivative_source: Derivative on error or on measurement.
        derivative_filter_time_constant_s: First-order filter on the rate (>= 0 s; 0 = none).
    """

    kp: float = 0.0
    ki: float = 0.0
    kd: float = 0.0
    output_min: float = -math.inf
    output_max: float = math.inf
    integral_min: float = -math.inf
    integral_max: float = math.inf
    antiwindup: AntiWindup = AntiWindup.NONE
    tracking_time_constant_s: float | None = None
    derivative_source: DerivativeSource = DerivativeSource.ERROR
    derivative_filter_time_constant_s: float = 0.0

    def __post_init__(self) -> None:
        for name in ("kp", "ki", "kd", "derivative_filter_time_constant_s"):
            require_non_negative("PidConfig", name, getattr(self, name))
        require_ordered("PidConfig", "output_min", self.output_min, "output_max", self.output_max)
        require_ordered(
            "PidConfig", "integral_min", self.integral_min, "integral_max", self.integral_max
        )
        if not isinstance(self.antiwindup, AntiWindup):
            raise ControlConfigError(
                f"PidConfig.antiwindup = {self.antiwindup!r} is not an AntiWindup"
            )
        if not isinstance(self.derivative_source, DerivativeSource):
            raise ControlConfigError(
                f"PidConfig.derivative_source = {self.derivative_source!r} is not a DerivativeSource"
            )
        if self.tracking_time_constant_s is not None:
            require_positive("PidConfig", "tracking_time_constant_s", self.tracking_time_constant_s)
        elif self.antiwindup is AntiWindup.BACK_CALCULATION and self.tracking_time_constant == 0.0:
            raise ControlConfigError(
                "PidConfig: BACK_CALCULATION with kp = kd = 0 has no default tracking time "
                "constant; set tracking_time_constant_s > 0"
            )

    @property
    def tracking_time_constant(self) -> float:
        """Resolved back-calculation time constant in s (``inf`` when ``ki == 0``)."""
        if self.tracking_time_constant_s is not None:
            return self.tracking_time_constant_s
        if self.ki == 0.0:
            return math.inf
        return math.sqrt(self.kd / self.ki) if self.kd > 0.0 else self.kp / self.ki

    def replace(self, **changes: object) -> PidConfig:
        """A validated copy with some fields changed (raises :class:`ControlConfigError`)."""
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]


@dataclass(frozen=True)
class PidState:
    """PID memory plus the last step's terms (what a PID state topic publishes).

    Attributes:
        p_term, i_term, d_term: Last proportional, integral and derivative terms (output units);
            ``i_term`` is also the integrator state.
        error: Last error.
        output: Last (saturated) output.
        saturated: True when the last output was clipped.
        rate: Last filtered derivative signal (error units per s).
        last_error, last_measurement: Previous samples for the finite difference (None = none).
    """

    p_term: float = 0.0
    i_term: float = 0.0
    d_term: float = 0.0
    error: float = 0.0
    output: float = 0.0
    saturated: bool = False
    rate: float = 0.0
    last_error: float | None = None
    last_measurement: float | None = None


def _raw_rate(
    state: PidState, config: PidConfig, error: float, measurement: float | None, dt: float
) -> float:
    if config.derivative_source is DerivativeSource.ERROR:
        return 0.0 if state.last_error is None else (error - state.last_error) / dt
    if measurement is None:
        raise ControlError(
            "pid_step: derivative_source is MEASUREMENT but measurement is None; pass the "
            "measurement or an error_rate"
        )
    if state.last_measurement is None:
        return 0.0
    return -(measurement - state.last_measurement) / dt


def _filtered_rate(state: PidState, config: PidConfig, raw: float, dt: float) -> float:
    tau = config.derivative_filter_time_constant_s
    if tau == 0.0 or (state.last_error is None and state.last_measurement is None):
        return raw
    return state.rate + dt / (tau + dt) * (raw - state.rate)


def _integral_term(config: PidConfig, i_old: float, error: float, dt: float, base: float) -> float:
    """New integral term; ``base`` is ``p + d + feedforward``."""
    lo, hi = config.output_min, config.output_max
    step = config.ki * error * dt
    candidate = i_old + step
    strategy = config.antiwindup
    if strategy is AntiWindup.CLAMP:
        total = base + candidate
        if (total > hi and step > 0.0) or (total < lo and step < 0.0):
            candidate = i_old
    elif strategy is AntiWindup.CONDITIONAL_INTEGRATION:
        if not lo <= base + i_old <= hi:
            candidate = i_old
    elif strategy is AntiWindup.BACK_CALCULATION and config.ki > 0.0:
        total = base + candidate
        gain = min(dt / config.tracking_time_constant, 1.0)
        candidate += (min(max(total, lo), hi) - total) * gain
    return min(max(candidate, config.integral_min), config.integral_max)


def pid_step(
    state: PidState,
    config: PidConfig,
    error: float,
    measurement: float | None,
    dt: float,
    feedforward: float = 0.0,
    error_rate: float | None = None,
) -> tuple[PidState, float, PidStatus]:
    """One PID update (pure).

    Args:
        state: State after the previous step.
        config: Gains and limits.
        error: Set-point minus measurement.
        measurement: Measured value; required for ``DerivativeSource.MEASUREMENT`` unless
            ``error_rate`` is given, otherwise only stored.
        dt: Time since the previous step, s (see module docstring for 0, < 0, non-finite).
        feedforward: Added to the output before saturation (output units).
        error_rate: Rate of the error per s; replaces the internal finite difference (for
            derivative on measurement pass ``-d(measurement)/dt``). Still filtered.

    Returns:
        ``(new_state, output, status)``.
    """
    optional = [v for v in (measurement, error_rate) if v is not None]
    if not all(math.isfinite(v) for v in (error, dt, feedforward, *optional)):
        return state, state.output, PidStatus.NONFINITE_INPUT
    if classify_dt(dt) is DtKind.ZERO:
        return state, state.output, PidStatus.ZERO_DT
    raw = error_rate if error_rate is not None else _raw_rate(state, config, error, measurement, dt)
    rate = _filtered_rate(state, config, raw, dt)
    p_term, d_term = config.kp * error, config.kd * rate
    i_term = _integral_term(config, state.i_term, error, dt, p_term + d_term + feedforward)
    unclipped = p_term + i_term + d_term + feedforward
    output = min(max(unclipped, config.output_min), config.output_max)
    saturated = output != unclipped
    new_state = PidState(p_term, i_term, d_term, error, output, saturated, rate, error, measurement)
    return new_state, output, PidStatus.SATURATED if saturated else PidStatus.OK


class Pid:
    """Stateful wrapper of :func:`pid_step` (the object a controller or node holds).

    Args:
        config: Initial gains and limits.
    """

    def __init__(self, config: PidConfig) -> None:
        self._config = self._checked(config)
        self._state = PidState()
        self._status = PidStatus.OK

    @staticmethod
    def _checked(config: PidConfig) -> PidConfig:
        if not isinstance(config, PidConfig):
            raise ControlConfigError(f"expected a PidConfig, got {type(config).__name__}")
        return dataclasses.replace(config)  # re-runs validation

    @property
    def config(self) -> PidConfig:
        """Current gains and limits."""
        return self._config

    @property
    def state(self) -> PidState:
        """Snapshot after the last update (for a PID state topic)."""
        return self._state

    @property
    def status(self) -> PidStatus:
        """Status of the last update."""
        return self._status

    def update(
        self,
        error: float,
        dt: float,
        measurement: float | None = None,
        feedforward: float = 0.0,
        error_rate: float | None = None,
    ) -> float:
        """Advance one step (see :func:`pid_step`) and return the output."""
        self._state, output, self._status = pid_step(
            self._state, self._config, error, measurement, dt, feedforward, error_rate
        )
        return output

    def reset(self, keep_integral: bool = False) -> None:
        """Clear the memory (optionally keeping the integral term, like control_toolbox)."""
        i_term = self._state.i_term if keep_integral else 0.0
        self._state = PidState(i_term=i_term)
        self._status = PidStatus.OK

    def set_gains(self, new_config: PidConfig) -> None:
        """Switch to ``new_config`` after validating it.

        Raises:
            ControlConfigError: ``new_config`` is invalid; the old gains stay in place.

        The integral term is kept (bumpless) but clamped into the new integral limits.
        """
        checked = self._checked(new_config)
        i_term = min(max(self._state.i_term, checked.integral_min), checked.integral_max)
        self._config = checked
        self._state = dataclasses.replace(self._state, i_term=i_term)
