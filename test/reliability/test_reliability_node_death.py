"""kill -9 each node of the sensing/control chain in turn during a closed-loop run (real processes).

The controller runs with ``on_stale: silence`` so that upstream deaths reach the pneumatics
watchdog; venting is one cycle with the fast slew of the overrides. The figure is measured at
the source: the pneumatics node reports on ``/diagnostics`` (``setpoint_to_safe_state_s``, on its
monotonic clock) the time from the arrival of the last accepted set-point to the write of the
vented command. The default-suite test asserts the behaviour with a loose bound on that figure
(robust on a loaded machine); the ``timing`` test asserts the issue's bound, watchdog + 20 ms.
The monitor's own view (last set-point it saw to first vented command it saw) adds its receive
lag and is only reported.

The graph runs on Fast DDS over UDP on loopback (config/fastdds_udp_loopback.xml), as
the README advises where nodes may be killed: with the shared-memory transport a node
killed while it writes into another process's port can leave the port locked, and every later
write into it then blocks for 1 s with the GIL held (tools/dds_kill_probe.py). Seen once in CI
with the controller as the victim: the pneumatics vented 1006 ms after the last set-point and
the monitor heard nothing from it for the next 15 s.
"""

from __future__ import annotations

import itertools
import os
import signal

import pytest
from reliability_figures import record_figure
from reliability_graph import OVERRIDES, Graph, Monitor, now_s, safe_after
from ros_testing import ProcessGroup, udp_loopback_environment

pytestmark = pytest.mark.ros

LIMIT_PA = 0.31e6
TIMEOUT_S = 0.5  # config/pneumatics.yaml command_timeout_s
LOOSE_S = 0.25  # default suite: the figure may exceed the watchdog by this much on a loaded machine
# Sensing at the seed's 250 Hz control rate: seven processes at 1 kHz saturate a 2-core CI machine, the
# chain's latency then exceeds the nodes' 0.5 s max_stamp_age_s and a restarted loop stays vented (seen
# once in a fresh-clone run: the estimator rejected 1.02 s old lengths after the calibration restart).
DEATH_OVERRIDES = {**OVERRIDES, "ldc1614_reader": ("sample_rate_hz:=250.0",),
                   "joint_estimator": (*OVERRIDES["joint_estimator"], "sample_rate_hz:=250.0")}
TIGHT_S = 0.02  # timing test: the bound
VICTIMS = ("ldc1614_reader", "calibration", "joint_estimator", "controller")
SAFETY = "pneumatics: safety"


@pytest.fixture
def ros_env() -> dict[str, str]:
    """Every process of these tests on UDP over loopback, without shared memory (module docstring)."""
    return udp_loopback_environment()


def _pressurised(monitor: Monitor, since_s: float) -> bool:
    commands = monitor.records("/valve_command", since_s)
    return len(monitor.records("/pressure_setpoint", since_s)) > 20 and any(max(r["p"]) > 0 for r in commands[-5:])


def _trip(record: dict) -> int:
    return int(record["values"].get("setpoint_to_safe_state_trip", "0"))


def _source_figure(monitor: Monitor, since_s: float, after_trip: int) -> dict | None:
    """The first safety status since ``since_s`` carrying a figure of a trip after ``after_trip``."""
    fresh = [r for r in monitor.diagnostics(SAFETY, since_s) if _trip(r) > after_trip]
    return fresh[0] if fresh else None


def _kill_and_measure(graph: Graph, monitor: Monitor, victim: str) -> dict:
    trips_before = max((_trip(r) for r in monitor.diagnostics(SAFETY)), default=0)
    proc = graph.procs[victim]
    killed_s = now_s()
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=5)
    # The set-points stop (at once, or after the controller's stale_after_s); then the watchdog.
    assert monitor.wait(lambda: _source_figure(monitor, killed_s, trips_before) is not None, 15.0), \
        graph.stall_report(monitor)
    status = _source_figure(monitor, killed_s, trips_before)
    last_s = max((r["t"] for r in monitor.records("/pressure_setpoint", killed_s - 1.0)), default=killed_s)
    safe_s = safe_after(monitor, last_s)
    return {"victim": victim, "source_s": float(status["values"]["setpoint_to_safe_state_s"]),
            "reason": status["message"], "level": status["level"],
            "monitor_s": None if safe_s is None else safe_s - last_s,
            "valve_gap_s": _longest_gap_s(monitor, "/valve_command", last_s, safe_s)}


