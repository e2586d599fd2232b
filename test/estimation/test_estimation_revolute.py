"""Revolute estimator: compliance compensation (Eqs 5.1-5.5) with Table 5.1/5.2 values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from softinduct_ros.estimation.revolute import RevoluteConfig, estimate_revolute
from softinduct_ros.models.mckibben import (
    ACTUATOR_1_CALIBRATION,
    ACTUATOR_2_CALIBRATION,
    PULLEY_RADIUS_M,
    contraction_for_angle_m,
    pressure_for_force_pa,
)

CONFIG = RevoluteConfig()
ANGLE_RAD = 0.1
PRELOAD_N = 10.0


def _static_case(load_torque_nm: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lengths, pressures and forces of the joint held at ANGLE_RAD against a load torque."""
    net = load_torque_nm / PULLEY_RADIUS_M
    forces = np.array([PRELOAD_N + max(net, 0.0), PRELOAD_N + max(-net, 0.0)])
    cals = (ACTUATOR_1_CALIBRATION, ACTUATOR_2_CALIBRATION)
    x = np.array([float(contraction_for_angle_m(c, ANGLE_RAD, f)) for c, f in zip(cals, forces)])
    lengths = np.array([CONFIG.neutral_lengths_m[0] - x[0], CONFIG.neutral_lengths_m[1] + x[1]])
    solutions = [pressure_for_force_pa(poly, f, length, max_pressure_pa=0.6e6)
                 for poly, f, length in zip(CONFIG.force_polynomials, forces, lengths)]
    assert all(bool(s.reachable) for s in solutions)
    return lengths, np.array([float(s.pressure_pa) for s in solutions]), forces


@pytest.mark.parametrize("load_torque_nm", [0.65, -0.65])
def test_uncompensated_estimate_carries_the_connection_stretch_bias(load_torque_nm: float) -> None:
    lengths, pressures, forces = _static_case(load_torque_nm)
    raw = estimate_revolute(RevoluteConfig(compensate=False), lengths, pressures)
    expected_bias = np.array([forces[0] * 0.0547e-3, -forces[1] * 0.110e-3]) / 0.0254  # Table 5.1
    np.testing.assert_allclose(raw.actuator_angle_rad - ANGLE_RAD, expected_bias, rtol=1e-6)
    assert np.max(np.abs(np.degrees(expected_bias))) > 3.0


@pytest.mark.parametrize("load_torque_nm", [0.65, -0.65])
def test_compensated_estimate_removes_the_bias(load_torque_nm: float) -> None:
    lengths, pressures, forces = _static_case(load_torque_nm)
    estimate = estimate_revolute(CONFIG, lengths, pressures)
    np.testing.assert_allclose(estimate.force_n, forces, rtol=1e-6)
    np.testing.assert_allclose(estimate.actuator_angle_rad, ANGLE_RAD, atol=math.radians(0.01))
    assert estimate.angle_rad == pytest.approx(ANGLE_RAD, abs=math.radians(0.01))


def test_unhealthy_actuator_is_left_out_of_the_fused_angle() -> None:
    lengths, pressures, _ = _static_case(0.65)
    estimate = estimate_revolute(CONFIG, lengths + np.array([0.01, 0.0]), pressures, healthy=(False, True))
    assert estimate.angle_rad == pytest.approx(ANGLE_RAD, abs=math.radians(0.01))


def test_invalid_lengths_give_an_invalid_estimate() -> None:
    estimate = estimate_revolute(CONFIG, [math.nan, math.nan], [2e5, 2e5])
    assert not estimate.valid
    assert math.isnan(estimate.angle_rad)
