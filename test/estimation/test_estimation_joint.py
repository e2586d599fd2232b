"""Joint estimation pipeline: modes, fault handling, rates, filtering."""

from __future__ import annotations

import math

import numpy as np
import pytest

from softinduct_ros.estimation.errors import EstimationConfigError
from softinduct_ros.estimation.joint import JointEstimator, JointEstimatorConfig, JointMode, RateMethod
from softinduct_ros.estimation.revolute import RevoluteConfig

NEUTRAL = RevoluteConfig().neutral_lengths_m
R = 0.0254


def _lengths(angle: float) -> np.ndarray:
    """Lengths of the joint at ``angle`` with rigid connections (Eq 5.1 inverted, no stretch)."""
    return np.array([NEUTRAL[0] - R * angle, NEUTRAL[1] + R * angle])


def _revolute(**kwargs: object) -> JointEstimator:
    config = JointEstimatorConfig(JointMode.REVOLUTE, ("muscle_1", "muscle_2"),
                                  revolute=RevoluteConfig(compensate=False), **kwargs)  # type: ignore[arg-type]
    return JointEstimator(config)


@pytest.mark.parametrize("method", list(RateMethod))
def test_revolute_ramp_gives_position_and_rate(method: RateMethod) -> None:
    estimator = _revolute(rate_method=method)
    for k in range(200):
        out = estimator.step(k * 0.004, _lengths(0.5 * k * 0.004), [2e5, 2e5])
    assert out.position[0] == pytest.approx(0.5 * 199 * 0.004, abs=1e-3)
    assert out.velocity[0] == pytest.approx(0.5, rel=0.05)
    assert out.valid[0]


def test_biased_sensor_is_flagged_and_estimation_continues_from_the_other() -> None:
    estimator = _revolute()
    for k in range(250):
        t = k * 0.004
        lengths = _lengths(0.2)
        if t >= 0.5:
            lengths[1] += 0.005  # a 5 mm bias on muscle 2 (11 deg)
        out = estimator.step(t, lengths, [2e5, 2e5])
    assert list(out.actuator_healthy) == [True, False]
    assert out.position[0] == pytest.approx(0.2, abs=1e-6)
    assert "flagged" in out.status_message


def test_invalid_inputs_give_invalid_output() -> None:
    out = _revolute().step(0.0, [math.nan, math.nan], [2e5, 2e5])
    assert not out.valid[0]
    assert out.status_message


def test_butterworth_input_filter_settles_on_a_constant() -> None:
    estimator = _revolute(butterworth=True)
    for k in range(50):
        out = estimator.step(k * 0.001, _lengths(0.1), [2e5, 2e5])
    assert out.position[0] == pytest.approx(0.1, abs=1e-9)


def test_bellows_mode_needs_a_calibration() -> None:
    with pytest.raises(EstimationConfigError, match="calibrate"):
        JointEstimatorConfig(JointMode.BELLOWS, ("L_1a", "L_2a", "L_3b", "L_4b"))


def _disagreeing_scans(estimator: JointEstimator, pressure_pa: float) -> object:
    """1 s of slack-cable scans: the two muscles' angles 1.1 rad apart (seen with vented muscles)."""
    lengths = _lengths(0.0) + np.array([-R * 1.1, -R * 1.1])  # both contracted: +1.1 and -1.1 rad
    for k in range(250):
        out = estimator.step(k * 0.004, lengths, [pressure_pa, pressure_pa])
    return out


def test_vented_muscles_are_not_flagged_and_pressurised_ones_are() -> None:
    vented = _disagreeing_scans(_revolute(), 0.01e6)
    assert list(vented.actuator_healthy) == [True, True] and vented.valid[0]
    pressurised = _disagreeing_scans(_revolute(), 0.2e6)
    assert not any(pressurised.actuator_healthy) and not pressurised.valid[0]
