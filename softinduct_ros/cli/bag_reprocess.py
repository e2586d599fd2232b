"""``softinduct bag reprocess``: re-run calibration and joint estimation over a bag, offline.

    softinduct bag reprocess BAG --params FILE.yaml -o OUT [--prefix /reprocessed] [--progress]

``--params`` is the ROS parameter YAML the nodes take with ``--params-file`` (sections
``calibration:`` and ``joint_estimator:``, or ``/calibration``, or ``/**``, each with
``ros__parameters:``; several matching sections apply in file order, later wins, as rclpy does).
Parameters not given take the node defaults. Values are checked against the nodes' own
parameter tables (``PARAMETERS`` of :mod:`softinduct_ros.nodes.calibration` and
:mod:`softinduct_ros.nodes.joint_estimator`, types as strict as rclpy's: ``0`` is not a double)
and their consistency checks, and the core configurations are built by the nodes' functions
(``LengthCalibration.from_parameters``, ``config_from_parameters``), so the command and the live
nodes cannot disagree. A key the node does not declare is an error, as the node refuses it. The
calibration node's stamp check (``max_stamp_age_s``, ``max_future_stamp_s``) is applied with the
scan's log time as the clock. The work itself is :func:`softinduct_ros.bags.reprocess.reprocess_bag`.

A progress bar goes to stderr when it is a terminal, or with ``--progress``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, TextIO

from softinduct_ros.bags.reprocess import DEFAULT_PREFIX, ReprocessConfig, ReprocessReport, reprocess_bag
from softinduct_ros.control.freshness import FreshnessConfig
from softinduct_ros.errors import ConfigurationError
from softinduct_ros.paramfile import read_node_parameters

__all__ = ["ProgressBar", "add_reprocess", "node_values", "reprocess_config"]

_KINDS = {bool: "bool", int: "integer", float: "double", str: "string"}
#: Parameters rclpy declares on every node itself.
_RCLPY_PARAMETERS = frozenset({"use_sim_time", "start_type_description_service"})


def _type_reason(spec: Any, value: Any) -> str | None:
    """Why ``value`` has the wrong type for ``spec`` (rclpy rules: no int for double), or None."""
    def fits(element: Any) -> bool:
        return type(element) is spec.kind
    expected = _KINDS[spec.kind] + (" array" if spec.array else "")
    if spec.array:
        ok = isinstance(value, list) and all(fits(v) for v in value)
    else:
        ok = fits(value)
    if ok:
        return None
    hint = " (write 0.0, not 0)" if spec.kind is float else ""
    return f"{value!r} is not a {expected}{hint}"


def node_values(path: Path, node_name: str, specs: Sequence[Any], given: Mapping[str, Any]) -> dict[str, Any]:
    """Defaults of ``specs`` overridden by ``given``, each checked as the node's table checks it.

    Raises:
        ConfigurationError: a value of the wrong type or out of range, or a name the node does not
            declare (``UnknownParameterError``, as the node raises it); the message names the file.
    """
    from softinduct_ros.nodes.parameters import UnknownParameterError  # rclpy: only in this shell

    table = {spec.name: spec for spec in specs}
    if unknown := sorted(set(given) - set(table) - _RCLPY_PARAMETERS):
        raise ConfigurationError(f"{path}: {UnknownParameterError(f'/{node_name}', unknown, table)}")
    values = {name: spec.default for name, spec in table.items()}
    for name, value in ((n, v) for n, v in given.items() if n in table):
        spec = table[name]
        reason = _type_reason(spec, value) or spec.check(value)
        if reason:
            raise ConfigurationError(f"{path}: {node_name}.{name}: {reason}")
        values[name] = list(value) if spec.array else value
    return values


def _consistent(path: Path, node_name: str, values: Mapping[str, Any], check: Any) -> None:
    reason = check(values)
    if reason:
        raise ConfigurationError(f"{path}: {node_name}: {reason}")


def reprocess_config(params: Path | None, prefix: str = DEFAULT_PREFIX,
                     inductance_topic: str = "/inductance", pressures_topic: str = "/pressures") -> ReprocessConfig:
    """The :class:`ReprocessConfig` of a params file (None: the nodes' defaults)."""
    # The nodes' modules import rclpy (message classes, QoS): only this shell loads them.
    from softinduct_ros.estimation.configuration import DEFAULT_JOINT_NAMES, config_from_parameters
    from softinduct_ros.estimation.lengths import LengthCalibration
    from softinduct_ros.nodes import calibration, joint_estimator

    source = params or Path("<node defaults>")
    sections = {name: read_node_parameters(params, name) if params else {}
                for name in ("calibration", "joint_estimator")}
    cal = node_values(source, "calibration", calibration.PARAMETERS, sections["calibration"])
    _consistent(source, "calibration", cal, calibration.calibration_reason)
    est = node_values(source, "joint_estimator", joint_estimator.PARAMETERS, sections["joint_estimator"])
    _consistent(source, "joint_estimator", est, joint_estimator.config_reason)
    config = config_from_parameters(est)
    joint_names = est["joint_names"] or DEFAULT_JOINT_NAMES.get(config.mode, ["position"])
    freshness = FreshnessConfig(cal["max_stamp_age_s"], cal["max_future_stamp_s"]) if "max_stamp_age_s" in cal \
        else None
    return ReprocessConfig(LengthCalibration.from_parameters(cal), config, tuple(joint_names),
                           est["pressure_timeout_s"], prefix, inductance_topic, pressures_topic, freshness)


class ProgressBar:
    """``[#####.....]  42%  123456/290000 messages  12.3 s`` redrawn in place, at most 5 times a second."""

    WIDTH = 30

    def __init__(self, stream: TextIO | None = None) -> None:
        self._stream = stream or sys.stderr
        self._started = time.monotonic()
        self._drawn = 0.0

    def __call__(self, done: int, total: int) -> None:
        now = time.monotonic()
        if done < total and now - self._drawn < 0.2:
            return
        self._drawn = now
        fraction = done / total if total else 1.0
        filled = round(self.WIDTH * fraction)
        self._stream.write(f"\r[{'#' * filled}{'.' * (self.WIDTH - filled)}] {100 * fraction:3.0f}%  "
                           f"{done}/{total} messages  {now - self._started:.1f} s")
        if done >= total:
            self._stream.write("\n")
        self._stream.flush()


def _summary(report: ReprocessReport) -> str:
    rate = sum(report.copied.values()) / max(report.elapsed_s, 1e-9)
    head = f"wrote {report.output}: {report.scans} scans reprocessed in {report.elapsed_s:.2f} s ({rate:.0f} msg/s)"
    lines = [head]
    lines += [f"  {topic}: {count} (copied)" for topic, count in report.copied.items()]
    lines += [f"  {topic}: {count} (recomputed)" for topic, count in report.written.items()]
    if report.rejected_scans:
        lines.append(f"  {report.rejected_scans} scans rejected by the stamp check (max_stamp_age_s, "
                     "max_future_stamp_s against the log time)")
    if report.invalid_estimates:
        lines.append(f"  {report.invalid_estimates} of {report.scans} estimates have an invalid component")
    return "\n".join(lines)


def _reprocess(args: argparse.Namespace) -> int:
    config = reprocess_config(args.params, args.prefix, args.inductance_topic, args.pressures_topic)
    show = args.progress or sys.stderr.isatty()
    report = reprocess_bag(args.bag, args.output, config, progress=ProgressBar() if show else None)
    if args.json:
        print(json.dumps({**report._asdict(), "output": str(report.output)}))
    else:
        print(_summary(report))
    needs_pressures = config.estimator.mode.value == "revolute" and config.estimator.revolute.compensate
    if needs_pressures and not report.pressures_used:
        print(f"WARNING: no {config.pressures_topic} in the bag: compliance compensation had no pressures, every "
              "estimate is invalid (set joint_estimator compensate: false, or --pressures-topic)", file=sys.stderr)
    return 0


def add_reprocess(bag_subparsers: argparse._SubParsersAction) -> None:
    """Add ``bag reprocess``."""
    text = "re-run calibration and joint estimation over a bag's /inductance with new parameters"
    parser = bag_subparsers.add_parser("reprocess", help=text, description=text)
    parser.add_argument("bag", type=Path, help="bag folder (metadata.yaml + .mcap) or one .mcap file")
    parser.add_argument("--params", type=Path, metavar="FILE.yaml",
                        help="ROS parameter YAML (calibration:, joint_estimator:, /**:); default: node defaults")
    parser.add_argument("-o", "--output", type=Path, required=True, help="new bag folder to write")
    parser.add_argument("--prefix", default=DEFAULT_PREFIX, help=f"namespace of the recomputed topics ({DEFAULT_PREFIX})")
    parser.add_argument("--inductance-topic", default="/inductance", help="recorded scans (/inductance)")
    parser.add_argument("--pressures-topic", default="/pressures", help="recorded pressures (/pressures)")
    parser.add_argument("--progress", action="store_true", help="progress bar on stderr even when not a terminal")
    parser.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    parser.set_defaults(func=_reprocess)
