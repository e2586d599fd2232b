"""``softinduct calibrate BAG``: fit calibrations from a recorded bag and write node parameters.

Inputs and ground truth are ``TOPIC:FIELD[SELECTOR]`` specs; the selector picks an array element
by index or by the message's names (``/inductance:inductance_h[muscle_1]``,
``/sim/ground_truth:position[alpha]``). Ground truth is interpolated at the input stamps
(:mod:`softinduct_ros.estimation.alignment`), samples with LDC error flags or ``valid = false``
are dropped, the last 25 % (``--holdout``) or a second bag (``--verify``) verifies the fit.

Presets (seed equations):

- ``muscle-length``: per channel ``l = a L + b`` (Eq 4.2), ``/inductance`` -> ``/sim/actuator_lengths``;
  writes the ``calibration`` node's parameters.
- ``muscle-force``: Eq 5.5 per muscle from ``/pressures`` and ``/sim/actuator_lengths`` against the
  cable tensions ``/sim/ground_truth:position[cable_tension_i]``; writes the revolute ``force_*``.
- ``continuum-angle``: Eq 5.11 from two inductances against ``position[alpha]``.
- ``bellows-orientation``: Table 6.3 4th-order polynomials per half (``--sensors 2`` or 1); also
  reports the tip orientation RMSE of Table 6.3 against the IMU. The per-half targets come from
  the instruments in ``/sim/ground_truth`` (:mod:`softinduct_ros.estimation.halves`), chosen with
  ``--halves``:

  - ``pose`` (default): the IMU orientation (``u_imu, v_imu``, or ``u, v``) and the motion-capture
    plate position (``x_mocap, y_mocap, z_mocap``, base frame) solved as two constant-curvature
    halves (Eq 6.2). The default, by measurement on the simulated bed (full calibration and
    verification protocols, three §6.4.2 trials; issue 6 report): two-sensor lateral error
    -0.02/0.03/0.01 mm instead of 2.09/2.15/2.12 mm, Table 6.3 verification RMSE 0.071 deg instead of
    0.193 deg (one-sensor 0.175 instead of 0.219 deg). Needs motion capture during the calibration
    sweep (the seed had it only in §6.4.2).
  - ``imu-split``: the seed's ``u_a = u_b = u_imu / 2``, ``v_a = v_b = v_imu / 2`` (§6.4.1): IMU only,
    but biased wherever the halves bend unevenly (an end mass on the arm), which the lateral
    estimate inherits.

  The true half angles a simulator may also publish (``u_a`` ...) are never used as targets.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import re
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from matplotlib.figure import Figure

from softinduct_ros.bags.errors import BagConfigError
from softinduct_ros.bags.reader import TopicArrays, read_topic_arrays
from softinduct_ros.cli.bag_plot import field_unit
from softinduct_ros.estimation.alignment import align_to, holdout_split
from softinduct_ros.estimation.bellows import (
    BELLOWS_TARGETS,
    BellowsCalibration,
    orientation_error_rad,
    sensor_inputs,
)
from softinduct_ros.estimation.errors import CalibrationFitError, EstimationConfigError
from softinduct_ros.estimation.fits import (
    CalibrationModel,
    FitScore,
    ModelKind,
    fit_model,
    score_model,
    write_ros_parameters,
)
from softinduct_ros.estimation.halves import HalfTargets, calibration_halves, imu_split_halves
from softinduct_ros.estimation.lengths import LengthCalibration

__all__ = ["FieldSpec", "HalfTarget", "parse_spec", "register", "run"]

PRESETS = ("muscle-length", "muscle-force", "continuum-angle", "bellows-orientation")
_SPEC = re.compile(r"^(?P<topic>/[^:]+):(?P<field>[A-Za-z_][\w.]*)(?:\[(?P<selector>[^\]]+)\])?$")
_NAME_FIELDS = {"inductance_h": "channel_names", "frequency_hz": "channel_names", "data_codes": "channel_names",
                "length_m": "names", "velocity_m_per_s": "names", "pressure_pa": "names",
                "position": "name", "velocity": "name", "effort": "name"}
_VALIDITY = {"inductance_h": ("error_flags", lambda f: f == 0), "length_m": ("valid", lambda v: v.astype(bool))}


class FieldSpec(NamedTuple):
    """``topic:field[selector]`` with an affine map ``value * scale + offset`` (for derived inputs)."""

    topic: str
    field: str
    selector: str | None = None
    scale: float = 1.0
    offset: float = 0.0

    @property
    def label(self) -> str:
        """The selector, or ``field`` when there is none."""
        return self.selector or self.field


def parse_spec(text: str) -> FieldSpec:
    """Parse ``/topic:field`` or ``/topic:field[selector]``.

    Raises:
        EstimationConfigError: the text does not have that form.
    """
    match = _SPEC.match(text)
    if match is None:
        raise EstimationConfigError(
            f"field spec {text!r} is not TOPIC:FIELD[SELECTOR], e.g. /inductance:inductance_h[muscle_1]")
    return FieldSpec(match["topic"], match["field"], match["selector"])


class Series(NamedTuple):
    """One field over time: times (s) and values (NaN where the message flags them invalid)."""

    time_s: np.ndarray
    values: np.ndarray


def _column(spec: FieldSpec, values: np.ndarray, names: np.ndarray | None) -> int:
    if spec.selector is None:
        if values.ndim == 1:
            return -1
        raise EstimationConfigError(f"{spec.topic}:{spec.field} is an array; add [index] or [name]")
    if spec.selector.isdigit():
        return int(spec.selector)
    row = [str(n) for n in names[0]] if names is not None and len(names) else []
    if spec.selector not in row:
        raise EstimationConfigError(f"{spec.topic} has no {spec.selector!r} in its names {row}")
    return row.index(spec.selector)


def read_series(bag: Path, spec: FieldSpec) -> Series:
    """Read one spec from a bag (time = ``header.stamp`` when set, else the receive time)."""
    extra = [f for f in (_NAME_FIELDS.get(spec.field), _VALIDITY.get(spec.field, (None,))[0]) if f]
    arrays = read_topic_arrays(bag, spec.topic, [spec.field, *extra])
    names = arrays.values.get(_NAME_FIELDS.get(spec.field, ""))
    raw = np.asarray(arrays.values[spec.field], dtype=float)
    column = _column(spec, raw, names)
    values = raw if column < 0 else raw[:, column]
    if spec.field in _VALIDITY:
        field, ok = _VALIDITY[spec.field]
        flags = np.asarray(arrays.values[field])
        values = np.where(ok(flags if column < 0 else flags[:, column]), values, np.nan)
    return Series(_stamps_s(arrays), values * spec.scale + spec.offset)


def _stamps_s(arrays: TopicArrays) -> np.ndarray:
    """Message times (s): ``header.stamp`` when set, else the receive time."""
    stamps = arrays.stamp_ns if arrays.stamp_ns is not None and np.any(arrays.stamp_ns) else arrays.log_time_ns
    return np.asarray(stamps, dtype=float) * 1e-9


class HalfTarget(NamedTuple):
    """A bellows half component (``u_a`` ...) derived from the tip pose instruments (``--halves``)."""

    component: str
    halves: HalfTargets

    @property
    def label(self) -> str:
        """The component's name."""
        return self.component


