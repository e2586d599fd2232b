"""The simulated, replay and hardware launch files run as real processes (markers ros, slow).

Each launch runs a one-step protocol and is judged on what it recorded or published: valves
commanded with pressure, an estimate that ends nearer the reference than half the step, re-computed lengths from
a replayed bag, and a clean refusal when the I2C adapter does not exist. Loose checks only: the
machine may be loaded.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from launch_files_testkit import LAUNCH_DIR, REPO
from ros_testing import PYTHON, ProcessGroup, probe_messages, wait_for

from softinduct_ros.bags import BagReader
from softinduct_ros.cli.main import main

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def _launch(processes: ProcessGroup, name: str, *arguments: str):
    return processes.start([PYTHON, "-m", "softinduct_ros.cli.main", "launch", str(LAUNCH_DIR / name), *arguments],
                           f"launch-{name}")


def _finished(processes: ProcessGroup, launcher, timeout_s: float) -> int:
    assert wait_for(lambda: launcher.poll() is not None, timeout_s=timeout_s), processes.log(launcher)[-3000:]
    return launcher.returncode


def _positions(bag: Path, topic: str) -> np.ndarray:
    with BagReader(bag) as reader:
        return np.array([list(msg.position) for _, msg in reader.decoded([topic])])


def _peak_valve_pa(bag: Path) -> float:
    with BagReader(bag) as reader:
        return max(max(msg.pressure_pa) for _, msg in reader.decoded(["/valve_command"]))


@pytest.mark.parametrize("use", ["continuum_sim", "bellows_sim", "revolute_sim_all_in_one"])
def test_simulated_graph_commands_pressure_and_tracks_the_reference(
        use: str, processes: ProcessGroup, tmp_path: Path) -> None:
    launcher = _launch(processes, f"{use}.launch.yaml", "steps:=1", "step_duration_s:=6.0",
                       f"bag_dir:={tmp_path}", "bag_name:=bag")
    assert _finished(processes, launcher, 120.0) == 0, processes.log(launcher)[-3000:]
    bag = tmp_path / "bag"
    reference, estimate = _positions(bag, "/joint_reference")[-1], _positions(bag, "/joint_estimate")
    assert _peak_valve_pa(bag) > 20e3
    estimate = estimate[np.all(np.isfinite(estimate), axis=1)]  # invalid (NaN) until the loop engages
    assert len(estimate) > 10
    # Every bed starts straight (0 rad) and steps away from it: the estimate must end nearer the
    # reference than half the step (loose: one short step on a possibly loaded machine).
    step = np.linalg.norm(reference)
    assert step > 0.1
    assert np.linalg.norm(reference - estimate[-1]) < 0.5 * step, (reference, estimate[-1])


def test_replay_recomputes_actuator_lengths_from_a_recorded_bag(
        processes: ProcessGroup, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "revolute", "--duration", "2", "--record", str(tmp_path / "sim")]) == 0
    capsys.readouterr()
    launcher = _launch(processes, "replay.launch.yaml", f"bag:={tmp_path / 'sim'}")
    messages = probe_messages(processes, 4.0, "/actuator_lengths:softinduct_msgs/msg/ActuatorLengthArray:sensor")
    assert _finished(processes, launcher, 60.0) == 0
    lengths = [m["msg"]["length_m"] for m in messages if all(m["msg"]["valid"])]
    assert messages and lengths
    assert all(0.2 < value < 0.35 for row in lengths for value in row)  # a 29 cm muscle, contracted < 30 %


def _node_errors(log: str) -> list[str]:
    """The one-line ``ERROR:`` refusals the nodes print (not rclpy's log lines)."""
    return re.findall(r"^\[\w+\] ERROR: (.*)$", log, re.MULTILINE)


@pytest.mark.parametrize("use", ["revolute_hw", "continuum_hw", "bellows_hw"])
def test_hardware_launch_without_the_i2c_adapter_fails_with_one_clear_error(
        use: str, processes: ProcessGroup, tmp_path: Path) -> None:
    calibration = [f"calibration:={REPO / 'config' / 'experiments' / 'bellows.yaml'}"] if use == "bellows_hw" else []
    launcher = _launch(processes, f"{use}.launch.yaml", "i2c_bus:=250", f"bag_dir:={tmp_path}", *calibration)
    assert _finished(processes, launcher, 60.0) != 0
    log = processes.log(launcher)
    assert _node_errors(log) == [_node_errors(log)[0]] and "/dev/i2c-250" in _node_errors(log)[0], log[-3000:]
    assert "FAILED: ldc1614_reader failed" in log
