"""``softinduct launch``: start a node graph from a ROS 2 YAML launch file, like ``ros2 launch``.

``softinduct launch FILE [name:=value ...]`` or ``softinduct launch PKG FILE [name:=value ...]``
(FILE looked up in ``share/PKG/launch/``, then ``share/PKG/``, then anywhere below ``share/PKG``).
Everything is checked before the first process starts. Options: ``--print`` shows the resolved
command lines and exits, ``--show-args`` lists the arguments the file itself declares (not
those of its includes), ``--until-exit NODE`` makes NODE end the launch when it ends (as
``on_exit: shutdown`` does in the file), and the SIGINT -> SIGTERM -> SIGKILL delays come from ``--sigterm-timeout``/``--sigkill-timeout``, or the
launch arguments ``sigterm_timeout:=S``/``sigkill_timeout:=S`` as in ``ros2 launch`` (default 5 s
each). Exit status 0 only when every node ended cleanly (see
:mod:`softinduct_ros.launching.supervisor`).
"""

from __future__ import annotations

import argparse
import re
import shlex
import signal
import tempfile
from pathlib import Path

from softinduct_ros import PACKAGE
from softinduct_ros.errors import ConfigurationError
from softinduct_ros.launching.executables import PackageIndex
from softinduct_ros.launching.launch_file import (
    LaunchArgument,
    LaunchDescription,
    OnExit,
    declared_arguments,
    load_launch_file,
)
from softinduct_ros.launching.supervisor import (
    ProcessSpec,
    ShutdownTimeouts,
    Supervisor,
)

__all__ = ["launch", "register", "run_description"]

_ARGUMENT = re.compile(r"([A-Za-z_][A-Za-z0-9_\-]*):=(.*)\Z", re.DOTALL)


def _add_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("-p", "--print", dest="print_only", action="store_true",
                        help="print the resolved command lines and exit")
    parser.add_argument("-s", "--show-args", action="store_true", help="list the launch arguments and exit")
    parser.add_argument("--until-exit", action="append", default=[], metavar="NODE",
                        help="end the launch when NODE ends (repeatable; like on_exit: shutdown)")
    parser.add_argument("--sigterm-timeout", type=float, metavar="S",
                        help="seconds from SIGINT to SIGTERM at shutdown (default 5)")
    parser.add_argument("--sigkill-timeout", type=float, metavar="S",
                        help="seconds from SIGTERM to SIGKILL at shutdown (default 5)")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``launch`` to the top-level parser."""
    parser = subparsers.add_parser(
        "launch", help="start nodes from a ROS 2 YAML launch file (like ros2 launch)",
        description="Start the nodes of a ROS 2 YAML launch file; Ctrl-C stops them all.")
    parser.add_argument("target", nargs=argparse.REMAINDER, metavar="[PKG] FILE [name:=value ...]",
                        help="launch file path, or package and file name; then launch arguments "
                             "(options may also follow)")
    _add_options(parser)
    parser.set_defaults(func=_handle)


def _merge_trailing_options(args: argparse.Namespace) -> argparse.Namespace:
    """Options may come after FILE (``softinduct launch f.yaml --print``): parse them too."""
    trailing = argparse.ArgumentParser(prog="softinduct launch", add_help=False)
    trailing.add_argument("target", nargs="*")
    _add_options(trailing)
    late = trailing.parse_intermixed_args(args.target)
    return argparse.Namespace(
        target=late.target,
        print_only=args.print_only or late.print_only,
        show_args=args.show_args or late.show_args,
        until_exit=args.until_exit + late.until_exit,
        sigterm_timeout=late.sigterm_timeout if late.sigterm_timeout is not None else args.sigterm_timeout,
        sigkill_timeout=late.sigkill_timeout if late.sigkill_timeout is not None else args.sigkill_timeout,
    )


def _split_target(target: list[str]) -> tuple[list[str], dict[str, str]]:
    words, arguments = [], {}
    for token in target:
        match = _ARGUMENT.match(token)
        if match:
            arguments[match.group(1)] = match.group(2)
        elif arguments:
            raise ConfigurationError(f"expected name:=value after the launch arguments, got {token!r}")
        else:
            words.append(token)
    if len(words) not in (1, 2):
        raise ConfigurationError(f"expected FILE or PKG FILE before the name:=value arguments, got {words}")
    return words, arguments


def resolve_launch_file(words: list[str], index: PackageIndex) -> Path:
    """``[FILE]`` -> that path; ``[PKG, FILE]`` -> the file inside PKG's share folder."""
    if len(words) == 1:
        return Path(words[0])
    share = index.share_directory(words[0])
    for candidate in (share / "launch" / words[1], share / words[1]):
        if candidate.is_file():
            return candidate
    found = sorted(share.rglob(words[1])) if share.is_dir() else []
    if not found:
        raise ConfigurationError(f"package {words[0]!r} has no launch file {words[1]!r} (searched {share})")
    return found[0]


