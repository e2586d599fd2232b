"""``softinduct param``: inspect and change node parameters, like ``ros2 param``.

Verbs: ``list NODE``, ``get NODE NAME``, ``set NODE NAME VALUE``, ``describe NODE NAME...``,
``dump NODE [-o FILE]``, ``load NODE FILE``. They talk to the standard ``rcl_interfaces``
parameter services every ROS 2 node offers, from a short-lived node with a random name in the
``ROS_DOMAIN_ID`` of the environment. Every wait is bounded by ``--timeout`` (default 5 s): an
absent node gives ``node /x not found (no parameter services within 5 s)`` and status 1.

VALUE is read as YAML, as ``ros2 param set`` does (``1.5``, ``true``, ``[1, 2]``, anything else a
string). ``set`` prints ``Set parameter successful``, or ``Setting parameter failed: <reason>``
with the node's own reason and status 1. ``get`` of an unset parameter prints
``Parameter not set.`` with status 1. ``dump`` writes ``/node: ros__parameters:`` YAML (dotted
names nested), which ``--params-file`` and ``load`` accept; ``load`` applies the file's entries
for the node (and ``/**`` unless ``--no-use-wildcard``) one by one, skips read-only parameters
whose value is unchanged, and fails (status 1) if any parameter was refused.
"""

from __future__ import annotations

import argparse
import secrets
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from softinduct_ros.errors import InputFileError, SoftinductError
from softinduct_ros.paramfile import dump_parameters, nest_parameters

if TYPE_CHECKING:
    from rcl_interfaces.msg import Parameter as ParameterMsg
    from rcl_interfaces.msg import ParameterDescriptor, ParameterValue

# rclpy is imported where it is used, so the other ``softinduct`` commands start without it.

__all__ = ["ParameterClient", "ParameterServiceError", "register"]

# rcl_interfaces/msg/ParameterType values.
_NOT_SET = 0
_TYPE_NAMES = {
    _NOT_SET: "not set",
    1: "boolean",
    2: "integer",
    3: "double",
    4: "string",
    5: "byte array",
    6: "boolean array",
    7: "integer array",
    8: "double array",
    9: "string array",
}


class ParameterServiceError(SoftinductError, TimeoutError):
    """The node's parameter services are absent or did not answer in time."""


def _absolute(node_name: str) -> str:
    return node_name if node_name.startswith("/") else "/" + node_name


class ParameterClient:
    """Calls one node's parameter services from a private, short-lived rclpy context.

    Args:
        node_name: the target, ``/ns/name`` (a leading ``/`` is added when missing).
        timeout_s: bound of every wait (service discovery, each answer) [s].
    """

    def __init__(self, node_name: str, timeout_s: float) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from rclpy.signals import SignalHandlerOptions

        self._rclpy = rclpy
        self.target = _absolute(node_name)
        self.timeout_s = timeout_s
        self._context = Context()
        rclpy.init(args=[], context=self._context, signal_handler_options=SignalHandlerOptions.NO)
        self._node = Node(f"softinduct_param_{secrets.token_hex(4)}", context=self._context,
                          start_parameter_services=False, enable_rosout=False)
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self._node)

    def close(self) -> None:
        """Destroy the node and shut the private context down."""
        self._executor.shutdown()
        self._node.destroy_node()
        self._rclpy.try_shutdown(context=self._context)

    def call(self, service_type: Any, service: str, request: Any) -> Any:
        """Call ``<target>/<service>`` and return the response.

        Raises:
            ParameterServiceError: no such service, or no answer, within the timeout.
        """
        client = self._node.create_client(service_type, f"{self.target}/{service}")
        try:
            if not client.wait_for_service(timeout_sec=self.timeout_s):
                raise ParameterServiceError(
                    f"node {self.target} not found (no parameter services within {self.timeout_s:g} s); "
                    "check the full node name (/namespace/name) and that ROS_DOMAIN_ID matches the node's")
            future = client.call_async(request)
            self._executor.spin_until_future_complete(future, timeout_sec=self.timeout_s)
            if not future.done() or future.result() is None:
                raise ParameterServiceError(f"node {self.target} did not answer {service} within {self.timeout_s:g} s")
            return future.result()
        finally:
            self._node.destroy_client(client)

    def names(self) -> list[str]:
        """All parameter names, sorted."""
        from rcl_interfaces.srv import ListParameters

        return sorted(self.call(ListParameters, "list_parameters", ListParameters.Request()).result.names)

    def values(self, names: list[str]) -> list[ParameterValue]:
        """The values of ``names`` (type NOT_SET for unknown ones)."""
        from rcl_interfaces.srv import GetParameters

        return list(self.call(GetParameters, "get_parameters", GetParameters.Request(names=names)).values)

    def types(self, names: list[str]) -> list[int]:
        """The ``ParameterType`` of each of ``names``."""
        from rcl_interfaces.srv import GetParameterTypes

        return list(self.call(GetParameterTypes, "get_parameter_types", GetParameterTypes.Request(names=names)).types)

    def describe(self, names: list[str]) -> list[ParameterDescriptor]:
        """The descriptors of ``names``.

        Raises:
            SoftinductError: a name is not declared on the node.
        """
        from rcl_interfaces.srv import DescribeParameters

        descriptors = list(self.call(DescribeParameters, "describe_parameters",
                                     DescribeParameters.Request(names=names)).descriptors)
        if len(descriptors) != len(names):
            raise SoftinductError(f"node {self.target} does not declare all of {', '.join(names)}")
        return descriptors

    def set(self, parameters: list[ParameterMsg]) -> list[Any]:
        """Set each parameter (not atomically); one ``SetParametersResult`` per parameter."""
        from rcl_interfaces.srv import SetParameters

        return list(self.call(SetParameters, "set_parameters", SetParameters.Request(parameters=parameters)).results)


