"""Benchmark: bellows coil-circuit inductance paths (seed Ch VI) against the adaptive reference.

Reported, for the seed's 12-coil circuit (66 coil pairs) at random poses within |u|, |v| <= 45 deg
per half:

- adaptive reference (Eq 6.7 by ``scipy.integrate.dblquad``, rtol 1e-10) versus the fast
  vectorised Neumann path (closed-form inner integral, periodic trapezoid with 32 nodes): time per
  coil pair of each and their ratio, and the largest relative difference over the sampled pairs
  (the reference is the baseline; it is sampled on ``--pairs`` pairs because one whole circuit
  costs it tens of seconds);
- fast path time per whole circuit pose (batch of poses) and per pose one at a time;
- table path (:class:`JointInductanceTable`, bicubic splines): build time, time per pose for all
  four channels, and its largest and RMS relative error against the fast path.

Run: ``.venv/bin/python -m softinduct_ros.bench.bellows [--pairs 8 --poses 200 --grid 41]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from softinduct_ros.models import bellows, coils

__all__ = ["main", "run"]

_HALF_RANGE_RAD = np.pi / 4.0


def _random_poses(n_poses: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-_HALF_RANGE_RAD, _HALF_RANGE_RAD, size=(n_poses, 4))


def _bench_reference(n_pairs: int) -> dict[str, float]:
    """Adaptive reference vs fast path on ``n_pairs`` coil pairs of bent seed circuits."""
    circuit = bellows.SEED_JOINT.circuit(bellows.Half.DISTAL)
    radius = circuit.coil_radius_m
    rng = np.random.default_rng(1)
    i_all, j_all = np.triu_indices(circuit.n_coils, k=1)
    picks = rng.choice(len(i_all), size=n_pairs, replace=False)
    poses = _random_poses(n_pairs, seed=2)
    reference_s = fast_s = 0.0
    worst = 0.0
    for pick, pose in zip(picks, poses, strict=True):
        centres, normals = bellows.bent_coil_loops(circuit, pose[0], pose[1])
        loops = (centres[i_all[pick]], normals[i_all[pick]], radius, centres[j_all[pick]], normals[j_all[pick]], radius)
        start = time.perf_counter()
        reference = coils.mutual_inductance_neumann(*loops)
        reference_s += time.perf_counter() - start
        start = time.perf_counter()
        fast = float(coils.mutual_inductance(*loops))
        fast_s += time.perf_counter() - start
        worst = max(worst, abs(fast / reference - 1.0))
    return {
        "pairs_sampled": n_pairs,
        "reference_s_per_pair": reference_s / n_pairs,
        "fast_s_per_pair_single_call": fast_s / n_pairs,
        "speedup_single_pair": reference_s / fast_s,
        "max_relative_error_fast_vs_reference": worst,
    }


def _bench_fast_and_table(n_poses: int, n_grid: int) -> dict[str, float]:
    """Fast path per circuit pose and table path per joint pose, with the table's accuracy."""
    circuit = bellows.SEED_JOINT.circuit(bellows.Half.DISTAL)
    poses = _random_poses(n_poses)
    start = time.perf_counter()
    fast = bellows.joint_inductances(bellows.JointPose(*poses.T))
    fast_batch_s = (time.perf_counter() - start) / (n_poses * fast.shape[-1])
    start = time.perf_counter()
    for pose in poses[:20]:
        bellows.bent_circuit_inductance(circuit, pose[0], pose[1])
    fast_single_s = (time.perf_counter() - start) / min(20, n_poses)
    start = time.perf_counter()
    table = bellows.JointInductanceTable(half_range_rad=_HALF_RANGE_RAD, n_grid=n_grid)
    build_s = time.perf_counter() - start
    start = time.perf_counter()
    tabulated = np.array([table.inductances(*pose) for pose in poses])
    table_s = (time.perf_counter() - start) / n_poses
    error = np.abs(tabulated / fast - 1.0)
    return {
        "fast_s_per_circuit_pose_batched": fast_batch_s,
        "fast_s_per_circuit_pose_single": fast_single_s,
        "table_grid_points_per_axis": n_grid,
        "table_build_s": build_s,
        "table_s_per_joint_pose_4_channels": table_s,
        "table_max_relative_error": float(error.max()),
        "table_rms_relative_error": float(np.sqrt(np.mean(error**2))),
    }


def run(n_pairs: int = 8, n_poses: int = 200, n_grid: int = 41) -> dict[str, dict[str, float]]:
    """Run the benchmark and return ``{"reference_vs_fast": ..., "fast_and_table": ...}``."""
    reference = _bench_reference(n_pairs)
    fast_and_table = _bench_fast_and_table(n_poses, n_grid)
    pairs = bellows.SEED_JOINT.circuit(bellows.Half.DISTAL).n_coils
    pairs = pairs * (pairs - 1) // 2
    reference["reference_s_per_circuit_pose_estimated"] = reference["reference_s_per_pair"] * pairs
    reference["speedup_per_circuit_pose"] = (
        reference["reference_s_per_circuit_pose_estimated"] / fast_and_table["fast_s_per_circuit_pose_batched"]
    )
    return {"reference_vs_fast": reference, "fast_and_table": fast_and_table}


def _unit(name: str) -> str:
    """Unit of a figure from its name."""
    if name.endswith("_s") or "_s_per_" in name:
        return "s"
    if "speedup" in name:
        return "x"
    return "1" if "error" in name else ""


def _print_table(results: dict[str, dict[str, float]]) -> None:
    for section, figures in results.items():
        print(section)
        for name, value in figures.items():
            text = f"{value:.3e}" if isinstance(value, float) else str(value)
            print(f"  {name:<45} {text:>12} {_unit(name)}")


def main(argv: list[str] | None = None) -> dict[str, dict[str, float]]:
    """Print the table and return the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pairs", type=int, default=8, help="coil pairs sampled for the adaptive reference")
    parser.add_argument("--poses", type=int, default=200, help="random joint poses for fast and table paths")
    parser.add_argument("--grid", type=int, default=41, help="table grid points per axis")
    args = parser.parse_args(argv)
    results = run(args.pairs, args.poses, args.grid)
    _print_table(results)
    return results


if __name__ == "__main__":
    main()
