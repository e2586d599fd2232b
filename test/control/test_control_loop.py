"""Tests of softinduct_ros.control.loop and control.checks."""

import math

import numpy as np
import pytest

from softinduct_ros.control.checks import require_ordered
from softinduct_ros.control.errors import ControlConfigError, ControlError
from softinduct_ros.control.loop import (
    ControllerStatus,
    DtKind,
    InvalidInputPolicy,
    classify_dt,
    fallback_command,
)
from softinduct_ros.errors import ConfigurationError, SoftinductError


@pytest.mark.parametrize(
    ("dt", "kind"), [(0.01, DtKind.STEP), (0.0, DtKind.ZERO), (math.nan, DtKind.NONFINITE)]
)
def test_classify_dt(dt, kind):
    assert classify_dt(dt) is kind


def test_negative_dt_raises_value_error_subclass():
    with pytest.raises(ValueError, match="negative"):
        classify_dt(-1e-3)
    assert issubclass(ControlError, SoftinductError)
    assert issubclass(ControlConfigError, ConfigurationError)


@pytest.mark.parametrize(
    ("policy", "expected", "status"),
    [
        (InvalidInputPolicy.HOLD, [1.0, 2.0], ControllerStatus.HOLD),
        (InvalidInputPolicy.NEUTRAL, [5.0, 5.0], ControllerStatus.NEUTRAL),
        (InvalidInputPolicy.VENT, [0.0, 0.0], ControllerStatus.VENT),
    ],
)
def test_fallback_command(policy, expected, status):
    pressure, got = fallback_command(policy, np.array([1.0, 2.0]), np.array([5.0, 5.0]))
    np.testing.assert_allclose(pressure, expected)
    assert got is status


def test_require_ordered_rejects_nan():
    with pytest.raises(ControlConfigError, match="must be a number"):
        require_ordered("X", "lo", math.nan, "hi", 1.0)


def test_a_hold_longer_than_its_limit_becomes_the_neutral_command():
    last, neutral = np.array([1.0, 2.0]), np.array([5.0, 5.0])
    within, status = fallback_command(InvalidInputPolicy.HOLD, last, neutral, held_s=1.0, hold_limit_s=1.0)
    np.testing.assert_allclose(within, last)
    assert status is ControllerStatus.HOLD
    beyond, status = fallback_command(InvalidInputPolicy.HOLD, last, neutral, held_s=1.001, hold_limit_s=1.0)
    np.testing.assert_allclose(beyond, neutral)
    assert status is ControllerStatus.NEUTRAL
    vent, status = fallback_command(InvalidInputPolicy.VENT, last, neutral, held_s=5.0, hold_limit_s=1.0)
    np.testing.assert_allclose(vent, [0.0, 0.0])
    assert status is ControllerStatus.VENT
