"""Tracking report of a recorded experiment: the seed's metrics from a bag (no rclpy).

Reads ``/joint_reference`` and ``/sim/ground_truth`` (sensor_msgs/JointState) and, when present,
``/valve_command`` (peak pressure) and ``/joint_estimate`` (the estimate that was fed back, for the
plot, and the actuator forces: preload statistics).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from softinduct_ros.bags import BagReader
from softinduct_ros.bags.errors import BagConfigError
from softinduct_ros.experiments.metrics import TrackingReport, tracking_report

__all__ = ["plot_tracking", "report_from_bag", "summary"]

REFERENCE_TOPIC = "/joint_reference"
TRUTH_TOPIC = "/sim/ground_truth"
ESTIMATE_TOPIC = "/joint_estimate"


def _joint_states(reader: BagReader, topic: str) -> tuple[np.ndarray, list[str], np.ndarray]:
    if topic not in reader.topics:
        raise BagConfigError(f"{reader.path} has no {topic} topic (topics: {sorted(reader.topics)})")
    times, names, rows = [], [], []
    for _, msg in reader.decoded([topic]):
        times.append(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)
        names = list(msg.name)
        rows.append(np.asarray(msg.position, dtype=float))
    return np.asarray(times), names, np.vstack(rows)


def _columns(names: list[str], wanted: list[str], topic: str) -> list[int]:
    missing = [n for n in wanted if n not in names]
    if missing:
        raise BagConfigError(f"{topic} has no joint(s) {missing} (names: {names}); choose with --truth")
    return [names.index(n) for n in wanted]


def _peak_pressure_pa(reader: BagReader) -> float:
    if "/valve_command" not in reader.topics:
        return math.nan
    peaks = [max(msg.pressure_pa, default=math.nan) for _, msg in reader.decoded(["/valve_command"])]
    return float(np.nanmax(peaks)) if peaks else math.nan


def _preload_n(reader: BagReader) -> dict[str, float]:
    if "/joint_estimate" not in reader.topics:
        return {}
    forces = [np.asarray(msg.actuator_force_n, dtype=float) for _, msg in reader.decoded(["/joint_estimate"])]
    minima = np.array([np.nanmin(f) for f in forces if f.size and np.isfinite(f).any()])
    if minima.size == 0:
        return {}
    return {"preload_mean_n": float(minima.mean()), "preload_max_n": float(minima.max())}


def _estimate_series(reader: BagReader, names: list[str]) -> tuple[np.ndarray, np.ndarray] | None:
    """``(t, position)`` of ``/joint_estimate`` for the reference's joints (NaN where invalid)."""
    if ESTIMATE_TOPIC not in reader.topics:
        return None
    times, rows = [], []
    for _, msg in reader.decoded([ESTIMATE_TOPIC]):
        joints = list(msg.joint_names)
        columns = [joints.index(n) for n in names] if set(names) <= set(joints) else list(range(len(names)))
        position = np.asarray(msg.position, dtype=float)
        valid = np.asarray(msg.valid, dtype=bool)
        if position.size < len(names):
            continue
        ok = valid[columns] if valid.size == position.size else np.ones(len(columns), dtype=bool)
        row = np.where(ok, position[columns], np.nan)
        times.append(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)
        rows.append(row)
    return (np.asarray(times), np.vstack(rows)) if rows else None


def report_from_bag(bag: Path, truth_names: list[str] | None = None) -> tuple[TrackingReport, dict[str, Any]]:
    """Compute the tracking report of ``bag`` and the extra figures (peak pressure, preload)."""
    with BagReader(bag) as reader:
        t_ref, ref_names, ref = _joint_states(reader, REFERENCE_TOPIC)
        t_true, true_names, true = _joint_states(reader, TRUTH_TOPIC)
        columns = _columns(true_names, truth_names or ref_names, TRUTH_TOPIC)
        extras = {"max_valve_pressure_pa": _peak_pressure_pa(reader), **_preload_n(reader)}
        extras["estimate_series"] = _estimate_series(reader, ref_names)
    report = tracking_report(t_ref, ref, t_true, true[:, columns])
    extras["series"] = (t_ref, ref, t_true, true[:, columns])
    return report, extras


def summary(report: TrackingReport, extras: dict[str, Any]) -> dict[str, Any]:
    """The seed's figures in degrees, plus per-step values."""
    deg = math.degrees
    result: dict[str, Any] = {
        "steps": len(report.steps),
        "steady_state_rms_deg": deg(report.steady_mean_rad),
        "steady_state_rms_sd_deg": deg(report.steady_sd_rad),
        "transient_rms_deg": deg(report.transient_mean_rad),
        "transient_rms_sd_deg": deg(report.transient_sd_rad),
        "max_valve_pressure_pa": extras["max_valve_pressure_pa"],
    }
    result.update({k: v for k, v in extras.items() if k.startswith("preload")})
    result["per_step"] = [
        {"reference_deg": [deg(v) for v in s.reference_rad], "transient_rms_deg": deg(s.transient_rms_rad),
         "steady_state_rms_deg": deg(s.steady_rms_rad)} for s in report.steps]
    return result


def plot_tracking(path: Path, series: tuple[np.ndarray, ...],
                  estimate: tuple[np.ndarray, np.ndarray] | None = None) -> None:
    """PNG of reference, estimate (when recorded) and ground truth against time, in degrees."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t_ref, ref, t_true, true = series
    origin = min(t_ref[0], t_true[0])
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.step(t_ref - origin, np.degrees(ref), where="post", label="reference")
    if estimate is not None:
        ax.plot(estimate[0] - origin, np.degrees(estimate[1]), label="estimate", linewidth=0.8)
    ax.plot(t_true - origin, np.degrees(true), label="ground truth", linewidth=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("joint angle [deg]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
