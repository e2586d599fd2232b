"""Redundant-sensor fault detection (seed §7.2)."""

from __future__ import annotations

import math

import numpy as np

from softinduct_ros.estimation.faults import FaultConfig, RedundancyMonitor, suspects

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
