"""``softinduct bag``: inspect and repair rosbag2 MCAP bags.

Sub-commands: ``info <bag> [--json]`` (like ``ros2 bag info``) and ``recover <bag> [--json]``
(rebuild the index and ``metadata.yaml`` of a bag whose recorder was killed). More sub-commands
(``play``, ``reprocess``, ``plot``) are added by appending an ``add_<name>(bag_subparsers)``
function to :data:`SUBCOMMANDS`, here or in a sibling module (which must not define
``register``, or ``softinduct`` would list it as a top-level command).
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from softinduct_ros.bags.info import bag_info, format_bag_info
from softinduct_ros.bags.recover import RecoveryReport, recover_bag
from softinduct_ros.cli.bag_play import add_play
from softinduct_ros.cli.bag_plot import add_plot
from softinduct_ros.cli.bag_reprocess import add_reprocess

__all__ = ["SUBCOMMANDS", "add_info", "add_recover", "register"]


def _print_json(result: dict[str, Any]) -> None:
    print(json.dumps(result, allow_nan=True))


def _info(args: argparse.Namespace) -> int:
    info = bag_info(args.bag)
    if args.json:
        _print_json(info)
    else:
        print(format_bag_info(info))
    return 0


def _format_recovery(report: RecoveryReport) -> str:
    lines = []
    for item in report.files:
        action = f"rebuilt (original kept as {item.original.name})" if item.original else "intact"
        lines.append(
            f"{item.path.name}: {action}, {sum(item.topic_counts.values())} messages, "
            f"{item.bytes_dropped} bytes dropped, {item.chunks_dropped} bad chunks"
        )
    lines += [f"  {topic}: {count}" for topic, count in report.topic_counts.items()]
    if report.metadata_path:
        lines.append(f"wrote {report.metadata_path}")
    return "\n".join(lines)


def _recover(args: argparse.Namespace) -> int:
    report = recover_bag(args.bag)
    if args.json:
        _print_json(report.to_dict())
    else:
        print(_format_recovery(report))
    return 0


def _add(
    bag_subparsers: argparse._SubParsersAction,
    name: str,
    help_text: str,
    handler: Callable[[argparse.Namespace], int],
) -> argparse.ArgumentParser:
    parser = bag_subparsers.add_parser(name, help=help_text, description=help_text)
    parser.add_argument(
        "bag", type=Path, help="bag folder (metadata.yaml + .mcap) or one .mcap file"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=handler)
    return parser


def add_info(bag_subparsers: argparse._SubParsersAction) -> None:
    """Add ``bag info``."""
    _add(bag_subparsers, "info", "files, duration, message counts and topics of a bag", _info)


def add_recover(bag_subparsers: argparse._SubParsersAction) -> None:
    """Add ``bag recover``."""
    _add(
        bag_subparsers,
        "recover",
        "rebuild the index and metadata.yaml of a bag left by a killed recorder "
        "(originals kept as *.mcap.orig)",
        _recover,
    )


#: Functions adding the ``bag`` sub-commands, in help order.
SUBCOMMANDS: tuple[Callable[[argparse._SubParsersAction], None], ...] = (
    add_info, add_recover, add_play, add_reprocess, add_plot)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``bag`` and its sub-commands to the top-level parser."""
    parser = subparsers.add_parser("bag", help="inspect and repair rosbag2 MCAP bags")
    bag_subparsers = parser.add_subparsers(dest="bag_command", metavar="BAG_COMMAND", required=True)
    for add in SUBCOMMANDS:
        add(bag_subparsers)
