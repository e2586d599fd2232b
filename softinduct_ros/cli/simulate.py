"""``softinduct simulate``: run a simulated test bed in-process, closed-loop or scripted.

Closed loop (the default): the seed's step protocol with the seed's controller for the bed,
through the same cores as the ROS graph (:mod:`softinduct_ros.experiments.closed_loop`),
calibrated from a params file (default ``config/experiments/<bed>.yaml``, written by
``--calibrate-to``)::

    softinduct simulate revolute --json                       # Smart Braid feedback, Table 5.3 PID
    softinduct simulate revolute --controller revolute_pid --feedback estimate --load-torque 0.65 --json
    softinduct simulate bellows --mass 9 --record bags/bellows9 && softinduct report bags/bellows9
    softinduct simulate continuum --calibrate-to config/experiments/continuum.yaml

Scripted (open-loop) valve sequences, selected by ``--protocol`` or ``--duration``::

    softinduct simulate continuum --protocol calibration --duration 60 --seed 3 --record bags/cal --json
    softinduct simulate bellows --protocol lateral --json     # §6.4.2: three levelled ~14 mm offsets

``--coil-play-rad`` gives the bellows coils a play (sensor hysteresis) in every mode; calibrate
with the same play as the loop runs (``--calibrate-to F --coil-play-rad W``, then ``--params F
--coil-play-rad W``).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np

from softinduct_ros.cli.output import emit
from softinduct_ros.cli.report import summary as report_summary
from softinduct_ros.control.configuration import ControllerMode
from softinduct_ros.estimation.fits import read_ros_parameters
from softinduct_ros.experiments.beds import SEED_CONTROLLER, FeedbackKind, loop_parameters
from softinduct_ros.experiments.calibrate_bed import (
    SweepData,
    calibrate,
    calibration_parameters,
    collect_sweep,
    read_parameters,
    verify,
    write_parameters,
)
from softinduct_ros.experiments.closed_loop import ExperimentConfig, run_experiment
from softinduct_ros.experiments.errors import ExperimentConfigError
from softinduct_ros.models.bellows import SEED_JOINT
from softinduct_ros.sim.errors import SimConfigError
from softinduct_ros.sim.protocols import BedKind, ProtocolKind, lateral_levelled_times_s, operator_for, schedule_for
from softinduct_ros.sim.recording import BagRecorder
from softinduct_ros.sim.runner import RunOptions, Trace, build_bed, recording_config_for, run

__all__ = ["default_params_file", "lateral_trials", "register", "write_calibration"]

_GAINS_NOTE = {
    BedKind.REVOLUTE: "revolute gains are not set here: the loop uses Table 5.3 by feedback type (Smart Braid kp 18.15, "
                      "ki 52.27, kd 4.16; encoder 19.80, 74.05, 3.4) and JOINT_GAIN_SCALE x those for revolute_joint; "
                      "add revolute.kp/ki/kd to override",
    BedKind.CONTINUUM: "continuum: seed k_c; a_cp, b_cp fitted (Eq 5.13)",
    BedKind.BELLOWS: "bellows: seed a_p, k_p; k_d is 0 (0 kg) or 0.1 (9 kg) by load case unless bellows.kd is set",
}
_CLOSED_LOOP_OPTIONS = ("controller", "feedback", "load_torque", "mass", "steps", "step_duration", "params")
_SCRIPTED_OPTIONS = ("protocol", "duration")


#: Experiment extras that the summary passes through (set-point peak, preload, error budget).
_SUMMARY_EXTRAS = ("max_setpoint", "steady_preload", "steady_estimation", "steady_control")

def default_params_file(kind: BedKind) -> Path:
    """``config/experiments/<bed>.yaml`` of the source tree."""
    return Path(__file__).resolve().parents[2] / "config" / "experiments" / f"{kind.value}.yaml"


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``simulate`` to the top-level parser."""
    parser = subparsers.add_parser("simulate", help="run a simulated test bed (revolute, continuum, bellows)")
    parser.add_argument("bed", choices=[k.value for k in BedKind], help="which test bed of the seed")
    scripted = parser.add_argument_group("scripted valve sequence (either of these runs it instead of the closed loop)")
    scripted.add_argument("--protocol", choices=[p.value for p in ProtocolKind], default=None,
                          help="scripted valve-command sequence (calibration when only --duration is given; "
                               "lateral: the bellows joint's §6.4.2 string test with an operator levelling it by "
                               "the IMU)")
    scripted.add_argument("--duration", type=float, default=None, metavar="S",
                          help="simulated seconds of a scripted run (default: the whole protocol)")
    parser.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    parser.add_argument("--record", type=Path, default=None, metavar="DIR",
                        help="write a rosbag2 MCAP bag of the graph's topics to this new folder")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--coil-play-rad", type=float, default=None, metavar="RAD",
                        help="bellows: play between each half's bend and the bend its coils see (sensor "
                             "hysteresis, 0-0.2 rad; default 0; 0.0097 gives the seed's 1.11 deg calibration "
                             "error, Table 6.3); applies to the calibration, scripted and closed-loop runs alike")
    loop = parser.add_argument_group("closed loop (the default: the seed's step protocol and controller)")
    loop.add_argument("--controller", choices=[m.value for m in ControllerMode], default=None,
                      help="controller (default: the seed's: revolute_pid, continuum_rate, bellows_rate)")
    loop.add_argument("--feedback", choices=[f.value for f in FeedbackKind], default=None,
                      help="estimate (inductance sensors, default) or ground_truth (encoder / camera / IMU)")
    loop.add_argument("--load-torque", type=float, default=None, metavar="NM", help="revolute load torque (N m)")
    loop.add_argument("--mass", type=float, default=None, metavar="KG", help="bellows end mass: 0 (default) or 9 kg")
    loop.add_argument("--steps", type=int, default=None, metavar="N", help="reference steps (default: all)")
    loop.add_argument("--step-duration", type=float, default=None, metavar="S", help="seconds per step (default 10)")
    loop.add_argument("--params", type=Path, default=None, metavar="FILE.yaml",
                      help="calibration and controller parameters (default: config/experiments/<bed>.yaml)")
    parser.add_argument("--calibrate-to", type=Path, default=None, metavar="FILE.yaml",
                        help="run the calibration and verification protocols, fit the bed's calibration and "
                             "write it with the loop's node parameters to this params file")
    parser.set_defaults(func=_handle)


