"""Lateral plate displacement from the two halves vs from the orientation alone (estimation.lateral, §6.4.2)."""

from __future__ import annotations

import numpy as np

from softinduct_ros.estimation.lateral import constant_curvature_offset_m, split_joint_offset_m
from softinduct_ros.models.bellows import SEED_JOINT


def _planar_plate_x(theta_b: float, theta_a: float, half_m: float) -> float:
    """Independent planar geometry: arc b, then arc a turned by theta_b (bending towards +x = v)."""
    def arc(theta: float) -> tuple[float, float]:
        return half_m * (1 - np.cos(theta)) / theta, half_m * np.sin(theta) / theta
    lateral_b, _ = arc(theta_b)
    lateral_a, axial_a = arc(theta_a)
    return lateral_b + lateral_a * np.cos(theta_b) + axial_a * np.sin(theta_b)


def test_a_level_displaced_plate_is_seen_by_the_split_joint_estimate_only() -> None:
    h = SEED_JOINT.cable_length_m
    offset = split_joint_offset_m(0.0, -0.14, 0.0, 0.14, h)
    assert offset[0] > 10e-3 and abs(offset[1]) < 1e-12
    np.testing.assert_allclose(offset[0], _planar_plate_x(0.14, -0.14, h / 2), rtol=1e-12)
    np.testing.assert_allclose(constant_curvature_offset_m(0.0, 0.0, h), [0.0, 0.0], atol=1e-15)


def test_both_estimates_agree_on_a_constant_curvature_bend() -> None:
    h = SEED_JOINT.cable_length_m
    np.testing.assert_allclose(split_joint_offset_m(0.0, 0.1, 0.0, 0.1, h), constant_curvature_offset_m(0.0, 0.2, h),
                               atol=1e-12)
