"""Tests of ``softinduct run``: lookup, argument and exit-status pass-through, signals."""

import signal
import textwrap
from pathlib import Path

import pytest
from launching.fake_ament import make_prefix, python_script
from ros_testing import PYTHON, ProcessGroup, wait_for

from softinduct_ros.cli.main import main
from softinduct_ros.cli.run import resolve_command
from softinduct_ros.launching.executables import PackageIndex

ECHOER = python_script("import os, sys\nprint('pid', os.getpid(), 'args', sys.argv[1:], flush=True)\nsys.exit(7)")
WAITER = python_script(textwrap.dedent("""
    import os, signal, sys, time
    signal.signal(signal.SIGINT, lambda *_: (print("got SIGINT", flush=True), sys.exit(0)))
    print("pid", os.getpid(), flush=True)
    time.sleep(30)
    """))


@pytest.fixture
def prefix(tmp_path: Path) -> Path:
    return make_prefix(tmp_path / "prefix", "demo", {"echoer": ECHOER, "waiter": WAITER})


def test_arguments_and_exit_status_pass_through(processes: ProcessGroup, prefix: Path,
                                                ros_env: dict[str, str]) -> None:
    env = {**ros_env, "AMENT_PREFIX_PATH": str(prefix)}
    proc = processes.start([PYTHON, "-m", "softinduct_ros.cli.main", "run", "demo", "echoer", "a",
                            "--ros-args", "-p", "x:=1"], "run", env=env)
    assert proc.wait(timeout=10) == 7
    assert f"pid {proc.pid} args ['a', '--ros-args', '-p', 'x:=1']" in processes.log(proc)


def test_signals_reach_the_executable(processes: ProcessGroup, prefix: Path, ros_env: dict[str, str]) -> None:
    env = {**ros_env, "AMENT_PREFIX_PATH": str(prefix)}
    proc = processes.start([PYTHON, "-m", "softinduct_ros.cli.main", "run", "demo", "waiter"], "run", env=env)
    assert wait_for(lambda: f"pid {proc.pid}" in processes.log(proc), timeout_s=10.0)
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=10) == 0
    assert "got SIGINT" in processes.log(proc)


def test_one_word_form_uses_softinduct_ros(prefix: Path) -> None:
    index = PackageIndex([prefix])
    assert resolve_command(["softinduct", "--version"], index)[-1] == "--version"
    assert resolve_command(["demo", "echoer", "x"], index) == [str(prefix / "lib/demo/echoer"), "x"]


def test_unknown_executable_is_reported(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "no_such_node"]) == 1
    assert "has no executable 'no_such_node'" in capsys.readouterr().err
