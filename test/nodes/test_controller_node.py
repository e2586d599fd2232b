"""The controller node as a real process (revolute_pid), fed by ``controller_probe.py``."""

from __future__ import annotations

import json
import math
import time

import pytest
from rclpy.context import Context
from rclpy.parameter import Parameter
from ros_testing import PYTHON, REPO, ProcessGroup, wait_for
from sensor_msgs.msg import JointState

from softinduct_msgs.msg import ActuatorLengthArray, JointEstimate, PressureArray
from softinduct_ros.estimation.configuration import force_parameters
from softinduct_ros.models.mckibben import ForcePolynomial, polynomial_force_n
from softinduct_ros.nodes.controller import ControllerMode, ControllerNode

PROBE = str(REPO / "test" / "ros_scripts" / "controller_probe.py")
# P-only (ki = kd = 0): constant inputs give a constant command, so a gain change is visible.
NODE = [PYTHON, "-m", "softinduct_ros.nodes.controller", "--ros-args", "-p", "mode:=revolute_pid",
        "-p", "revolute.ki:=0.0", "-p", "revolute.kd:=0.0", "-p", "rate_hz:=100.0",
        "-p", "diagnostics_period_s:=0.1"]


def run(processes: ProcessGroup, scenario: str) -> dict:
    processes.start(NODE, "controller")
    probe = processes.start([PYTHON, PROBE, scenario], f"probe_{scenario}")
    assert wait_for(lambda: probe.poll() is not None, timeout_s=60), processes.log(probe)
    assert probe.returncode == 0, processes.log(probe)
    return json.loads(processes.log(probe).strip().splitlines()[-1])


@pytest.mark.ros
def test_invalid_gain_is_refused_with_the_core_reason_and_a_valid_one_applies(processes: ProcessGroup) -> None:
    result = run(processes, "gains")
    assert result["started"], result
    successful, reason = result["refused"]
    assert not successful and "PidConfig.kp = -1.0 must be >= 0" in reason
    assert result["kp_after_refusal"] == pytest.approx(18.15)
    assert result["after_refusal"] == pytest.approx(result["before"], rel=1e-9)
    assert result["accepted"][0] is True
    # A positive error (reference 0.1 rad above the estimate): a larger kp pulls harder with
    # actuator 1 and relaxes actuator 2 (Eq 5.8).
    assert result["after_change"][0] > result["before"][0] + 1e3
    assert result["after_change"][1] < result["before"][1] - 1e3


@pytest.mark.ros
def test_output_carries_the_stamp_of_the_estimate_used(processes: ProcessGroup) -> None:
    result = run(processes, "stamps")
    assert result["started"] and result["outputs"] > 20 and result["foreign_stamps"] == [], result


@pytest.mark.ros
def test_stale_estimate_holds_the_command_and_warns(processes: ProcessGroup) -> None:
    result = run(processes, "stale")
    assert result["started"] and result["ok_before"], result
    assert result["warned"], result
    assert result["held"] == pytest.approx(result["steady"], rel=1e-9)


@pytest.mark.ros
def test_shipped_config_file_starts_the_node(processes: ProcessGroup) -> None:
    node = processes.start([PYTHON, "-m", "softinduct_ros.nodes.controller", "--ros-args", "--params-file",
                            str(REPO / "config" / "controller.yaml")], "controller")
    assert wait_for(lambda: "mode revolute_joint" in processes.log(node), timeout_s=30), processes.log(node)
    assert processes.stop(node) == 0


@pytest.mark.parametrize("mode", list(ControllerMode))
def test_every_mode_turns_a_positive_error_into_bounded_pressures(ros_context: Context, mode: ControllerMode) -> None:
    node = ControllerNode(context=ros_context, parameter_overrides=[Parameter("mode", value=mode.value)])
    sent: list[PressureArray] = []
    node._publisher.publish = sent.append  # capture the output without a second node
    names = ["muscle_1", "muscle_2"]
    node._on_reference(JointState(name=["u", "v"], position=[0.1, 0.1]))
    estimate = JointEstimate(joint_names=["u", "v"], position=[0.0, 0.0], valid=[True, True],
                             actuator_names=names, actuator_force_n=[10.0, 10.0])
    estimate.header.stamp = node.get_clock().now().to_msg()
    node._on_estimate(estimate)
    node._on_lengths(ActuatorLengthArray(names=names, length_m=[0.23618, 0.24164], valid=[True, True]))
    for _ in range(3):
        node._cycle()
        time.sleep(0.01)
    node.destroy_node()
    last = sent[-1]
    limit = {"revolute": 0.31e6, "continuum": 0.20e6, "bellows": 0.41e6}[mode.value.split("_")[0]]
    assert len(last.pressure_pa) == (4 if mode is ControllerMode.BELLOWS_RATE else 2)
    assert all(math.isfinite(p) and 0.0 <= p <= limit for p in last.pressure_pa)
    if mode is not ControllerMode.CONTINUUM_FEEDFORWARD:
        assert last.header.stamp == estimate.header.stamp
    if mode is ControllerMode.BELLOWS_RATE:
        assert last.pressure_pa[1] > last.pressure_pa[3]  # +u error raises P2, lowers P4 (Eq 6.14)
    else:
        assert last.pressure_pa[0] > last.pressure_pa[1]  # +error pressurises actuator 1


