"""The machine description's host-speed reading (pure, no graph)."""

from __future__ import annotations

from softinduct_ros.bench.machine import host_speed


def test_host_speed_times_a_fixed_workload_and_a_wakeup() -> None:
    speed = host_speed(repeats=2, iterations=2_000, wakeups=5)
    assert set(speed) == {"python_us_per_1000", "wakeup_cpu_us"}
    assert speed["python_us_per_1000"] > 0.0  # a workload that ran
    assert 0.0 <= speed["wakeup_cpu_us"] < 1e6  # CPU time of a 1 ms sleep, not its wall time
