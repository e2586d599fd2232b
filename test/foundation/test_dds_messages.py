"""Two separate processes exchange softinduct_msgs/InductanceArray over real DDS."""

from __future__ import annotations

import json
import math

import pytest
from ros_testing import PYTHON, REPO, ProcessGroup, wait_for

pytestmark = pytest.mark.ros

SCRIPTS = REPO / "test" / "ros_scripts"


def test_inductance_array_crosses_processes_field_by_field(processes: ProcessGroup) -> None:
    publisher = processes.start([PYTHON, str(SCRIPTS / "inductance_publisher.py")], "publisher")
    listener = processes.start([PYTHON, str(SCRIPTS / "inductance_listener.py"), "5"], "listener")
    assert wait_for(lambda: listener.poll() is not None, timeout_s=60), processes.log(listener)
    assert listener.returncode == 0, processes.log(listener)
    assert publisher.poll() is None, processes.log(publisher)
    messages = [json.loads(line) for line in processes.log(listener).splitlines() if line.startswith("{")]
    assert len(messages) == 5
    first = messages[0]
    assert first["frame_id"] == "ldc1614"
    assert first["channel_names"] == ["muscle_1", "muscle_2", "open"]
    assert first["data_codes"] == [0x1234567, 0x0ABCDEF, 0xFFFFFFF]
    assert first["frequency_hz"][:2] == [1.0e6, 2.5e6] and math.isnan(first["frequency_hz"][2])
    assert first["inductance_h"][:2] == [6.88e-6, 2.96e-6] and math.isnan(first["inductance_h"][2])
    assert first["error_flags"] == [0, 0, 2 | 8]
    sequences = [m["sequence"] for m in messages]
    assert sequences == sorted(sequences) and len(set(sequences)) == 5
    assert all(m["stamp_ns"] > 0 for m in messages)


def test_a_graph_in_another_domain_receives_nothing(processes: ProcessGroup, ros_env: dict[str, str]) -> None:
    other_domain = dict(ros_env, ROS_DOMAIN_ID=str((int(ros_env["ROS_DOMAIN_ID"]) % 101) + 1))
    processes.start([PYTHON, str(SCRIPTS / "inductance_publisher.py")], "publisher")
    listener = processes.start([PYTHON, str(SCRIPTS / "inductance_listener.py"), "1"], "listener", env=other_domain)
    assert not wait_for(lambda: listener.poll() is not None, timeout_s=4)
    assert "{" not in processes.log(listener)
