"""Ctrl-C during ``make run`` (``softinduct experiment revolute``) leaves no orphan processes and a
closed, readable bag (markers ros, slow).

The experiment runs in its own session, as under a terminal; every process below it is recorded
from /proc while it runs (the launcher starts each node in its own session, so a process group
would not find them). SIGINT goes to the experiment's process group, as Ctrl-C does.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import pytest
from launch_files_testkit import alive, descendants
from ros_testing import PYTHON, ProcessGroup, wait_for
from rosbags.highlevel import AnyReader

from softinduct_ros.cli.main import main

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def _bag_files(output_dir: Path) -> list[Path]:
    return sorted(output_dir.glob("*_revolute/bag/*.mcap"))


def _watch(pid: int, seen: set[tuple[int, int]], duration_s: float) -> None:
    """Add every process below ``pid`` to ``seen`` for ``duration_s``."""
    deadline = time.monotonic() + duration_s
    while time.monotonic() < deadline:
        seen.update(descendants(pid))
        time.sleep(0.2)


@pytest.mark.parametrize(("deployment", "graph_processes"), [("all_in_one", 1), ("composed", 4)])
def test_ctrl_c_during_make_run_leaves_no_orphans_and_a_readable_bag(
        deployment: str, graph_processes: int, processes: ProcessGroup, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    experiment = processes.start([PYTHON, "-m", "softinduct_ros.cli.main", "experiment", "revolute",
                                  "--steps", "3", "--output-dir", str(tmp_path), "--deployment", deployment],
                                 "experiment")
    seen: set[tuple[int, int]] = set()

    def writing() -> bool:
        seen.update(descendants(experiment.pid))
        return any(path.stat().st_size > 0 for path in _bag_files(tmp_path))

    assert wait_for(writing, timeout_s=60.0, interval_s=0.2), processes.log(experiment)[-3000:]
    _watch(experiment.pid, seen, 2.0)
    os.killpg(experiment.pid, signal.SIGINT)
    assert wait_for(lambda: experiment.poll() is not None, timeout_s=40.0), processes.log(experiment)[-3000:]
    assert len(seen) >= graph_processes  # all in one (the default); composed: plant, chain, reference, recorder
    assert wait_for(lambda: not any(alive(p) for p in seen), timeout_s=5.0), [p for p in seen if alive(p)]
    bag = _bag_files(tmp_path)[0].parent
    assert (bag / "metadata.yaml").is_file()
    assert main(["bag", "info", str(bag)]) == 0
    assert "Messages:" in capsys.readouterr().out
    with AnyReader([bag]) as reader:
        assert reader.message_count > 0
