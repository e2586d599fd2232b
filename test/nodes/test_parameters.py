"""ParameterTable: descriptors, start-up validation and atomic, reasoned runtime updates."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import pytest
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter

from softinduct_ros.errors import ConfigurationError
from softinduct_ros.nodes.parameters import ParameterSpec, ParameterTable, UnknownParameterError

SPECS = (
    ParameterSpec("gain", float, 1.0, "proportional gain", unit="N/m", min_value=0.0, max_value=10.0),
    ParameterSpec("limits_pa", float, [3.1e5, 3.1e5], "maximum pressures", unit="Pa", array=True,
                  read_only=True, min_value=0.0, max_value=1.0e6, min_length=1),
    ParameterSpec("mode", str, "sim", "backend", choices=("sim", "i2c")),
    ParameterSpec("names", str, [], "channel names", array=True),
    ParameterSpec("low", float, 0.0, "lower bound", unit="m"),
    ParameterSpec("high", float, 1.0, "upper bound", unit="m"),
)


def _ordered(values: Mapping[str, Any]) -> str | None:
    return None if values["low"] < values["high"] else f"low ({values['low']}) must be below high ({values['high']})"


def _node(context: Context, overrides: list[Parameter] | None = None) -> tuple[Node, ParameterTable, list[set[str]]]:
    node = Node("param_test", context=context, parameter_overrides=overrides or [])
    changes: list[set[str]] = []
    return node, ParameterTable(node, SPECS, consistency=[_ordered], on_change=changes.append), changes


def test_overrides_are_loaded_and_typed(ros_context: Context) -> None:
    _, table, _ = _node(ros_context, [Parameter("gain", value=2.5), Parameter("names", value=["a", "b"])])
    assert table["gain"] == 2.5
    assert table["names"] == ["a", "b"]
    assert table["limits_pa"] == [3.1e5, 3.1e5]


def test_descriptor_carries_range_unit_and_read_only(ros_context: Context) -> None:
    node, _, _ = _node(ros_context)
    gain, limits = node.describe_parameters(["gain", "limits_pa"])
    assert gain.floating_point_range[0].to_value == 10.0
    assert "[N/m]" in gain.description
    assert limits.read_only


def test_invalid_startup_value_names_the_parameter(ros_context: Context) -> None:
    with pytest.raises(ConfigurationError, match="parameter gain.*out of range.*12.0"):
        _node(ros_context, [Parameter("gain", value=12.0)])


def test_wrong_typed_startup_value_is_a_configuration_error(ros_context: Context) -> None:
    with pytest.raises(ConfigurationError, match="parameter gain"):
        _node(ros_context, [Parameter("gain", value="fast")])


def test_out_of_range_update_is_rejected_with_reason_and_changes_nothing(ros_context: Context) -> None:
    node, table, changes = _node(ros_context)
    result = node.set_parameters([Parameter("gain", value=-1.0)])[0]
    assert not result.successful and "gain" in result.reason
    assert table["gain"] == 1.0 and not changes


def test_update_is_atomic_across_parameters(ros_context: Context) -> None:
    node, table, _ = _node(ros_context)
    result = node.set_parameters_atomically([Parameter("gain", value=3.0), Parameter("mode", value="usb")])
    assert not result.successful and "mode" in result.reason
    assert table["gain"] == 1.0 and node.get_parameter("gain").value == 1.0


def test_consistency_check_rejects_crossing_bounds(ros_context: Context) -> None:
    node, table, _ = _node(ros_context)
    result = node.set_parameters([Parameter("low", value=2.0)])[0]
    assert not result.successful and "must be below high" in result.reason
    assert table["low"] == 0.0


def test_read_only_parameter_cannot_change(ros_context: Context) -> None:
    node, table, _ = _node(ros_context)
    result = node.set_parameters([Parameter("limits_pa", value=[9.0e5, 9.0e5])])[0]
    assert not result.successful
    assert table["limits_pa"] == [3.1e5, 3.1e5]


def test_valid_update_is_applied_and_reported(ros_context: Context) -> None:
    node, table, changes = _node(ros_context)
    assert node.set_parameters([Parameter("gain", value=4.0)])[0].successful
    assert table["gain"] == 4.0
    assert changes == [{"gain"}]


def test_undeclared_override_is_refused_with_the_closest_name(ros_context: Context) -> None:
    with pytest.raises(UnknownParameterError, match=r"node /param_test: unknown parameter 'gian' \(did you mean 'gain'\?\)"):
        _node(ros_context, [Parameter("gian", value=2.0)])


def test_override_without_a_close_match_is_refused_without_a_guess(ros_context: Context) -> None:
    with pytest.raises(UnknownParameterError, match=r"unknown parameter 'zzz_qqq': the node does not declare it"):
        _node(ros_context, [Parameter("zzz_qqq", value=1)])


def test_parameters_rclpy_declares_itself_are_not_unknown(ros_context: Context) -> None:
    node, _, _ = _node(ros_context, [Parameter("use_sim_time", value=True)])
    assert node.get_clock().ros_time_is_active
