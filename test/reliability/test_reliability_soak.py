"""Soak: the closed-loop revolute graph for 10 minutes, RSS and CPU sampled per process (slow).

Run: ``.venv/bin/python -m pytest -m soak test/reliability/test_reliability_soak.py -s``
(``SOFTINDUCT_SOAK_S`` overrides the 600 s duration). The default graph is what ``make run``
launches, every node in one process (``launch/revolute_sim_all_in_one.launch.yaml``, without its
recorder), with the simulated joint's fitted calibration (config/experiments/revolute.yaml) and
the shipped node settings, the reference stepping every 2 s; ``SOFTINDUCT_SOAK_DEPLOYMENT=composed``
soaks ``launch/revolute_sim_composed.launch.yaml``'s split instead (the sensing-to-valve chain
composed in one process under the events executor, plant and reference apart), ``=per_process``
every node as its own process (on 2 cores that saturates the machine at these rates,
docs/performance.md). Checks: every node alive, no RSS growth
trend (the last third's median RSS at most 10 % + 8 MB above the second third's), no command
above the 0.31 MPa limit, the pneumatics watchdog never fired (no gap in the control chain as
long as ``command_timeout_s``), and no ``/inductance`` scan lost between the
reader and the calibration node (the chain's own count of sequence gaps, ``scans_missed``;
best-effort sensor QoS). What an external best-effort subscriber (the monitor) lost is reported
beside it: it measures that subscriber's share of a loaded machine, not the chain. The rates
reached are reported: on a shared 2-core machine they depend on the other load.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pytest
from reliability_figures import record_figure
from reliability_graph import FITTED_CALIBRATION, OVERRIDES, Graph, Monitor
from ros_testing import ProcessGroup

from softinduct_ros.paramfile import dump_parameters

DURATION_S = float(os.environ.get("SOFTINDUCT_SOAK_S", "600"))
DEPLOYMENT = os.environ.get("SOFTINDUCT_SOAK_DEPLOYMENT", "all_in_one")  # all_in_one | composed | per_process
COMPOSED = DEPLOYMENT == "composed"
ALL_IN_ONE = DEPLOYMENT == "all_in_one"
#: Sensing rate (Hz): 500 by default, what the composed chain sustains on 2 cores; at the shipped
#: 1 kHz its one process is GIL-bound (86 % of a core) and misses ~1 % of the scans.
SENSE_HZ = float(os.environ.get("SOFTINDUCT_SOAK_SENSE_HZ", "500"))
# pytest.ini's 300 s per-test timeout would end the soak half-way.
pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.soak, pytest.mark.timeout(DURATION_S + 180)]
SAMPLE_PERIOD_S = 5.0
#: Scans the control chain may miss (sequence gaps at the calibration node): none. With the
#: sensor-data profile's history of 5 it missed 4 of 266,283; with SCAN_STREAM_QOS (50) 0 of 260,669.
CHAIN_LOSS_LIMIT = 0.0
LIMIT_PA = 0.31e6
VALVE_RATE_HZ = 250.0
TICK_S = 1.0 / os.sysconf("SC_CLK_TCK")
# The shipped node settings; only the reference is made to step every 2 s for the whole run.
SOAK_OVERRIDES = {"reference": OVERRIDES["reference"]}


def _sample(pid: int) -> tuple[float, float]:
    """(RSS in MB, CPU seconds used so far) of ``pid`` from /proc."""
    with open(f"/proc/{pid}/status") as handle:
        rss_kb = next(int(line.split()[1]) for line in handle if line.startswith("VmRSS:"))
    with open(f"/proc/{pid}/stat") as handle:
        fields = handle.read().rsplit(")", 1)[1].split()
    return rss_kb / 1024.0, (int(fields[11]) + int(fields[12])) * TICK_S


def _rates_file(path: Path) -> Path:
    """Parameter file setting the sensing rate of the reader and the estimator's filter design."""
    path.write_text(dump_parameters({node: {"ros__parameters": {"sample_rate_hz": SENSE_HZ}}
                                     for node in ("ldc1614_reader", "joint_estimator")}))
    return path


def test_ten_minute_closed_loop_soak(processes: ProcessGroup, tmp_path: Path) -> None:
    monitor = Monitor(processes, "--inductance")
    graph = Graph(processes, overrides=SOAK_OVERRIDES, composed=COMPOSED, all_in_one=ALL_IN_ONE,
                  params_files=[FITTED_CALIBRATION, _rates_file(tmp_path / "rates.yaml")])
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
    finite = all(np.isfinite(r["p"]).all() for r in commands)
    rate_hz = len(times) / (times[-1] - times[0])
    longest_gap_s = float(np.diff(times).max())
    scans = monitor.records("/inductance", start_s)
    received = sum(r["received"] for r in scans)
    sent = scans[-1]["last"] - scans[0]["first"] + 1  # the reader numbers every scan it publishes
    lost = sent - received
    loss = lost / max(sent, 1)
    chain = monitor.diagnostics("calibration: muscle_1", start_s)
    chain_seen = sum(int(r["values"]["scans"]) for r in chain)
    chain_missed = sum(int(r["values"]["scans_missed"]) for r in chain)
    chain_loss = chain_missed / max(chain_seen + chain_missed, 1)
    safety = monitor.diagnostics("pneumatics: safety", start_s)
    timeouts = int(safety[-1]["values"]["count_watchdog_timeout"]) - int(safety[0]["values"]["count_watchdog_timeout"])
    lines, growth = [], []
    for name, rows in samples.items():
        rss = np.array([r[1] for r in rows])
        third = max(1, len(rss) // 3)
        middle, last = float(np.median(rss[third:2 * third] if len(rss) >= 3 else rss)), float(np.median(rss[-third:]))
        cpu_percent = 100.0 * (rows[-1][2] - rows[0][2]) / max(rows[-1][0] - rows[0][0], 1e-9)
        lines.append(f"{name}: RSS {middle:.1f} -> {last:.1f} MB, CPU {cpu_percent:.0f} %")
        growth.append(last > 1.10 * middle + 8.0)
    deployment = {"composed": "composed chain (events executor)", "all_in_one": "every node in one process",
                  "per_process": "every node its own process"}[DEPLOYMENT] + f", sensing {SENSE_HZ:g} Hz"
    summary = (f"{deployment}; /valve_command {rate_hz:.0f} Hz (nominal {VALVE_RATE_HZ:.0f}), longest gap "
               f"{longest_gap_s * 1e3:.0f} ms, {timeouts} watchdog timeouts, peak {peak_pa / 1e3:.0f} kPa; "
               f"/inductance: calibration missed {chain_missed} of {chain_seen + chain_missed} scans "
               f"({100 * chain_loss:.2f} %), an external best-effort subscriber {lost} of {sent} ({100 * loss:.2f} %)")
    print(f"\nsoak {DURATION_S:.0f} s: {summary}\n" + "\n".join(lines))
    # Recorded before the checks, so that a failed soak's figures reach docs/reliability.md too.
    record_figure(f"soak: closed loop for {DURATION_S:.0f} s", "all nodes alive; checked: no RSS growth trend, no "
                  "command above the limit, no watchdog timeout, no scan lost in the chain",
                  f"{summary}; " + "; ".join(lines), "soak")
    assert not any(growth), lines
    assert peak_pa <= LIMIT_PA and finite, summary
    assert timeouts == 0, summary
    assert chain_loss <= CHAIN_LOSS_LIMIT, summary