@contextmanager
def _client(args: argparse.Namespace) -> Iterator[ParameterClient]:
    client = ParameterClient(args.node, args.timeout)
    try:
        yield client
    finally:
        client.close()


def _format_get(value: ParameterValue, hide_type: bool) -> str:
    from rclpy.parameter import parameter_value_to_python

    python = parameter_value_to_python(value)
    if hide_type:
        return str(python)
    label = _TYPE_NAMES[value.type].split()[0].capitalize()
    plural = isinstance(python, list)
    return f"{label} {'values are' if plural else 'value is'}: {python}"


def _list(args: argparse.Namespace) -> int:
    with _client(args) as client:
        names = client.names()
        types = client.types(names) if args.param_type and names else []
    for index, name in enumerate(names):
        suffix = f" (type: {_TYPE_NAMES.get(types[index], '?')})" if types else ""
        print(f"  {name}{suffix}")
    return 0


def _get(args: argparse.Namespace) -> int:
    with _client(args) as client:
        value = client.values([args.name])[0]
    if value.type == _NOT_SET:
        print("Parameter not set.")
        return 1
    print(_format_get(value, args.hide_type))
    return 0


def _set(args: argparse.Namespace) -> int:
    from rcl_interfaces.msg import Parameter as ParameterMsg
    from rclpy.parameter import get_parameter_value

    parameter = ParameterMsg(name=args.name, value=get_parameter_value(args.value))
    with _client(args) as client:
        result = client.set([parameter])[0]
    if result.successful:
        print("Set parameter successful")
        return 0
    print("Setting parameter failed" + (f": {result.reason}" if result.reason else ""), file=sys.stderr)
    return 1


def _describe_lines(descriptor: ParameterDescriptor) -> list[str]:
    lines = [f"Parameter name: {descriptor.name}", f"  Type: {_TYPE_NAMES.get(descriptor.type, '?')}"]
    if descriptor.description:
        lines.append(f"  Description: {descriptor.description}")
    constraints = []
    if descriptor.read_only:
        constraints.append("Read only: true")
    if descriptor.dynamic_typing:
        constraints.append("Dynamic typing: true")
    for bound in list(descriptor.floating_point_range) + list(descriptor.integer_range):
        constraints += [f"Min value: {bound.from_value}", f"Max value: {bound.to_value}", f"Step: {bound.step}"]
    if descriptor.additional_constraints:
        constraints.append(f"Additional constraints: {descriptor.additional_constraints}")
    if constraints:
        lines.append("  Constraints:")
        lines += [f"    {line}" for line in constraints]
    return lines


def _describe(args: argparse.Namespace) -> int:
    with _client(args) as client:
        descriptors = client.describe(args.names)
    for descriptor in descriptors:
        print("\n".join(_describe_lines(descriptor)))
    return 0


