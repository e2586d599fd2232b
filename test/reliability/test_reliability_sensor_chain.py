"""Bus and sensor faults through the LDC1614 emulator's hooks, followed down the chain (in-process).

Chip -> ResilientReader -> calibration core (lengths_from_scan) -> joint estimator core, on a
simulated clock: NACK storms, EIO bursts, a stuck bus and a chip reset never raise and recover;
an open coil and a frequency out of range are flagged by the chip, make that actuator's length
invalid, and the estimate continues from the healthy muscle (or goes invalid when both fail).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from reliability_figures import record_figure

from softinduct_ros.estimation.joint import JointEstimator, JointEstimatorConfig, JointMode
from softinduct_ros.estimation.lengths import LengthCalibration, lengths_from_scan
from softinduct_ros.ldc1614 import EmulatedBus, Ldc1614, Ldc1614Emulator, SensorSpec, SimulatedClock, derive_config
from softinduct_ros.ldc1614.reader import ReaderHealth, ResilientReader

NAMES = ("muscle_1", "muscle_2")
TANK_F = 390e-12
COILS_H = [4.4e-6, 4.9e-6]  # both within the seed calibration range 2.96-6.88 uH
PERIOD_S = 1e-3
CALIBRATION = LengthCalibration(NAMES, NAMES, (-14.68e3, -14.68e3), (0.333628, 0.333628), (2.96e-6, 2.96e-6),
                                (6.88e-6, 6.88e-6))


class Chain:
    """Emulated chip + resilient reader + calibration + estimator on one simulated clock."""

    def __init__(self) -> None:
        self.clock = SimulatedClock()
        self.chip = Ldc1614Emulator(clock=self.clock, tank_capacitance_f=[TANK_F] * 4, series_resistance_ohm=[0.3] * 4,
                                    inductance_h=[*COILS_H, *COILS_H], noise_rms_h=0.0, rng=1)
        sensors = [SensorSpec(tank_capacitance_f=TANK_F, inductance_range_h=(2.5e-6, 8e-6), quality_factor=50.0)] * 2
        self.reader = ResilientReader(Ldc1614(EmulatedBus([self.chip]), derive_config(sensors, 500.0), clock=self.clock))
        self.estimator = JointEstimator(JointEstimatorConfig(JointMode.REVOLUTE, NAMES, faults=None))
        self.outputs: list[tuple[float, np.ndarray, np.ndarray, bool]] = []

    def run(self, seconds: float) -> None:
        """Poll for ``seconds``; record (time, flags, length validity, estimate validity) per scan."""
        for _ in range(round(seconds / PERIOD_S)):
            self.clock.advance(PERIOD_S)
            scan = self.reader.poll(self.clock()).scan
            if scan is None:
                continue
            lengths = lengths_from_scan(CALIBRATION, NAMES, scan.inductance_h, scan.error_flags)
            x = np.where(lengths.valid, lengths.length_m, np.nan)
            estimate = self.estimator.step(self.clock(), x, (0.1e6, 0.1e6))
            self.outputs.append((self.clock(), np.asarray(scan.error_flags), lengths.valid, bool(estimate.valid[0])))

    def since(self, t_s: float) -> list[tuple[float, np.ndarray, np.ndarray, bool]]:
        return [o for o in self.outputs if o[0] >= t_s]


# fault -> (injection, simulated seconds to run: each failed retry costs one transfer and the
# backoff doubles to 1 s, so 20 failing transfers take ~14 s to drain)
BUS_FAULTS: dict[str, tuple[Callable[[Ldc1614Emulator], None], float]] = {
    "NACK storm (20 transfers)": (lambda chip: chip.inject_nack(20), 20.0),
    "EIO burst (20 transfers)": (lambda chip: chip.inject_eio(20), 20.0),
    "stuck bus (0.5 s)": (lambda chip: chip.inject_stuck_bus(0.5), 2.5),
    "chip reset mid-run": (lambda chip: chip.inject_reset(), 1.0),
}


@pytest.mark.parametrize("fault", sorted(BUS_FAULTS))
def test_bus_fault_is_survived_counted_and_recovered(fault: str) -> None:
    chain = Chain()
    chain.run(0.1)
    start_s = chain.clock()
    inject, seconds = BUS_FAULTS[fault]
    inject(chain.chip)
    chain.run(seconds)  # the reader never raises: run() would fail otherwise
    counters = chain.reader.counters
    assert counters.bus_errors + counters.resets_detected >= 1, counters
    assert chain.reader.health is ReaderHealth.RUNNING
    after = chain.since(start_s)
    assert after and after[-1][3] and all(v for _, _, valid, _ in after[-10:] for v in valid)
    gaps = np.diff([start_s] + [t for t, *_ in after])
    record_figure(f"LDC1614 {fault}", f"reader kept running: {counters.bus_errors} bus errors, "
                  f"{counters.reinitialisations} re-inits, {counters.resets_detected} resets detected; "
                  "scans resume, estimate valid again", f"recovered {gaps.max() * 1e3:.0f} ms (longest gap in scans)",
                  "sensor")


SENSOR_FAULTS = {"open coil": math.nan, "frequency out of range (over)": 1e-9,
                 "frequency out of range (under)": 1.0}


@pytest.mark.parametrize("fault", sorted(SENSOR_FAULTS))
def test_sensor_fault_flags_the_channel_and_the_estimate_continues_from_the_other(fault: str) -> None:
    chain = Chain()
    chain.run(0.1)
    start_s = chain.clock()
    chain.chip.set_inductance(0, SENSOR_FAULTS[fault])
    chain.run(0.2)
    during = chain.since(start_s + 0.02)
    assert during and all(flags[0] != 0 and flags[1] == 0 for _, flags, _, _ in during)
    assert all(not valid[0] and valid[1] for _, _, valid, _ in during)
    assert all(ok for *_, ok in during)  # the redundant muscle carries the estimate
    chain.chip.set_inductance(1, SENSOR_FAULTS[fault])
    both_s = chain.clock()
    chain.run(0.2)
    assert not any(ok for *_, ok in chain.since(both_s + 0.02))  # both lost: invalid, not wrong
    chain.chip.set_inductances(COILS_H)
    fixed_s = chain.clock()
    chain.run(0.3)
    recovered = [t for t, _, valid, ok in chain.since(fixed_s) if ok and all(valid)]
    assert recovered
    record_figure(f"sensor: {fault}", "chip flags the channel; calibration marks it invalid; estimate continues "
                  "from the other muscle; both failed -> estimate invalid", f"valid again "
                  f"{(recovered[0] - fixed_s) * 1e3:.0f} ms after the coil is restored", "sensor")
