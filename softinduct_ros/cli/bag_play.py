"""``softinduct bag play``: replay a bag into the running graph (the ``player`` node, in-process).

The options become a ``--ros-args -p name:=value`` command line for
:func:`softinduct_ros.nodes.runtime.run_nodes`, exactly as if ``ros2 run softinduct_ros player``
had been given them; the command returns when the bag has been played (exit status 0). A bad remap, bag or topic
is reported as one ``ERROR:`` line (exit 1) before ROS starts. The caller's SIGINT/SIGTERM
handlers are restored afterwards.
"""

from __future__ import annotations

import argparse
import json
import signal
from pathlib import Path
from typing import Any

from softinduct_ros.bags.reader import BagReader

__all__ = ["add_play", "player_arguments"]


def _param(name: str, value: Any) -> list[str]:
    """One ``-p name:=value``; lists and strings as JSON (valid YAML, keeps ':=' inside)."""
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, (list, str)):
        text = json.dumps(value)
    else:
        text = repr(value)
    return ["-p", f"{name}:={text}"]


def player_arguments(args: argparse.Namespace) -> list[str]:
    """The player's command line for the parsed ``bag play`` options."""
    values: dict[str, Any] = {
        "bag": str(args.bag.resolve()),
        "rate": float(args.rate),
        "loop": bool(args.loop),
        "start_offset_s": float(args.start_offset),
        "duration_s": float(args.duration),
        "clock_rate_hz": float(args.clock),
        "delay_s": float(args.delay),
    }
    if args.topics:
        values["topics"] = list(args.topics)
    if args.remap:
        values["remap"] = list(args.remap)
    command = ["softinduct-bag-play", "--ros-args"]
    for name, value in values.items():
        command += _param(name, value)
    return command


def _play(args: argparse.Namespace) -> int:
    from softinduct_ros.nodes.player import PlayerNode, parse_remaps  # rclpy only when playing
    from softinduct_ros.nodes.runtime import run_nodes

    parse_remaps(args.remap)  # user errors: one ERROR line and exit 1, before ROS starts
    with BagReader(args.bag) as reader:
        reader.messages(args.topics or None)
    previous = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        return run_nodes([PlayerNode], player_arguments(args))
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def add_play(bag_subparsers: argparse._SubParsersAction) -> None:
    """Add ``bag play``."""
    text = "publish a bag's messages with their original timing (like ros2 bag play)"
    parser = bag_subparsers.add_parser("play", help=text, description=text)
    parser.add_argument("bag", type=Path, help="bag folder or .mcap file")
    parser.add_argument("--rate", type=float, default=1.0, help="speed factor (default 1.0)")
    parser.add_argument("--loop", action="store_true", help="start again at the end")
    parser.add_argument("--start-offset", type=float, default=0.0, metavar="S",
                        help="skip the first S seconds of the bag")
    parser.add_argument("--duration", type=float, default=0.0, metavar="S",
                        help="play only S seconds (default: to the end)")
    parser.add_argument("--topics", nargs="+", default=[], metavar="TOPIC",
                        help="topics to play (default: all)")
    parser.add_argument("--remap", nargs="+", default=[], metavar="OLD:=NEW",
                        help="publish topic OLD as NEW")
    parser.add_argument("--clock", type=float, default=0.0, metavar="HZ",
                        help="publish /clock at HZ (default: no /clock)")
    parser.add_argument("--delay", type=float, default=0.0, metavar="S",
                        help="wait S seconds before playing (lets subscribers connect)")
    parser.set_defaults(func=_play)