def dump_document(node_name: str, names: list[str], values: list[ParameterValue]) -> dict[str, Any]:
    """The ``/node: ros__parameters: ...`` document for these parameters (dotted names nested)."""
    from rclpy.parameter import parameter_value_to_python

    flat = {name: parameter_value_to_python(value) for name, value in zip(names, values)
            if value.type != _NOT_SET}
    return {_absolute(node_name): {"ros__parameters": nest_parameters(flat)}}


def _dump(args: argparse.Namespace) -> int:
    with _client(args) as client:
        names = client.names()
        document = dump_document(client.target, names, client.values(names) if names else [])
    text = dump_parameters(document, sort_keys=True)
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
    else:
        print(text, end="")
    return 0


def _file_parameters(path: Path, node_name: str, use_wildcard: bool) -> dict[str, ParameterMsg]:
    from rclpy.parameter import parameter_dict_from_yaml_file

    if not path.is_file():
        raise InputFileError(f"parameter file {path} does not exist")
    try:
        return parameter_dict_from_yaml_file(str(path), use_wildcard, target_nodes=[_absolute(node_name)])
    except (RuntimeError, yaml.YAMLError, AttributeError, TypeError) as err:
        raise InputFileError(f"{path}: not a usable ROS parameter file for {_absolute(node_name)}: {err}") from err


def _unchanged_read_only(client: ParameterClient, parameters: dict[str, ParameterMsg]) -> set[str]:
    from rclpy.parameter import parameter_value_to_python

    names = [name for name in parameters if name in set(client.names())]
    if not names:
        return set()
    read_only = [d.name or n for d, n in zip(client.describe(names), names) if d.read_only]
    if not read_only:
        return set()
    current = client.values(read_only)
    return {name for name, value in zip(read_only, current)
            if parameter_value_to_python(value) == parameter_value_to_python(parameters[name].value)}


def _load(args: argparse.Namespace) -> int:
    parameters = _file_parameters(Path(args.file), args.node, not args.no_use_wildcard)
    with _client(args) as client:
        skipped = _unchanged_read_only(client, parameters)
        to_set = [p for name, p in parameters.items() if name not in skipped]
        results = client.set(to_set) if to_set else []
    for name in sorted(skipped):
        print(f"Parameter {name} is read-only and unchanged: skipped")
    failed = 0
    for parameter, result in zip(to_set, results):
        if result.successful:
            print(f"Set parameter {parameter.name} successful")
        else:
            failed += 1
            print(f"Set parameter {parameter.name} failed" + (f": {result.reason}" if result.reason else ""),
                  file=sys.stderr)
    return 1 if failed else 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``param`` and its verbs to the top-level parser."""
    parser = subparsers.add_parser("param", help="list/get/set/describe/dump/load node parameters (like ros2 param)")
    verbs = parser.add_subparsers(dest="param_command", metavar="VERB", required=True)
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("node", metavar="NODE", help="node name, e.g. /controller")
    common.add_argument("--timeout", type=float, default=5.0, metavar="S",
                        help="bound of each wait for the node [s] (default 5)")

    def verb(name: str, handler: Any, help_text: str) -> argparse.ArgumentParser:
        sub = verbs.add_parser(name, parents=[common], help=help_text)
        sub.set_defaults(func=handler)
        return sub

    verb("list", _list, "list the parameter names").add_argument(
        "--param-type", action="store_true", help="also show each type")
    get = verb("get", _get, "print one value")
    get.add_argument("name", metavar="NAME")
    get.add_argument("--hide-type", action="store_true", help="print the value only")
    set_ = verb("set", _set, "set one value (read as YAML)")
    set_.add_argument("name", metavar="NAME")
    set_.add_argument("value", metavar="VALUE")
    verb("describe", _describe, "show descriptors (type, description, ranges, read-only)").add_argument(
        "names", nargs="+", metavar="NAME")
    verb("dump", _dump, "write all values as a ROS parameter file").add_argument(
        "-o", "--output", metavar="FILE", help="write to FILE instead of stdout")
    load = verb("load", _load, "apply a ROS parameter file")
    load.add_argument("file", metavar="FILE")
    load.add_argument("--no-use-wildcard", action="store_true", help="ignore the file's /** entries")
