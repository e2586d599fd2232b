"""The node runtime: SIGINT/SIGTERM end the process cleanly after each node's close()."""

from __future__ import annotations

import faulthandler
import os
import random
import signal
from collections.abc import Iterator
from pathlib import Path

import pytest
from ros_testing import PYTHON, REPO, ProcessGroup, wait_for

from softinduct_ros.nodes.calibration import CalibrationNode
from softinduct_ros.nodes.pneumatics import PneumaticsNode
from softinduct_ros.nodes.runtime import run_nodes

SCRIPT = str(REPO / "test" / "ros_scripts" / "closing_node.py")
FAILING = str(REPO / "test" / "ros_scripts" / "failing_periodic.py")


@pytest.mark.ros
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_closes_nodes_while_they_can_still_publish(processes: ProcessGroup, sig: int) -> None:
    proc = processes.start([PYTHON, SCRIPT, "--ros-args", "-p", "label:=tested"], "node")
    assert wait_for(lambda: "spinning" in processes.log(proc), timeout_s=30), processes.log(proc)
    assert processes.stop(proc, sig=sig, timeout_s=10) == 0, processes.log(proc)
    assert "closed cleanly label=tested" in processes.log(proc)


@pytest.mark.ros
def test_sigusr1_dumps_every_threads_stack_and_the_node_keeps_running(processes: ProcessGroup) -> None:
    proc = processes.start([PYTHON, SCRIPT, "--ros-args", "-p", "label:=dumped"], "node")
    assert wait_for(lambda: "spinning" in processes.log(proc), timeout_s=30), processes.log(proc)
    os.kill(proc.pid, signal.SIGUSR1)
    assert wait_for(lambda: "in run_nodes" in processes.log(proc), timeout_s=10), processes.log(proc)
    assert "Current thread" in processes.log(proc) and proc.poll() is None
    assert processes.stop(proc, timeout_s=10) == 0, processes.log(proc)
    assert "closed cleanly label=dumped" in processes.log(proc)


@pytest.mark.ros
@pytest.mark.parametrize("where", ["executor", "thread"])
def test_periodic_work_that_raises_ends_the_process_after_closing_every_node(processes: ProcessGroup,
                                                                             where: str) -> None:
    proc = processes.start([PYTHON, FAILING, where], f"failing_{where}")
    assert wait_for(lambda: proc.poll() is not None, timeout_s=30), processes.log(proc)
    log = processes.log(proc)
    assert proc.returncode == 1, log
    assert "periodic work 'failing-work' failed: RuntimeError: simulated fault in periodic work" in log
    assert "Traceback" in log and "call 4" not in log  # logged with its traceback, never called again
    assert "failing_node closed after 3 calls" in log and "pneumatics closed: vented" in log


@pytest.mark.ros
def test_invalid_parameter_type_exits_non_zero_with_one_error_line(processes: ProcessGroup) -> None:
    proc = processes.start([PYTHON, SCRIPT, "--ros-args", "-p", "label:=3"], "node")
    assert wait_for(lambda: proc.poll() is not None, timeout_s=30)
    log = processes.log(proc)
    assert proc.returncode == 2, log
    assert "ERROR: node /closing_node: parameter label" in log
    assert "Traceback" not in log


@pytest.fixture
def own_domain(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """A random DDS domain for run_nodes in this process; its signal handlers are undone after."""
    monkeypatch.setenv("ROS_DOMAIN_ID", str(random.SystemRandom().randint(1, 101)))
    handlers = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    yield
    for sig, handler in handlers.items():
        signal.signal(sig, handler)
    faulthandler.unregister(signal.SIGUSR1)


def _params_file(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "params.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_unknown_key_names_the_node_the_key_and_its_file(own_domain: None, tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    good = _params_file(tmp_path, "calibration:\n  ros__parameters:\n    range_margin_fraction: 0.05\n")
    typo = tmp_path / "typo.yaml"
    typo.write_text("/**:\n  ros__parameters:\n    range_margin_fractoin: 0.05\n", encoding="utf-8")
    status = run_nodes([CalibrationNode], ["prog", "--ros-args", "--params-file", str(good), "--params-file", str(typo)])
    errors = [line for line in capsys.readouterr().err.splitlines() if line.startswith("ERROR:")]
    assert status == 2
    assert len(errors) == 1 and "node /calibration: unknown parameter 'range_margin_fractoin'" in errors[0]
    assert "did you mean 'range_margin_fraction'?" in errors[0] and f"(in {typo})" in errors[0]


def test_unknown_key_from_the_command_line_says_so(own_domain: None, capsys: pytest.CaptureFixture[str]) -> None:
    status = run_nodes([CalibrationNode], ["prog", "--ros-args", "-p", "diagnostic_period_s:=0.5"])
    err = capsys.readouterr().err
    assert status == 2
    assert "'diagnostic_period_s' (did you mean 'diagnostics_period_s'?)" in err and "from a -p override" in err


def test_composed_nodes_each_check_their_own_section(own_domain: None, tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    path = _params_file(tmp_path, "calibration:\n  ros__parameters:\n    range_margin_fraction: 0.05\n"
                                  "pneumatics:\n  ros__parameters:\n    range_margin_fraction: 0.05\n")
    status = run_nodes([CalibrationNode, PneumaticsNode], ["prog", "--ros-args", "--params-file", str(path)])
    err = capsys.readouterr().err
    assert status == 2
    assert "node /pneumatics: unknown parameter 'range_margin_fraction'" in err and f"(in {path})" in err
    assert "node /calibration" not in err
