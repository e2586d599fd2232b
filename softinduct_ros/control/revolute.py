"""Controllers of the antagonistic McKibben revolute joint (Ch V §5.2).

Geometry and sign conventions (Eqs 5.1, 5.3): actuator 1 contracting (``x1 = l1,n - l1 > 0``)
turns the joint to positive angles, actuator 2 extends (``x2 = l2 - l2,n``) as it does. With
connection compliance ``c_i = 1 / k_i`` the actuator contractions are ``x1 = r α + F1 c1`` and
``x2 = r α - F2 c2``, so each actuator gives its own, compliance-compensated angle estimate
``α1 = (x1 - F̂1 c1) / r`` and ``α2 = (x2 + F̂2 c2) / r``, and its error (Eqs 5.6-5.7)
``e_i = (x_i,des - x_i) / r = α_des - α_i``. (Eq 5.6 prints ``+F̂2/k̂2`` for actuator 2; we
follow Eq 5.3, which is what keeps ``e_2 = α_des - α_2``.) With encoder feedback
``e1 = e2 = α_des - α_measured`` (Eq 5.9). A positive error raises the force, hence the pressure,
of actuator 1 and lowers that of actuator 2.

- :class:`RevolutePidController`: the seed's scheme (Eq 5.8): one PID per actuator,
  ``F1 = max(PID(e1) + F_pre, 0)``, ``F2 = max(-PID(e2) + F_pre, 0)``, ``|k_i ∫e| <= 50 N``.
  With Smart Braid feedback ``e1 != e2``, and the two integrators can drift apart in common
  mode: the preload winds up (the seed saw ~70 N).
- :class:`RevoluteJointController`: the seed's proposal (§5.4): one joint-level PID on
  ``e = (e1 + e2) / 2`` giving ``u``, applied as a differential force of ``2u`` on top of the
  co-contraction force ``F_c`` (``F1 = F_c + 2 max(u, 0)``, ``F2 = F_c + 2 max(-u, 0)``; the
  ``2u`` keeps Table 5.3's gains meaning the same torque as Eq 5.8 with ``e1 = e2``), and a
  preload loop ``F_c = max(F_pre + PID_pre(F_pre - F̂_pre), 0)`` on the measured preload
  ``F̂_pre = min(F̂1, F̂2)``, the tension of the less-loaded cable. A single integrator acts on
  the angle, and the preload is regulated explicitly, so it cannot wind up.

Both convert forces to pressures with an injected ``force_to_pressure_pa(actuator_index,
force_n, length_m) -> pressure_pa`` (the inverse of Eq 5.5) and clip to
``[0, max_pressure_pa]`` (0.31 MPa in the seed). ``e_dot`` is a five-point moving average
(§5.2.4). Invalid inputs (a False validity flag, a non-finite value, a missing encoder angle,
or a force-to-pressure failure) freeze the loops and apply the configured
:class:`~softinduct_ros.control.loop.InvalidInputPolicy`; the neutral command is the preload
force at the neutral lengths.
"""

from __future__ import annotations

import abc
import enum
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.control.checks import (
    require_int_at_least,
    require_non_negative,
    require_positive,
)
from softinduct_ros.control.derivatives import DerivativeMethod, WindowedDerivative
from softinduct_ros.control.errors import ControlConfigError, ControlError
from softinduct_ros.control.loop import (
    ControllerStatus,
    DtKind,
    HoldTimer,
    InvalidInputPolicy,
    classify_dt,
    fallback_command,
    require_hold_limit,
)
from softinduct_ros.control.pid import DerivativeSource, PidConfig, PidState, pid_step

__all__ = [
    "ENCODER_PID",
    "INTEGRAL_TERM_LIMIT_N",
    "PRELOAD_PID",
    "SMART_BRAID_PID",
    "FeedbackSource",
    "ForceToPressure",
    "RevoluteCommand",
    "RevoluteGeometry",
    "RevoluteJointConfig",
    "RevoluteJointController",
    "RevolutePidConfig",
    "RevolutePidController",
    "actuator_angles_rad",
    "compensated_errors_rad",
    "contractions_m",
    "measured_preload_n",
    "table_5_3_pid",
]

FloatArray = NDArray[np.float64]
#: ``force_to_pressure_pa(actuator_index, force_n, length_m) -> pressure_pa`` (inverse Eq 5.5).
ForceToPressure = Callable[[int, float, float], float]