def _longest_gap_s(monitor: Monitor, topic: str, since_s: float, until_s: float | None) -> float | None:
    """The longest silence of ``topic`` at the monitor between two times: the pneumatics publish at a
    fixed rate, so a late vent with a gap of about the excess means the pneumatics process stalled
    (seen once: vented 1.05 s after the last set-point, watchdog 0.5 s), small gaps that it decided late."""
    times = [r["t"] for r in monitor.records(topic, since_s) if until_s is None or r["t"] <= until_s]
    return max((b - a for a, b in itertools.pairwise(times)), default=None)


def _restart(graph: Graph, monitor: Monitor, victim: str) -> float:
    """Restart ``victim``; seconds until the loop pressurises the muscles again."""
    restarted_s = now_s()
    graph.start(victim)
    assert monitor.wait(lambda: _pressurised(monitor, restarted_s), 60.0), graph.stall_report(monitor)
    return monitor.records("/pressure_setpoint", restarted_s)[0]["t"] - restarted_s


def _kill_in_turn(processes: ProcessGroup) -> list[dict]:
    """One graph; kill -9 each victim in turn, check the rest keeps running, restart it."""
    monitor = Monitor(processes)
    graph = Graph(processes, overrides=DEATH_OVERRIDES)
    assert monitor.wait(lambda: _pressurised(monitor, 0.0), 60.0), graph.logs()
    results = []
    for victim in VICTIMS:
        result = _kill_and_measure(graph, monitor, victim)
        print(f"kill -9 {victim}: {result}")
        assert set(graph.procs) - {victim} <= set(graph.running()), graph.logs()
        results.append(result | {"resumed_s": _restart(graph, monitor, victim)})
    commands = monitor.records("/valve_command")
    assert commands and max(max(r["p"]) for r in commands) <= LIMIT_PA
    assert min(min(r["p"]) for r in commands) >= 0.0
    return results


def _record(result: dict) -> None:
    monitor = "not seen" if result["monitor_s"] is None else f"{result['monitor_s'] * 1e3:.1f} ms"
    record_figure(f"kill -9 {result['victim']} (closed loop)",
                  "controller silent, pneumatics watchdog vents, /diagnostics WARN 'no valid set-point within "
                  "command_timeout_s'; other nodes keep running; restart resumes control, no pressure above the limit",
                  f"vented {result['source_s'] * 1e3:.1f} ms after the last accepted set-point arrived (measured in "
                  f"pneumatics; watchdog {TIMEOUT_S * 1e3:.0f} ms, timing limit {(TIMEOUT_S + TIGHT_S) * 1e3:.0f} ms; "
                  f"monitor saw {monitor}); control resumed {result['resumed_s']:.1f} s after the restart "
                  "(process start-up)", "node death")


def test_killing_each_chain_node_vents_says_why_and_restart_resumes(processes: ProcessGroup) -> None:
    for result in _kill_in_turn(processes):
        _record(result)
        assert TIMEOUT_S <= result["source_s"] <= TIMEOUT_S + LOOSE_S, result
        assert "command_timeout_s" in result["reason"] and result["level"] >= 1, result


@pytest.mark.timing
def test_node_death_vents_within_the_watchdog_plus_20_ms_measured_at_the_source(processes: ProcessGroup) -> None:
    results = _kill_in_turn(processes)
    assert all(TIMEOUT_S <= r["source_s"] <= TIMEOUT_S + TIGHT_S for r in results), results
