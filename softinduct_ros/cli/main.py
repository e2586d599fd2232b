"""Entry point of the ``softinduct`` command.

argparse, not click/typer: it is in the standard library (nothing more to install on a robot),
it is what ros2cli itself is built on, so ``softinduct param ...`` and ``ros2 param ...`` parse
alike, and sub-commands are plain modules that each register a sub-parser.

Every module of this package that defines ``register(subparsers)`` is a sub-command: it adds its
parser and sets ``func(args) -> int`` as the handler. Modules are registered in name order, so a
new command is a new module and nothing else changes. Errors derived from
:class:`~softinduct_ros.errors.SoftinductError` become one ``ERROR: ...`` line on stderr and exit
status 1, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Iterator, Sequence

import softinduct_ros.cli as cli_package
from softinduct_ros import __version__
from softinduct_ros.errors import SoftinductError

__all__ = ["build_parser", "main"]


def _subcommand_modules() -> Iterator[object]:
    """Yield the modules of this package that define ``register``, in name order."""
    for info in sorted(pkgutil.iter_modules(cli_package.__path__), key=lambda i: i.name):
        if info.name == "main":
            continue
        module = importlib.import_module(f"{cli_package.__name__}.{info.name}")
        if callable(getattr(module, "register", None)):
            yield module


def build_parser() -> argparse.ArgumentParser:
    """Return the top-level parser with every landed sub-command registered."""
    parser = argparse.ArgumentParser(
        prog="softinduct",
        description="Inductance-sensed soft pneumatic robots on ROS 2: tools around the node graph.",
    )
    parser.add_argument("--version", action="version", version=f"softinduct {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in _subcommand_modules():
        module.register(subparsers)  # type: ignore[attr-defined]
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line ``argv`` (default: ``sys.argv[1:]``) and return the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    handler = getattr(args, "func", None)
    if handler is None:
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(handler(args))
    except SoftinductError as err:
        print(f"ERROR: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