#: Limit of the integral term ``|k_i ∫e|``, N (§5.2.4).
INTEGRAL_TERM_LIMIT_N = 50.0


class FeedbackSource(enum.Enum):
    """Where the joint error comes from: Smart Braid lengths (Eqs 5.6-5.7) or an encoder (Eq 5.9)."""

    SMART_BRAID = "smart_braid"
    ENCODER = "encoder"


#: Table 5.3, Smart Braid feedback: kp 18.15 N/rad, kd 4.16 N/(rad/s), ki 52.27 N/(rad s).
SMART_BRAID_PID = PidConfig(
    kp=18.15, ki=52.27, kd=4.16,
    integral_min=-INTEGRAL_TERM_LIMIT_N, integral_max=INTEGRAL_TERM_LIMIT_N,
)  # fmt: skip
#: Table 5.3, encoder feedback: kp 19.80 N/rad, kd 3.4 N/(rad/s), ki 74.05 N/(rad s).
ENCODER_PID = PidConfig(
    kp=19.80, ki=74.05, kd=3.4,
    integral_min=-INTEGRAL_TERM_LIMIT_N, integral_max=INTEGRAL_TERM_LIMIT_N,
)  # fmt: skip
#: Preload loop default (not in the seed): integral-only, 2 N/(N s), integral within ±20 N.
PRELOAD_PID = PidConfig(ki=2.0, integral_min=-20.0, integral_max=20.0)


def table_5_3_pid(feedback: FeedbackSource) -> PidConfig:
    """Table 5.3 gains for a feedback type, with the 50 N integral-term limit."""
    return SMART_BRAID_PID if feedback is FeedbackSource.SMART_BRAID else ENCODER_PID


@dataclass(frozen=True)
class RevoluteGeometry:
    """Joint geometry (Eqs 5.1, 5.3).

    Attributes:
        neutral_length_m: ``(l1,n, l2,n)``: actuator lengths at 0 rad with taut, unstretched
            cables, m (> 0; not given in the seed, must match the plant).
        pulley_radius_m: ``r`` = 25.4 mm (§5.2).
        connection_compliance_m_per_n: ``1/k̂`` per actuator, m/N (Table 5.1: 0.0547 and
            0.110 mm/N).
    """

    neutral_length_m: tuple[float, float]
    pulley_radius_m: float = 0.0254
    connection_compliance_m_per_n: tuple[float, float] = (0.0547e-3, 0.110e-3)

    def __post_init__(self) -> None:
        for name in ("neutral_length_m", "connection_compliance_m_per_n"):
            values = tuple(float(v) for v in getattr(self, name))
            if len(values) != 2:
                raise ControlConfigError(
                    f"RevoluteGeometry.{name} needs 2 values, got {len(values)}"
                )
            for i, value in enumerate(values):
                require_non_negative("RevoluteGeometry", f"{name}[{i}]", value)
            object.__setattr__(self, name, values)
        for i, value in enumerate(self.neutral_length_m):
            require_positive("RevoluteGeometry", f"neutral_length_m[{i}]", value)
        require_positive("RevoluteGeometry", "pulley_radius_m", self.pulley_radius_m)


def contractions_m(geometry: RevoluteGeometry, lengths_m: ArrayLike) -> FloatArray:
    """Actuator contractions ``(x1, x2)`` from lengths, m (Eq 5.1)."""
    length = np.asarray(lengths_m, dtype=float)
    neutral = np.asarray(geometry.neutral_length_m)
    return np.array([neutral[0] - length[0], length[1] - neutral[1]])


def actuator_angles_rad(
    geometry: RevoluteGeometry, lengths_m: ArrayLike, forces_n: ArrayLike
) -> FloatArray:
    """Compliance-compensated joint angle seen by each actuator, rad (Eq 5.3 inverted)."""
    stretch = np.asarray(forces_n, dtype=float) * np.asarray(geometry.connection_compliance_m_per_n)
    return (contractions_m(geometry, lengths_m) + np.array([-stretch[0], stretch[1]])) / (
        geometry.pulley_radius_m
    )


def compensated_errors_rad(
    geometry: RevoluteGeometry, reference_rad: float, lengths_m: ArrayLike, forces_n: ArrayLike
) -> FloatArray:
    """Per-actuator errors ``e_i = (x_i,des - x_i) / r = α_des - α_i``, rad (Eqs 5.6-5.7)."""
    return reference_rad - actuator_angles_rad(geometry, lengths_m, forces_n)


