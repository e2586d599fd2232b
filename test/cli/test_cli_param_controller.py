"""``softinduct param set`` on the running controller: an out-of-range gain is refused with the
node's reason and the old value stays (issue #9); the valid-set-takes-effect half is
test/nodes/test_controller_node.py's probe test."""

import pytest
from ros_testing import PYTHON, ProcessGroup, wait_for

from softinduct_ros.cli.main import main

pytestmark = pytest.mark.ros


def test_out_of_range_gain_is_refused_with_the_reason_and_the_old_value_stays(
        processes: ProcessGroup, ros_env: dict[str, str], monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    for name in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE"):
        monkeypatch.setenv(name, ros_env[name])
    node = processes.start([PYTHON, "-m", "softinduct_ros.nodes.controller", "--ros-args",
                            "-p", "mode:=revolute_pid"], "controller")
    assert wait_for(lambda: "mode revolute_pid" in processes.log(node), timeout_s=30), processes.log(node)
    assert main(["param", "get", "/controller", "revolute.kp", "--hide-type"]) == 0
    before = capsys.readouterr().out.strip()
    assert main(["param", "set", "/controller", "revolute.kp", "-1.0"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("Setting parameter failed: ") and "kp = -1.0 must be >= 0" in err, err
    assert main(["param", "get", "/controller", "revolute.kp", "--hide-type"]) == 0
    assert capsys.readouterr().out.strip() == before and float(before) > 0.0