_TRUTH_TOPIC = "/sim/ground_truth"
_ORIENTATION_FIELDS = (("u_imu", "v_imu"), ("u", "v"))
_POSITION_FIELDS = ("x_mocap", "y_mocap", "z_mocap")


@functools.lru_cache(maxsize=4)
def _truth_columns(bag: Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Stamps (s) and every named column of the ground-truth topic, read once per bag and run."""
    arrays = read_topic_arrays(bag, _TRUTH_TOPIC, ["position", "name"])
    if not len(arrays.values["name"]):
        raise CalibrationFitError(f"{bag}: topic {_TRUTH_TOPIC} has no messages")
    position = np.asarray(arrays.values["position"], dtype=float)
    return _stamps_s(arrays), {str(n): position[:, i] for i, n in enumerate(arrays.values["name"][0])}


def _tip_orientation(bag: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stamps (s) and the IMU's tip rotation vector ``u, v`` (rad; ``u_imu, v_imu``, else ``u, v``)."""
    time_s, columns = _truth_columns(bag)
    for u, v in _ORIENTATION_FIELDS:
        if u in columns and v in columns:
            return time_s, columns[u], columns[v]
    raise EstimationConfigError(f"{bag}: {_TRUTH_TOPIC} has no tip orientation (u_imu, v_imu or u, v) for the "
                                f"bellows targets (names: {list(columns)})")


@functools.lru_cache(maxsize=4)
def _half_series(bag: Path, halves: HalfTargets) -> dict[str, Series]:
    """All four half components at the ground-truth stamps (:func:`~softinduct_ros.estimation.halves.calibration_halves`)."""
    time_s, u, v = _tip_orientation(bag)
    columns = _truth_columns(bag)[1]
    position = None
    if halves is HalfTargets.POSE:
        if not set(_POSITION_FIELDS) <= set(columns):
            raise EstimationConfigError(
                f"{bag}: --halves pose needs the plate position {', '.join(_POSITION_FIELDS)} in {_TRUTH_TOPIC} "
                f"(names: {list(columns)}); record motion capture during the sweep or use --halves imu-split")
        position = np.column_stack([columns[f] for f in _POSITION_FIELDS])
    targets = calibration_halves(halves, u, v, position)
    return {name: Series(time_s, values) for name, values in targets.items()}


def read_target(bag: Path, target: FieldSpec | HalfTarget) -> Series:
    """A job's ground truth: a recorded field, or a half component derived from the tip pose."""
    if isinstance(target, HalfTarget):
        return _half_series(bag, target.halves)[target.component]
    return read_series(bag, target)


class Job(NamedTuple):
    """One model to fit: kind, input specs, target spec, names and units."""

    kind: ModelKind
    inputs: tuple[FieldSpec, ...]
    target: FieldSpec | HalfTarget
    target_name: str
    input_units: tuple[str, ...]
    target_unit: str


class Dataset(NamedTuple):
    """Aligned finite samples of a job: inputs (N, k), target (N,), times (N,), alignment figures."""

    inputs: np.ndarray
    target: np.ndarray
    time_s: np.ndarray
    max_gap_s: float
    alignment_rms: float


def assemble(bag: Path, job: Job) -> Dataset:
    """Read, align (to the first input's stamps) and drop invalid samples."""
    first = read_series(bag, job.inputs[0])
    columns = [first.values]
    for spec in job.inputs[1:]:
        series = read_series(bag, spec)
        same = series.time_s.shape == first.time_s.shape and np.array_equal(series.time_s, first.time_s)
        columns.append(series.values if same else align_to(series.time_s, series.values, first.time_s).values)
    truth = read_target(bag, job.target)
    aligned = align_to(truth.time_s, truth.values, first.time_s)
    x, y = np.column_stack(columns), aligned.values
    keep = np.all(np.isfinite(x), axis=1) & np.isfinite(y)
    if not np.any(keep):
        raise CalibrationFitError(f"{bag}: no valid aligned samples for {job.target_name}")
    return Dataset(x[keep], y[keep], first.time_s[keep], aligned.max_gap_s, aligned.residual_rms)


class JobResult(NamedTuple):
    """A fitted model with its verification data and score."""

    model: CalibrationModel
    fit: Dataset
    verify: Dataset
    verification: FitScore


def _subset(data: Dataset, part: slice) -> Dataset:
    return data._replace(inputs=data.inputs[part], target=data.target[part], time_s=data.time_s[part])


def run_job(job: Job, bag: Path, verify_bag: Path | None, holdout: float) -> JobResult:
    """Fit on the bag (or its first part) and score on the verification data."""
    data = assemble(bag, job)
    if verify_bag is None:
        fit_part, verify_part = holdout_split(data.target.size, holdout)
        fit_data, verify_data = _subset(data, fit_part), _subset(data, verify_part)
    else:
        fit_data, verify_data = data, assemble(verify_bag, job)
    model = fit_model(job.kind, fit_data.inputs, fit_data.target, input_names=[s.label for s in job.inputs],
                      target_name=job.target_name, input_units=job.input_units, target_unit=job.target_unit)
    return JobResult(model, fit_data, verify_data, score_model(model, verify_data.inputs, verify_data.target))


def _bag_names(bag: Path, spec: FieldSpec) -> list[str]:
    names_field = _NAME_FIELDS[spec.field]
    arrays = read_topic_arrays(bag, spec.topic, [names_field])
    column = arrays.values[names_field]
    if not len(column):
        raise CalibrationFitError(f"{bag}: topic {spec.topic} has no messages")
    return [str(n) for n in column[0]]


def _muscle_length_jobs(args: argparse.Namespace) -> list[Job]:
    channels = args.channels or _bag_names(args.bag, FieldSpec("/inductance", "inductance_h"))
    actuators = args.actuators or _bag_names(args.bag, FieldSpec("/sim/actuator_lengths", "length_m"))
    if not args.actuators and set(channels) <= set(actuators):
        actuators = channels
    return [Job(ModelKind.LINEAR, (FieldSpec("/inductance", "inductance_h", c),),
                FieldSpec("/sim/actuator_lengths", "length_m", a), a, ("H",), "m")
            for c, a in zip(channels, actuators)]


def _muscle_force_jobs(args: argparse.Namespace) -> list[Job]:
    actuators = args.actuators or _bag_names(args.bag, FieldSpec("/pressures", "pressure_pa"))[:2]
    le = args.extended_length_m
    return [Job(ModelKind.FORCE, (FieldSpec("/pressures", "pressure_pa", a),
                                  FieldSpec("/sim/actuator_lengths", "length_m", a, -1.0 / le, 1.0)),
                FieldSpec("/sim/ground_truth", "position", f"cable_tension_{i + 1}"), a, ("Pa", "1"), "N")
            for i, a in enumerate(actuators)]


def _continuum_jobs(args: argparse.Namespace) -> list[Job]:
    channels = args.channels or ["muscle_1", "muscle_2"]
    return [Job(ModelKind.LINEAR2, tuple(FieldSpec("/inductance", "inductance_h", c) for c in channels[:2]),
                FieldSpec("/sim/ground_truth", "position", "alpha"), "alpha", ("H", "H"), "rad")]


def _bellows_jobs(args: argparse.Namespace) -> list[Job]:
    kind = ModelKind.POLY4_2D if args.sensors == 2 else ModelKind.POLY4
    return [Job(kind, tuple(FieldSpec("/inductance", "inductance_h", c) for c in sensor_inputs(t, args.sensors)),
                HalfTarget(t, HalfTargets(args.halves)), t, ("H",) * args.sensors, "rad") for t in BELLOWS_TARGETS]


def _explicit_jobs(args: argparse.Namespace) -> list[Job]:
    if not (args.model and args.input and args.target):
        raise EstimationConfigError("give --preset, or all of --model, --input (repeatable) and --target")
    inputs = tuple(parse_spec(s) for s in args.input)
    target = parse_spec(args.target)
    return [Job(ModelKind(args.model), inputs, target, target.label,
                tuple(field_unit(s.field) for s in inputs), field_unit(target.field))]


_JOBS: dict[str | None, Callable[[argparse.Namespace], list[Job]]] = {
    "muscle-length": _muscle_length_jobs, "muscle-force": _muscle_force_jobs,
    "continuum-angle": _continuum_jobs, "bellows-orientation": _bellows_jobs, None: _explicit_jobs,
}


def node_parameters(args: argparse.Namespace, results: Sequence[JobResult]) -> tuple[str, dict[str, Any]]:
    """The node name and flat parameters the fitted models configure."""
    models = [r.model for r in results]
    if args.preset == "muscle-length":
        return "calibration", LengthCalibration.from_models([m.target_name for m in models], models).to_parameters()
    if args.preset == "muscle-force":
        terms = ("p00_n", "p10_n_per_pa", "p01_n", "p11_n_per_pa", "p02_n")
        return "joint_estimator", {"mode": "revolute", "input_names": [m.target_name for m in models],
                                   "extended_length_m": [args.extended_length_m] * len(models),
                                   **{f"force_{t}": [m.coefficients[i] for m in models] for i, t in enumerate(terms)}}
    if args.preset == "continuum-angle":
        m = models[0]
        return "joint_estimator", {"mode": "continuum_inductance", "input_names": list(m.input_names),
                                   "continuum_coefficients": list(m.coefficients),
                                   "continuum_min_inductance_h": list(m.input_min),
                                   "continuum_max_inductance_h": list(m.input_max)}
    if args.preset == "bellows-orientation":
        calibration = BellowsCalibration({m.target_name: m for m in models})
        return "joint_estimator", {"mode": "bellows", "input_names": ["L_1a", "L_2a", "L_3b", "L_4b"],
                                   **calibration.to_parameters()}
    return args.node, {f"model.{k}": v for k, v in models[0].to_parameters().items()}


def _bellows_orientation_rmse(results: Sequence[JobResult], verify_bag: Path, cable_length_m: float) -> float:
    """Table 6.3's metric on the verification data: RMS angle between estimated and IMU tip axes.

    The IMU split of the verification bag composes to exactly the IMU's tip axis, whatever the targets.
    """
    by_target = {r.model.target_name: r for r in results}
    n = min(r.verify.target.size for r in results)
    estimated = np.column_stack([by_target[t].model.evaluate(by_target[t].verify.inputs[:n]) for t in BELLOWS_TARGETS])
    time_s = by_target[BELLOWS_TARGETS[0]].verify.time_s[:n]
    stamps_s, u, v = _tip_orientation(verify_bag)
    truth = imu_split_halves(align_to(stamps_s, u, time_s).values, align_to(stamps_s, v, time_s).values)
    errors = orientation_error_rad(estimated, truth, cable_length_m)
    return float(np.sqrt(np.nanmean(errors**2)))


def summary(args: argparse.Namespace, results: Sequence[JobResult]) -> dict[str, Any]:
    """The figures printed by ``--json`` (worst case over the models, plus each model's)."""
    units = sorted({r.model.target_unit for r in results})
    report: dict[str, Any] = {
        "preset": args.preset, "output": str(args.output), "units": units[0] if len(units) == 1 else units,
        "r2": min(r.model.r_squared for r in results), "residual_rms": max(r.model.residual_rms for r in results),
        "verification_rms": max(r.verification.residual_rms for r in results),
        "verification_r2": min(r.verification.r_squared for r in results),
        "alignment_max_gap_s": max(r.fit.max_gap_s for r in results),
        "alignment_rms": max(r.fit.alignment_rms for r in results),
        "models": [{"target": r.model.target_name, "inputs": list(r.model.input_names), "kind": r.model.kind.value,
                    "r2": r.model.r_squared, "residual_rms": r.model.residual_rms, "n_fit": r.model.n_samples,
                    "verification_rms": r.verification.residual_rms, "verification_r2": r.verification.r_squared,
                    "n_verify": r.verification.n_samples, "units": r.model.target_unit} for r in results],
    }
    if args.preset == "bellows-orientation":
        report["halves"] = args.halves
        report["orientation_rmse_rad"] = _bellows_orientation_rmse(results, args.verify or args.bag, 0.197)
    return report


def save_plot(path: Path, results: Sequence[JobResult]) -> None:
    """PNG per model: truth vs prediction (fit and verification) and residuals over time."""
    figure = Figure(figsize=(10, 3.2 * len(results)), layout="tight")
    axes = figure.subplots(len(results), 2, squeeze=False)
    for row, r in zip(axes, results):
        unit = r.model.target_unit
        for data, label in ((r.fit, "fit"), (r.verify, "verification")):
            predicted = r.model.evaluate(data.inputs)
            row[0].plot(data.target, predicted, ".", ms=2, label=label)
            row[1].plot(data.time_s - r.fit.time_s[0], data.target - predicted, ".", ms=2, label=label)
        row[0].set(xlabel=f"ground truth {r.model.target_name} [{unit}]", ylabel=f"calibrated [{unit}]",
                   title=f"{r.model.target_name}: R2 {r.model.r_squared:.5f}")
        row[1].set(xlabel="time [s]", ylabel=f"residual [{unit}]",
                   title=f"RMS fit {r.model.residual_rms:.3g}, verify {r.verification.residual_rms:.3g} {unit}")
        row[0].legend()
    figure.savefig(path, dpi=100)


def _print_text(report: dict[str, Any]) -> None:
    for m in report["models"]:
        print(f"{m['target']:>16} {m['kind']:>9}  R2 {m['r2']:.6f}  residual RMS {m['residual_rms']:.4g} "
              f"{m['units']}  verification RMS {m['verification_rms']:.4g} {m['units']} "
              f"(n = {m['n_fit']} + {m['n_verify']})")
    print(f"alignment: max gap {report['alignment_max_gap_s'] * 1e3:.2f} ms, "
          f"interpolation residual RMS {report['alignment_rms']:.3g}")
    if "orientation_rmse_rad" in report:
        print(f"tip orientation RMSE (verification, {report['halves']} half targets) "
              f"{math.degrees(report['orientation_rmse_rad']):.3f} deg")
    print(f"wrote {report['output']}")


def run(args: argparse.Namespace) -> int:
    """Handler of ``softinduct calibrate``."""
    _truth_columns.cache_clear()  # ground truth and derived targets are shared by the jobs of one run only
    _half_series.cache_clear()
    try:
        jobs = _JOBS[args.preset](args)
    except BagConfigError as err:
        raise EstimationConfigError(f"{args.bag}: {err}") from err
    results = [run_job(job, args.bag, args.verify, args.holdout) for job in jobs]
    node, parameters = node_parameters(args, results)
    write_ros_parameters(args.output, node, parameters)
    if args.plot:
        save_plot(args.plot, results)
    report = summary(args, results)
    if args.json:
        json.dump(report, sys.stdout)
        print()
    else:
        _print_text(report)
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``calibrate`` to the top-level parser."""
    parser = subparsers.add_parser("calibrate", help="fit calibrations from a bag and write node parameters",
                                   description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("bag", type=Path, help="bag folder with inputs and ground truth")
    parser.add_argument("--preset", choices=PRESETS, help="what to calibrate (see above)")
    parser.add_argument("--model", choices=[k.value for k in ModelKind], help="explicit model kind")
    parser.add_argument("--input", action="append", help="explicit input TOPIC:FIELD[SELECTOR] (repeatable)")
    parser.add_argument("--target", help="explicit ground truth TOPIC:FIELD[SELECTOR]")
    parser.add_argument("--node", default="calibration", help="node name of an explicit model's YAML")
    parser.add_argument("--verify", type=Path, help="verify on this bag instead of a hold-out part")
    parser.add_argument("--holdout", type=float, default=0.25, help="fraction held out for verification")
    parser.add_argument("--sensors", type=int, choices=(1, 2), default=2, help="bellows: sensors per component")
    parser.add_argument("--halves", choices=[h.value for h in HalfTargets], default=HalfTargets.POSE.value,
                        help="bellows: per-half targets from IMU + motion capture (pose) or the seed's IMU split")
    parser.add_argument("--channels", nargs="+", help="inductance channels (default: from the bag)")
    parser.add_argument("--actuators", nargs="+", help="actuator names (default: from the bag)")
    parser.add_argument("--extended-length-m", type=float, default=0.29, help="muscle-force: l_e of Eq 5.4 [m]")
    parser.add_argument("-o", "--output", type=Path, required=True, help="parameter YAML to write")
    parser.add_argument("--json", action="store_true", help="print one JSON object of figures")
    parser.add_argument("--plot", type=Path, help="save a PNG of fit and residuals")
    parser.set_defaults(func=run)