def measured_preload_n(forces_n: ArrayLike) -> float:
    """Preload = tension of the less-loaded cable, ``min(F̂1, F̂2)``, N."""
    return float(np.min(np.asarray(forces_n, dtype=float)))


@dataclass(frozen=True)
class _RevoluteCommon:
    """Fields shared by both revolute controller configs (see the subclasses)."""

    geometry: RevoluteGeometry
    preload_n: float = 10.0
    feedback: FeedbackSource = FeedbackSource.SMART_BRAID
    derivative_window: int = 5
    max_pressure_pa: float = 0.31e6
    invalid_input: InvalidInputPolicy = InvalidInputPolicy.HOLD
    hold_limit_s: float = math.inf

    def __post_init__(self) -> None:
        owner = type(self).__name__
        require_hold_limit(owner, self.hold_limit_s)
        if not isinstance(self.geometry, RevoluteGeometry):
            raise ControlConfigError(f"{owner}.geometry must be a RevoluteGeometry")
        require_non_negative(owner, "preload_n", self.preload_n)
        require_positive(owner, "max_pressure_pa", self.max_pressure_pa)
        require_int_at_least(owner, "derivative_window", self.derivative_window, 2)
        for name, kind in (("feedback", FeedbackSource), ("invalid_input", InvalidInputPolicy)):
            if not isinstance(getattr(self, name), kind):
                raise ControlConfigError(
                    f"{owner}.{name} = {getattr(self, name)!r} is not a {kind.__name__}"
                )
        for name, config in self._pid_configs():
            _check_force_pid(owner, name, config)

    def _pid_configs(self) -> tuple[tuple[str, PidConfig], ...]:
        return ()


def _check_force_pid(owner: str, name: str, config: PidConfig) -> None:
    if not isinstance(config, PidConfig):
        raise ControlConfigError(f"{owner}.{name} must be a PidConfig")
    if config.derivative_source is not DerivativeSource.ERROR:
        raise ControlConfigError(
            f"{owner}.{name}.derivative_source must be ERROR: the controller feeds the "
            "moving-average error rate (§5.2.4)"
        )
    if config.output_max <= 0.0:
        raise ControlConfigError(f"{owner}.{name}.output_max = {config.output_max} must be > 0 N")


@dataclass(frozen=True)
class RevolutePidConfig(_RevoluteCommon):
    """Config of :class:`RevolutePidController` (seed defaults).

    Attributes:
        geometry: Joint geometry.
        preload_n: ``F_pre``, N (the seed tested 5-20 N; 10 N in Fig 5.7).
        feedback: Error source.
        derivative_window: Samples in the ``e_dot`` moving average (5, §5.2.4).
        max_pressure_pa: Pressure clip, Pa (0.31 MPa, §5.2.4).
        invalid_input: Fallback on invalid inputs.
        pid: Per-actuator PID (Table 5.3; its lower output limit is raised to 0 N, the force
            floor of Eq 5.8, so anti-windup strategies see it).
    """

    pid: PidConfig = SMART_BRAID_PID

    def _pid_configs(self) -> tuple[tuple[str, PidConfig], ...]:
        return (("pid", self.pid),)


@dataclass(frozen=True)
class RevoluteJointConfig(_RevoluteCommon):
    """Config of :class:`RevoluteJointController` (common fields as :class:`RevolutePidConfig`).

    Attributes:
        joint_pid: Joint-angle PID, output ``u`` in N (differential force ``2u``); Table 5.3.
        preload_pid: Preload loop on ``F_pre - min(F̂)`` in N (not in the seed: integral-only,
            2 s⁻¹, ±20 N); its lower output limit is raised to 0 N.
    """

    joint_pid: PidConfig = SMART_BRAID_PID
    preload_pid: PidConfig = PRELOAD_PID

    def _pid_configs(self) -> tuple[tuple[str, PidConfig], ...]:
        return (("joint_pid", self.joint_pid), ("preload_pid", self.preload_pid))


class RevoluteCommand(NamedTuple):
    """One revolute controller output.

    Attributes:
        pressure_pa: Pressure set-points ``(P1, P2)``, Pa, within ``[0, max_pressure_pa]``.
        force_n: Desired forces ``(F1, F2)``, N (last computed ones while holding).
        error_rad: Errors ``(e1, e2)``, rad (the joint controller also uses their mean).
        preload_n: Measured preload ``min(F̂1, F̂2)`` of this cycle's input, N (NaN if invalid).
        status: What the controller did.
    """

    pressure_pa: FloatArray
    force_n: FloatArray
    error_rad: FloatArray
    preload_n: float
    status: ControllerStatus


