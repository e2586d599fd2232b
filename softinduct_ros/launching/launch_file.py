"""Parser of ROS 2 YAML launch files (the subset ``ros2 launch`` accepts that a node graph needs).

A file is ``launch:`` followed by a list of entries, each a one-key mapping:

- ``arg``: ``name``, ``default``, ``description``, ``choices`` (list of ``{value}``).
- ``let``: ``name``, ``value`` (a variable for ``$(var ...)``).
- ``node`` (launch_ros): ``pkg``, ``exec``, ``name``, ``namespace``, ``exec_name`` (output label),
  ``param`` (list of ``{name, value}``, ``{name, param: [...]}`` nested groups, ``{from: FILE}``),
  ``remap`` (list of ``{from, to}``), ``args`` and ``ros_args`` (strings split like a shell),
  ``env`` (list of ``{name, value}``), ``launch-prefix``, ``output`` (``screen``/``log``/``both``/
  ``own_log``: accepted, all output goes to the screen prefixed with the node's label),
  ``respawn``, ``respawn_delay`` and ``on_exit: shutdown`` -- the YAML form of ROS 1's
  ``required="true"``: when that node ends, the whole launch shuts down.
- ``include``: ``file``, ``arg`` (list of ``{name, value}``); the included file sees the
  includer's variables plus these arguments, and its own variables do not leak back.
- ``group``: ``scoped`` (default true), ``forwarding`` (default true), ``keep`` (list of
  ``{name, value}``), ``children`` (entries); namespace a group with a
  ``push-ros-namespace: {namespace: NS}`` child (``push_ros_namespace`` also accepted).
- every entry accepts ``if`` / ``unless`` (``true``/``false``/``1``/``0`` after substitution).

Everything is checked while parsing, before any process starts: an unknown entry or key, a
missing file, an unknown package or executable, an undefined ``$(var)``, an unknown or missing
launch argument and malformed YAML are reported as ``FILE:LINE: message``.

Semantics follow launch/launch_ros: a string parameter value is substituted and then read as
YAML (``"$(var rate)"`` becomes a number; a string that looks like a number cannot be passed
inline, use a parameter file); list elements are substituted but not re-read; ints mixed with
floats in a list become floats. Inline parameters override ``from`` files (they come after them
on the command line); scalars become ``-p name:=value``, lists go to one generated
``/**: ros__parameters:`` file so their types survive.
"""

from __future__ import annotations

import math
import os
import re
import shlex
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, replace
from enum import Enum
from pathlib import Path
from typing import Any

import yaml

from softinduct_ros.launching.errors import LaunchError, LaunchFileError
from softinduct_ros.launching.executables import Executable, PackageIndex
from softinduct_ros.launching.substitution import SubstitutionContext, substitute
from softinduct_ros.launching.yaml_lines import LocatedList, LocatedMap, load_located
from softinduct_ros.paramfile import dump_parameters, nest_parameters

__all__ = [
    "BUILTIN_ARGUMENTS",
    "LaunchArgument",
    "LaunchDescription",
    "Location",
    "NodeLaunch",
    "OnExit",
    "Output",
    "declared_arguments",
    "load_launch_file",
]

Scalar = bool | int | float | str
ParameterValue = Scalar | tuple[Scalar, ...]

# Launch configurations the launcher itself reads (as ``ros2 launch`` does): never "unknown".
BUILTIN_ARGUMENTS = ("sigterm_timeout", "sigkill_timeout")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_CONDITION_KEYS = ("if", "unless")
_NODE_KEYS = ("pkg", "exec", "name", "namespace", "exec_name", "param", "remap", "args", "ros_args",
              "env", "launch-prefix", "output", "respawn", "respawn_delay", "on_exit")
_OUTPUTS = ("screen", "log", "both", "own_log")


class OnExit(Enum):
    """What the launch does when a node ends by itself."""

    CONTINUE = "continue"  # the others keep running (default)
    SHUTDOWN = "shutdown"  # ``on_exit: shutdown``: the launch shuts down (a required node)


class Output(Enum):
    """The ``output`` attribute (accepted for compatibility; output is always shown)."""

    SCREEN = "screen"
    LOG = "log"
    BOTH = "both"
    OWN_LOG = "own_log"


@dataclass(frozen=True)
class Location:
    """A place in a launch file."""

    file: Path
    line: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}"


@dataclass(frozen=True)
class LaunchArgument:
    """A declared launch argument (``arg``); ``default`` None means it is required."""

    name: str
    default: str | None
    description: str
    choices: tuple[str, ...]
    location: Location


