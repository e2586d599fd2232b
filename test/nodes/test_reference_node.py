"""The reference node as a real process: publishes the sequence at rate, then exits 0."""

from __future__ import annotations

import itertools
import json
import math
import statistics
import subprocess
from pathlib import Path

import numpy as np
import pytest
from ros_testing import PYTHON, REPO, ProcessGroup, wait_for

from softinduct_ros.control.reference import BELLOWS_STEPS_9KG_DEG, REVOLUTE_STEPS_DEG

pytestmark = pytest.mark.ros

LISTENER = str(REPO / "test" / "ros_scripts" / "reference_listener.py")
NODE = [PYTHON, "-m", "softinduct_ros.nodes.reference", "--ros-args", "-p", "start_delay_s:=0.2",
        "-p", "wait_for_subscribers:=1"]


def play(processes: ProcessGroup, *args: str) -> tuple[subprocess.Popen[bytes], list[dict]]:
    listener = processes.start([PYTHON, LISTENER], "listener")
    assert wait_for(lambda: "listening" in processes.log(listener), timeout_s=30)
    node = processes.start([*NODE, *args], "reference")
    assert wait_for(lambda: node.poll() is not None, timeout_s=30), processes.log(node)
    wait_for(lambda: False, timeout_s=0.3)  # let the last message arrive
    lines = processes.log(listener).splitlines()
    return node, [json.loads(line) for line in lines if line.startswith("{")]


def distinct(values: list[list[float]]) -> list[list[float]]:
    return [v for i, v in enumerate(values) if i == 0 or v != values[i - 1]]


def test_protocol_steps_are_published_at_rate_and_the_node_exits_0(processes: ProcessGroup) -> None:
    node, messages = play(processes, "-p", "steps:=3", "-p", "step_duration_s:=0.3", "-p", "rate_hz:=50.0")
    assert node.returncode == 0, processes.log(node)
    assert "sequence finished" in processes.log(node)
    expected = [[math.radians(v)] for v in REVOLUTE_STEPS_DEG[:3]]
    np.testing.assert_allclose(distinct([m["position"] for m in messages]), expected)
    assert messages[-1]["position"] == pytest.approx(expected[-1]) and messages[0]["name"] == ["position"]
    intervals = [b["stamp_s"] - a["stamp_s"] for a, b in itertools.pairwise(messages)]
    assert statistics.median(intervals) == pytest.approx(0.02, abs=0.004)
    assert 30 <= len(messages) <= 60  # 0.9 s at 50 Hz = 45, plus the final message


def test_bellows_sequence_uses_the_given_joint_names(processes: ProcessGroup) -> None:
    node, messages = play(processes, "-p", "sequence:=bellows_9kg", "-p", "steps:=2",
                          "-p", "step_duration_s:=0.2", "-p", "joint_names:=[u_tip, v_tip]")
    assert node.returncode == 0
    expected = [[math.radians(u), math.radians(v)] for u, v in BELLOWS_STEPS_9KG_DEG[:2]]
    np.testing.assert_allclose(distinct([m["position"] for m in messages]), expected)
    assert messages[0]["name"] == ["u_tip", "v_tip"]


def test_file_sequence_is_played(processes: ProcessGroup, tmp_path: Path) -> None:
    steps = tmp_path / "steps.yaml"
    steps.write_text("steps:\n  - {position_deg: 10, duration_s: 0.2}\n  - {position_rad: -0.1, duration_s: 0.2}\n")
    node, messages = play(processes, "-p", "sequence:=file", "-p", f"sequence_file:={steps}")
    assert node.returncode == 0
    np.testing.assert_allclose(distinct([m["position"] for m in messages]), [[math.radians(10)], [-0.1]])


def test_missing_file_exits_2_naming_it(processes: ProcessGroup, tmp_path: Path) -> None:
    node = processes.start([*NODE, "-p", "sequence:=file", "-p", f"sequence_file:={tmp_path / 'nope.yaml'}"],
                           "reference")
    assert wait_for(lambda: node.poll() is not None, timeout_s=30)
    assert node.returncode == 2
    assert "nope.yaml" in processes.log(node) and "ERROR:" in processes.log(node)


def test_shipped_config_file_starts_the_node(processes: ProcessGroup) -> None:
    node = processes.start([PYTHON, "-m", "softinduct_ros.nodes.reference", "--ros-args", "--params-file",
                            str(REPO / "config" / "reference.yaml")], "reference")
    assert wait_for(lambda: "revolute_protocol, 21 steps, 210 s" in processes.log(node), timeout_s=30)
    assert processes.stop(node) == 0
