"""--realtime-priority: parsing, refusal of bad values, and a real node process under SCHED_FIFO."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest
from ros_testing import PYTHON, ProcessGroup, wait_for

from softinduct_ros.errors import ConfigurationError
from softinduct_ros.nodes.composed import parse_arguments
from softinduct_ros.nodes.realtime import apply_realtime_priority, realtime_priority

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(("argv", "expected"), [
    (["node"], 0), (["node", "--realtime-priority", "50"], 50), (["node", "--realtime-priority=7"], 7),
    (["node", "--realtime-priority", "0"], 0),
    (["node", "--ros-args", "--realtime-priority", "50"], 0)])  # after --ros-args it is not ours
def test_the_priority_comes_from_before_ros_args(argv: list[str], expected: int) -> None:
    assert realtime_priority(argv) == expected


@pytest.mark.parametrize("value", ["100", "-1", "high", ""])
def test_a_priority_outside_1_to_99_is_refused(value: str) -> None:
    with pytest.raises(ConfigurationError, match=r"give an integer in \[1, 99\]"):
        realtime_priority(["node", "--realtime-priority", value] if value else ["node", "--realtime-priority"])


def test_priority_zero_changes_nothing() -> None:
    before = os.sched_getscheduler(0)
    assert apply_realtime_priority(0) == ""
    assert os.sched_getscheduler(0) == before


def test_the_composed_executable_accepts_the_option() -> None:
    assert parse_arguments(["--nodes", "reference", "--realtime-priority", "40"]).names == ["reference"]


@pytest.mark.ros
def test_a_node_process_runs_under_sched_fifo_or_says_why_not(processes: ProcessGroup) -> None:
    node = processes.start([PYTHON, "-m", "softinduct_ros.nodes.reference", "--realtime-priority", "10",
                            "--ros-args", "--params-file", str(REPO / "config" / "reference.yaml")], "reference")
    assert wait_for(lambda: "reference:" in processes.log(node), 30.0), processes.log(node)
    threads = [int(t) for t in os.listdir(f"/proc/{node.pid}/task")]
    policies = {os.sched_getscheduler(t) for t in threads}
    log = processes.log(node)
    if "not permitted" in log:  # an unprivileged machine: normal scheduling, one warning
        assert policies == {os.SCHED_OTHER} and log.count("WARNING: --realtime-priority 10") == 1
    else:
        assert policies == {os.SCHED_FIFO}, log
        assert {os.sched_getparam(t).sched_priority for t in threads} == {10}
    assert processes.stop(node) == 0


def test_a_bad_priority_stops_the_node_with_one_error_line() -> None:
    done = subprocess.run([PYTHON, "-m", "softinduct_ros.nodes.reference", "--realtime-priority", "200"],
                          capture_output=True, text=True, timeout=60, cwd=REPO, check=False)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        "ERROR: --realtime-priority '200': give an integer in [1, 99] (SCHED_FIFO priority; 0: normal scheduling)"]
