"""ROS parameter files: section matching in file order, flatten/nest, floats as rcl reads them, no aliases."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from softinduct_ros.errors import ConfigurationError, InputFileError
from softinduct_ros.paramfile import (
    dump_parameters,
    flatten_parameters,
    nest_parameters,
    node_parameters,
    read_node_parameters,
)


def test_nest_parameters_groups_dotted_names() -> None:
    assert nest_parameters({"pid.kp": 1.0, "pid.limits": (1, 2), "rate": 3}) == {
        "pid": {"kp": 1.0, "limits": [1, 2]}, "rate": 3}


def test_flatten_is_the_inverse_of_nest() -> None:
    flat = {"models.u_a.kind": "poly4", "models.u_a.coefficients": [1.0, 2.0], "rate_hz": 250.0}
    assert flatten_parameters(nest_parameters(flat)) == flat


def test_matching_sections_apply_in_file_order(tmp_path: Path) -> None:
    path = tmp_path / "p.yaml"
    path.write_text("calibration:\n  ros__parameters: {a: 1, b: 2}\n/**:\n  ros__parameters: {b: 3}\n"
                    "controller:\n  ros__parameters: {a: 9}\n/calibration:\n  ros__parameters: {c: {d: 1e-6}}\n")
    assert read_node_parameters(path, "calibration") == {"a": 1, "b": 3, "c.d": 1e-6}
    assert read_node_parameters(path, "controller") == {"a": 9, "b": 3}


def test_a_section_without_ros_parameters_is_refused() -> None:
    with pytest.raises(ConfigurationError, match="section 'calibration' has no 'ros__parameters:'"):
        node_parameters({"calibration": {"a": 1}}, "calibration")


@pytest.mark.parametrize("text", ["a: [1, 2\n", "- just a list\n"])
def test_malformed_files_are_refused_with_the_path(tmp_path: Path, text: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises((InputFileError, ConfigurationError), match="bad.yaml"):
        read_node_parameters(path, "calibration")


def test_dump_writes_shared_values_without_aliases() -> None:
    shared = [1.0, 2.0]
    text = dump_parameters({"node": {"ros__parameters": {"a": shared, "b": shared}}})
    assert "&" not in text and "*" not in text
    assert yaml.safe_load(text) == {"node": {"ros__parameters": {"a": shared, "b": shared}}}
