"""``softinduct experiment BED``: a seed experiment through the real ROS graph (launch file, DDS, recorded bag).

The main job (``make run``), end to end:

1. The calibration fitted from simulated sweeps: by default ``config/experiments/<bed>.yaml``,
   written by ``softinduct simulate <bed> --calibrate-to`` (the bed's calibration protocol run
   in-process with the emulated LDC1614, the seed's calibrations fitted to what the sensors saw,
   checked on the verification protocol; never the simulator's own model). ``--recalibrate``
   redoes that sweep for this run (several minutes).
2. Write the run's parameter file, one section per node: the calibration, then the use's
   settings (``config/<bed>_sim.yaml``), then the run's options.
3. Launch the graph, recorder included: ``launch/<bed>_sim_all_in_one.launch.yaml`` (every node
   in one process, the default), ``..._composed`` or ``<bed>_sim.launch.yaml`` (one process per
   node) by ``--deployment``; the launch ends when the reference node has played its sequence.
4. Compute the seed's metrics from the recorded bag (``softinduct report``) and plot them.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from softinduct_ros import PACKAGE
from softinduct_ros.cli import launch as launch_command
from softinduct_ros.cli.output import emit
from softinduct_ros.cli.simulate import default_params_file, write_calibration
from softinduct_ros.experiments.calibrate_bed import collect_sweep
from softinduct_ros.experiments.errors import ExperimentError
from softinduct_ros.experiments.report import plot_tracking, report_from_bag, summary
from softinduct_ros.launching.executables import PackageIndex
from softinduct_ros.paramfile import dump_parameters
from softinduct_ros.sim.protocols import BedKind, ProtocolKind

__all__ = ["GraphExperiment", "register", "run_graph_experiment", "run_parameters"]


@dataclass(frozen=True)
class GraphExperiment:
    """Options of one graph run.

    Attributes:
        bed: the simulated test bed (only the revolute joint has a graph launch file so far).
        steps: reference steps to play (the seed's protocol has 21).
        step_duration_s: seconds per step (seed: 10 s; first half transient, second steady).
        calibration_file: the fitted calibration (None: fit one now from the simulated sweeps).
        node_overrides: extra ``{node: {parameter: value}}`` merged into the run's file.
        launch_arguments: extra ``name:=value`` launch arguments (e.g. load_torque_n_m).
        output_dir: folder of the run folder (bag, parameter file, plot).
        seed: noise seed of the sweep and of the plant.
        deployment: ``all_in_one`` (every node in one process: the measured default,
            docs/performance.md), ``composed`` (reader, calibration, estimator, controller and
            pneumatics in one process under EventsExecutor; plant, reference and recorder in their
            own) or ``processes`` (every node its own process).
    """

    bed: BedKind = BedKind.REVOLUTE
    steps: int = 8
    step_duration_s: float = 10.0
    calibration_file: Path | None = None
    node_overrides: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    launch_arguments: Mapping[str, str] = field(default_factory=dict)
    output_dir: Path = Path("bags")
    seed: int = 0
    deployment: str = "all_in_one"


#: deployment -> launch file suffix (``launch/<bed>_sim<suffix>.launch.yaml``)
_LAUNCH_SUFFIX = {"composed": "_composed", "all_in_one": "_all_in_one", "processes": ""}


def _share() -> Path:
    return PackageIndex.from_environment().share_directory(PACKAGE)


def _sections(path: Path) -> dict[str, Any]:
    document = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    if not isinstance(document, dict):
        raise ExperimentError(f"{path} is not a ROS parameter file (node: ros__parameters: ...)")
    return document


def run_parameters(calibration_file: Path, use_file: Path,
                   overrides: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """The run's parameter document: the calibration, then the use's settings, then ``overrides``."""
    document = _sections(calibration_file)
    layers = [{node: section.get("ros__parameters", {}) for node, section in _sections(use_file).items()}, overrides]
    for layer in layers:
        for node, values in layer.items():
            document.setdefault(node, {}).setdefault("ros__parameters", {}).update(values)
    return document


def _calibration_file(run: GraphExperiment, run_dir: Path) -> Path:
    if run.calibration_file is not None:
        return run.calibration_file
    print(f"[experiment] fitting the calibration from simulated {run.bed.value} sweeps (several minutes) ...",
          flush=True)
    path = run_dir / "calibration.yaml"
    data = collect_sweep(run.bed, ProtocolKind.CALIBRATION, run.seed)
    check = collect_sweep(run.bed, ProtocolKind.VERIFICATION, run.seed + 1)
    print(f"[experiment] {write_calibration(path, run.bed, run.seed, data, check)}", flush=True)
    return path


def run_graph_experiment(run: GraphExperiment) -> dict[str, Any]:
    """Calibrate, launch the graph, and return the seed's metrics of the recorded run.

    Raises:
        ExperimentError: the bed has no graph launch file, or the launch failed.
    """
    suffix = _LAUNCH_SUFFIX[run.deployment]
    launch_file = _share() / "launch" / f"{run.bed.value}_sim{suffix}.launch.yaml"
    base = _share() / "config" / f"{run.bed.value}_sim.yaml"
    if not launch_file.is_file() or not base.is_file():
        raise ExperimentError(f"no graph launch file for the {run.bed.value} bed yet ({launch_file})")
    name = f"{_dt.datetime.now():%Y_%m_%d-%H_%M_%S}_{run.bed.value}"
    run_dir = run.output_dir.resolve() / name
    run_dir.mkdir(parents=True)
    calibration = _calibration_file(run, run_dir)
    params = run_dir / "params.yaml"
    params.write_text(dump_parameters(run_parameters(calibration, base, run.node_overrides)),
                      encoding="utf-8")
    print(f"[experiment] calibration {calibration}; run parameters {params}", flush=True)
    arguments = {"params": str(params), "steps": str(run.steps), "step_duration_s": str(run.step_duration_s),
                 "seed": str(run.seed), "bag_dir": str(run_dir), "bag_name": "bag", **run.launch_arguments}
    status = launch_command.launch(launch_file, arguments)
    bag = run_dir / "bag"
    if not (bag / "metadata.yaml").is_file():
        raise ExperimentError(f"the launch ended with status {status} and left no closed bag in {bag}")
    report, extras = report_from_bag(bag)
    plot = run_dir / "tracking.png"
    plot_tracking(plot, extras["series"], extras["estimate_series"])
    result = summary(report, extras)
    result.update({"launch_exit_status": status, "bag": str(bag), "plot": str(plot), "parameters": str(params),
                   "calibration": str(calibration)})
    return result


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``experiment`` to the top-level parser."""
    parser = subparsers.add_parser(
        "experiment", help="run a seed experiment through the real ROS graph (make run)",
        description="Calibrate from a simulated sweep, launch the whole ROS graph (recorder included; "
                    "every node in one process by default, see --deployment), and print the seed's "
                    "tracking metrics of the recorded bag.")
    parser.add_argument("bed", choices=[BedKind.REVOLUTE.value], help="simulated test bed")
    parser.add_argument("--steps", type=int, default=8, help="reference steps (seed protocol: 21; default 8)")
    parser.add_argument("--full", action="store_true", help="the seed's whole protocol: 21 steps of 10 s")
    parser.add_argument("--step-duration", type=float, default=10.0, metavar="S", help="seconds per step")
    parser.add_argument("--controller", default="revolute_pid", choices=("revolute_pid", "revolute_joint"))
    parser.add_argument("--feedback", default="estimate", choices=("estimate", "ground_truth"),
                        help="estimate: Smart Braids; ground_truth: the encoder")
    parser.add_argument("--load-torque", type=float, default=0.0, metavar="NM", help="external load torque")
    parser.add_argument("--calibration", type=Path, default=None, metavar="FILE.yaml",
                        help="fitted calibration (default: config/experiments/<bed>.yaml, from "
                             "'softinduct simulate <bed> --calibrate-to')")
    parser.add_argument("--recalibrate", action="store_true",
                        help="fit the calibration from new simulated sweeps for this run (several minutes)")
    parser.add_argument("--output-dir", type=Path, default=Path("bags"), metavar="DIR")
    parser.add_argument("--deployment", default="all_in_one", choices=tuple(_LAUNCH_SUFFIX),
                        help="all_in_one: every node in one process (default: the cheapest measured); composed: "
                             "the sensing/control chain in one process, plant, reference and recorder apart; "
                             "processes: every node its own process")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    if args.steps < 1:
        raise ExperimentError(f"--steps {args.steps} must be at least 1")
    controller = {"mode": args.controller, "feedback": args.feedback}
    run = GraphExperiment(
        bed=BedKind(args.bed), steps=21 if args.full else args.steps, step_duration_s=args.step_duration,
        calibration_file=None if args.recalibrate else (args.calibration or default_params_file(BedKind(args.bed))),
        node_overrides={"controller": controller},
        launch_arguments={"load_torque_n_m": str(args.load_torque)}, output_dir=args.output_dir, seed=args.seed,
        deployment=args.deployment)
    result = run_graph_experiment(run)
    if args.json:
        print(json.dumps(result, default=float))
    else:
        emit({k: v for k, v in result.items() if k != "per_step"}, as_json=False,
             title=f"{args.bed} experiment through the ROS graph")
    return 0 if result["launch_exit_status"] == 0 else 1