def _timeouts(args: argparse.Namespace, description: LaunchDescription) -> ShutdownTimeouts:
    def pick(option: float | None, name: str) -> float:
        if option is not None:
            return option
        text = description.variables.get(name, "5")
        try:
            return float(text)
        except ValueError as err:
            raise ConfigurationError(f"launch argument {name}:={text} must be a number of seconds") from err

    return ShutdownTimeouts(pick(args.sigterm_timeout, "sigterm_timeout"),
                            pick(args.sigkill_timeout, "sigkill_timeout"))


def _show_arguments(arguments: tuple[LaunchArgument, ...]) -> None:
    if not arguments:
        print("The launch file declares no arguments.")
        return
    print("Arguments (pass arguments as '<name>:=<value>'):\n")
    for argument in arguments:
        print(f"    '{argument.name}':")
        print(f"        {argument.description or 'no description given'}")
        if argument.choices:
            print(f"        Valid choices are: {argument.choices}")
        print(f"        (default: {argument.default!r})\n" if argument.default is not None else "        (required)\n")


def _process_specs(description: LaunchDescription, directory: Path) -> list[ProcessSpec]:
    specs = []
    for node in description.nodes:
        ours = node.executable.package == PACKAGE  # run by softinduct's node runtime
        specs.append(ProcessSpec(label=node.label,
                                 argv=node.command_line(node.write_generated_parameters(directory)),
                                 environment=node.environment,
                                 shutdown_on_exit=node.on_exit is OnExit.SHUTDOWN,
                                 respawn=node.respawn,
                                 respawn_delay_s=node.respawn_delay_s,
                                 defer_sigint=ours,
                                 stack_dump_signal=signal.SIGUSR1 if ours else None))
    return specs


def _print_description(description: LaunchDescription) -> None:
    directory = Path(tempfile.mkdtemp(prefix="softinduct_launch_"))
    for spec, node in zip(_process_specs(description, directory), description.nodes):
        flags = [flag for flag, on in (("on_exit: shutdown", node.on_exit is OnExit.SHUTDOWN),
                                       ("respawn", node.respawn)) if on]
        print(f"{spec.label} ({node.executable.origin}{'; ' + ', '.join(flags) if flags else ''}):")
        env = " ".join(f"{name}={shlex.quote(value)}" for name, value in node.environment)
        print(f"  {env + ' ' if env else ''}{shlex.join(spec.argv)}")
    if any(node.generated_parameters for node in description.nodes):
        print(f"(generated parameter files kept in {directory})")


def _handle(args: argparse.Namespace) -> int:
    args = _merge_trailing_options(args)
    index = PackageIndex.from_environment()
    words, arguments = _split_target(args.target)
    path = resolve_launch_file(words, index)
    if args.show_args:
        _show_arguments(declared_arguments(path))
        return 0
    description = load_launch_file(path, arguments, index)
    if args.until_exit:
        description = description.with_shutdown_on_exit(tuple(args.until_exit))
    timeouts = _timeouts(args, description)
    if args.print_only:
        _print_description(description)
        return 0
    return run_description(description, timeouts)


def run_description(description: LaunchDescription, timeouts: ShutdownTimeouts | None = None) -> int:
    """Run every node of ``description`` until the launch ends; return the exit status."""
    timeouts = timeouts or ShutdownTimeouts()
    if not description.nodes:
        print(f"{description.file} starts no nodes.")
        return 0
    with tempfile.TemporaryDirectory(prefix="softinduct_launch_") as directory:
        result = Supervisor(_process_specs(description, Path(directory)), timeouts).run()
    return result.exit_code


def launch(path: Path, arguments: dict[str, str]) -> int:
    """Load ``path`` with ``arguments`` (checked before anything starts) and run it."""
    index = PackageIndex.from_environment()
    return run_description(load_launch_file(path, arguments, index))