def _revolute_output(ros_context: Context, overrides: list[Parameter], truth: JointState | None = None) -> list[float]:
    """Two revolute_pid cycles on constant inputs; returns the last published pressures."""
    node = ControllerNode(context=ros_context, parameter_overrides=[Parameter("mode", value="revolute_pid"),
                                                                    *overrides])
    sent: list[PressureArray] = []
    node._publisher.publish = sent.append
    names = ["muscle_1", "muscle_2"]
    node._on_reference(JointState(name=["alpha"], position=[0.0]))
    node._on_lengths(ActuatorLengthArray(names=names, length_m=[0.23618, 0.24164], valid=[True, True]))
    if truth is None:
        estimate = JointEstimate(joint_names=["alpha"], position=[0.0], valid=[True], actuator_names=names,
                                 actuator_force_n=[10.0, 10.0])
        estimate.header.stamp = node.get_clock().now().to_msg()
        node._on_estimate(estimate)
    else:
        node._on_pressures(PressureArray(names=names, pressure_pa=[0.2e6, 0.2e6]))
        truth.header.stamp = node.get_clock().now().to_msg()
        node._on_joint_state(truth)
    for _ in range(2):  # the first cycle has dt = 0 (no output yet)
        node._cycle()
        time.sleep(0.01)
    node.destroy_node()
    return list(sent[-1].pressure_pa)


def test_ground_truth_feedback_reads_the_instrument_named_in_ground_truth_names(ros_context: Context) -> None:
    # The exact angle is +0.3 rad, the encoder reads -0.2 rad: the reference 0 is above the encoder.
    truth = JointState(name=["alpha", "alpha_encoder"], position=[0.3, -0.2])
    params = [Parameter("feedback", value="ground_truth"), Parameter("joint_names", value=["alpha"])]
    encoder = _revolute_output(ros_context, [*params, Parameter("ground_truth_names", value=["alpha_encoder"])], truth)
    exact = _revolute_output(ros_context, params, truth)
    assert encoder[0] > encoder[1]  # positive error: actuator 1 pulls (Eq 5.8)
    assert exact[0] < exact[1]  # without ground_truth_names the joint_names column (alpha) is used


def test_forces_become_pressures_with_the_force_polynomial_parameters(ros_context: Context) -> None:
    fitted = ForcePolynomial(-30.77, 5.693e-4, 23.78, -2.348e-3, 532.4, 0.29)
    gains = [Parameter(f"revolute.k{term}", value=0.0) for term in "pid"]  # zero error, P-only: F = F_pre = 10 N
    polys = [Parameter(name, value=values) for name, values in force_parameters((fitted, fitted)).items()]
    pressures = _revolute_output(ros_context, gains + polys)
    forces = [float(polynomial_force_n(fitted, p, length)) for p, length in zip(pressures, [0.23618, 0.24164])]
    assert forces == pytest.approx([10.0, 10.0], abs=1e-6)


def test_stale_feedback_is_not_used(ros_context: Context) -> None:
    node = ControllerNode(context=ros_context, parameter_overrides=[Parameter("mode", value="revolute_pid")])
    sent: list[PressureArray] = []
    node._publisher.publish = sent.append
    node._on_reference(JointState(name=["alpha"], position=[0.1]))
    estimate = JointEstimate(joint_names=["alpha"], position=[0.0], valid=[True])
    estimate.header.stamp.sec = 42  # decades older than max_stamp_age_s
    node._on_estimate(estimate)
    for _ in range(2):
        node._cycle()
    status = node.stamp_status()
    node.destroy_node()
    assert sent == []  # no feedback was admitted, so no command
    assert status.level == bytes([1]) and "stale 1" in status.message