def _handle(args: argparse.Namespace) -> int:
    kind = BedKind(args.bed)
    _check_coil_play(args, kind)
    if args.calibrate_to is not None:
        return _calibrate(args, kind)
    loop_options = [name for name in _CLOSED_LOOP_OPTIONS if getattr(args, name) is not None]
    scripted_options = [name for name in _SCRIPTED_OPTIONS if getattr(args, name) is not None]
    if loop_options and scripted_options:
        raise SimConfigError(
            f"{_flags(scripted_options)} run a scripted valve sequence and {_flags(loop_options)} the closed loop; "
            "give options of one kind")
    return _scripted(args, kind) if scripted_options else _closed_loop(args, kind)


def _check_coil_play(args: argparse.Namespace, kind: BedKind) -> None:
    play = args.coil_play_rad
    if play is None:
        return
    if kind is not BedKind.BELLOWS:
        raise SimConfigError(f"--coil-play-rad applies to the bellows bed, not {kind.value}")
    if not 0.0 <= play <= 0.2:
        raise SimConfigError(f"--coil-play-rad {play} must be in [0, 0.2] rad (0: no play)")


def _coil_play(args: argparse.Namespace) -> float:
    return args.coil_play_rad or 0.0


def _flags(names: list[str]) -> str:
    return ", ".join(f"--{name.replace('_', '-')}" for name in names)


def _scripted(args: argparse.Namespace, kind: BedKind) -> int:
    if args.duration is not None and not args.duration > 0.0:
        raise SimConfigError(f"--duration {args.duration} must be > 0 s")
    protocol = ProtocolKind(args.protocol or ProtocolKind.CALIBRATION.value)
    bed = build_bed(kind, seed=args.seed, coil_play_rad=_coil_play(args))
    schedule = schedule_for(kind, protocol, bed.max_pressure_pa)
    recorder = None
    if args.record is not None:
        recorder = BagRecorder(args.record, bed, recording_config_for(kind), seed=args.seed)
    try:
        result = run(bed, schedule, RunOptions(duration_s=args.duration), controller=operator_for(kind, protocol),
                     recorder=recorder)
    finally:
        if recorder is not None:
            recorder.close()
    summary = {"bed": kind.value, "protocol": protocol.value, "seed": args.seed, **result.summary()}
    if protocol is ProtocolKind.LATERAL:
        summary["lateral_trials"] = lateral_trials(result.trace, SEED_JOINT.cable_length_m)
    emit(summary, args.json, title=f"simulate {kind.value} {protocol.value}")
    return 0


def lateral_trials(trace: Trace, cable_length_m: float) -> list[dict[str, float]]:
    """Per §6.4.2 trial reached in ``trace``: motion-capture x, IMU v and the x a constant-curvature
    reading of the IMU predicts, ``h (1 - cos v) / v`` (the seed's IMU estimate), when levelled."""
    names = trace.truth_names
    x_index, v_index = names.index("x_mocap"), names.index("v_imu")
    trials = []
    for time_s in lateral_levelled_times_s():
        if trace.time_s.size == 0 or trace.time_s[-1] < time_s:
            break
        row = trace.truth_position[int(np.searchsorted(trace.time_s, time_s))]
        v = float(row[v_index])
        imu_x = cable_length_m * (1.0 - math.cos(v)) / v if v != 0.0 else 0.0
        trials.append({"time_s": time_s, "x_mocap_m": float(row[x_index]), "v_imu_rad": v, "imu_x_m": imu_x})
    return trials


