"""kill -9 each node of the sensing/control chain during a closed-loop run (real processes).

The figure: time from the last ``/pressure_setpoint`` the monitor saw to the first vented
``/valve_command`` (the controller runs with ``on_stale: silence`` so that upstream deaths
reach the pneumatics watchdog; venting is one cycle with the fast slew of the overrides).
"""

from __future__ import annotations

import os
import signal

import pytest
from reliability_figures import record_figure
from reliability_graph import Graph, Monitor, now_s, safe_after
from ros_testing import ProcessGroup

pytestmark = pytest.mark.ros

LIMIT_PA = 0.31e6
TIMEOUT_S = 0.5  # config/pneumatics.yaml command_timeout_s
VICTIMS = ("ldc1614_reader", "calibration", "joint_estimator", "controller")


def _pressurised(monitor: Monitor, since_s: float) -> bool:
    commands = monitor.records("/valve_command", since_s)
    return len(monitor.records("/pressure_setpoint", since_s)) > 20 and any(max(r["p"]) > 0 for r in commands[-5:])


def _last_setpoint_s(monitor: Monitor, since_s: float) -> float:
    return max((r["t"] for r in monitor.records("/pressure_setpoint", since_s)), default=since_s)


def _kill_and_measure(graph: Graph, monitor: Monitor, victim: str) -> dict:
    proc = graph.procs[victim]
    killed_s = now_s()
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=5)
    # The set-points stop (at once, or after the controller's stale_after_s); then the watchdog.
    silent = monitor.wait(lambda: now_s() - _last_setpoint_s(monitor, killed_s - 1.0) > 1.5, 10.0)
    assert silent, graph.logs()
    last_s = _last_setpoint_s(monitor, killed_s - 1.0)
    safe_s = safe_after(monitor, last_s)
    assert safe_s is not None, graph.logs()
    reasons = [d["message"] for d in monitor.diagnostics("pneumatics: safety", safe_s)]
    return {"victim": victim, "delay_s": safe_s - last_s, "reasons": reasons,
            "silent_after_kill_s": last_s - killed_s}


@pytest.mark.timing
def test_killing_each_chain_node_vents_within_the_watchdog_and_restart_resumes(processes: ProcessGroup) -> None:
    monitor = Monitor(processes)
    graph = Graph(processes)
    assert monitor.wait(lambda: _pressurised(monitor, 0.0), 60.0), graph.logs()
    figures = []
    for victim in VICTIMS:
        result = _kill_and_measure(graph, monitor, victim)
        figures.append(result)
        print(f"kill -9 {victim}: vented {result['delay_s'] * 1e3:.1f} ms after the last set-point")
        assert TIMEOUT_S - 0.01 <= result["delay_s"] <= TIMEOUT_S + 0.02, result
        assert any("command_timeout_s" in r for r in result["reasons"]), result
        others = set(graph.procs) - {victim}
        assert others <= set(graph.running()), graph.logs()
        restarted_s = now_s()
        graph.start(victim)
        assert monitor.wait(lambda since=restarted_s: _pressurised(monitor, since), 60.0), graph.logs()
        resumed_s = monitor.records("/pressure_setpoint", restarted_s)[0]["t"]
        record_figure(f"kill -9 {victim} (closed loop)",
                      "controller silent, pneumatics watchdog vents, /diagnostics WARN 'no valid set-point "
                      "within command_timeout_s'; other nodes keep running; restart resumes control",
                      f"vented {result['delay_s'] * 1e3:.1f} ms after the last set-point (limit "
                      f"{(TIMEOUT_S + 0.02) * 1e3:.0f} ms); control resumed {resumed_s - restarted_s:.1f} s "
                      "after the restart (process start-up)", "node death")
    commands = monitor.records("/valve_command")
    assert commands and max(max(r["p"]) for r in commands) <= LIMIT_PA
    assert min(min(r["p"]) for r in commands) >= 0.0
