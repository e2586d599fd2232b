"""The pneumatics node as a real process, driven by ``pneumatics_probe.py`` over DDS."""

from __future__ import annotations

import json
import subprocess

import pytest
from ros_testing import PYTHON, REPO, ProcessGroup, wait_for

pytestmark = pytest.mark.ros

PROBE = str(REPO / "test" / "ros_scripts" / "pneumatics_probe.py")
LIMIT_PA = 0.31e6
# A fast slew so that venting takes one cycle and the watchdog figure is the mode change.
FAST = ["-p", "slew_rate_pa_per_s:=1.0e9", "-p", "diagnostics_period_s:=0.1"]


def start_node(processes: ProcessGroup, *args: str) -> subprocess.Popen[bytes]:
    return processes.start([PYTHON, "-m", "softinduct_ros.nodes.pneumatics", "--ros-args", *FAST, *args],
                           "pneumatics")


def run_probe(processes: ProcessGroup, scenario: str) -> dict:
    probe = processes.start([PYTHON, PROBE, scenario], f"probe_{scenario}")
    assert wait_for(lambda: probe.poll() is not None, timeout_s=60), processes.log(probe)
    assert probe.returncode == 0, processes.log(probe)
    return json.loads(processes.log(probe).strip().splitlines()[-1])


def test_malicious_setpoints_never_exceed_the_limit_and_are_reported(processes: ProcessGroup) -> None:
    node = start_node(processes)
    result = run_probe(processes, "malicious")
    assert result["reached"], result
    assert result["finite"] and result["min"] >= 0.0 and result["max"] <= LIMIT_PA
    assert result["final"] == [0.1e6, 0.05e6]
    safety = result["safety"]
    for reason in ("rejected_nonfinite", "rejected_over_limit", "rejected_negative", "rejected_shape"):
        assert int(safety[f"count_{reason}"]) > 0, (reason, safety)
    assert int(safety["rejected_names"]) > 0 and int(safety["interventions"]) > 0
    assert 1 in result["levels"]  # a WARN diagnostic
    assert processes.stop(node) == 0, processes.log(node)


def _watchdog(processes: ProcessGroup) -> tuple[dict, float]:
    """A set-point, then silence: the probe's result and the node's own figure (s, its monotonic clock)."""
    start_node(processes, "-p", "command_timeout_s:=0.5")
    result = run_probe(processes, "watchdog")
    print(f"watchdog: safe state {result['delay_s']:.4f} s after the last set-point was sent, "
          f"{result['safety'].get('setpoint_to_safe_state_s')} s by the node's clock")
    assert result["reached"], result
    assert result["last_held_s"] >= 0.45, result  # the command is held until the timeout
    assert int(result["safety"]["count_watchdog_timeout"]) >= 1
    return result, float(result["safety"]["setpoint_to_safe_state_s"])


def test_watchdog_holds_the_command_then_reaches_the_safe_state(processes: ProcessGroup) -> None:
    # Loose bounds: a loaded machine delays the cycle; the 20 ms bound is the timing test below.
    result, at_source_s = _watchdog(processes)
    assert 0.5 <= at_source_s <= 0.75, result
    assert 0.45 <= result["delay_s"] <= 0.8, result


@pytest.mark.timing
def test_watchdog_reaches_the_safe_state_within_timeout_plus_20_ms(processes: ProcessGroup) -> None:
    result, at_source_s = _watchdog(processes)
    assert 0.5 <= at_source_s <= 0.52, result
    assert 0.5 <= result["delay_s"] <= 0.52, result


def test_estop_latches_until_reset_and_lifecycle_vents(processes: ProcessGroup) -> None:
    start_node(processes)
    result = run_probe(processes, "estop")
    assert result["reached"] and result["vented_on_estop"], result
    assert result["reset_while_engaged"] is False
    assert result["after_release"] == [0.0, 0.0]  # still latched after /estop goes false
    assert result["reset_after_release"] is True and result["restored"], result
    assert result["deactivate"] and result["vented_inactive"], result
    assert result["activate"] and result["restored_after_activate"], result
    assert int(result["safety"]["count_estop_reset_refused"]) == 1


def test_a_setpoint_cycle_takes_the_place_of_the_next_periodic_cycle(processes: ProcessGroup) -> None:
    # set-points at 100 Hz, cycle at 50 Hz: one command per set-point, not one more per period
    start_node(processes, "-p", "publish_on_setpoint:=true", "-p", "rate_hz:=50.0")
    result = run_probe(processes, "on_setpoint")
    print(f"on_setpoint: {result}")
    assert result["reached"], result
    assert 0.8 * result["sent"] <= result["written"] <= 1.1 * result["sent"] + 3, result  # the periodic cycle would add ~50 %
    assert result["written_after"] >= 20, result  # without set-points the cycle writes at rate_hz
    assert result["first_after_s"] <= 0.2, result


def test_close_vents_before_exit(processes: ProcessGroup) -> None:
    node = start_node(processes, "-p", "backend:=mcp4728", "-p", "i2c_bus:=250")
    assert wait_for(lambda: "cannot open /dev/i2c-250" in processes.log(node), timeout_s=30), processes.log(node)
    assert node.poll() is None  # a missing DAC is reported, not fatal
    assert processes.stop(node) == 0
    assert "pneumatics closed: vented" in processes.log(node)


def test_shipped_config_file_starts_the_node(processes: ProcessGroup) -> None:
    node = processes.start([PYTHON, "-m", "softinduct_ros.nodes.pneumatics", "--ros-args", "--params-file",
                            str(REPO / "config" / "pneumatics.yaml")], "pneumatics")
    assert wait_for(lambda: "backend sim, active" in processes.log(node), timeout_s=30), processes.log(node)
    assert processes.stop(node) == 0
