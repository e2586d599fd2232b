"""``softinduct report BAG``: the seed's tracking metrics from a recorded experiment.

Per-step transient and steady-state RMS of (reference - ground truth) in degrees with their means
and standard deviations over steps, peak valve pressure and preload statistics
(:mod:`softinduct_ros.experiments.report`).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from softinduct_ros.cli.output import emit
from softinduct_ros.experiments.report import plot_tracking, report_from_bag, summary

__all__ = ["register"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``report`` to the top-level parser."""
    parser = subparsers.add_parser("report", help="tracking metrics (per-step transient/steady RMS) of a bag")
    parser.add_argument("bag", type=Path, help="rosbag2 folder or .mcap file")
    parser.add_argument("--truth", default="", metavar="NAMES",
                        help="comma-separated ground-truth joint names (default: the reference's names)")
    parser.add_argument("--plot", type=Path, default=None, metavar="PNG", help="save reference vs truth plot")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    truth = [n for n in args.truth.split(",") if n] or None
    report, extras = report_from_bag(args.bag, truth)
    result = summary(report, extras)
    if args.plot is not None:
        plot_tracking(args.plot, extras["series"], extras["estimate_series"])
        result["plot"] = str(args.plot)
    if args.json:
        emit(result, as_json=True)
    else:
        table = {k: v for k, v in result.items() if k != "per_step"}
        emit(table, as_json=False, title=f"tracking metrics of {args.bag}")
    return 0
