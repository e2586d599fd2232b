"""``make run`` completes unattended (markers ros, slow): the entry point it calls,
``softinduct experiment revolute``, on the shortest protocol with a temporary output folder,
exits 0, leaves a closed bag and a PNG, and prints a finite steady-state RMS."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from launch_files_testkit import finite_number
from ros_testing import PYTHON, ProcessGroup, wait_for

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_make_run_entry_point_completes_with_bag_plot_and_rms(processes: ProcessGroup, tmp_path: Path) -> None:
    run = processes.start([PYTHON, "-m", "softinduct_ros.cli.main", "experiment", "revolute", "--steps", "1",
                           "--step-duration", "6", "--output-dir", str(tmp_path)], "experiment")
    assert wait_for(lambda: run.poll() is not None, timeout_s=150.0, interval_s=0.2), processes.log(run)[-3000:]
    log = processes.log(run)
    assert run.returncode == 0, log[-3000:]
    (run_dir,) = tmp_path.glob("*_revolute")
    assert (run_dir / "bag" / "metadata.yaml").is_file()
    assert (run_dir / "tracking.png").stat().st_size > 0
    rms = re.findall(r"^\s*steady_state_rms_deg\s*[:=]?\s*(\S+)\s*$", log, re.MULTILINE)
    assert len(rms) == 1 and finite_number(rms[0]), log[-2000:]