def _pair(values: ArrayLike) -> list[float] | None:
    """Two Python floats from a length-2 sequence or array (None for any other shape)."""
    if isinstance(values, (list, tuple)) and len(values) == 2:
        return [float(values[0]), float(values[1])]
    array = np.asarray(values, dtype=float)
    return array.tolist() if array.shape == (2,) else None


def _force_floor(config: PidConfig) -> PidConfig:
    return config.replace(output_min=max(config.output_min, 0.0))


class _RevoluteController(abc.ABC):
    """Shared update path: dt rules, validity, errors, force-to-pressure, fallback.

    Subclasses implement :meth:`_control` on two PID states held in ``self._states``.
    """

    def __init__(self, config: _RevoluteCommon, force_to_pressure_pa: ForceToPressure) -> None:
        if not callable(force_to_pressure_pa):
            raise ControlConfigError(
                "force_to_pressure_pa must be callable (index, force_n, length_m)"
            )
        self._config = config
        self._to_pressure = force_to_pressure_pa
        self._derivative = WindowedDerivative(
            config.derivative_window, DerivativeMethod.MOVING_AVERAGE
        )
        self._time_s = 0.0
        self._neutral = config.geometry.neutral_length_m
        self._compliance = config.geometry.connection_compliance_m_per_n
        self._radius_m = config.geometry.pulley_radius_m
        self._states = (PidState(), PidState())
        self._held = HoldTimer()
        self._last = RevoluteCommand(
            np.zeros(2), np.zeros(2), np.zeros(2), math.nan, ControllerStatus.OK
        )

    @property
    def config(self) -> _RevoluteCommon:
        """The controller's config."""
        return self._config

    @property
    def pid_states(self) -> tuple[PidState, PidState]:
        """Snapshots of the two PIDs (see the subclass for which loop is which)."""
        return self._states

    def reset(self) -> None:
        """Clear both PIDs and the derivative window (the last command is kept for HOLD)."""
        self._states = (PidState(), PidState())
        self._derivative.reset()

    def _pressures(self, forces_n: Sequence[float], lengths_m: Sequence[float]) -> list[float] | None:
        try:
            values = [float(self._to_pressure(i, float(forces_n[i]), float(lengths_m[i]))) for i in range(2)]
        except (TypeError, ValueError):
            return None
        if not all(math.isfinite(v) for v in values):
            return None
        top = self._config.max_pressure_pa
        return [min(max(v, 0.0), top) for v in values]  # np.clip

    def _errors(
        self, reference_rad: float, lengths: list[float], forces: list[float], angle_rad: float | None
    ) -> list[float] | None:
        if self._config.feedback is FeedbackSource.ENCODER:
            if angle_rad is None or not math.isfinite(angle_rad):
                return None
            return [reference_rad - angle_rad] * 2
        # compensated_errors_rad on floats (Eqs 5.1, 5.3, 5.6-5.7), in its operation order
        (n1, n2), (c1, c2), r = self._neutral, self._compliance, self._radius_m
        return [reference_rad - ((n1 - lengths[0]) + -(forces[0] * c1)) / r,
                reference_rad - ((lengths[1] - n2) + forces[1] * c2) / r]

    def _fallback(self, dt_s: float) -> RevoluteCommand:
        neutral_pa = self._pressures([self._config.preload_n] * 2, self._neutral)
        pressure, status = fallback_command(
            self._config.invalid_input,
            self._last.pressure_pa,
            np.zeros(2) if neutral_pa is None else np.array(neutral_pa),
            self._held.invalid(dt_s),
            self._config.hold_limit_s,
        )
        self._derivative.reset()
        self._last = self._last._replace(pressure_pa=pressure, preload_n=math.nan, status=status)
        return self._last

    def update(
        self,
        reference_rad: float,
        lengths_m: ArrayLike,
        forces_n: ArrayLike,
        dt_s: float,
        valid: bool | Sequence[bool] = True,
        angle_rad: float | None = None,
    ) -> RevoluteCommand:
        """One control cycle.

        Args:
            reference_rad: Desired joint angle ``α_des``, rad.
            lengths_m: Estimated actuator lengths ``(l1, l2)``, m (Eq 5.2 via the calibration).
            forces_n: Estimated actuator forces ``(F̂1, F̂2)``, N (Eq 5.5 at the measured
                pressures and lengths).
            dt_s: Time since the previous update, s (0: repeat; < 0: ControlError).
            valid: Validity of the estimates (one flag, or one per actuator).
            angle_rad: Encoder angle, rad (required with ``FeedbackSource.ENCODER``).

        Returns:
            The command; ``status`` says whether it is new, repeated or a fallback.
        """
        kind = classify_dt(dt_s)
        lengths, forces = _pair(lengths_m), _pair(forces_n)
        if lengths is None or forces is None:
            raise ControlError(
                f"lengths_m {np.shape(lengths_m)} and forces_n {np.shape(forces_n)} must have shape (2,)"
            )
        if kind is DtKind.ZERO:
            return self._last._replace(status=ControllerStatus.ZERO_DT)
        finite = math.isfinite(reference_rad) and all(math.isfinite(v) for v in (*lengths, *forces))
        errors = self._errors(reference_rad, lengths, forces, angle_rad) if finite else None
        all_valid = valid if isinstance(valid, bool) else bool(np.all(valid))
        if kind is DtKind.NONFINITE or errors is None or not all_valid:
            return self._fallback(dt_s)
        self._time_s += dt_s
        desired, pending = self._control(errors, forces, dt_s)
        pressure = self._pressures(desired, lengths)
        if pressure is None:
            return self._fallback(dt_s)
        self._held.valid()
        self._states = pending
        self._last = RevoluteCommand(
            np.array(pressure), np.array(desired), np.array(errors), min(forces), ControllerStatus.OK
        )
        return self._last

    @abc.abstractmethod
    def _control(
        self, errors: list[float], forces: list[float], dt_s: float
    ) -> tuple[list[float], tuple[PidState, PidState]]:
        """Desired forces ``(F1, F2)`` in N and the PID states to commit if the cycle succeeds."""


