"""Bad configuration files: one ERROR line naming the file and key, exit 2, no valve commanded."""

from __future__ import annotations

from pathlib import Path

import pytest
from reliability_figures import record_figure
from reliability_graph import Monitor
from ros_testing import ProcessGroup, executable, wait_for

pytestmark = pytest.mark.ros

# (node, YAML text of its ros__parameters section, words the ERROR line must contain)
CASES = {
    "malformed_yaml": ("pneumatics", "    rate_hz: [1, 2\n", ["Couldn't parse params file", "near line 3"]),
    "out_of_range": ("pneumatics", "    rate_hz: 5000.0\n", ["rate_hz", "out of range", "Max: 2000.0"]),
    "wrong_type": ("pneumatics", "    command_timeout_s: soon\n", ["command_timeout_s", "expecting type 'DOUBLE'"]),
    "limits_for_other_actuators": ("pneumatics", "    actuator_names: [a, b, c]\n",
                                   ["max_pressure_pa has 2 values for 3 actuator_names"]),
    "calibration_for_other_channels": ("calibration", ("    channel_names: [bellows_1, bellows_2, bellows_3]\n"
                                       "    actuator_names: [bellows_1, bellows_2, bellows_3]\n"), ["slope_m_per_h"]),
    "wrong_gain_type": ("controller", "    revolute.kp: [1.0, 2.0]\n", ["revolute.kp"]),
    # rclpy alone would drop an undeclared key silently: the watchdog would stay at its default.
    "misspelt_key": ("pneumatics", "    command_timout_s: 0.1\n",
                     ["node /pneumatics", "unknown parameter 'command_timout_s'", "did you mean 'command_timeout_s'?"]),
}


def _write(tmp_path: Path, node: str, body: str) -> Path:
    path = tmp_path / f"{node}_bad.yaml"
    path.write_text(f"{node}:\n  ros__parameters:\n{body}")
    return path


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_config_is_one_error_line_and_nothing_is_commanded(processes: ProcessGroup, tmp_path: Path,
                                                               case: str) -> None:
    node, body, words = CASES[case]
    path = _write(tmp_path, node, body)
    monitor = Monitor(processes)
    assert monitor.wait(lambda: bool(monitor.records("ready")), 30.0)
    proc = processes.start([executable(node), "--ros-args", "--params-file", str(path)], node)
    assert wait_for(lambda: proc.poll() is not None, timeout_s=30), processes.log(proc)
    log = processes.log(proc)
    errors = [line for line in log.splitlines() if line.startswith("ERROR:")]
    assert proc.returncode == 2, log
    assert len(errors) == 1 and "Traceback" not in log, log
    assert str(path) in errors[0] and all(word in errors[0] for word in words), errors
    monitor.wait(lambda: False, 0.5)
    assert not monitor.records("/valve_command") and not monitor.records("/pressure_setpoint")
    record_figure(f"bad config: {case.replace('_', ' ')} ({node})", f"exit {proc.returncode}, one line: "
                  f"`{errors[0][:110]}...`", "no valve command, no traceback", "configuration")
