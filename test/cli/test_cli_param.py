"""Tests of ``softinduct param`` against a real node (test/ros_scripts/closing_node.py)."""

import subprocess
from pathlib import Path

import pytest
import yaml
from ros_testing import PYTHON, ProcessGroup, wait_for

from softinduct_ros.cli.main import main

pytestmark = pytest.mark.ros
NODE = "/closing_node"


@pytest.fixture
def node(processes: ProcessGroup, ros_env: dict[str, str], monkeypatch: pytest.MonkeyPatch) -> subprocess.Popen[bytes]:
    """closing_node (string parameter ``label`` = "x") running; this process in the same domain."""
    for name in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE"):
        monkeypatch.setenv(name, ros_env[name])
    proc = processes.start([PYTHON, "test/ros_scripts/closing_node.py"], "closing_node")
    assert wait_for(lambda: "spinning" in processes.log(proc), timeout_s=15.0), processes.log(proc)
    return proc


def _param(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    status = main(["param", *args])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_list_shows_declared_parameters(node: subprocess.Popen[bytes], capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = _param(capsys, "list", NODE, "--param-type")
    assert status == 0
    assert "  label (type: string)" in out.splitlines()
    assert "  use_sim_time (type: boolean)" in out.splitlines()


def test_set_then_get(node: subprocess.Popen[bytes], capsys: pytest.CaptureFixture[str]) -> None:
    assert _param(capsys, "get", "closing_node", "label")[1] == "String value is: x\n"
    assert _param(capsys, "set", NODE, "label", "hello") == (0, "Set parameter successful\n", "")
    assert _param(capsys, "get", NODE, "label", "--hide-type")[1] == "hello\n"


def test_set_with_the_wrong_type_is_refused_with_the_reason(node: subprocess.Popen[bytes],
                                                            capsys: pytest.CaptureFixture[str]) -> None:
    status, _, err = _param(capsys, "set", NODE, "label", "[1, 2]")
    assert status == 1
    assert err.startswith("Setting parameter failed: ") and len(err.strip()) > len("Setting parameter failed:")
    assert _param(capsys, "get", NODE, "label")[1] == "String value is: x\n"


def test_describe_shows_type_and_description(node: subprocess.Popen[bytes],
                                             capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = _param(capsys, "describe", NODE, "label")
    assert status == 0
    assert out.splitlines() == ["Parameter name: label", "  Type: string", "  Description: label"]


def test_dump_load_round_trip_and_params_file(node: subprocess.Popen[bytes], processes: ProcessGroup,
                                              tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    dump = tmp_path / "dump.yaml"
    assert _param(capsys, "set", NODE, "label", "saved")[0] == 0
    assert _param(capsys, "dump", NODE, "-o", str(dump))[0] == 0
    assert yaml.safe_load(dump.read_text())[NODE]["ros__parameters"]["label"] == "saved"
    assert _param(capsys, "set", NODE, "label", "changed")[0] == 0
    status, out, _ = _param(capsys, "load", NODE, str(dump))
    assert status == 0 and "Set parameter label successful" in out
    assert _param(capsys, "get", NODE, "label", "--hide-type")[1] == "saved\n"
    processes.stop(node)
    second = processes.start([PYTHON, "test/ros_scripts/closing_node.py", "--ros-args", "--params-file", str(dump)],
                             "second")
    assert wait_for(lambda: "spinning" in processes.log(second), timeout_s=15.0)
    processes.stop(second)
    assert "closed cleanly label=saved" in processes.log(second)


def test_absent_node_is_reported_within_the_timeout(monkeypatch: pytest.MonkeyPatch, ros_env: dict[str, str],
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("ROS_DOMAIN_ID", ros_env["ROS_DOMAIN_ID"])
    status, _, err = _param(capsys, "get", "/nobody", "x", "--timeout", "0.5")
    assert status == 1
    assert "ERROR: node /nobody not found (no parameter services within 0.5 s)" in err
