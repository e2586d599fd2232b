"""Declarative ROS parameters: one spec per parameter gives its descriptor, its checks and docs.

Every node lists its parameters as :class:`ParameterSpec` values. :class:`ParameterTable`
declares them with full descriptors (description with unit, ranges, read-only for structural
ones), checks the values loaded from ``--params-file`` at start-up (an invalid one raises
:class:`~softinduct_ros.errors.ConfigurationError` naming the parameter, so the process exits
before doing anything), and validates runtime updates atomically: a set request containing one
invalid value is rejected whole with the reason and changes nothing.

rclpy silently ignores a ``--params-file`` key (or ``-p`` override) that the node never
declares, so a typo (``k_p`` for ``kp``) would be dropped without a word. The table refuses it:
any override left undeclared once the specs are declared raises :class:`UnknownParameterError`
with the closest declared names (``use_sim_time`` and the other parameters rclpy declares
itself are declared by then, so they pass).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.exceptions import ParameterException, ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter

from softinduct_ros.errors import ConfigurationError

__all__ = ["ParameterSpec", "ParameterTable", "UnknownParameterError", "undeclared_overrides"]

Value = Any
# A cross-parameter check: gets the would-be values of all parameters, returns a reason or None.
Consistency = Callable[[Mapping[str, Value]], "str | None"]

_TYPES: dict[type, Parameter.Type] = {
    bool: Parameter.Type.BOOL,
    int: Parameter.Type.INTEGER,
    float: Parameter.Type.DOUBLE,
    str: Parameter.Type.STRING,
}
_ARRAY_TYPES: dict[type, Parameter.Type] = {
    bool: Parameter.Type.BOOL_ARRAY,
    int: Parameter.Type.INTEGER_ARRAY,
    float: Parameter.Type.DOUBLE_ARRAY,
    str: Parameter.Type.STRING_ARRAY,
}


class UnknownParameterError(ConfigurationError):
    """A node was given parameters it does not declare (a typo in a params file or ``-p``).

    Attributes:
        node_name: the node's fully qualified name.
        names: the undeclared names, sorted.
    """

    def __init__(self, node_name: str, names: Sequence[str], declared: Iterable[str]) -> None:
        self.node_name, self.names = node_name, tuple(names)
        known = sorted(declared)
        parts = []
        for name in self.names:
            close = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
            parts.append(f"{name!r}" + (f" (did you mean {close[0]!r}?)" if close else ""))
        super().__init__(f"node {node_name}: unknown parameter {', '.join(parts)}: the node does not declare "
                         "it; correct or remove it (docs/nodes.md lists every node's parameters)")


def undeclared_overrides(node: Node) -> list[str]:
    """Names given to ``node`` as overrides (params files, ``-p``, ``parameter_overrides``) that it
    has not declared. rclpy keeps them in ``Node._parameter_overrides`` (no public accessor; filled
    in ``Node.__init__`` from the context's and the node's arguments plus the constructor's list)."""
    overrides = getattr(node, "_parameter_overrides", {})
    return sorted(name for name in overrides if not node.has_parameter(name))


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter: name, type, default, documentation and the checks its values must pass.

    Attributes:
        name: parameter name (dots allowed for groups, e.g. ``pid.kp``).
        kind: element type: ``bool``, ``int``, ``float`` or ``str``.
        default: default value (a list for arrays).
        description: what it does; shown by ``ros2 param describe`` and in the README.
        unit: SI unit of the value (``""`` when dimensionless).
        array: True for a list parameter.
        read_only: structural or safety parameters that cannot change at runtime.
        min_value, max_value: inclusive bounds of the value (of every element for arrays).
        choices: allowed values of a string parameter.
        min_length: minimum number of elements of an array.
    """

    name: str
    kind: type
    default: Value
    description: str
    unit: str = ""
    array: bool = False
    read_only: bool = False
    min_value: float | None = None
    max_value: float | None = None
    choices: tuple[str, ...] = ()
    min_length: int = 0

    @property
    def parameter_type(self) -> Parameter.Type:
        """The rclpy parameter type."""
        return (_ARRAY_TYPES if self.array else _TYPES)[self.kind]

    def descriptor(self) -> ParameterDescriptor:
        """The ROS parameter descriptor (description, ranges, read-only)."""
        text = self.description + (f" [{self.unit}]" if self.unit else "")
        if self.choices:
            text += f" (one of: {', '.join(self.choices)})"
        descriptor = ParameterDescriptor(
            name=self.name, type=int(self.parameter_type), description=text, read_only=self.read_only
        )
        if not self.array and self.kind in (int, float) and self.min_value is not None and self.max_value is not None:
            if self.kind is int:
                descriptor.integer_range = [IntegerRange(
                    from_value=int(self.min_value), to_value=int(self.max_value), step=0)]
            else:
                descriptor.floating_point_range = [FloatingPointRange(
                    from_value=float(self.min_value), to_value=float(self.max_value), step=0.0)]
        return descriptor

    def check(self, value: Value) -> str | None:
        """Return why ``value`` is not acceptable, or None when it is."""
        values = list(value) if self.array else [value]
        if self.array and len(values) < self.min_length:
            return f"{self.name} needs at least {self.min_length} element(s), got {len(values)}"
        for element in values:
            reason = self._check_element(element)
            if reason:
                return reason
        return None

    def _check_element(self, element: Value) -> str | None:
        if self.kind in (int, float):
            if self.kind is float and not math.isfinite(float(element)):
                return f"{self.name} must be finite, got {element}"
            if self.min_value is not None and element < self.min_value:
                return f"{self.name} = {element} is below its minimum {self.min_value} {self.unit}".rstrip()
            if self.max_value is not None and element > self.max_value:
                return f"{self.name} = {element} is above its maximum {self.max_value} {self.unit}".rstrip()
        if self.choices and element not in self.choices:
            return f"{self.name} = {element!r} is not one of {', '.join(self.choices)}"
        return None


class ParameterTable:
    """Declares a node's parameters and keeps their current, validated values.

    Args:
        node: the node to declare on.
        specs: its parameter specs.
        consistency: optional cross-parameter checks run on every (would-be) full set of values.
        on_change: called with the names that changed after an update was accepted.
    """

    def __init__(
        self,
        node: Node,
        specs: Iterable[ParameterSpec],
        consistency: Sequence[Consistency] = (),
        on_change: Callable[[set[str]], None] | None = None,
    ) -> None:
        self._node = node
        self._specs = {spec.name: spec for spec in specs}
        self._consistency = tuple(consistency)
        self._on_change = on_change
        self._values: dict[str, Value] = {}
        for spec in self._specs.values():
            self._values[spec.name] = self._declare(spec)
        unknown = undeclared_overrides(node)
        if unknown:
            raise UnknownParameterError(node.get_fully_qualified_name(), unknown, node.list_parameters([], 0).names)
        reason = self._validate(self._values)
        if reason:
            raise ConfigurationError(f"node {node.get_fully_qualified_name()}: {reason}")
        node.add_on_set_parameters_callback(self._on_set)
        node.add_post_set_parameters_callback(self._after_set)

    @property
    def specs(self) -> Mapping[str, ParameterSpec]:
        """The specs by name."""
        return self._specs

    def __getitem__(self, name: str) -> Value:
        return self._values[name]

    def values(self) -> dict[str, Value]:
        """A copy of all current values."""
        return dict(self._values)

    def _declare(self, spec: ParameterSpec) -> Value:
        # An empty list has no type of its own: declare by type, then read back.
        default = spec.parameter_type if spec.array and not spec.default else spec.default
        try:
            self._node.declare_parameter(spec.name, default, spec.descriptor())
        except (ParameterException, TypeError, ValueError) as err:
            raise ConfigurationError(
                f"node {self._node.get_fully_qualified_name()}: parameter {spec.name} "
                f"({spec.parameter_type.name.lower()}): {_first_line(err)}") from err
        try:
            value = self._node.get_parameter(spec.name).value
        except ParameterUninitializedException:
            self._node.set_parameters([Parameter(spec.name, spec.parameter_type, [])])
            value = []
        return self._coerce(spec, value)

    @staticmethod
    def _coerce(spec: ParameterSpec, value: Value) -> Value:
        if spec.array:
            return [spec.kind(v) for v in value]
        return spec.kind(value)

    def _validate(self, values: Mapping[str, Value]) -> str | None:
        for name, value in values.items():
            reason = self._specs[name].check(value)
            if reason:
                return reason
        for check in self._consistency:
            reason = check(values)
            if reason:
                return reason
        return None

    def _on_set(self, parameters: list[Parameter]) -> SetParametersResult:
        proposed = dict(self._values)
        for parameter in parameters:
            spec = self._specs.get(parameter.name)
            if spec is None:
                continue  # e.g. use_sim_time: rclpy handles it
            if parameter.type_ != spec.parameter_type:
                return SetParametersResult(successful=False, reason=(
                    f"{spec.name} must be of type {spec.parameter_type.name.lower()}, "
                    f"got {parameter.type_.name.lower()}"))
            proposed[spec.name] = self._coerce(spec, parameter.value)
        reason = self._validate(proposed)
        return SetParametersResult(successful=reason is None, reason=reason or "")

    def _after_set(self, parameters: list[Parameter]) -> None:
        changed = {p.name for p in parameters if p.name in self._specs}
        for name in changed:
            self._values[name] = self._coerce(self._specs[name], self._node.get_parameter(name).value)
        if changed and self._on_change is not None:
            self._on_change(changed)


def _first_line(err: Exception) -> str:
    text = str(err).strip()
    return text.splitlines()[0] if text else type(err).__name__
