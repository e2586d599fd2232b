"""Simulator figures: real-time factor per bed, continuum hysteresis, braid linearity.

Run ``.venv/bin/python -m softinduct_ros.bench.sim`` (full: ~1.5 min; RTF best of 3 runs of 10 s) or ``--quick``. Prints a table and returns
the figures as a dict. Targets (the issue): RTF >= 20 (revolute, continuum), >= 5 (bellows).
Seed figures: continuum linear fit R^2 = 0.826 and 597 deg/MPa (Table 5.4); braid sensitivity
7.4e-8 H/mm (Ch V, §5.4) and 6.81e-8 H/mm (Ch IV, Eq 4.2).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence

import numpy as np

from softinduct_ros.sim.bellows_joint import BellowsConfig, BellowsJoint
from softinduct_ros.sim.continuum import ContinuumManipulator
from softinduct_ros.sim.muscle import SEED_MUSCLE_1, SEED_MUSCLE_2, MuscleTables
from softinduct_ros.sim.plant import PlantModel
from softinduct_ros.sim.protocols import BedKind, ProtocolKind, Schedule, bellows_pressures_pa, schedule_for
from softinduct_ros.sim.revolute import RevoluteJoint
from softinduct_ros.sim.runner import RunOptions, run

TARGET_RTF = {"revolute": 20.0, "continuum": 20.0, "bellows": 5.0}
SEED_R_SQUARED = 0.826
SEED_SLOPE_DEG_PER_MPA = 597.0
SEED_SENSITIVITY_H_PER_MM = 7.4e-8


def _rtf(bed: PlantModel, command: np.ndarray, seconds: float) -> float:
    start = time.perf_counter()
    for _ in range(round(seconds / 1e-3)):
        bed.step(command, 1e-3)
    return seconds / (time.perf_counter() - start)


def real_time_factors(seconds: float, tables: MuscleTables, repeats: int = 1) -> dict[str, float]:
    """Bed.step at 1 ms for ``seconds`` of simulated time, per bed: the best of ``repeats`` runs
    (wall clock on one core; the best run is the least disturbed by other processes)."""
    bellows_table = BellowsJoint(BellowsConfig(table_grid_points=16)).inductance_table
    beds = {
        "revolute": (lambda: RevoluteJoint(tables=tables), np.array([0.25e6, 0.15e6])),
        "continuum": (lambda: ContinuumManipulator(tables=tables), np.array([0.12e6, 0.05e6])),
        "bellows": (lambda: BellowsJoint(BellowsConfig(table_grid_points=16), inductance_table=bellows_table),
                    bellows_pressures_pa(0.03e6, 0.02e6)),
    }
    return {name: max(_rtf(build(), command, seconds) for _ in range(repeats))
            for name, (build, command) in beds.items()}


def continuum_hysteresis(tables: MuscleTables, duration_s: float | None) -> dict[str, float]:
    """Linear fit of tip angle on measured Delta P over the §5.3.2 calibration (Eq 5.13)."""
    bed = ContinuumManipulator(seed=0, tables=tables)
    schedule: Schedule = schedule_for(BedKind.CONTINUUM, ProtocolKind.CALIBRATION, bed.max_pressure_pa)
    result = run(bed, schedule, RunOptions(trace_period_s=0.05, duration_s=duration_s))
    angle = np.degrees(result.trace.truth_position[:, 0])
    delta = (result.trace.pressure_pa[:, 0] - result.trace.pressure_pa[:, 1]) / 1e6
    slope, offset = np.polyfit(delta, angle, 1)
    r_squared = 1.0 - np.var(angle - (slope * delta + offset)) / np.var(angle)
    return {"r_squared": float(r_squared), "slope_deg_per_mpa": float(slope), "offset_deg": float(offset),
            "run_rtf": result.real_time_factor}


def braid_linearity(tables: MuscleTables) -> dict[str, float]:
    """Linear fit of L(l) over Ch IV's stroke (290 -> 232.5 mm) and the revolute stroke."""
    figures = {}
    for label, (low, high) in {"ch4_stroke": (0.2325, 0.29), "revolute_stroke": (0.2407, 0.2813)}.items():
        lengths = np.linspace(low, high, 60)
        inductance = np.array([tables.table(np.array([x, x]))[3, 0] for x in lengths])
        slope, offset = np.polyfit(lengths * 1e3, inductance, 1)
        residual = inductance - (slope * lengths * 1e3 + offset)
        figures[f"{label}_sensitivity_h_per_mm"] = float(-slope)
        figures[f"{label}_r_squared"] = float(1.0 - residual.var() / inductance.var())
    figures["inductance_range_uh"] = (float(tables.inductance_range_h()[0] * 1e6),
                                      float(tables.inductance_range_h()[1] * 1e6))
    return figures


def main(argv: Sequence[str] | None = None) -> dict[str, object]:
    """Measure and print the figures; ``--quick`` for a short run (tests)."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="0.5 s RTF runs, 20 s of the continuum protocol")
    args = parser.parse_args(list(argv) if argv is not None else [])
    tables = MuscleTables((SEED_MUSCLE_1, SEED_MUSCLE_2))
    rtf = real_time_factors(0.5 if args.quick else 10.0, tables, 1 if args.quick else 3)
    hysteresis = continuum_hysteresis(tables, 20.0 if args.quick else None)
    braid = braid_linearity(tables)
    print(f"{'figure':<44}{'value':>14}{'seed/target':>14}{'ratio':>9}")
    for bed, value in rtf.items():
        print(f"{'RTF ' + bed + ' (bed.step, 1 ms, best)':<44}{value:>14.2f}{TARGET_RTF[bed]:>14.1f}{value / TARGET_RTF[bed]:>9.2f}")
    rows = [("continuum linear-fit R^2", hysteresis["r_squared"], SEED_R_SQUARED),
            ("continuum slope (deg/MPa)", hysteresis["slope_deg_per_mpa"], SEED_SLOPE_DEG_PER_MPA),
            ("braid sensitivity Ch IV stroke (H/mm)", braid["ch4_stroke_sensitivity_h_per_mm"], SEED_SENSITIVITY_H_PER_MM),
            ("braid R^2 Ch IV stroke", braid["ch4_stroke_r_squared"], 0.9996),
            ("braid R^2 revolute stroke", braid["revolute_stroke_r_squared"], 0.99942)]
    for label, value, seed in rows:
        print(f"{label:<44}{value:>14.6g}{seed:>14.6g}{value / seed:>9.3f}")
    return {"real_time_factor": rtf, "continuum_hysteresis": hysteresis, "braid": braid}


if __name__ == "__main__":
    main(sys.argv[1:])
