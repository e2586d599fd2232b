"""Joint-estimator parameters -> JointEstimatorConfig (the wiring shared by the node and the in-process loop)."""

from __future__ import annotations

import pytest

from softinduct_ros.estimation.configuration import (
    ESTIMATOR_DEFAULTS,
    config_from_parameters,
    estimator_parameters,
    force_parameters,
    force_polynomials,
    revolute_config,
    revolute_parameters,
)
from softinduct_ros.estimation.errors import EstimationConfigError
from softinduct_ros.estimation.joint import JointMode
from softinduct_ros.estimation.revolute import RevoluteConfig
from softinduct_ros.models.mckibben import ACTUATOR_1_FORCE_POLYNOMIAL, ForcePolynomial

FITTED = ForcePolynomial(-30.77, 5.693e-4, 23.78, -2.348e-3, 532.4, 0.29)


def test_the_defaults_are_the_seeds_revolute_estimator() -> None:
    config = config_from_parameters(estimator_parameters())
    assert config.mode is JointMode.REVOLUTE and config.input_names == ("muscle_1", "muscle_2")
    assert revolute_parameters(config.revolute) == revolute_parameters(RevoluteConfig())  # Tables 5.1, 5.2
    assert config.faults is not None and config.faults.min_pressure_pa == ESTIMATOR_DEFAULTS["fault_min_pressure_pa"]


def test_force_parameters_round_trip() -> None:
    flat = force_parameters((ACTUATOR_1_FORCE_POLYNOMIAL, FITTED))
    assert flat["force_p01_n"] == [ACTUATOR_1_FORCE_POLYNOMIAL.p01_n, FITTED.p01_n]
    assert force_parameters(force_polynomials(flat)) == flat


def test_revolute_parameters_round_trip() -> None:
    config = RevoluteConfig(neutral_lengths_m=(0.26, 0.261), force_polynomials=(FITTED, FITTED))
    flat = revolute_parameters(config)
    assert flat["neutral_length_m"] == [0.26, 0.261]
    assert revolute_parameters(revolute_config(estimator_parameters(flat))) == flat


def test_an_unknown_parameter_is_refused_by_name() -> None:
    with pytest.raises(EstimationConfigError, match=r"\['fault_treshold_rad'\] are not joint_estimator parameters"):
        estimator_parameters({"fault_treshold_rad": 0.1})


def test_a_single_force_term_is_refused_with_its_name() -> None:
    with pytest.raises(EstimationConfigError, match=r"\['force_p02_n'\] need one value per muscle"):
        force_polynomials(estimator_parameters({"force_p02_n": [1.0]}))


@pytest.mark.parametrize(("enabled", "expected"), [(True, 0.1e6), (False, None)])
def test_fault_detection_and_its_pressure_gate_come_from_the_parameters(enabled: bool, expected: float | None) -> None:
    config = config_from_parameters(estimator_parameters({"fault_detection": enabled,
                                                          "fault_min_pressure_pa": 0.1e6}))
    assert (config.faults.min_pressure_pa if config.faults else None) == expected
