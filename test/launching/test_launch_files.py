"""The repository's launch files (launch/*.launch.yaml) and the parameter files they load.

Every launch file parses with our launcher's parser, and every parameter its nodes get (the
``from:`` files' sections for that node, then the inline values) is a parameter the node
declares, of the declared type and within its range (the PARAMETERS tables) -- checked without
starting anything. Every section of every such file names a node and passes the same check,
and no file uses YAML aliases, which rcl's parser refuses.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path
from typing import Any

import pytest
import yaml
from launch_files_testkit import (
    LAUNCH_DIR,
    REQUIRED_ARGUMENTS,
    flat_parameters,
    load_parameter_file,
    node_specs,
    parameter_problems,
    yaml_aliases,
)

from softinduct_ros.launching import LaunchDescription, NodeLaunch, load_launch_file
from softinduct_ros.nodes.composed import NODE_CLASSES, parse_arguments

LAUNCH_FILES = sorted(LAUNCH_DIR.glob("*.launch.yaml"))
USES = ("revolute_sim", "continuum_sim", "bellows_sim", "revolute_hw", "continuum_hw", "bellows_hw", "replay")


@cache
def _load(path: Path) -> LaunchDescription:
    return load_launch_file(path, REQUIRED_ARGUMENTS.get(path.name, {}))


def _node_names(node: NodeLaunch) -> list[str]:
    """The softinduct node(s) a launched process runs (the composed executable runs several)."""
    if node.executable.name == "composed":
        return parse_arguments(node.arguments)[0]
    return [node.name or node.executable.name]


def _sections(path: Path) -> dict[str, Any]:
    return load_parameter_file(path)


def _values_for(node_name: str, node: NodeLaunch) -> dict[str, Any]:
    """What the node reads: its sections of the ``from`` files in order (``/**`` too), then inline values."""
    values: dict[str, Any] = {}
    for path in node.parameter_files:
        for key, section in _sections(path).items():
            if key.lstrip("/") in (node_name, "**"):
                values.update(flat_parameters(section.get("ros__parameters", {})))
    values.update({name: list(v) if isinstance(v, tuple) else v for name, v in node.parameters})
    if node.executable.name == "composed":  # --param NODE:NAME:=VALUE, parsed as rcl parses -p values
        values.update({name: yaml.safe_load(value) if value else "" for target, name, value
                       in parse_arguments(node.arguments).overrides if target == node_name})
    return values


def _parameter_files() -> list[Path]:
    return sorted({path for launch in LAUNCH_FILES for node in _load(launch).nodes for path in node.parameter_files})


def test_every_use_has_a_launch_file_and_a_config_file() -> None:
    assert {p.name for p in LAUNCH_FILES} >= {f"{use}.launch.yaml" for use in USES}
    assert all((LAUNCH_DIR.parent / "config" / f"{use}.yaml").is_file() for use in USES)


@pytest.mark.parametrize("path", LAUNCH_FILES, ids=lambda p: p.name)
def test_launch_file_parses_into_known_nodes(path: Path) -> None:
    description = _load(path)
    names = [name for node in description.nodes for name in _node_names(node)]
    assert names and set(names) <= set(NODE_CLASSES)


@pytest.mark.parametrize("path", LAUNCH_FILES, ids=lambda p: p.name)
def test_every_node_gets_only_declared_valid_parameters(path: Path) -> None:
    problems = [f"{node.label}/{name}: {problem}" for node in _load(path).nodes for name in _node_names(node)
                for problem in parameter_problems(node_specs(name), _values_for(name, node))]
    assert problems == []


@pytest.mark.parametrize("path", _parameter_files(), ids=lambda p: p.name)
def test_every_section_of_a_parameter_file_is_valid_for_its_node(path: Path) -> None:
    problems = [f"{key}: {problem}" for key, section in _sections(path).items()
                for problem in (parameter_problems(node_specs(key.lstrip("/")),
                                                   flat_parameters(section["ros__parameters"]))
                                if key.lstrip("/") in NODE_CLASSES else [f"section of no node ({key!r})"])]
    assert problems == []


@pytest.mark.parametrize("path", _parameter_files(), ids=lambda p: p.name)
def test_parameter_file_has_no_yaml_aliases(path: Path) -> None:
    assert yaml_aliases(path) == [], f"{path}: rcl refuses YAML anchors/aliases (write lists out)"


@pytest.mark.parametrize("use", ("revolute_hw", "continuum_hw", "bellows_hw"))
def test_hardware_files_select_the_i2c_backends_and_no_plant(use: str) -> None:
    description = _load(LAUNCH_DIR / f"{use}.launch.yaml")
    reader, pneumatics = description.node("ldc1614_reader"), description.node("pneumatics")
    assert _values_for("ldc1614_reader", reader)["backend"] == "i2c"
    assert _values_for("pneumatics", pneumatics)["backend"] == "mcp4728"
    assert "plant_sim" not in [node.executable.name for node in description.nodes]


def test_hardware_i2c_bus_argument_reaches_reader_and_pneumatics() -> None:
    description = load_launch_file(LAUNCH_DIR / "revolute_hw.launch.yaml", {"i2c_bus": "7"})
    assert [_values_for(n, description.node(n))["i2c_bus"] for n in ("ldc1614_reader", "pneumatics")] == [7, 7]


def test_replay_plays_only_the_inputs_of_the_recomputed_topics() -> None:
    description = load_launch_file(LAUNCH_DIR / "replay.launch.yaml", {"bag": "/tmp/x"})
    player = _values_for("player", description.node("player"))
    assert player["bag"] == "/tmp/x" and player["topics"] == ["/inductance", "/pressures"]


def test_checker_reports_unknown_mistyped_and_out_of_range_values(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("controller:\n  ros__parameters:\n    rate_hz: 250\n    kp_typo: 1.0\n"
                    "    stale_after_s: 99.0\n", encoding="utf-8")
    values = flat_parameters(load_parameter_file(path)["controller"]["ros__parameters"])
    problems = parameter_problems(node_specs("controller"), values)
    assert [p.split()[0] for p in problems] == ["rate_hz", "unknown", "stale_after_s"]


@pytest.mark.parametrize("name", ["revolute_sim", "revolute_sim_composed", "revolute_hw", "continuum_sim",
                                  "continuum_hw", "bellows_sim", "bellows_hw"])
def test_realtime_priority_reaches_the_chain_and_the_recorder_its_own(name: str) -> None:
    path = LAUNCH_DIR / f"{name}.launch.yaml"
    arguments = {**REQUIRED_ARGUMENTS.get(path.name, {}), "realtime_priority": "50", "recorder_priority": "40"}
    priorities = {}
    for node in load_launch_file(path, arguments).nodes:
        args = list(node.arguments)
        priority = args[args.index("--realtime-priority") + 1] if "--realtime-priority" in args else None
        for node_name in _node_names(node):
            priorities[node_name] = priority
    chain = {"ldc1614_reader", "calibration", "joint_estimator", "controller", "pneumatics"} & set(priorities)
    assert len(chain) >= 4 and {priorities[n] for n in chain} == {"50"}
    assert priorities["recorder"] == "40" and priorities["reference"] is None
    assert priorities.get("plant_sim") is None


def test_replay_gives_the_player_and_the_reprocessing_nodes_the_realtime_priority() -> None:
    path = LAUNCH_DIR / "replay.launch.yaml"
    nodes = load_launch_file(path, {**REQUIRED_ARGUMENTS.get(path.name, {}), "realtime_priority": "50"}).nodes
    priorities = {name: list(node.arguments)[list(node.arguments).index("--realtime-priority") + 1]
                  for node in nodes for name in _node_names(node)}
    assert priorities == {"player": "50", "calibration": "50", "joint_estimator": "50"}


def test_the_all_in_one_process_takes_the_realtime_priority() -> None:
    (node,) = load_launch_file(LAUNCH_DIR / "revolute_sim_all_in_one.launch.yaml", {"realtime_priority": "50"}).nodes
    args = list(node.arguments)
    assert args[args.index("--realtime-priority") + 1] == "50"
