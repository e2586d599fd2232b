"""The 2-D play operator: dead zone of radius w, drag at w beyond it, a lag of 2 w on reversal."""

from __future__ import annotations

import math

import pytest

from softinduct_ros.sim.hysteresis import vector_play


def test_inside_the_radius_the_output_stays_put() -> None:
    assert vector_play(0.1, -0.2, 0.1 + 0.006, -0.2 - 0.008, 0.01) == (0.1, -0.2)  # |x - y| = 0.01


def test_beyond_the_radius_the_output_is_dragged_to_the_radius() -> None:
    u, v = vector_play(0.0, 0.0, 0.3, 0.4, 0.1)
    assert (u, v) == pytest.approx((0.24, 0.32))  # on the line to the input, 0.1 short of it
    assert math.hypot(0.3 - u, 0.4 - v) == pytest.approx(0.1)


def test_a_reversal_in_one_dimension_lags_by_twice_the_radius() -> None:
    radius, seen, trail = 0.02, (0.0, 0.0), {}
    path = [0.001 * k for k in range(201)] + [0.001 * k for k in range(199, 99, -1)]  # up to 0.2, back to 0.1
    for k, x in enumerate(path):
        seen = vector_play(*seen, x, 0.0, radius)
        trail[k] = seen
    up, down = trail[150][0], trail[250][0]  # both at x = 0.15
    assert up == pytest.approx(0.15 - radius)
    assert down - up == pytest.approx(2 * radius)
    assert trail[239] == trail[200]  # still at 0.2 - w after 0.039 of travel back


def test_a_zero_radius_is_the_identity() -> None:
    assert vector_play(0.5, -0.5, 0.123, -0.456, 0.0) == (0.123, -0.456)
