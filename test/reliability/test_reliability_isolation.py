"""Isolation: a graph in another ROS_DOMAIN_ID never sees this test's pressure commands.

test/foundation/test_dds_messages.py shows that a plain topic does not cross domains; here two
pneumatics nodes run side by side, one per domain, and only the commanded one moves.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from reliability_figures import record_figure
from reliability_graph import Monitor, start_node
from ros_testing import PYTHON, ProcessGroup, udp_loopback_environment, wait_for

pytestmark = pytest.mark.ros

GARBAGE = str(Path(__file__).with_name("reliability_garbage.py"))


@pytest.fixture
def ros_env() -> dict[str, str]:
    """UDP over loopback, no shared memory: in one fresh-clone run (2026-12-24, after the suite's
    SIGKILL tests) this domain's pneumatics never received a set-point that its matched sender
    wrote 4,946 times, the lost-topic symptom of a jammed shared-memory port (docs/performance.md,
    run Z). Domains are as separate on UDP, where they are separate ports."""
    return udp_loopback_environment()


def test_commands_in_one_domain_do_not_reach_a_graph_in_another(processes: ProcessGroup, tmp_path: Path,
                                                                 ros_env: dict[str, str]) -> None:
    other = ProcessGroup(tmp_path / "other", dict(ros_env, ROS_DOMAIN_ID=str(int(ros_env["ROS_DOMAIN_ID"]) % 101 + 1)))
    other.log_dir.mkdir()
    try:
        here_monitor, other_monitor = Monitor(processes), Monitor(other)
        start_node(processes, "pneumatics")
        start_node(other, "pneumatics")
        assert wait_for(lambda: other_monitor.records("/valve_command"), 60.0)
        sender = processes.start([PYTHON, GARBAGE, "pneumatics", "2.0"], "sender")
        assert wait_for(lambda: sender.poll() is not None, 60.0), processes.log(sender)
        here = here_monitor.records("/valve_command")
        assert any(max(r["p"]) > 0 for r in here)  # the commands do arrive in their own domain
        there = other_monitor.records("/valve_command")
        assert there and all(r["p"] == [0.0, 0.0] for r in there)
        assert not other_monitor.records("/pressure_setpoint")
        sent = json.loads(processes.log(sender).strip().splitlines()[-1])["sent_per_topic"]
        record_figure("commands in another ROS_DOMAIN_ID", "the other domain's pneumatics stays vented; its "
                      "monitor sees no /pressure_setpoint", f"0 of {sent} set-points crossed", "isolation")
    finally:
        other.close()
