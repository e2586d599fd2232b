"""Benchmark: LDC1614 driver scans on the emulated bus versus the datasheet limit.

For 1, 2 and 4 channels (seed-like tanks, settings derived for the requested rate) the emulator
runs on a simulated clock advanced by exactly the datasheet scan period before every
``read_scan``. Reported per channel count:

- datasheet scan rate of the configuration (the baseline) and the rate of complete fresh scans
  achieved through the driver on the simulated clock, with their ratio (1.0 = no scan lost);
- bus transfers per scan versus the minimum (2 N: MSB + LSB per channel);
- wall-clock Python cost per scan (driver + emulated bus + emulator), us, and the scan rate that
  cost alone would allow; the best of ``--repeats`` runs, since on a shared machine the other
  runs measure the load;
- the same through :class:`~softinduct_ros.ldc1614.reader.ResilientReader` polled
  :data:`~softinduct_ros.ldc1614.reader.POLLS_PER_SCAN` times per scan period, as the
  ``ldc1614_reader`` node polls (one STATUS read per poll without a new scan), us per scan;
- estimated I2C time per scan at 400 kHz SCL (47 bit times per register read: START, address+W,
  register, repeated START, address+R, 2 data bytes, STOP, with ACKs).

Run: ``.venv/bin/python -m softinduct_ros.bench.ldc1614``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

from softinduct_ros.ldc1614 import (
    EmulatedBus,
    Ldc1614,
    Ldc1614Emulator,
    SensorSpec,
    SimulatedClock,
    derive_config,
)
from softinduct_ros.ldc1614.bus import i2c_read_time_s
from softinduct_ros.ldc1614.driver import minimum_transfers_per_scan
from softinduct_ros.ldc1614.reader import POLLS_PER_SCAN, ResilientReader
from softinduct_ros.ldc1614.timing import first_conversion_delay_s

__all__ = ["main", "run"]

_TANKS_F = (390e-12, 100e-12, 390e-12, 100e-12)
_INDUCTANCES_H = (6.88e-6, 10e-6, 2.96e-6, 12e-6)
_SERIES_RESISTANCE_OHM = (0.3, 2.0, 0.3, 2.0)


def _rig(n_channels: int, sample_rate_hz: float) -> tuple[Ldc1614, EmulatedBus, SimulatedClock]:
    """A configured driver on an emulated chip, the clock just past its first complete scan."""
    sensors = [SensorSpec(tank_capacitance_f=c, inductance_range_h=(0.8 * l, 1.2 * l), quality_factor=50.0)
               for c, l in zip(_TANKS_F[:n_channels], _INDUCTANCES_H[:n_channels], strict=True)]
    config = derive_config(sensors, sample_rate_hz)
    clock = SimulatedClock()
    chip = Ldc1614Emulator(clock=clock, tank_capacitance_f=_TANKS_F, inductance_h=_INDUCTANCES_H,
                           series_resistance_ohm=_SERIES_RESISTANCE_OHM, rng=0)
    bus = EmulatedBus([chip])
    driver = Ldc1614(bus, config, clock=clock)
    driver.configure()
    # Read mid-way between result times so float rounding cannot move a result across a read.
    first = first_conversion_delay_s(config.channels[0].rcount, config.channels[0].settlecount, config.f_ref_hz(0))
    clock.advance(max(first, config.scan_period_s) + 0.5 * config.scan_period_s)
    driver.read_scan()
    return driver, bus, clock


def _time_scans(driver: Ldc1614, clock: SimulatedClock, n_scans: int) -> tuple[float, int]:
    """Wall time of ``n_scans`` read_scan calls one scan period apart, s, and how many were complete."""
    period_s = driver.config.scan_period_s
    complete = 0
    wall_start = time.perf_counter()
    for _ in range(n_scans):
        clock.advance(period_s)
        complete += all(driver.read_scan().fresh_values)
    return time.perf_counter() - wall_start, complete


def _time_polls(driver: Ldc1614, clock: SimulatedClock, n_scans: int) -> tuple[float, int]:
    """Wall time of polling ``n_scans`` scan periods as the node does, s, and the scans read."""
    reader = ResilientReader(driver)
    reader.poll(clock())  # configures
    step_s = driver.config.scan_period_s / POLLS_PER_SCAN
    wall_start = time.perf_counter()
    for _ in range(round(n_scans * POLLS_PER_SCAN)):
        reader.poll(clock.advance(step_s))
    return time.perf_counter() - wall_start, reader.counters.scans


def _best_us_per_scan(run: Callable[[], tuple[float, int]], n_scans: int, repeats: int) -> tuple[float, int]:
    """Lowest wall time per scan period over ``repeats`` runs, us, and the count of the last run."""
    best_s, count = min(run() for _ in range(repeats))
    return 1e6 * best_s / n_scans, count


def _bench_channels(n_channels: int, sample_rate_hz: float, n_scans: int, repeats: int = 1) -> dict[str, float]:
    driver, bus, clock = _rig(n_channels, sample_rate_hz)
    config = driver.config
    transfers_before = bus.transfer_count
    cost_us, complete = _best_us_per_scan(lambda: _time_scans(driver, clock, n_scans), n_scans, repeats)
    transfers_per_scan = (bus.transfer_count - transfers_before) / (n_scans * repeats)
    polled_driver, _, polled_clock = _rig(n_channels, sample_rate_hz)
    polled_us, polled_scans = _best_us_per_scan(lambda: _time_polls(polled_driver, polled_clock, n_scans), n_scans,
                                                repeats)
    achieved_hz = complete / (n_scans * config.scan_period_s)
    return {
        "channels": n_channels,
        "rcount": config.channels[0].rcount,
        "datasheet_scan_rate_hz": config.scan_rate_hz,
        "achieved_scan_rate_hz": achieved_hz,
        "ratio_to_datasheet": achieved_hz / config.scan_rate_hz,
        "transfers_per_scan": transfers_per_scan,
        "minimum_transfers_per_scan": minimum_transfers_per_scan(n_channels),
        "python_cost_per_scan_us": cost_us,
        "python_limited_rate_hz": 1e6 / cost_us,
        "polled_cost_per_scan_us": polled_us,
        "polled_scans_per_period": polled_scans / n_scans,
        "i2c_time_per_scan_us_400khz": 1e6 * i2c_read_time_s(driver.transfers_per_scan, 400e3),
    }


def run(n_scans: int = 2000, sample_rate_hz: float = 1000.0, channel_counts: tuple[int, ...] = (1, 2, 4),
        repeats: int = 3) -> dict:
    """Run the benchmark and return ``{"channels_<n>": figures}`` (costs: best of ``repeats`` runs)."""
    return {f"channels_{n}": _bench_channels(n, sample_rate_hz, n_scans, repeats) for n in channel_counts}


def _print_table(results: dict) -> None:
    header = (f"{'ch':>3} {'RCOUNT':>7} {'datasheet Hz':>13} {'achieved Hz':>12} {'ratio':>6} "
              f"{'xfer/scan':>9} {'min':>4} {'py us/scan':>11} {'py-limit Hz':>12} {'polled us':>10} "
              f"{'I2C us@400k':>12}")
    print(header)
    for fig in results.values():
        print(f"{fig['channels']:>3} {fig['rcount']:>7} {fig['datasheet_scan_rate_hz']:>13.1f} "
              f"{fig['achieved_scan_rate_hz']:>12.1f} {fig['ratio_to_datasheet']:>6.3f} "
              f"{fig['transfers_per_scan']:>9.1f} {fig['minimum_transfers_per_scan']:>4} "
              f"{fig['python_cost_per_scan_us']:>11.1f} {fig['python_limited_rate_hz']:>12.0f} "
              f"{fig['polled_cost_per_scan_us']:>10.1f} {fig['i2c_time_per_scan_us_400khz']:>12.1f}")


def main(argv: list[str] | None = None) -> dict:
    """Print the table and return the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scans", type=int, default=2000, help="scans per channel count")
    parser.add_argument("--rate", type=float, default=1000.0, help="requested sample rate, Hz")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs per channel count (the best is reported)")
    args = parser.parse_args(argv)
    results = run(args.scans, args.rate, repeats=args.repeats)
    _print_table(results)
    return results


if __name__ == "__main__":
    main()
