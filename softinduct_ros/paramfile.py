"""ROS 2 parameter files (``--params-file`` YAML): read, flatten, nest and write them.

One module for every reader and writer in softinduct (nodes, ``calibrate``, ``bag reprocess``,
``param dump``, the launcher, experiments), so they agree with each other and with rcl:

- a file maps node names (``calibration``, ``/calibration``, wildcards such as ``/**``) to
  ``ros__parameters:`` mappings; nested mappings are dotted names (``pid.kp``);
- sections that match a node apply in file order, a later one overriding an earlier one (rcl);
- a plain ``1e-6`` is a float, as rcl's parser reads it (PyYAML's YAML 1.1 resolver wants ``1.0e-6``);
- rcl refuses YAML anchors and aliases, so :func:`dump_parameters` never writes them.
"""

from __future__ import annotations

import fnmatch
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from softinduct_ros.errors import ConfigurationError, InputFileError

__all__ = [
    "dump_parameters",
    "flatten_parameters",
    "load_parameter_document",
    "nest_parameters",
    "node_parameters",
    "read_node_parameters",
]


class _ParameterLoader(yaml.SafeLoader):
    """Safe YAML, plus plain ``1e-6`` as a float."""


_ParameterLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float", re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))


class _NoAliasDumper(yaml.SafeDumper):
    """Writes a value shared by two keys twice instead of as an anchor and an alias."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


def load_parameter_document(path: Path | str) -> Mapping[str, Any]:
    """The parsed parameter file.

    Raises:
        InputFileError: the file is missing, unreadable or not YAML.
        ConfigurationError: the YAML is not a mapping of node names.
    """
    try:
        document = yaml.load(Path(path).read_text(encoding="utf-8"), Loader=_ParameterLoader)  # a SafeLoader subclass
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as err:
        raise InputFileError(f"cannot read parameter file {path}: {str(err).splitlines()[0]}") from err
    if not isinstance(document, Mapping):
        raise ConfigurationError(f"{path} is not a ROS parameter file (node_name: ros__parameters: ...)")
    return document


def _matches(section: str, node_name: str) -> bool:
    """Whether section key ``section`` applies to the node ``node_name`` (``name`` or ``/ns/name``)."""
    full = "/" + node_name.lstrip("/")
    return fnmatch.fnmatchcase(full, "/" + str(section).lstrip("/"))


def node_parameters(document: Mapping[str, Any], node_name: str, source: str = "the parameter file") -> dict[str, Any]:
    """The flat (dotted) parameters that ``document`` gives ``node_name``, sections merged in file order.

    Raises:
        ConfigurationError: a matching section has no ``ros__parameters:`` mapping.
    """
    values: dict[str, Any] = {}
    for key, section in document.items():
        if not _matches(key, node_name):
            continue
        parameters = section.get("ros__parameters") if isinstance(section, Mapping) else None
        if not isinstance(parameters, Mapping):
            raise ConfigurationError(f"{source}: section {key!r} has no 'ros__parameters:' mapping")
        values.update(flatten_parameters(parameters))
    return values


def read_node_parameters(path: Path | str, node_name: str) -> dict[str, Any]:
    """:func:`node_parameters` of the file at ``path`` (errors as :func:`load_parameter_document`)."""
    return node_parameters(load_parameter_document(path), node_name, str(path))


def flatten_parameters(nested: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested mappings as dotted names: ``{"pid": {"kp": 1}}`` -> ``{"pid.kp": 1}``."""
    flat: dict[str, Any] = {}
    for key, value in nested.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flatten_parameters(value, f"{name}."))
        else:
            flat[name] = value
    return flat


def nest_parameters(parameters: Mapping[str, Any]) -> dict[str, Any]:
    """Group dotted names as ROS parameter files do: ``{"pid.kp": 1}`` -> ``{"pid": {"kp": 1}}``.

    Tuples become lists. A name that is both a value and a group (``a`` and ``a.b``) keeps its
    dotted form at the top level, which ROS reads the same way.
    """
    nested: dict[str, Any] = {}
    for name, value in sorted(parameters.items()):
        *groups, leaf = name.split(".")
        target: Any = nested
        for group in groups:
            target = target.setdefault(group, {}) if isinstance(target, dict) else None
        if not isinstance(target, dict) or leaf in target:
            target, leaf = nested, name
        target[leaf] = list(value) if isinstance(value, tuple) else value
    return nested


def dump_parameters(document: Mapping[str, Any], sort_keys: bool = False) -> str:
    """YAML text of a parameter document (block style, no anchors or aliases, keys in order)."""
    return yaml.dump(dict(document), Dumper=_NoAliasDumper, default_flow_style=False, sort_keys=sort_keys)
