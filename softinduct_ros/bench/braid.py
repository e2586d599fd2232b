"""Benchmark: Smart Braid inductance table of the seed's McKibben muscle (Ch III-IV).

Reported for the seed's prototype braid (eta = 1, 8 + 8 fibers in series, b = 34 cm, 3.375 turns,
a = 0.42 mm, 1.346 mm fiber diameter) over the seed's stroke (290 -> 232.5 mm):

- time to tabulate L(l) at ``--lengths`` lengths with the default discretisation, per length;
- discretisation error of the default against ``--reference-spt`` segments per turn;
- L at both ends, the linear-fit sensitivity and R^2, each next to the seed's measurement (Ch IV:
  2.96 -> 6.88 uH, -6.81e-8 H/mm, R^2 = 0.9996) and the long-solenoid estimate (Eq 4.1), with
  the model / seed ratio.

Run: ``.venv/bin/python -m softinduct_ros.bench.braid [--lengths 100 --reference-spt 64]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from softinduct_ros.models import braid

__all__ = ["main", "run"]

PROTOTYPE = braid.BraidGeometry(
    eta=1.0, b_beta_m=0.34, turns_0=3.375, fibers_per_family=8,
    wire_radius_m=0.42e-3, fiber_diameter_m=1.346e-3,
)
SEED = {"l_extended_h": 2.96e-6, "l_contracted_h": 6.88e-6, "sensitivity_h_per_m": -6.81e-5,
        "r_squared": 0.9996}
EXTENDED_M, CONTRACTED_M = 0.29, 0.2325


def _line(lengths: np.ndarray, values: np.ndarray) -> tuple[float, float]:
    """Slope (H/m) and R^2 of a linear fit of ``values`` against ``lengths``."""
    coefficients = np.polyfit(lengths, values, 1)
    residual = values - np.polyval(coefficients, lengths)
    return float(coefficients[0]), float(1.0 - residual @ residual / np.sum((values - values.mean()) ** 2))


def _figures(lengths: np.ndarray, values: np.ndarray) -> dict[str, float]:
    slope, r_squared = _line(lengths, values)
    return {"l_extended_h": float(values[-1]), "l_contracted_h": float(values[0]),
            "sensitivity_h_per_m": slope, "r_squared": r_squared}


def run(n_lengths: int, reference_spt: int) -> dict[str, dict[str, float]]:
    """Measure the figures; returns ``{"timing": ..., "model": ..., "solenoid": ..., "seed": ...}``."""
    lengths = np.linspace(CONTRACTED_M, EXTENDED_M, n_lengths)
    start = time.perf_counter()
    table = braid.braid_inductance_table(PROTOTYPE, lengths)
    elapsed = time.perf_counter() - start
    ends = lengths[[0, -1]]
    reference = braid.braid_inductance_table(
        dataclasses.replace(PROTOTYPE, segments_per_turn=reference_spt), ends
    )
    solenoid = np.array([braid.solenoid_inductance_h(PROTOTYPE, float(b))
                         for b in braid.beta_for_length(PROTOTYPE, lengths)])
    timing = {"table_s": elapsed, "s_per_length": elapsed / n_lengths,
              "segments_per_turn": float(PROTOTYPE.segments_per_turn),
              "max_relative_discretisation_error": float(np.max(np.abs(table[[0, -1]] / reference - 1.0)))}
    return {"timing": timing, "model": _figures(lengths, table),
            "solenoid": _figures(lengths, solenoid), "seed": dict(SEED)}


def _print(results: dict[str, dict[str, float]]) -> None:
    timing = results["timing"]
    print(f"table: {timing['table_s']:.3f} s ({timing['s_per_length'] * 1e3:.1f} ms per length, "
          f"{timing['segments_per_turn']:.0f} segments/turn, discretisation error "
          f"{timing['max_relative_discretisation_error']:.2e})")
    print(f"{'figure':<28}{'model':>12}{'Eq 4.1':>12}{'seed':>12}{'model/seed':>12}")
    for key, unit in (("l_extended_h", "H"), ("l_contracted_h", "H"),
                      ("sensitivity_h_per_m", "H/m"), ("r_squared", "")):
        model, solenoid, seed = (results[name][key] for name in ("model", "solenoid", "seed"))
        print(f"{key + (' [' + unit + ']' if unit else ''):<28}{model:>12.4g}{solenoid:>12.4g}"
              f"{seed:>12.4g}{model / seed:>12.3f}")


def main(argv: list[str] | None = None) -> dict[str, dict[str, float]]:
    """Parse options, run, print the table and return the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lengths", type=int, default=100, help="lengths in the table")
    parser.add_argument("--reference-spt", type=int, default=64, help="reference segments/turn")
    args = parser.parse_args(argv)
    results = run(args.lengths, args.reference_spt)
    _print(results)
    return results


if __name__ == "__main__":
    main()
