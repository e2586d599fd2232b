"""Shared helpers of the launch-file tests: the repository's launch files, parameter-file checks
against the nodes' PARAMETERS tables, and a /proc scan of a process tree (no psutil)."""

from __future__ import annotations

import importlib
import math
import os
import re
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import yaml

from softinduct_ros.nodes.parameters import ParameterSpec

__all__ = [
    "LAUNCH_DIR",
    "REPO",
    "REQUIRED_ARGUMENTS",
    "ROS_OWN_PARAMETERS",
    "alive",
    "descendants",
    "finite_number",
    "flat_parameters",
    "load_parameter_file",
    "node_specs",
    "parameter_problems",
    "yaml_aliases",
]

REPO = Path(__file__).resolve().parents[2]
LAUNCH_DIR = REPO / "launch"
#: Launch arguments without a default, per launch file, with a value that parses.
REQUIRED_ARGUMENTS: dict[str, dict[str, str]] = {
    "replay.launch.yaml": {"bag": "bags/any"},
    "bellows_hw.launch.yaml": {"calibration": str(REPO / "config" / "experiments" / "bellows.yaml")},
}
#: Parameters rclpy declares on every node (valid in any params file section).
ROS_OWN_PARAMETERS = frozenset({"use_sim_time", "start_type_description_service"})
_TYPES = {bool: (bool,), int: (int,), float: (float,), str: (str,)}


class _RclLoader(yaml.SafeLoader):
    """PyYAML's safe loader, reading ``2.0e6`` as a float as rcl does (YAML 1.1 wants ``2.0e+6``)."""


_RclLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)?\.?[0-9]+[eE][-+]?[0-9]+$|^[-+]?[0-9][0-9_]*\.[0-9]*(?:[eE][-+]?[0-9]+)?$"),
    list("-+0123456789."))


def load_parameter_file(path: Path) -> dict[str, Any]:
    """A ROS parameter file as rcl types its scalars (node or ``/**`` -> ``ros__parameters``)."""
    return yaml.load(path.read_text(encoding="utf-8"), Loader=_RclLoader)


def flat_parameters(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"a": {"b": 1}}`` -> ``{"a.b": 1}``, as rcl reads nested parameter groups."""
    flat: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(flat_parameters(value, name + "."))
        else:
            flat[name] = value
    return flat


def node_specs(executable: str) -> dict[str, ParameterSpec]:
    """The PARAMETERS table of the node module ``softinduct_ros.nodes.<executable>``, by name."""
    module = importlib.import_module(f"softinduct_ros.nodes.{executable}")
    return {spec.name: spec for spec in module.PARAMETERS}


def _type_problem(spec: ParameterSpec, value: Any) -> str | None:
    """rclpy refuses a value whose YAML type differs from the declared one (1 for a double)."""
    elements = value if spec.array else [value]
    if spec.array and not isinstance(value, list):
        return f"{spec.name} must be a list of {spec.kind.__name__}, got {value!r}"
    for element in elements:
        if isinstance(element, bool) != (spec.kind is bool) or not isinstance(element, _TYPES[spec.kind]):
            return f"{spec.name} must hold {spec.kind.__name__} values (rclpy does not convert), got {element!r}"
    return None


def parameter_problems(specs: Mapping[str, ParameterSpec], values: Mapping[str, Any]) -> list[str]:
    """Unknown names, wrong types and out-of-range values of ``values`` against ``specs``."""
    problems = []
    for name, value in values.items():
        spec = specs.get(name)
        if spec is None:
            if name not in ROS_OWN_PARAMETERS:
                problems.append(f"unknown parameter {name!r}")
            continue
        reason = _type_problem(spec, value) or spec.check(value)
        if reason:
            problems.append(reason)
    return problems


def yaml_aliases(path: Path) -> list[int]:
    """Lines of YAML anchors/aliases in ``path``: rcl's parser refuses them ("Will not support aliasing")."""
    with path.open(encoding="utf-8") as handle:
        return [token.start_mark.line + 1 for token in yaml.scan(handle)
                if isinstance(token, (yaml.AnchorToken, yaml.AliasToken))]


def _stat(pid: int) -> tuple[int, str, int] | None:
    """(parent pid, state, start time in clock ticks) of ``pid``, or None when it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2:].split()
    return int(fields[1]), fields[0], int(fields[19])


def _all_pids() -> Iterator[int]:
    return (int(entry) for entry in os.listdir("/proc") if entry.isdigit())


def descendants(root: int) -> set[tuple[int, int]]:
    """Every process below ``root`` now, as ``(pid, start time)`` (the start time tells a reused pid)."""
    parents: dict[int, list[tuple[int, int]]] = {}
    for pid in _all_pids():
        stat = _stat(pid)
        if stat is not None:
            parents.setdefault(stat[0], []).append((pid, stat[2]))
    found: set[tuple[int, int]] = set()
    pending = [root]
    while pending:
        for child in parents.get(pending.pop(), []):
            if child not in found:
                found.add(child)
                pending.append(child[0])
    return found


def alive(process: tuple[int, int]) -> bool:
    """True while that very process (same pid and start time) exists and is not a zombie."""
    stat = _stat(process[0])
    return stat is not None and stat[2] == process[1] and stat[1] != "Z"


def finite_number(text: str) -> bool:
    """True when ``text`` is a finite decimal number."""
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False
