"""Killing a process does not stall the others on the UDP loopback profile (real processes).

``tools/dds_kill_probe.py`` SIGKILLs a flat-out publisher again and again beside a 1 kHz
bystander publisher and a listener of both. With Fast DDS's shared-memory transport (what
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` gives) a kill sometimes left a port locked and the
bystander's next publish blocked 1 s with the GIL held (docs/performance.md run Z, README); the
profile the node-death tests and the README recommend, config/fastdds_udp_loopback.xml, must
not. The shared-memory case is the probe's to show (``--transport shm``), not asserted here:
it is a defect of the transport (9 stalls in 60 kills there).
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest
from reliability_figures import record_figure
from ros_testing import PYTHON, REPO

pytestmark = pytest.mark.ros

PROBE = str(REPO / "tools" / "dds_kill_probe.py")
KILLS = 12
# The shared-memory stall is the lock's 1 s timeout (1,001-1,006 ms measured); with a CPU hog beside the
# probe, UDP runs here saw publishes and ticker gaps of up to 190 ms (scheduling), so the bound sits between.
STALL_S = 0.8


def test_killed_publishers_never_stall_a_bystander_on_the_udp_loopback_profile(tmp_path: Path) -> None:
    done = subprocess.run([PYTHON, PROBE, "--transport", "udp", "--kills", str(KILLS), "--flood-s", "1.0", "--json",
                           "--workdir", str(tmp_path)], capture_output=True, text=True, timeout=180, check=False)
    assert done.returncode == 0, done.stdout + done.stderr
    figures = json.loads(done.stdout)
    print(figures)
    assert figures["bystander_maps_shared_memory"] is False, figures  # the profile took shared memory away
    assert figures["listener_seconds"] >= KILLS and figures["listener_min_bystander_per_s"] > 100, figures
    assert figures["longest_publish_s"] < STALL_S and figures["longest_ticker_gap_s"] < STALL_S, figures
    record_figure(f"kill -9 a flat-out publisher {KILLS} times (UDP loopback profile)",
                  "a 1 kHz bystander publisher in another process keeps publishing; a listener keeps receiving it",
                  f"longest bystander publish {figures['longest_publish_s'] * 1e3:.0f} ms, longest stall of a thread "
                  f"beside it {figures['longest_ticker_gap_s'] * 1e3:.0f} ms ({figures['slow_publishes']} publishes "
                  f"> 50 ms); listener's lowest rate {figures['listener_min_bystander_per_s']}/s; no shared memory",
                  "node death")
