"""Tests of ``softinduct launch``: printing, arguments, and real launches stopped by signals."""

import os
import re
import signal
import subprocess
import textwrap
from pathlib import Path

import pytest
from launching.fake_ament import make_prefix, python_script
from ros_testing import PYTHON, ProcessGroup, wait_for

from softinduct_ros.cli.main import main

RUNNER = python_script(textwrap.dedent("""
    import signal, sys, time
    def stop(signum, frame):
        print("bye", flush=True)
        sys.exit(0)
    signal.signal(signal.SIGINT, stop)
    print("ready", sys.argv[1:], flush=True)
    while True:
        time.sleep(0.05)
    """))
QUITTER = python_script("import sys, time\ntime.sleep(float(sys.argv[2]))\nprint('done', flush=True)\n"
                        "sys.exit(int(sys.argv[1]))")


@pytest.fixture
def prefix(tmp_path: Path) -> Path:
    root = make_prefix(tmp_path / "prefix", "demo", {"runner": RUNNER, "quitter": QUITTER})
    (root / "share" / "demo" / "launch" / "graph.launch.yaml").write_text(textwrap.dedent("""
        launch:
        - arg: {name: rate, default: "100", description: "loop rate [Hz]"}
        - arg: {name: finish, default: "0"}
        - node: {pkg: demo, exec: runner, name: estimator, param: [{name: rate_hz, value: "$(var rate)"}]}
        - node: {pkg: demo, exec: quitter, name: reference, args: "$(var finish) 0.5"}
        """))
    return root


@pytest.fixture
def launch_env(prefix: Path, ros_env: dict[str, str]) -> dict[str, str]:
    return {**ros_env, "AMENT_PREFIX_PATH": str(prefix)}


def _launcher(processes: ProcessGroup, env: dict[str, str], *args: str) -> subprocess.Popen[bytes]:
    return processes.start([PYTHON, "-m", "softinduct_ros.cli.main", "launch", *args], "launch", env=env)


def _pids(log: str) -> list[int]:
    return [int(pid) for pid in re.findall(r"started, pid (\d+)", log)]


def _gone(pid: int) -> bool:
    def dead() -> bool:
        try:
            os.killpg(pid, 0)
        except ProcessLookupError:
            return True
        return False
    return wait_for(dead, timeout_s=5.0)


def test_print_shows_resolved_command_lines(prefix: Path, monkeypatch: pytest.MonkeyPatch,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    assert main(["launch", "demo", "graph.launch.yaml", "--print", "rate:=250"]) == 0
    out = capsys.readouterr().out
    assert f"{prefix}/lib/demo/runner --ros-args -r __node:=estimator -p rate_hz:=250" in out
    assert f"{prefix}/lib/demo/quitter 0 0.5 --ros-args -r __node:=reference" in out


def test_show_args_lists_descriptions_and_defaults(prefix: Path, monkeypatch: pytest.MonkeyPatch,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    assert main(["launch", "-s", "demo", "graph.launch.yaml"]) == 0
    out = capsys.readouterr().out
    assert "'rate':\n        loop rate [Hz]\n        (default: '100')" in out


def test_unknown_argument_is_an_error_before_anything_starts(prefix: Path, monkeypatch: pytest.MonkeyPatch,
                                                            capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    assert main(["launch", str(prefix / "share/demo/launch/graph.launch.yaml"), "rtae:=5"]) == 1
    assert "ERROR: " in capsys.readouterr().err


def test_sigint_stops_every_node_cleanly(processes: ProcessGroup, launch_env: dict[str, str]) -> None:
    launcher = _launcher(processes, launch_env, "demo", "graph.launch.yaml", "finish:=0")
    assert wait_for(lambda: "[estimator] ready" in processes.log(launcher), timeout_s=10.0)
    launcher.send_signal(signal.SIGINT)
    assert launcher.wait(timeout=10) == 0
    log = processes.log(launcher)
    assert "[estimator] bye" in log
    assert "reference stopped by SIGINT (killed by SIGINT)" in log
    assert all(_gone(pid) for pid in _pids(log))


def test_failing_required_node_ends_the_launch_with_an_error(processes: ProcessGroup,
                                                             launch_env: dict[str, str]) -> None:
    launcher = _launcher(processes, launch_env, "demo", "graph.launch.yaml", "finish:=4",
                         "--until-exit", "reference")
    assert launcher.wait(timeout=15) == 1
    log = processes.log(launcher)
    assert "FAILED: reference failed (exit status 4)" in log
    assert "estimator stopped by SIGINT" in log


def test_until_exit_node_finishing_ends_the_launch_cleanly(processes: ProcessGroup,
                                                           launch_env: dict[str, str]) -> None:
    launcher = _launcher(processes, launch_env, "demo", "graph.launch.yaml", "--until-exit", "reference")
    assert launcher.wait(timeout=15) == 0
    assert "[estimator] bye" in processes.log(launcher)


def test_killed_launcher_leaves_no_orphans(processes: ProcessGroup, launch_env: dict[str, str]) -> None:
    launcher = _launcher(processes, launch_env, "demo", "graph.launch.yaml")
    assert wait_for(lambda: "[estimator] ready" in processes.log(launcher), timeout_s=10.0)
    launcher.kill()
    launcher.wait(timeout=5)
    assert all(_gone(pid) for pid in _pids(processes.log(launcher)))
