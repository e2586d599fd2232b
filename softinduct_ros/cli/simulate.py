"""``softinduct simulate``: run a simulated test bed in-process with a scripted protocol.

Example::

    softinduct simulate continuum --protocol calibration --duration 60 --seed 3 --record bags/cal --json
"""

from __future__ import annotations

import argparse
from pathlib import Path

from softinduct_ros.cli.output import emit
from softinduct_ros.sim.errors import SimConfigError
from softinduct_ros.sim.protocols import BedKind, ProtocolKind, schedule_for
from softinduct_ros.sim.recording import BagRecorder
from softinduct_ros.sim.runner import RunOptions, build_bed, recording_config_for, run

__all__ = ["register"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``simulate`` to the top-level parser."""
    parser = subparsers.add_parser("simulate", help="run a simulated test bed (revolute, continuum, bellows)")
    parser.add_argument("bed", choices=[k.value for k in BedKind], help="which test bed of the seed")
    parser.add_argument("--protocol", choices=[p.value for p in ProtocolKind], default=ProtocolKind.CALIBRATION.value,
                        help="scripted valve-command sequence (default: calibration)")
    parser.add_argument("--duration", type=float, default=None, metavar="S",
                        help="simulated seconds (default: the whole protocol)")
    parser.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    parser.add_argument("--record", type=Path, default=None, metavar="DIR",
                        help="write a rosbag2 MCAP bag of the graph's topics to this new folder")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=_handle)


def _handle(args: argparse.Namespace) -> int:
    if args.duration is not None and not args.duration > 0.0:
        raise SimConfigError(f"--duration {args.duration} must be > 0 s")
    kind, protocol = BedKind(args.bed), ProtocolKind(args.protocol)
    bed = build_bed(kind, seed=args.seed)
    schedule = schedule_for(kind, protocol, bed.max_pressure_pa)
    recorder = None
    if args.record is not None:
        recorder = BagRecorder(args.record, bed, recording_config_for(kind), seed=args.seed)
    try:
        result = run(bed, schedule, RunOptions(duration_s=args.duration), recorder=recorder)
    finally:
        if recorder is not None:
            recorder.close()
    summary = {"bed": kind.value, "protocol": protocol.value, "seed": args.seed, **result.summary()}
    emit(summary, args.json, title=f"simulate {kind.value} {protocol.value}")
    return 0
