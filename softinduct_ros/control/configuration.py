"""Controller parameters -> core configs -> controllers: one wiring for the node and the in-process loop.

The ``controller`` node and the in-process closed loop
(:mod:`softinduct_ros.experiments.closed_loop`) both start from the flat parameter values of
:data:`CONTROLLER_DEFAULTS` (the node's parameter names; seed defaults) overlaid with a params
file's ``controller`` section (:func:`controller_parameters`), build the mode's controller with
:func:`build_controller` and run one cycle with :func:`control_step`. So gains, geometry, the
Eq 5.5 force polynomials and limits cannot differ between the two paths.

Revolute gains follow Table 5.3 by feedback type: ``revolute.kp/ki/kd`` with the Smart Braid
estimate, ``revolute.encoder_kp/ki/kd`` with the encoder (``feedback = ground_truth``, Eq 5.9);
``revolute_joint`` multiplies them by ``revolute.joint_gain_scale`` (0.7, tuned: the seed gives
no gains for its proposed joint-level controller, and its ``2u`` differential force doubles Eq
5.8's force gain where one muscle would go to 0 N; with 1.0 the simulated joint limit-cycles,
+/-10 deg at ~1.2 Hz near +25 deg). Forces become pressures through the inverse of Eq 5.5 with
the polynomials of ``force_<term>`` / ``extended_length_m`` (the joint_estimator's names, so a
fitted calibration feeds both nodes the same values).
"""

from __future__ import annotations

import enum
import math
import sys
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.control.bellows import BellowsConfig, BellowsRateController
from softinduct_ros.control.continuum import (
    ContinuumConfig,
    ContinuumFeedforwardController,
    ContinuumRateController,
)
from softinduct_ros.control.errors import ControlConfigError
from softinduct_ros.control.loop import InvalidInputPolicy
from softinduct_ros.control.pid import PidConfig
from softinduct_ros.control.revolute import (
    ENCODER_PID,
    PRELOAD_PID,
    SMART_BRAID_PID,
    FeedbackSource,
    ForceToPressure,
    RevoluteGeometry,
    RevoluteJointConfig,
    RevoluteJointController,
    RevolutePidConfig,
    RevolutePidController,
)
from softinduct_ros.errors import SoftinductError
from softinduct_ros.estimation.configuration import force_parameters, force_polynomials
from softinduct_ros.models.mckibben import (
    ACTUATOR_1_FORCE_POLYNOMIAL,
    ACTUATOR_2_FORCE_POLYNOMIAL,
    ForcePolynomial,
)

__all__ = [
    "CONTROLLER_DEFAULTS",
    "JOINT_GAIN_SCALE",
    "ControlInput",
    "ControllerMode",
    "build_controller",
    "control_step",
    "controller_configs",
    "controller_parameters",
    "force_to_pressure_pa",
    "forces_from_pressures_n",
]

FloatArray = NDArray[np.float64]


class ControllerMode(enum.Enum):
    """Which core controller runs (the node's ``mode``)."""

    REVOLUTE_PID = "revolute_pid"
    REVOLUTE_JOINT = "revolute_joint"
    CONTINUUM_RATE = "continuum_rate"
    CONTINUUM_FEEDFORWARD = "continuum_feedforward"
    BELLOWS_RATE = "bellows_rate"

    @property
    def family(self) -> str:
        """The joint it drives: ``revolute``, ``continuum`` or ``bellows``."""
        return self.value.split("_", 1)[0]

    @property
    def joint_count(self) -> int:
        """Joint components of its reference and feedback: 2 (bellows u, v), else 1."""
        return 2 if self is ControllerMode.BELLOWS_RATE else 1


#: ``revolute_joint`` gain factor on Table 5.3 (module docstring).
JOINT_GAIN_SCALE = 0.7

_CONTINUUM_FIELDS = ("rate_gain_per_s", "angle_per_pressure_rad_per_pa", "angle_offset_rad", "base_pressure_pa",
                     "max_pressure_pa")
