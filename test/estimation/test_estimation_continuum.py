"""Continuum tip angle from lengths (Eq 5.10) and inductances (Eq 5.11, Table 5.5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from softinduct_ros.estimation.continuum import SEED_EQ_5_11, SpineGeometry, angle_from_inductances, angle_from_lengths


def test_eq_5_10_both_actuators_agree_on_constant_curvature() -> None:
    geometry = SpineGeometry(0.25, (0.02, 0.03))
    alpha = 0.4
    lengths = [0.25 - alpha * 0.02 / 2, 0.25 + alpha * 0.03 / 2]
    estimate = angle_from_lengths(geometry, lengths)
    np.testing.assert_allclose(estimate.actuator_angle_rad, alpha)
    assert estimate.angle_rad == pytest.approx(alpha)


def test_eq_5_11_matches_table_5_5_in_degrees() -> None:
    estimate = angle_from_inductances(SEED_EQ_5_11, [5.0e-6, 4.0e-6])
    assert math.degrees(estimate.angle_rad) == pytest.approx(31.93 * 5.0 - 45.11 * 4.0 + 77.08)


def test_eq_5_11_outside_the_calibrated_range_is_invalid() -> None:
    estimate = angle_from_inductances(SEED_EQ_5_11, [9.0e-6, 4.0e-6])
    assert not estimate.valid and math.isnan(estimate.angle_rad)
