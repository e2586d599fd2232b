"""``softinduct bench [--json] [--quick]``: measure the node graph against its limits and baselines.

Runs :func:`softinduct_ros.bench.suite.run_suite`: the revolute graph at 1 kHz per deployment
(every node its own process; the chain composed under each executor), the seed's 250 Hz loop,
the reader against the LDC1614 datasheet limit, the recorder write path, the model fast paths.
Prints a table (or, with ``--json``, the JSON object) and writes the JSON to
``bench/results/<timestamp>.json`` or ``--output``. ``--quick`` (five graph configurations, 5 s windows) takes about 75 s.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from softinduct_ros.bench.suite import SECTIONS, SuiteOptions, print_table, run_suite, write_json
from softinduct_ros.errors import ConfigurationError

__all__ = ["register"]


def _sections(text: str) -> tuple[str, ...]:
    names = tuple(name.strip() for name in text.split(",") if name.strip())
    unknown = [name for name in names if name not in SECTIONS]
    if unknown or not names:
        raise ConfigurationError(f"--sections {text!r}: unknown {unknown}; choose from {', '.join(SECTIONS)}")
    return names


def _handler(args: argparse.Namespace) -> int:
    if args.duration_s is not None and args.duration_s <= 0:
        raise ConfigurationError(f"--duration-s {args.duration_s}: must be > 0 s")
    options = SuiteOptions(quick=args.quick, duration_s=args.duration_s, sections=_sections(args.sections),
                           workdir=args.workdir, graph_keys=tuple(k for k in args.graph.split(",") if k))
    if args.json:  # progress lines go to stderr so stdout is the JSON object alone
        stdout, sys.stdout = sys.stdout, sys.stderr
        try:
            result = run_suite(options)
        finally:
            sys.stdout = stdout
    else:
        result = run_suite(options)
    output = args.output or Path("bench") / "results" / f"{time.strftime('%Y%m%d-%H%M%S')}.json"
    path = write_json(result, output)
    if args.json:
        print(path.read_text())
    else:
        print_table(result)
        print(f"wrote {path}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``bench``."""
    parser = subparsers.add_parser("bench", help="measure latency, loss, CPU and throughput of the graph",
                                   description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the JSON object on stdout instead of the table")
    parser.add_argument("--quick", action="store_true", help="short runs: five graph configurations, 5 s windows (about 75 s)")
    parser.add_argument("--output", type=Path, help="JSON file (default: bench/results/<timestamp>.json)")
    parser.add_argument("--duration-s", type=float, help="measurement window of each graph run, s "
                        "(default 60, quick 5)")
    parser.add_argument("--sections", default=",".join(SECTIONS), help=f"comma-separated subset of {', '.join(SECTIONS)}")
    parser.add_argument("--graph", default="", help="graph configurations to run, comma-separated (default: "
                        "all of the mode; e.g. composed_events,per_process)")
    parser.add_argument("--workdir", type=Path, help="where runs keep logs, probe data and bags (default: /tmp)")
    parser.set_defaults(func=_handler)