def _format_scalar(value: Scalar) -> str:
    """A value as ROS YAML on the command line; strings quoted so they stay strings."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    return "'" + value.replace("'", "''") + "'"


@dataclass(frozen=True)
class NodeLaunch:
    """One node to start, with everything resolved.

    Attributes:
        label: unique name for output prefixes and ``--until-exit`` (node name, else
            ``exec_name``, else the executable; ``-2``, ``-3`` appended to duplicates).
        executable: the resolved executable.
        name, namespace: ``__node`` / ``__ns`` remaps (None: the node's own default).
        arguments: non-ROS arguments (``args``).
        parameter_files: ``from`` parameter files, in order.
        parameters: inline parameters, dotted names; lists as tuples.
        remappings: ``(from, to)`` pairs.
        ros_arguments: extra arguments after ``--ros-args`` (``ros_args``).
        environment: extra environment variables.
        prefix: ``launch-prefix`` words.
        output: the ``output`` attribute.
        on_exit: what its ending does to the launch.
        respawn, respawn_delay_s: restart it when it ends (not during shutdown) [s].
        location: where it is declared.
    """

    label: str
    executable: Executable
    name: str | None = None
    namespace: str | None = None
    arguments: tuple[str, ...] = ()
    parameter_files: tuple[Path, ...] = ()
    parameters: tuple[tuple[str, ParameterValue], ...] = ()
    remappings: tuple[tuple[str, str], ...] = ()
    ros_arguments: tuple[str, ...] = ()
    environment: tuple[tuple[str, str], ...] = ()
    prefix: tuple[str, ...] = ()
    output: Output = Output.SCREEN
    on_exit: OnExit = OnExit.CONTINUE
    respawn: bool = False
    respawn_delay_s: float = 0.0
    location: Location | None = None

    @property
    def fully_qualified_name(self) -> str | None:
        """``/ns/name`` when the name is set by the launch file, else None."""
        if self.name is None:
            return None
        return (self.namespace or "").rstrip("/") + "/" + self.name

    @property
    def generated_parameters(self) -> dict[str, Any] | None:
        """The ``/**: ros__parameters:`` content for list parameters, or None when there are none."""
        lists = {name: value for name, value in self.parameters if isinstance(value, tuple)}
        return {"/**": {"ros__parameters": nest_parameters(lists)}} if lists else None

    def write_generated_parameters(self, directory: Path) -> Path | None:
        """Write :attr:`generated_parameters` into ``directory``; return its path (None if none)."""
        content = self.generated_parameters
        if content is None:
            return None
        path = directory / f"{self.label}.params.yaml"
        path.write_text(dump_parameters(content), encoding="utf-8")
        return path

    def command_line(self, generated_parameter_file: Path | None = None) -> tuple[str, ...]:
        """The full argv: prefix, executable, args, then ``--ros-args`` remaps and parameters.

        Raises:
            LaunchError: the node has list parameters but no generated file was given.
        """
        if (self.generated_parameters is None) != (generated_parameter_file is None):
            raise LaunchError(f"node {self.label}: pass the file written by write_generated_parameters()")
        ros: list[str] = []
        if self.name is not None:
            ros += ["-r", f"__node:={self.name}"]
        if self.namespace is not None:
            ros += ["-r", f"__ns:={self.namespace}"]
        for path in self.parameter_files:
            ros += ["--params-file", str(path)]
        if generated_parameter_file is not None:
            ros += ["--params-file", str(generated_parameter_file)]
        for name, value in self.parameters:
            if not isinstance(value, tuple):
                ros += ["-p", f"{name}:={_format_scalar(value)}"]
        for source, target in self.remappings:
            ros += ["-r", f"{source}:={target}"]
        ros += self.ros_arguments
        tail = ["--ros-args", *ros] if ros else []
        return (*self.prefix, *self.executable.command, *self.arguments, *tail)


@dataclass(frozen=True)
class LaunchDescription:
    """The parsed launch: the declared arguments and the nodes to start, in file order."""

    file: Path
    arguments: tuple[LaunchArgument, ...]
    variables: Mapping[str, str]
    nodes: tuple[NodeLaunch, ...]

    def node(self, label_or_name: str) -> NodeLaunch:
        """The node with this label or node name.

        Raises:
            LaunchError: no such node (the message lists the labels).
        """
        for node in self.nodes:
            if label_or_name in (node.label, node.name, node.fully_qualified_name):
                return node
        labels = ", ".join(n.label for n in self.nodes) or "none"
        raise LaunchError(f"no node {label_or_name!r} in {self.file} (nodes: {labels})")

    def with_shutdown_on_exit(self, labels: tuple[str, ...]) -> LaunchDescription:
        """A copy where the given nodes end the launch when they end (``--until-exit``)."""
        chosen = {self.node(label).label for label in labels}
        nodes = tuple(replace(n, on_exit=OnExit.SHUTDOWN) if n.label in chosen else n for n in self.nodes)
        return replace(self, nodes=nodes)


@dataclass
class _Scope:
    variables: dict[str, str]
    namespace: str = ""


@dataclass
class _File:
    path: Path
    declared: set[str] = field(default_factory=set)


def _error(file: Path, line: int, message: str) -> LaunchFileError:
    return LaunchFileError(f"{file}:{line}: {message}")


class _Entry:
    """The body of one entry, with checked, substituted access to its keys."""

    def __init__(self, kind: str, body: Any, line: int, parser: _Parser, file: _File, scope: _Scope) -> None:
        if not isinstance(body, LocatedMap):
            raise _error(file.path, line, f"'{kind}' needs a mapping of attributes, got {body!r}")
        self.kind, self.body, self.parser, self.file, self.scope = kind, body, parser, file, scope

    def error(self, key: str | None, message: str) -> LaunchFileError:
        line = self.body.line_of(key) if key is not None else self.body.line
        return _error(self.file.path, line, f"{self.kind}: {message}")

    def check_keys(self, allowed: tuple[str, ...]) -> None:
        allowed = allowed + _CONDITION_KEYS
        for key in self.body:
            if key not in allowed:
                raise self.error(key, f"unknown key {key!r} (allowed: {', '.join(allowed)})")

    def substitute(self, key: str | None, text: str) -> str:
        context = SubstitutionContext(self.scope.variables, self.parser.environ, self.file.path,
                                      self.parser.index.share_directory, self.parser.index.package_prefix)
        try:
            return substitute(text, context)
        except LaunchError as err:
            raise self.error(key, str(err)) from err

    def text(self, key: str, default: str | None = None, required: bool = False) -> str | None:
        if key not in self.body:
            if required:
                raise self.error(None, f"missing required key {key!r}")
            return default
        value = self.body[key]
        if isinstance(value, bool):
            value = "true" if value else "false"
        if not isinstance(value, (str, int, float)):
            raise self.error(key, f"{key!r} must be a string or number, got {value!r}")
        return self.substitute(key, str(value))

    def flag(self, key: str, default: bool) -> bool:
        text = self.text(key)
        if text is None:
            return default
        if text.strip().lower() in ("true", "1"):
            return True
        if text.strip().lower() in ("false", "0"):
            return False
        raise self.error(key, f"{key!r} must be true or false, got {text!r}")

    def items(self, key: str) -> Iterator[_Entry]:
        value = self.body.get(key)
        if value is None:
            return
        if not isinstance(value, LocatedList):
            raise self.error(key, f"{key!r} must be a list of mappings, got {value!r}")
        for item, line in zip(value, value.item_lines):
            yield _Entry(f"{self.kind} {key}", item, line, self.parser, self.file, self.scope)

    def enabled(self) -> bool:
        return self.flag("if", True) and not self.flag("unless", False)


def _push_namespace(current: str, pushed: str) -> str:
    """launch_ros namespace composition: absolute replaces, relative appends."""
    pushed = pushed.strip()
    combined = pushed if pushed.startswith("/") or not current else f"{current}/{pushed}"
    combined = "/" + "/".join(part for part in combined.split("/") if part)
    return combined


def _check_namespace(entry: _Entry, key: str, namespace: str) -> None:
    for token in namespace.strip("/").split("/"):
        if token and not _NAME.match(token):
            raise entry.error(key, f"invalid namespace {namespace!r}: each part must match [A-Za-z_][A-Za-z0-9_]*")


class _Parser:
    def __init__(self, index: PackageIndex, environ: Mapping[str, str]) -> None:
        self.index = index
        self.environ = environ
        self.nodes: list[NodeLaunch] = []
        self.arguments: list[LaunchArgument] = []
        self.stack: list[Path] = []

    def parse_file(self, path: Path, scope: _Scope, included_from: str) -> _File:
        resolved = path.resolve()
        if resolved in self.stack:
            raise LaunchFileError(f"{included_from}: include cycle: {' -> '.join(map(str, self.stack))} -> {path}")
        file = _File(path)
        entries = self._load(path, included_from)
        self.stack.append(resolved)
        for entry, line in zip(entries, entries.item_lines):
            self.entry(entry, line, file, scope)
        self.stack.pop()
        return file

    @staticmethod
    def _load(path: Path, included_from: str) -> LocatedList:
        if not path.is_file():
            raise LaunchFileError(f"{included_from}: launch file {path} does not exist")
        try:
            document = load_located(path)
        except yaml.YAMLError as err:
            mark = getattr(err, "problem_mark", None)
            line = mark.line + 1 if mark is not None else 1
            problem = getattr(err, "problem", None) or str(err)
            raise _error(path, line, f"malformed YAML: {problem}") from err
        if not isinstance(document, LocatedMap) or "launch" not in document:
            raise _error(path, 1, "a YAML launch file must start with 'launch:' followed by a list of entries")
        for key in document:
            if key != "launch":
                raise _error(path, document.line_of(key), f"unknown top-level key {key!r} (only 'launch')")
        entries = document["launch"]
        if entries is None:
            entries = LocatedList()
            entries.item_lines = []
        if not isinstance(entries, LocatedList):
            raise _error(path, document.line_of("launch"), "'launch' must be a list of entries")
        return entries

    def entry(self, raw: Any, line: int, file: _File, scope: _Scope) -> None:
        handlers = {"arg": self.arg, "let": self.let, "node": self.node, "include": self.include,
                    "group": self.group, "push-ros-namespace": self.push_namespace,
                    "push_ros_namespace": self.push_namespace}
        if not isinstance(raw, LocatedMap) or len(raw) != 1:
            raise _error(file.path, line, f"each entry must be a mapping with one key (one of: {', '.join(handlers)})")
        kind, body = next(iter(raw.items()))
        if kind not in handlers:
            raise _error(file.path, line, f"unknown entry {kind!r} (supported: {', '.join(handlers)})")
        entry = _Entry(kind, body, raw.line_of(kind), self, file, scope)
        if entry.enabled():
            handlers[kind](entry)

    def arg(self, entry: _Entry) -> None:
        entry.check_keys(("name", "default", "description", "choices"))
        name = entry.text("name", required=True) or ""
        choices = tuple(choice.text("value", required=True) or "" for choice in entry.items("choices"))
        default = entry.text("default")
        entry.file.declared.add(name)
        self.arguments.append(LaunchArgument(name, default, entry.text("description", "") or "", choices,
                                             Location(entry.file.path, entry.body.line)))
        if name not in entry.scope.variables:
            if default is None:
                raise entry.error("name", f"launch argument {name!r} is required (no default): pass {name}:=VALUE")
            entry.scope.variables[name] = default
        value = entry.scope.variables[name]
        if choices and value not in choices:
            raise entry.error("choices", f"launch argument {name!r} = {value!r} is not one of {', '.join(choices)}")

    def let(self, entry: _Entry) -> None:
        entry.check_keys(("name", "value"))
        name = entry.text("name", required=True) or ""
        entry.scope.variables[name] = entry.text("value", required=True) or ""

    def push_namespace(self, entry: _Entry) -> None:
        entry.check_keys(("namespace",))
        namespace = _push_namespace(entry.scope.namespace, entry.text("namespace", required=True) or "")
        _check_namespace(entry, "namespace", namespace)
        entry.scope.namespace = namespace

    def group(self, entry: _Entry) -> None:
        entry.check_keys(("scoped", "forwarding", "keep", "children"))
        scoped, forwarding = entry.flag("scoped", True), entry.flag("forwarding", True)
        if not scoped:
            inner = entry.scope
        elif forwarding:
            inner = _Scope(dict(entry.scope.variables), entry.scope.namespace)
        else:
            inner = _Scope({}, entry.scope.namespace)
        for kept in entry.items("keep"):
            inner.variables[kept.text("name", required=True) or ""] = kept.text("value", required=True) or ""
        children = entry.body.get("children")
        if not isinstance(children, LocatedList):
            raise entry.error("children", "'children' must be a list of entries")
        for child, line in zip(children, children.item_lines):
            self.entry(child, line, entry.file, inner)

    def include(self, entry: _Entry) -> None:
        entry.check_keys(("file", "arg"))
        path = Path(entry.text("file", required=True) or "")
        variables = dict(entry.scope.variables)
        passed: dict[str, int] = {}
        for arg in entry.items("arg"):
            name = arg.text("name", required=True) or ""
            variables[name] = arg.text("value", required=True) or ""
            passed[name] = arg.body.line
        where = f"{entry.file.path}:{entry.body.line_of('file')}"
        included = self.parse_file(path, _Scope(variables, entry.scope.namespace), where)
        for name, line in passed.items():
            if name not in included.declared:
                declared = ", ".join(sorted(included.declared)) or "none"
                raise _error(entry.file.path, line,
                             f"include passes argument {name!r} that {path} does not declare (it declares: {declared})")
        entry.file.declared |= included.declared

    def node(self, entry: _Entry) -> None:
        entry.check_keys(_NODE_KEYS)
        package = entry.text("pkg", required=True) or ""
        executable_name = entry.text("exec", required=True) or ""
        try:
            executable = self.index.executable(package, executable_name)
        except LaunchError as err:
            raise entry.error("exec", str(err)) from err
        name = entry.text("name")
        if name is not None and not _NAME.match(name):
            raise entry.error("name", f"invalid node name {name!r}: it must match [A-Za-z_][A-Za-z0-9_]*")
        files, parameters = self._parameters(entry)
        self.nodes.append(NodeLaunch(
            label=entry.text("exec_name") or name or executable_name,
            executable=executable,
            name=name,
            namespace=self._node_namespace(entry),
            arguments=tuple(shlex.split(entry.text("args", "") or "")),
            parameter_files=files,
            parameters=parameters,
            remappings=tuple((r.text("from", required=True) or "", r.text("to", required=True) or "")
                             for r in entry.items("remap")),
            ros_arguments=tuple(shlex.split(entry.text("ros_args", "") or "")),
            environment=tuple((e.text("name", required=True) or "", e.text("value", required=True) or "")
                              for e in entry.items("env")),
            prefix=tuple(shlex.split(entry.text("launch-prefix", "") or "")),
            output=self._output(entry),
            on_exit=self._on_exit(entry),
            respawn=entry.flag("respawn", False),
            respawn_delay_s=self._respawn_delay(entry),
            location=Location(entry.file.path, entry.body.line),
        ))

    @staticmethod
    def _node_namespace(entry: _Entry) -> str | None:
        own = entry.text("namespace")
        if own is None and not entry.scope.namespace:
            return None
        namespace = _push_namespace(entry.scope.namespace, own or "")
        _check_namespace(entry, "namespace", namespace)
        return namespace

    @staticmethod
    def _output(entry: _Entry) -> Output:
        text = entry.text("output", "screen") or "screen"
        if text not in _OUTPUTS:
            raise entry.error("output", f"output must be one of {', '.join(_OUTPUTS)}, got {text!r}")
        return Output(text)

    @staticmethod
    def _on_exit(entry: _Entry) -> OnExit:
        text = entry.text("on_exit")
        if text is None:
            return OnExit.CONTINUE
        if text != "shutdown":
            raise entry.error("on_exit", f"on_exit supports only 'shutdown' (end the launch when this node ends), got {text!r}")
        return OnExit.SHUTDOWN

    @staticmethod
    def _respawn_delay(entry: _Entry) -> float:
        text = entry.text("respawn_delay", "0") or "0"
        try:
            delay = float(text)
        except ValueError:
            delay = math.nan
        if not math.isfinite(delay) or delay < 0:
            raise entry.error("respawn_delay", f"respawn_delay must be a number of seconds >= 0, got {text!r}")
        return delay

    def _parameters(self, entry: _Entry) -> tuple[tuple[Path, ...], tuple[tuple[str, ParameterValue], ...]]:
        files: list[Path] = []
        inline: dict[str, ParameterValue] = {}
        for item in entry.items("param"):
            if "from" in item.body:
                item.check_keys(("from",))
                files.append(self._parameter_file(item))
            else:
                self._inline_parameter(item, "", inline)
        return tuple(files), tuple(inline.items())

    @staticmethod
    def _parameter_file(item: _Entry) -> Path:
        path = Path(item.text("from", required=True) or "")
        if not path.is_file():
            raise item.error("from", f"parameter file {path} does not exist")
        try:
            content = yaml.safe_load(path.read_text(encoding="utf-8"))
        except yaml.YAMLError as err:
            raise item.error("from", f"parameter file {path} is malformed YAML: {err}") from err
        if not isinstance(content, dict):
            raise item.error("from", f"parameter file {path} is not a ROS parameter file (NODE: ros__parameters: ...)")
        return path

    def _inline_parameter(self, item: _Entry, group: str, out: dict[str, ParameterValue]) -> None:
        item.check_keys(("name", "value", "param"))
        name = group + (item.text("name", required=True) or "")
        if ("value" in item.body) == ("param" in item.body):
            raise item.error("name", f"parameter {name!r} needs exactly one of 'value' or nested 'param'")
        if "param" in item.body:
            for child in item.items("param"):
                self._inline_parameter(child, name + ".", out)
            return
        out[name] = _parameter_value(item, name, item.body["value"])


def _parameter_value(item: _Entry, name: str, raw: Any) -> ParameterValue:
    if isinstance(raw, (bool, int, float)):
        return raw
    if isinstance(raw, str):
        text = item.substitute("value", raw)
        try:
            parsed = yaml.safe_load(text)
        except yaml.YAMLError:
            return text
        if parsed is None:
            return ""
        if isinstance(parsed, (bool, int, float, str)):
            return parsed
        return _list_value(item, name, parsed) if isinstance(parsed, list) else text
    if isinstance(raw, list):
        elements = [item.substitute("value", v) if isinstance(v, str) else v for v in raw]
        return _list_value(item, name, elements)
    raise item.error("value", f"parameter {name!r}: value must be a scalar or a list, got {raw!r} "
                              "(use nested 'param' entries for groups)")


def _list_value(item: _Entry, name: str, elements: list[Any]) -> tuple[Scalar, ...]:
    kinds = {bool if isinstance(v, bool) else type(v) for v in elements}
    if kinds == {int, float}:
        return tuple(float(v) for v in elements)
    if len(kinds) > 1 or not kinds <= {bool, int, float, str}:
        raise item.error("value", f"parameter {name!r}: a list must hold one type (bool, int, float or str), got {elements!r}")
    return tuple(elements)


def _unique_labels(nodes: list[NodeLaunch]) -> tuple[NodeLaunch, ...]:
    seen: dict[str, int] = {}
    result = []
    for node in nodes:
        count = seen.get(node.label, 0) + 1
        seen[node.label] = count
        result.append(node if count == 1 else replace(node, label=f"{node.label}-{count}"))
    return tuple(result)


def load_launch_file(
    path: Path,
    arguments: Mapping[str, str] | None = None,
    index: PackageIndex | None = None,
    environ: Mapping[str, str] | None = None,
) -> LaunchDescription:
    """Parse and check a YAML launch file and everything it includes.

    Args:
        path: the launch file.
        arguments: ``name:=value`` launch arguments (each must be declared somewhere in the
            file or its includes, or be one of :data:`BUILTIN_ARGUMENTS`).
        index: package lookup (default: from the environment).
        environ: environment for ``$(env ...)`` (default ``os.environ``).

    Raises:
        LaunchFileError: anything wrong, as ``FILE:LINE: message``.
    """
    arguments = dict(arguments or {})
    parser = _Parser(index or PackageIndex.from_environment(), os.environ if environ is None else environ)
    scope = _Scope(dict(arguments))
    top = parser.parse_file(Path(path), scope, "command line")
    unknown = sorted(set(arguments) - top.declared - set(BUILTIN_ARGUMENTS))
    if unknown:
        declared = ", ".join(sorted(top.declared)) or "none"
        raise LaunchFileError(f"{path}: unknown launch argument(s) {', '.join(unknown)} (declared: {declared})")
    return LaunchDescription(Path(path), tuple(parser.arguments), dict(scope.variables), _unique_labels(parser.nodes))


def declared_arguments(path: Path) -> tuple[LaunchArgument, ...]:
    """The ``arg`` entries of ``path`` itself (also inside groups), unevaluated, for ``--show-args``.

    Raises:
        LaunchFileError: missing or malformed file.
    """
    entries = _Parser._load(Path(path), "command line")
    found: list[LaunchArgument] = []
    pending = list(entries)
    while pending:
        raw = pending.pop(0)
        if not isinstance(raw, LocatedMap) or len(raw) != 1:
            continue
        kind, body = next(iter(raw.items()))
        if kind == "group" and isinstance(body, LocatedMap) and isinstance(body.get("children"), list):
            pending = list(body["children"]) + pending
        elif kind == "arg" and isinstance(body, LocatedMap) and "name" in body:
            choices = tuple(str(c.get("value")) for c in body.get("choices") or [] if isinstance(c, dict))
            default = body.get("default")
            found.append(LaunchArgument(str(body["name"]), None if default is None else str(default),
                                        str(body.get("description", "")), choices, Location(Path(path), body.line)))
    return tuple(found)
