"""``softinduct run``: run one node executable, like ``ros2 run softinduct_ros <executable>``.

``softinduct run EXECUTABLE [ARGS ...]`` runs an executable of ``softinduct_ros``;
``softinduct run PKG EXECUTABLE [ARGS ...]`` one of any package (the two-word form is chosen when
the first word names a known package and is not itself a ``softinduct_ros`` executable).
Everything after the executable, ``--ros-args ...`` included, is passed on unchanged. The
executable replaces this process (``exec``), so signals reach it directly and its exit status is
the command's. ``--prefix 'CMD ...'`` runs it under another program (e.g. ``gdb -ex run --args``).
Lookup rules: :class:`softinduct_ros.launching.executables.PackageIndex`.
"""

from __future__ import annotations

import argparse
import os
import shlex
import sys

from softinduct_ros import PACKAGE
from softinduct_ros.errors import ConfigurationError
from softinduct_ros.launching.errors import LaunchError
from softinduct_ros.launching.executables import PackageIndex

__all__ = ["DEFAULT_PACKAGE", "register", "resolve_command"]

DEFAULT_PACKAGE = PACKAGE


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``run`` to the top-level parser."""
    parser = subparsers.add_parser(
        "run", help="run a node executable (like ros2 run softinduct_ros EXECUTABLE)",
        description="Run an executable of softinduct_ros (or of PKG) in place of this process.")
    parser.add_argument("--prefix", metavar="CMD", help="run it under CMD, e.g. 'gdb -ex run --args'")
    parser.add_argument("command", nargs=argparse.REMAINDER, metavar="[PKG] EXECUTABLE [ARGS ...]",
                        help="executable (of PKG), then its arguments, --ros-args included")
    parser.set_defaults(func=_handle)


def _is_default_executable(index: PackageIndex, name: str) -> bool:
    try:
        index.executable(DEFAULT_PACKAGE, name)
    except LaunchError:
        return False
    return True


def resolve_command(words: list[str], index: PackageIndex) -> list[str]:
    """``[PKG] EXECUTABLE ARGS...`` -> the argv to exec.

    Raises:
        ConfigurationError: no executable named.
        PackageNotFoundError, ExecutableNotFoundError: lookup failed (the message lists the search).
    """
    if not words or words[0].startswith("-"):
        raise ConfigurationError("name the executable: softinduct run [PKG] EXECUTABLE [ARGS ...]")
    two_words = (len(words) >= 2 and not words[1].startswith("-") and index.has_package(words[0])
                 and not _is_default_executable(index, words[0]))
    package, name, rest = (words[0], words[1], words[2:]) if two_words else (DEFAULT_PACKAGE, words[0], words[1:])
    return [*index.executable(package, name).command, *rest]


def _handle(args: argparse.Namespace) -> int:
    argv = resolve_command(list(args.command), PackageIndex.from_environment())
    if args.prefix:
        argv = shlex.split(args.prefix) + argv
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        os.execvp(argv[0], argv)
    except OSError as err:
        raise ConfigurationError(f"cannot run {argv[0]}: {err}") from err
