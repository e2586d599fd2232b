"""The bench's choice of the best deployment: lossless only at the requested scan rate, with the
simulated plant in real time."""

from __future__ import annotations

from typing import Any

from softinduct_ros.bench.suite import SUSTAINED_FRACTION, best_run, plant_kept_real_time, sustained


def _run(scan_rate_hz: float, lost: int, p99_ms: float, plant: float = 1.0) -> dict[str, Any]:
    return {"scan_rate_hz": scan_rate_hz, "e2e_lost_messages": lost, "e2e_latency_ms": {"p99": p99_ms},
            "topics": {"/inductance": {"nominal_rate_hz": 1000.0}}, "plant_real_time_fraction": plant}


def test_a_starved_run_that_lost_nothing_is_not_sustained() -> None:
    assert not sustained(_run(289.0, 0, 28.8))
    assert sustained(_run(1000.0 * SUSTAINED_FRACTION, 0, 28.8))


def test_a_lossless_run_at_the_requested_rate_comes_first() -> None:
    runs = {"lossy_fast": _run(990.0, 3, 1.0), "lossless": _run(990.0, 0, 9.0)}
    assert best_run(runs, list(runs)) == "lossless"


def test_without_a_lossless_sustained_run_the_lowest_p99_wins_even_over_a_starved_lossless_one() -> None:
    runs = {"starved": _run(289.0, 0, 28.8), "lossy": _run(800.0, 21, 20.0)}
    assert best_run(runs, list(runs)) == "lossy"


def test_a_lossless_chain_beside_a_starved_plant_is_not_lossless() -> None:
    # the chain under SCHED_FIFO kept 1 kHz while the plant it controlled ran at a third of real time
    runs = {"starved_plant": _run(999.0, 0, 3.6, plant=0.32), "slower": _run(990.0, 0, 9.0)}
    assert not plant_kept_real_time(runs["starved_plant"])
    assert best_run(runs, list(runs)) == "slower"
    assert not plant_kept_real_time({"scan_rate_hz": 999.0})  # unknown (probe run): not kept
