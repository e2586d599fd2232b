"""Soak: the closed-loop revolute graph for 10 minutes, RSS and CPU sampled per process (slow).

Run: ``.venv/bin/python -m pytest -m soak test/reliability/test_reliability_soak.py -s``
(``SOFTINDUCT_SOAK_S`` overrides the 600 s duration). Checks: every node alive, no RSS growth
trend (the last third's median RSS at most 10 % + 8 MB above the second third's), no command
above the 0.31 MPa limit, the pneumatics watchdog never fired (no gap in the control chain as
long as ``command_timeout_s``), and at most 5 % of the ``/inductance`` scans lost between the
reader and a subscriber (sequence gaps; best-effort sensor QoS). The rates reached are reported:
on a shared 2-core machine they depend on the other load.
"""

from __future__ import annotations

import os
import time

import numpy as np
import pytest
from reliability_figures import record_figure
from reliability_graph import OVERRIDES, Graph, Monitor
from ros_testing import ProcessGroup

DURATION_S = float(os.environ.get("SOFTINDUCT_SOAK_S", "600"))
# pytest.ini's 300 s per-test timeout would end the soak half-way.
pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.soak, pytest.mark.timeout(DURATION_S + 180)]
SAMPLE_PERIOD_S = 5.0
LIMIT_PA = 0.31e6
VALVE_RATE_HZ = 250.0
TICK_S = 1.0 / os.sysconf("SC_CLK_TCK")
# The shipped controller settings (stale feedback -> hold), not the fault tests' "silence".
SOAK_OVERRIDES = {name: params for name, params in OVERRIDES.items() if name != "controller"}


def _sample(pid: int) -> tuple[float, float]:
    """(RSS in MB, CPU seconds used so far) of ``pid`` from /proc."""
    with open(f"/proc/{pid}/status") as handle:
        rss_kb = next(int(line.split()[1]) for line in handle if line.startswith("VmRSS:"))
    with open(f"/proc/{pid}/stat") as handle:
        fields = handle.read().rsplit(")", 1)[1].split()
    return rss_kb / 1024.0, (int(fields[11]) + int(fields[12])) * TICK_S


def test_ten_minute_closed_loop_soak(processes: ProcessGroup) -> None:
    monitor = Monitor(processes, "--inductance")
    graph = Graph(processes, overrides=SOAK_OVERRIDES)
    assert monitor.wait(lambda: len(monitor.records("/valve_command")) > 100, 60.0), graph.logs()
    start_s = time.monotonic()
    samples: dict[str, list[tuple[float, float, float]]] = {name: [] for name in graph.procs}
    while time.monotonic() - start_s < DURATION_S:
        for name, proc in graph.procs.items():
            assert proc.poll() is None, f"{name} died: {graph.logs()}"
            samples[name].append((time.monotonic() - start_s, *_sample(proc.pid)))
        time.sleep(SAMPLE_PERIOD_S)
    commands = monitor.records("/valve_command", start_s)
    times = np.array([r["t"] for r in commands])
    peak_pa = max(max(r["p"]) for r in commands)
    rate_hz = len(times) / (times[-1] - times[0])
    longest_gap_s = float(np.diff(times).max())
    sequence = np.array([r["seq"] for r in monitor.records("/inductance", start_s)])
    lost = int(np.clip(np.diff(sequence) - 1, 0, None).sum())
    loss = lost / max(int(sequence[-1] - sequence[0]), 1)
    safety = monitor.diagnostics("pneumatics: safety", start_s)
    timeouts = int(safety[-1]["values"]["count_watchdog_timeout"]) - int(safety[0]["values"]["count_watchdog_timeout"])
    lines = []
    for name, rows in samples.items():
        rss = np.array([r[1] for r in rows])
        third = max(1, len(rss) // 3)
        middle, last = float(np.median(rss[third:2 * third] if len(rss) >= 3 else rss)), float(np.median(rss[-third:]))
        cpu_percent = 100.0 * (rows[-1][2] - rows[0][2]) / max(rows[-1][0] - rows[0][0], 1e-9)
        lines.append(f"{name}: RSS {middle:.1f} -> {last:.1f} MB, CPU {cpu_percent:.0f} %")
        assert last <= 1.10 * middle + 8.0, (name, rss.tolist())
    summary = (f"/valve_command {rate_hz:.0f} Hz (nominal {VALVE_RATE_HZ:.0f}), longest gap "
               f"{longest_gap_s * 1e3:.0f} ms, {timeouts} watchdog timeouts, peak {peak_pa / 1e3:.0f} kPa; "
               f"/inductance {lost} of {len(sequence) + lost} scans lost ({100 * loss:.2f} %)")
    print(f"\nsoak {DURATION_S:.0f} s: {summary}\n" + "\n".join(lines))
    assert peak_pa <= LIMIT_PA
    assert timeouts == 0, summary
    assert loss <= 0.05, summary
    record_figure(f"soak: closed loop for {DURATION_S:.0f} s", "all nodes alive, no RSS growth trend, no command "
                  "above the limit, no watchdog timeout", f"{summary}; " + "; ".join(lines), "soak")