_BELLOWS_FIELDS = ("pressure_per_angle_pa_per_rad", "kp_per_s", "kd", "derivative_window", "base_pressure_pa",
                   "max_pressure_pa")


def _prefixed(prefix: str, config: Any, names: Sequence[str]) -> dict[str, Any]:
    return {f"{prefix}.{name}": getattr(config, name) for name in names}


#: Every parameter the controller core reads, with its default (seed values: Tables 5.1-5.4, §6.4.3).
CONTROLLER_DEFAULTS: Mapping[str, Any] = MappingProxyType({
    "mode": ControllerMode.REVOLUTE_JOINT.value, "feedback": "estimate",
    "invalid_input": InvalidInputPolicy.HOLD.value, "invalid_hold_limit_s": 1.0,
    "revolute.kp": SMART_BRAID_PID.kp, "revolute.ki": SMART_BRAID_PID.ki, "revolute.kd": SMART_BRAID_PID.kd,
    "revolute.encoder_kp": ENCODER_PID.kp, "revolute.encoder_ki": ENCODER_PID.ki,
    "revolute.encoder_kd": ENCODER_PID.kd, "revolute.joint_gain_scale": JOINT_GAIN_SCALE,
    "revolute.integral_limit_n": SMART_BRAID_PID.integral_max, "revolute.max_force_n": 500.0,
    "revolute.preload_n": 10.0, "revolute.preload_ki": PRELOAD_PID.ki,
    "revolute.preload_integral_limit_n": PRELOAD_PID.integral_max,
    "revolute.neutral_length_m": [0.23618, 0.24164], "revolute.pulley_radius_m": 0.0254,
    "revolute.compliance_m_per_n": [0.0547e-3, 0.110e-3], "revolute.derivative_window": 5,
    "revolute.max_pressure_pa": 0.31e6,
    **force_parameters((ACTUATOR_1_FORCE_POLYNOMIAL, ACTUATOR_2_FORCE_POLYNOMIAL)),
    **_prefixed("continuum", ContinuumConfig(), _CONTINUUM_FIELDS),
    **_prefixed("bellows", BellowsConfig(), _BELLOWS_FIELDS),
})


def controller_parameters(overrides: Mapping[str, Any] = MappingProxyType({})) -> dict[str, Any]:
    """:data:`CONTROLLER_DEFAULTS` with ``overrides`` (e.g. a params file's ``controller`` values).

    Raises:
        ControlConfigError: an override is not a parameter of the controller core (typo).
    """
    unknown = sorted(set(overrides) - set(CONTROLLER_DEFAULTS))
    if unknown:
        raise ControlConfigError(f"{unknown} are not controller core parameters (see docs/nodes.md)")
    return dict(CONTROLLER_DEFAULTS) | dict(overrides)


def _feedback_source(values: Mapping[str, Any]) -> FeedbackSource:
    return FeedbackSource.ENCODER if values["feedback"] == "ground_truth" else FeedbackSource.SMART_BRAID


def _revolute_pid(values: Mapping[str, Any], mode: ControllerMode) -> PidConfig:
    """Table 5.3 gains of the feedback type (module docstring), within the integral-term limit."""
    prefix = "revolute.encoder_k" if _feedback_source(values) is FeedbackSource.ENCODER else "revolute.k"
    scale = values["revolute.joint_gain_scale"] if mode is ControllerMode.REVOLUTE_JOINT else 1.0
    if not (math.isfinite(scale) and scale > 0.0):
        raise ControlConfigError(f"revolute.joint_gain_scale = {scale} must be finite and > 0 (tuned: 0.7)")
    limit = values["revolute.integral_limit_n"]
    kp, ki, kd = (scale * values[f"{prefix}{term}"] for term in "pid")
    return PidConfig(kp=kp, ki=ki, kd=kd, integral_min=-limit, integral_max=limit,
                     output_max=values["revolute.max_force_n"])


