"""Joint-estimator parameters -> :class:`~softinduct_ros.estimation.joint.JointEstimatorConfig`.

The one wiring of the ``joint_estimator`` node and the in-process closed loop
(:mod:`softinduct_ros.experiments.closed_loop`): both start from the flat parameter values of
:data:`ESTIMATOR_DEFAULTS` (the node's parameter names, seed defaults) overlaid with a params
file's ``joint_estimator`` section, and call :func:`config_from_parameters`. The Eq 5.5 force
polynomial parameters (``force_<term>``, ``extended_length_m``) are shared with the controller
(:mod:`softinduct_ros.control.configuration`), so one fitted calibration feeds both nodes.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from types import MappingProxyType
from typing import Any

from softinduct_ros.estimation.bellows import BELLOWS_TARGETS, BellowsCalibration
from softinduct_ros.estimation.continuum import SEED_EQ_5_11, SpineGeometry
from softinduct_ros.estimation.errors import EstimationConfigError
from softinduct_ros.estimation.faults import FaultConfig
from softinduct_ros.estimation.filters import KalmanTuning
from softinduct_ros.estimation.fits import CalibrationModel
from softinduct_ros.estimation.joint import JointEstimatorConfig, JointMode, RateMethod
from softinduct_ros.estimation.revolute import SEED_NEUTRAL_LENGTHS_M, RevoluteConfig
from softinduct_ros.models.mckibben import (
    ACTUATOR_1_CALIBRATION,
    ACTUATOR_1_FORCE_POLYNOMIAL,
    ACTUATOR_2_CALIBRATION,
    ACTUATOR_2_FORCE_POLYNOMIAL,
    PULLEY_RADIUS_M,
    ForcePolynomial,
)

__all__ = [
    "DEFAULT_INPUT_NAMES",
    "DEFAULT_JOINT_NAMES",
    "ESTIMATOR_DEFAULTS",
    "FORCE_TERMS",
    "MODEL_FIELDS",
    "config_from_parameters",
    "continuum_model",
    "estimator_parameters",
    "force_parameters",
    "force_polynomials",
    "revolute_config",
    "revolute_parameters",
]

#: Eq 5.5 terms, as the suffixes of the ``force_<term>`` parameters (one value per muscle).
FORCE_TERMS: tuple[str, ...] = ("p00_n", "p10_n_per_pa", "p01_n", "p11_n_per_pa", "p02_n")
#: Bellows calibration fields ``models.<target>.<field>``: (field, type, is a list).
MODEL_FIELDS: tuple[tuple[str, type, bool], ...] = (
    ("kind", str, False), ("coefficients", float, True), ("input_names", str, True), ("target_name", str, False),
    ("input_units", str, True), ("target_unit", str, False), ("input_min", float, True),
    ("input_max", float, True), ("input_offset", float, True), ("input_scale", float, True),
    ("r_squared", float, False), ("residual_rms", float, False), ("n_samples", int, False),
)
#: Inputs / joint names when the parameters leave them empty.
DEFAULT_INPUT_NAMES: Mapping[JointMode, tuple[str, ...]] = MappingProxyType(
    {JointMode.BELLOWS: ("L_1a", "L_2a", "L_3b", "L_4b")})
DEFAULT_JOINT_NAMES: Mapping[JointMode, tuple[str, ...]] = MappingProxyType({JointMode.BELLOWS: ("u", "v")})
_SEED_POLYNOMIALS = (ACTUATOR_1_FORCE_POLYNOMIAL, ACTUATOR_2_FORCE_POLYNOMIAL)
_EMPTY_MODEL_VALUE: Mapping[tuple[type, bool], Any] = MappingProxyType(
    {(str, False): "", (str, True): [], (float, True): [], (float, False): 0.0, (int, False): 0})


def force_parameters(polynomials: Sequence[ForcePolynomial]) -> dict[str, list[float]]:
    """Flat ``force_<term>`` and ``extended_length_m`` lists (one entry per muscle) of Eq 5.5 polynomials."""
    flat = {f"force_{term}": [float(getattr(p, term)) for p in polynomials] for term in FORCE_TERMS}
    return flat | {"extended_length_m": [float(p.extended_length_m) for p in polynomials]}


def force_polynomials(values: Mapping[str, Any]) -> tuple[ForcePolynomial, ForcePolynomial]:
    """The two muscles' Eq 5.5 polynomials from ``force_<term>`` and ``extended_length_m`` (inverse of above).

    Raises:
        EstimationConfigError: a list has fewer than two entries or a term is not finite.
    """
    names = [f"force_{term}" for term in FORCE_TERMS] + ["extended_length_m"]
    short = [name for name in names if len(values[name]) < 2]
    if short:
        raise EstimationConfigError(f"{short} need one value per muscle (2); got {[values[n] for n in short]}")
    try:
        return tuple(ForcePolynomial(*(float(values[name][i]) for name in names)) for i in range(2))  # type: ignore[return-value]
    except ValueError as err:
        raise EstimationConfigError(f"Eq 5.5 force polynomial parameters: {err}") from err


def _model_defaults() -> dict[str, Any]:
    return {f"models.{target}.{name}": _EMPTY_MODEL_VALUE[(kind, array)]
            for target in BELLOWS_TARGETS for name, kind, array in MODEL_FIELDS}


#: Every ``joint_estimator`` parameter with its default (seed values; units in the names and in
#: docs/nodes.md). The node declares exactly these.
ESTIMATOR_DEFAULTS: Mapping[str, Any] = MappingProxyType({
    "mode": JointMode.REVOLUTE.value, "joint_names": [], "input_names": [], "pressure_timeout_s": 0.5,
    "butterworth": False, "butterworth_order": 3, "butterworth_cutoff_hz": 10.0, "sample_rate_hz": 1000.0,
    "rate_method": RateMethod.MOVING_AVERAGE.value, "rate_window": 5,
    "kalman_measurement_std_rad": KalmanTuning().measurement_std_rad,
    "kalman_acceleration_psd": KalmanTuning().acceleration_psd,
    "fault_detection": True, "fault_threshold_rad": FaultConfig().threshold,
    "fault_persistence_s": FaultConfig().persistence_s, "fault_recovery_s": FaultConfig().recovery_s,
    "fault_min_pressure_pa": FaultConfig().min_pressure_pa,
    "neutral_length_m": list(SEED_NEUTRAL_LENGTHS_M),
    "compliance_m_per_n": [ACTUATOR_1_CALIBRATION.compliance_m_per_n, ACTUATOR_2_CALIBRATION.compliance_m_per_n],
    "pulley_radius_m": PULLEY_RADIUS_M, "compensate": True,
    **force_parameters(_SEED_POLYNOMIALS),
    "spine_length_m": SpineGeometry().spine_length_m, "actuator_diameters_m": list(SpineGeometry().diameters_m),
    "continuum_coefficients": list(SEED_EQ_5_11.coefficients),
    "continuum_min_inductance_h": list(SEED_EQ_5_11.input_min),
    "continuum_max_inductance_h": list(SEED_EQ_5_11.input_max),
    "cable_length_m": 0.197, "range_margin_fraction": 0.05,
    **_model_defaults(),
})


def estimator_parameters(overrides: Mapping[str, Any] = MappingProxyType({})) -> dict[str, Any]:
    """:data:`ESTIMATOR_DEFAULTS` with ``overrides`` (e.g. a params file's ``joint_estimator`` section).

    Raises:
        EstimationConfigError: an override is not a joint_estimator parameter (a typo would be ignored).
    """
    unknown = sorted(set(overrides) - set(ESTIMATOR_DEFAULTS))
    if unknown:
        raise EstimationConfigError(f"{unknown} are not joint_estimator parameters (see docs/nodes.md)")
    return dict(ESTIMATOR_DEFAULTS) | dict(overrides)


def revolute_config(values: Mapping[str, Any]) -> RevoluteConfig:
    """The revolute estimator's geometry, compliances (Eq 5.3) and Eq 5.5 polynomials."""
    calibrations = tuple(replace(cal, compliance_m_per_n=float(compliance)) for cal, compliance in
                         zip((ACTUATOR_1_CALIBRATION, ACTUATOR_2_CALIBRATION), values["compliance_m_per_n"]))
    neutral = tuple(float(v) for v in values["neutral_length_m"][:2])
    return RevoluteConfig(neutral, calibrations, force_polynomials(values),  # type: ignore[arg-type]
                          float(values["pulley_radius_m"]), bool(values["compensate"]))


def revolute_parameters(config: RevoluteConfig) -> dict[str, Any]:
    """Flat parameters of a revolute calibration (inverse of :func:`revolute_config`)."""
    return {"neutral_length_m": [float(v) for v in config.neutral_lengths_m],
            "compliance_m_per_n": [float(c.compliance_m_per_n) for c in config.calibrations],
            "pulley_radius_m": float(config.pulley_radius_m), **force_parameters(config.force_polynomials)}


def continuum_model(values: Mapping[str, Any]) -> CalibrationModel:
    """Eq 5.11 (Table 5.5 form) from ``continuum_coefficients`` and the calibrated inductance range."""
    names = values["input_names"] or ["muscle_1", "muscle_2"]
    return replace(SEED_EQ_5_11, coefficients=tuple(float(v) for v in values["continuum_coefficients"]),
                   input_names=tuple(names[:2]),
                   input_min=tuple(float(v) for v in values["continuum_min_inductance_h"]),
                   input_max=tuple(float(v) for v in values["continuum_max_inductance_h"]))


def _faults(values: Mapping[str, Any]) -> FaultConfig | None:
    if not values["fault_detection"]:
        return None
    return FaultConfig(values["fault_threshold_rad"], values["fault_persistence_s"], values["fault_recovery_s"],
                       min_pressure_pa=values["fault_min_pressure_pa"])


def config_from_parameters(values: Mapping[str, Any]) -> JointEstimatorConfig:
    """The estimator configuration from complete parameter values (:func:`estimator_parameters`).

    Raises:
        SoftinductError: an inconsistent configuration (the reason names the parameter).
    """
    mode = JointMode(values["mode"])
    bellows = BellowsCalibration.from_parameters(values) if mode is JointMode.BELLOWS else None
    inputs = values["input_names"] or DEFAULT_INPUT_NAMES.get(mode, ("muscle_1", "muscle_2"))
    return JointEstimatorConfig(
        mode=mode, input_names=tuple(inputs), revolute=revolute_config(values),
        spine=SpineGeometry(values["spine_length_m"], tuple(values["actuator_diameters_m"][:2])),
        continuum_model=continuum_model(values), bellows=bellows, butterworth=values["butterworth"],
        butterworth_order=values["butterworth_order"], butterworth_cutoff_hz=values["butterworth_cutoff_hz"],
        sample_rate_hz=values["sample_rate_hz"], rate_method=RateMethod(values["rate_method"]),
        rate_window=values["rate_window"],
        kalman=KalmanTuning(values["kalman_measurement_std_rad"], values["kalman_acceleration_psd"]),
        faults=_faults(values))

