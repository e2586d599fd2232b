"""Redundant-sensor fault detection (seed §7.2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from softinduct_ros.estimation.errors import EstimationConfigError
from softinduct_ros.estimation.faults import FaultConfig, RedundancyMonitor, suspects, taut

BIAS_RAD = math.radians(10.0)


def _run(n: int, biased: int, onset_s: float = 1.0, rate_hz: float = 250.0) -> tuple[float, list[bool]]:
    """Sinusoidal joint, all sensors agree (small noise) until one gets a bias; detection time."""
    rng = np.random.default_rng(5)
    monitor = RedundancyMonitor(n)
    detected = math.nan
    for k in range(int(3.0 * rate_hz)):
        t = k / rate_hz
        values = 0.3 * np.sin(2 * math.pi * 0.5 * t) + rng.normal(0, math.radians(0.3), n)
        if t >= onset_s:
            values[biased] += BIAS_RAD
        status = monitor.update(t, values)
        if math.isnan(detected) and not status.healthy[biased]:
            detected = t - onset_s
    return detected, list(status.healthy)


def test_two_sensor_bias_is_detected_within_half_a_second_and_attributed() -> None:
    delay, healthy = _run(2, biased=1)
    assert 0.0 <= delay <= 0.5
    assert healthy == [True, False]


def test_three_sensor_bias_is_attributed_by_the_median() -> None:
    delay, healthy = _run(3, biased=0)
    assert 0.0 <= delay <= 0.5
    assert healthy == [False, True, True]


def test_agreeing_sensors_are_never_flagged() -> None:
    monitor = RedundancyMonitor(2)
    for k in range(500):
        status = monitor.update(k * 0.004, [0.01 * k, 0.01 * k + math.radians(1.0)])
    assert all(status.healthy)


def test_flag_clears_after_agreement_for_recovery_time() -> None:
    monitor = RedundancyMonitor(2, FaultConfig(recovery_s=0.5))
    for k in range(100):
        monitor.update(k * 0.01, [0.0, 0.0 if k < 10 else BIAS_RAD])
    assert not monitor.update(1.0, [0.0, BIAS_RAD]).healthy[1]
    for k in range(60):
        status = monitor.update(1.01 + k * 0.01, [0.0, 0.0])
    assert all(status.healthy)


def test_two_sensors_moving_apart_alike_are_both_suspect() -> None:
    result = suspects([0.1, -0.1], [0.0, 0.0], FaultConfig(threshold=0.05))
    assert list(result) == [True, True]


def test_slack_scans_are_not_judged() -> None:
    monitor = RedundancyMonitor(2)
    for k in range(100):  # vented muscles: slack cables, angles +-1.1 rad apart for 1 s
        status = monitor.update(k * 0.01, [1.1, -1.1], judge=False)
    assert list(status.healthy) == [True, True] and not status.suspect.any()


def test_a_flag_survives_unjudged_scans() -> None:
    monitor = RedundancyMonitor(2)
    for k in range(50):
        monitor.update(k * 0.01, [0.0, 0.0])
    for k in range(50, 100):
        monitor.update(k * 0.01, [0.0, BIAS_RAD])
    for k in range(100, 300):  # agreement, but not judged: the flag is not cleared
        status = monitor.update(k * 0.01, [0.0, 0.0], judge=False)
    assert list(status.healthy) == [True, False]


def test_the_pressure_gate_closes_below_the_threshold_only() -> None:
    config = FaultConfig(min_pressure_pa=0.08e6)
    assert taut([0.1e6, 0.2e6], config)
    assert not taut([0.1e6, 0.05e6], config)
    assert taut([math.nan, math.nan], config)  # no pressure measured: nothing to gate on


def test_a_negative_gate_pressure_is_refused() -> None:
    with pytest.raises(EstimationConfigError, match="min_pressure_pa must be finite and >= 0 Pa"):
        FaultConfig(min_pressure_pa=-1.0)