def _revolute_common(values: Mapping[str, Any]) -> dict[str, Any]:
    geometry = RevoluteGeometry(tuple(values["revolute.neutral_length_m"]), values["revolute.pulley_radius_m"],
                                tuple(values["revolute.compliance_m_per_n"]))
    return {"geometry": geometry, "preload_n": values["revolute.preload_n"], "feedback": _feedback_source(values),
            "derivative_window": values["revolute.derivative_window"],
            "max_pressure_pa": values["revolute.max_pressure_pa"],
            "invalid_input": InvalidInputPolicy(values["invalid_input"]),
            "hold_limit_s": values["invalid_hold_limit_s"]}


def controller_configs(values: Mapping[str, Any]) -> dict[ControllerMode, Any]:
    """Every mode's core config from complete parameter values (raises ControlConfigError)."""
    common = _revolute_common(values)
    preload_limit = values["revolute.preload_integral_limit_n"]
    preload = PidConfig(ki=values["revolute.preload_ki"], integral_min=-preload_limit, integral_max=preload_limit)
    policy = InvalidInputPolicy(values["invalid_input"])
    hold = values["invalid_hold_limit_s"]
    continuum = ContinuumConfig(*(values[f"continuum.{name}"] for name in _CONTINUUM_FIELDS), invalid_input=policy,
                                hold_limit_s=hold)
    bellows = BellowsConfig(*(values[f"bellows.{name}"] for name in _BELLOWS_FIELDS), invalid_input=policy,
                            hold_limit_s=hold)
    return {
        ControllerMode.REVOLUTE_PID: RevolutePidConfig(pid=_revolute_pid(values, ControllerMode.REVOLUTE_PID),
                                                       **common),
        ControllerMode.REVOLUTE_JOINT: RevoluteJointConfig(
            joint_pid=_revolute_pid(values, ControllerMode.REVOLUTE_JOINT), preload_pid=preload, **common),
        ControllerMode.CONTINUUM_RATE: continuum,
        ControllerMode.CONTINUUM_FEEDFORWARD: continuum,
        ControllerMode.BELLOWS_RATE: bellows,
    }


def force_to_pressure_pa(polynomials: Sequence[ForcePolynomial], max_pressure_pa: float) -> ForceToPressure:
    """``(index, force_n, length_m) -> pressure_pa``: the inverse of Eq 5.5 with ``polynomials``.

    Unreachable forces saturate at 0 or ``max_pressure_pa``; NaN where no pressure gives a
    force at that length (``dF/dP <= 0``), which the core treats as an invalid cycle. Computed
    on Python floats in the operations of
    :func:`~softinduct_ros.models.mckibben.pressure_for_force_pa` (bitwise equal, without its
    per-call numpy cost).
    """
    terms = [(p.extended_length_m, p.p00_n, p.p01_n, p.p02_n, p.p10_n_per_pa, p.p11_n_per_pa) for p in polynomials]

    def invert(index: int, force_n: float, length_m: float) -> float:
        extended, p00, p01, p02, p10, p11 = terms[index]
        epsilon = (extended - length_m) / extended
        slope = p10 + p11 * epsilon
        if not slope > 0.0:
            return math.nan
        pressure = (force_n - (p00 + (p01 + p02 * epsilon) * epsilon)) / slope
        return min(max(pressure, 0.0), max_pressure_pa)  # np.clip (NaN stays NaN)
    return invert


def forces_from_pressures_n(polynomials: Sequence[ForcePolynomial], pressures_pa: ArrayLike,
                            lengths_m: ArrayLike) -> FloatArray:
    """Eq 5.5 forces (N) of both muscles at measured pressures (Pa) and lengths (m), shape (2,)."""
    pressures = np.asarray(pressures_pa, dtype=float).tolist()
    lengths = np.asarray(lengths_m, dtype=float).tolist()
    forces = []
    for i in range(2):  # polynomial_force_n on floats
        poly, length = polynomials[i], lengths[i]
        epsilon = (poly.extended_length_m - length) / poly.extended_length_m
        forces.append((poly.p00_n + (poly.p01_n + poly.p02_n * epsilon) * epsilon)
                      + (poly.p10_n_per_pa + poly.p11_n_per_pa * epsilon) * pressures[i])
    return np.array(forces)