class RevolutePidController(_RevoluteController):
    """The seed's independent per-actuator PIDs (Eq 5.8); see the module docstring.

    ``pid_states`` are the PIDs of actuators 1 and 2 (actuator 2's acts on ``-e2``).

    Args:
        config: Gains, preload and limits.
        force_to_pressure_pa: Inverse of Eq 5.5, ``(index, force_n, length_m) -> pressure_pa``.
    """

    def __init__(self, config: RevolutePidConfig, force_to_pressure_pa: ForceToPressure) -> None:
        super().__init__(config, force_to_pressure_pa)
        self._pid_config = _force_floor(config.pid)

    def _control(
        self, errors: list[float], forces: list[float], dt_s: float
    ) -> tuple[list[float], tuple[PidState, PidState]]:
        rates = self._derivative.update_values(self._time_s, errors)
        signs = (1.0, -1.0)
        steps = [
            pid_step(
                state, self._pid_config, sign * e, None, dt_s, self._config.preload_n, sign * rate
            )
            for state, sign, e, rate in zip(self._states, signs, errors, rates, strict=True)
        ]
        return [out for _, out, _ in steps], (steps[0][0], steps[1][0])


class RevoluteJointController(_RevoluteController):
    """Joint-level PID plus an explicit preload loop (the seed's proposal); see the module doc.

    ``pid_states`` are the joint PID and the preload PID.

    Args:
        config: Gains, preload and limits.
        force_to_pressure_pa: Inverse of Eq 5.5, ``(index, force_n, length_m) -> pressure_pa``.
    """

    def __init__(self, config: RevoluteJointConfig, force_to_pressure_pa: ForceToPressure) -> None:
        super().__init__(config, force_to_pressure_pa)
        self._joint_config = config.joint_pid
        self._preload_config = _force_floor(config.preload_pid)

    def _control(
        self, errors: list[float], forces: list[float], dt_s: float
    ) -> tuple[list[float], tuple[PidState, PidState]]:
        error = (errors[0] + errors[1]) / 2  # np.mean
        (rate,) = self._derivative.update_values(self._time_s, [error])
        joint, u, _ = pid_step(self._states[0], self._joint_config, error, None, dt_s, 0.0, rate)
        preload = self._config.preload_n
        preload_error = preload - min(forces)  # measured_preload_n
        loop, common, _ = pid_step(
            self._states[1], self._preload_config, preload_error, None, dt_s, preload
        )
        return [common + 2.0 * max(u, 0.0), common + 2.0 * max(-u, 0.0)], (joint, loop)
