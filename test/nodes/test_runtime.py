"""The node runtime: SIGINT/SIGTERM end the process cleanly after each node's close()."""

from __future__ import annotations

import signal

import pytest
from ros_testing import PYTHON, REPO, ProcessGroup, wait_for

pytestmark = pytest.mark.ros

SCRIPT = str(REPO / "test" / "ros_scripts" / "closing_node.py")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_closes_nodes_while_they_can_still_publish(processes: ProcessGroup, sig: int) -> None:
    proc = processes.start([PYTHON, SCRIPT, "--ros-args", "-p", "label:=tested"], "node")
    assert wait_for(lambda: "spinning" in processes.log(proc), timeout_s=30), processes.log(proc)
    assert processes.stop(proc, sig=sig, timeout_s=10) == 0, processes.log(proc)
    assert "closed cleanly label=tested" in processes.log(proc)


def test_invalid_parameter_type_exits_non_zero_with_one_error_line(processes: ProcessGroup) -> None:
    proc = processes.start([PYTHON, SCRIPT, "--ros-args", "-p", "label:=3"], "node")
    assert wait_for(lambda: proc.poll() is not None, timeout_s=30)
    log = processes.log(proc)
    assert proc.returncode == 2, log
    assert "ERROR: node /closing_node: parameter label" in log
    assert "Traceback" not in log