def build_controller(mode: ControllerMode, values: Mapping[str, Any]) -> Any:
    """The core controller of ``mode`` from complete parameter values (:func:`controller_parameters`).

    Raises:
        ControlConfigError: a value is invalid (the reason names it and its limit).
    """
    config = controller_configs(values)[mode]
    if mode in (ControllerMode.REVOLUTE_PID, ControllerMode.REVOLUTE_JOINT):
        try:
            polynomials = force_polynomials(values)
        except SoftinductError as err:
            raise ControlConfigError(str(err)) from err
        to_pressure = force_to_pressure_pa(polynomials, config.max_pressure_pa)
        kind = RevolutePidController if mode is ControllerMode.REVOLUTE_PID else RevoluteJointController
        return kind(config, to_pressure)
    if mode is ControllerMode.CONTINUUM_RATE:
        return ContinuumRateController(config)
    if mode is ControllerMode.CONTINUUM_FEEDFORWARD:
        return ContinuumFeedforwardController(config)
    return BellowsRateController(config)


class ControlInput(NamedTuple):
    """What a controller sees in one cycle.

    Attributes:
        position: joint position(s) (rad), ``(J,)``: the estimate or the instrument.
        valid: the estimate is valid (always True for an instrument).
        lengths_m: revolute: actuator lengths of the latest scan (m), ``(2,)``.
        forces_n: revolute: Eq 5.5 forces of the estimate (N), ``(2,)``.
    """

    position: FloatArray
    valid: bool
    lengths_m: FloatArray | None = None
    forces_n: FloatArray | None = None


def control_step(mode: ControllerMode, controller: Any, reference: ArrayLike, feedback: ControlInput,
                 dt_s: float) -> Any:
    """One cycle of ``controller`` (built by :func:`build_controller` for ``mode``).

    Args:
        mode: the controller's mode.
        controller: the core controller.
        reference: desired joint position(s) (rad), ``(J,)``.
        feedback: this cycle's feedback (revolute: with lengths and forces; missing ones make
            the cycle invalid, so the controller applies its ``invalid_input`` policy).
        dt_s: time since the previous cycle (s).

    Returns:
        The core's command (``.pressure_pa``, ``.status``).
    """
    ref = reference.tolist() if isinstance(reference, np.ndarray) else np.asarray(reference, dtype=float).tolist()
    if mode is ControllerMode.CONTINUUM_FEEDFORWARD:
        return controller.update(float(ref[0]), dt_s)
    if mode is ControllerMode.CONTINUUM_RATE:
        return controller.update(float(ref[0]), float(feedback.position[0]), dt_s, feedback.valid)
    if mode is ControllerMode.BELLOWS_RATE:
        return controller.update(ref, feedback.position, dt_s, feedback.valid)
    lengths = _revolute_input(feedback.lengths_m)
    forces = _revolute_input(feedback.forces_n)
    valid = feedback.valid and all(math.isfinite(v) for v in (*lengths, *forces))
    return controller.update(float(ref[0]), [_nan_to_num(v) for v in lengths], [_nan_to_num(v) for v in forces],
                             dt_s, valid, float(feedback.position[0]))


def _revolute_input(values: FloatArray | None) -> list[float]:
    """Lengths or forces of a revolute cycle as floats; NaN when missing."""
    if values is None:
        return [math.nan, math.nan]
    return values.tolist() if isinstance(values, np.ndarray) else [float(v) for v in values]


def _nan_to_num(value: float) -> float:
    """``np.nan_to_num`` of one float: NaN -> 0, +-inf -> the largest finite float of that sign."""
    if math.isnan(value):
        return 0.0
    if math.isinf(value):
        return math.copysign(sys.float_info.max, value)
    return value