def _experiment_config(args: argparse.Namespace, kind: BedKind, controller_values: dict[str, Any]) -> ExperimentConfig:
    mode = ControllerMode(args.controller) if args.controller else SEED_CONTROLLER[kind]
    optional = {"steps": args.steps, "step_duration_s": args.step_duration, "load_torque_n_m": args.load_torque,
                "end_mass_kg": args.mass, "coil_play_rad": args.coil_play_rad}
    return ExperimentConfig(mode, FeedbackKind(args.feedback or FeedbackKind.ESTIMATE.value), seed=args.seed,
                            controller_parameters=controller_values,
                            **{k: v for k, v in optional.items() if v is not None})


def _closed_loop(args: argparse.Namespace, kind: BedKind) -> int:
    if args.load_torque is not None and kind is not BedKind.REVOLUTE:
        raise ExperimentConfigError(f"--load-torque applies to the revolute bed, not {kind.value}; use --mass")
    if args.mass is not None and kind is not BedKind.BELLOWS:
        raise ExperimentConfigError(f"--mass applies to the bellows bed, not {kind.value}")
    params = args.params or default_params_file(kind)
    if not params.is_file():
        raise ExperimentConfigError(f"parameter file {params} does not exist; write it with "
                                    f"'softinduct simulate {kind.value} --calibrate-to {params}'")
    controller_values = {k: v for k, v in read_ros_parameters(params, "controller").items() if "." in k}
    config = _experiment_config(args, kind, controller_values)
    result = run_experiment(config, read_parameters(params, kind), args.record)
    extras = dict(result.extras)
    summary = {"bed": kind.value, "controller": config.mode.value, "feedback": config.feedback.value,
               "seed": config.seed, "params": str(params), "load_torque_n_m": config.load_torque_n_m,
               "end_mass_kg": config.end_mass_kg, "coil_play_rad": config.coil_play_rad,
               **report_summary(result.report, extras),
               **{k: v for k, v in extras.items() if k.startswith(_SUMMARY_EXTRAS)},
               "wall_time_s": result.wall_time_s, "bag": str(result.bag_dir or "")}
    if not args.json:
        summary.pop("per_step")
    emit(summary, args.json, title=f"closed loop {kind.value} {config.mode.value} ({config.feedback.value} feedback)")
    return 0


def _calibrate(args: argparse.Namespace, kind: BedKind) -> int:
    sample_period_s = 0.05 if kind is BedKind.BELLOWS else 0.02
    play = _coil_play(args)
    data = collect_sweep(kind, ProtocolKind.CALIBRATION, args.seed, sample_period_s, args.duration, coil_play_rad=play)
    check = collect_sweep(kind, ProtocolKind.VERIFICATION, args.seed + 1, sample_period_s, args.duration,
                          coil_play_rad=play)
    summary = write_calibration(args.calibrate_to, kind, args.seed, data, check, coil_play_rad=play)
    emit(summary, args.json, title=f"calibration of the {kind.value} bed")
    return 0


def write_calibration(path: Path, kind: BedKind, seed: int, data: SweepData, check: SweepData, *,
                      coil_play_rad: float = 0.0) -> dict[str, Any]:
    """Fit ``data``, verify on ``check``, write the params file; return the figures.

    ``coil_play_rad``: the bellows coils' play both sweeps ran with (rad; noted in the file's header).
    """
    calibration = calibrate(kind, data)
    scores = verify(calibration, check)
    nodes = loop_parameters(kind)
    for node, values in calibration_parameters(calibration).items():
        nodes[node] = nodes.get(node, {}) | values
    header = (f"softinduct simulate {kind.value} --calibrate-to (seed {seed}): fitted on the simulated "
              f"calibration sweep, verified on the verification sweep (seed {seed + 1})"
              + (f", coil play {coil_play_rad:g} rad" if coil_play_rad else "") + ".\n"
              + "\n".join(f"verification {k}: {v:.6g}" for k, v in scores.items()) + "\n" + _GAINS_NOTE[kind])
    write_parameters(path, nodes, header)
    play = {"coil_play_rad": coil_play_rad} if kind is BedKind.BELLOWS else {}
    return {"bed": kind.value, "params": str(path), "samples": int(data.time_s.size), **play,
            **{f"fit_{k}": v for k, v in (calibration.scores or {}).items()},
            **{f"verification_{k}": v for k, v in scores.items()},
            "fitted_pressure_per_angle_pa_per_rad": calibration.pressure_per_angle_pa_per_rad}
