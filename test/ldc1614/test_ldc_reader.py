"""ResilientReader: bus faults are retried with backoff and re-initialisation; resets are noticed."""

from __future__ import annotations

import numpy as np
from ldc_testkit import FOUR_CHANNELS, four_channel_config

from softinduct_ros.ldc1614 import EmulatedBus, Ldc1614, Ldc1614Emulator, SimulatedClock
from softinduct_ros.ldc1614.reader import ReaderHealth, ResilientReader


def _rig() -> tuple[ResilientReader, Ldc1614Emulator, SimulatedClock]:
    clock = SimulatedClock()
    chip = Ldc1614Emulator(clock=clock, tank_capacitance_f=[c for _, c, _ in FOUR_CHANNELS],
                           series_resistance_ohm=[r for *_, r in FOUR_CHANNELS],
                           inductance_h=[l for l, _, _ in FOUR_CHANNELS], noise_rms_h=0.0, rng=1)
    driver = Ldc1614(EmulatedBus([chip]), four_channel_config(), clock=clock)
    return ResilientReader(driver), chip, clock


def _run(reader: ResilientReader, clock: SimulatedClock, seconds: float, period_s: float = 1e-3) -> list:
    results = []
    for _ in range(round(seconds / period_s)):
        clock.advance(period_s)
        results.append(reader.poll(clock()))
    return results


def test_steady_polling_yields_fresh_scans_at_the_chip_rate() -> None:
    reader, _, clock = _rig()
    results = _run(reader, clock, 0.5)
    scans = [r.scan for r in results if r.scan is not None]
    assert len(scans) >= 0.95 * len(results)
    expected = np.array([l for l, _, _ in FOUR_CHANNELS])
    np.testing.assert_allclose(scans[-1].inductance_h, expected, rtol=1e-4)
    assert reader.health is ReaderHealth.RUNNING


def test_eio_burst_is_counted_backed_off_and_recovered() -> None:
    reader, chip, clock = _rig()
    _run(reader, clock, 0.05)
    chip.inject_eio(5)
    results = _run(reader, clock, 1.0)
    assert reader.counters.bus_errors == 5  # one failed transfer per retry
    assert reader.counters.stale_polls + reader.counters.scans < 900, "retries must back off"
    assert reader.counters.reinitialisations >= 1
    assert results[-1].scan is not None and reader.health is ReaderHealth.RUNNING


def test_stuck_bus_never_raises_and_recovers_after_it_frees() -> None:
    reader, chip, clock = _rig()
    _run(reader, clock, 0.05)
    chip.inject_stuck_bus(0.3)
    during = _run(reader, clock, 0.3)
    assert all(r.scan is None for r in during[5:])
    assert reader.health is ReaderHealth.FAULT and "I2C error" in reader.last_error
    after = _run(reader, clock, 1.5)
    assert after[-1].scan is not None


def test_chip_reset_mid_run_is_detected_and_reinitialised() -> None:
    reader, chip, clock = _rig()
    _run(reader, clock, 0.05)
    chip.inject_reset()
    results = _run(reader, clock, 0.2)
    assert reader.counters.resets_detected == 1
    assert results[-1].scan is not None
    assert np.all(np.isfinite(results[-1].scan.inductance_h))


def test_wrong_device_reports_identity_error_and_keeps_retrying() -> None:
    reader, _, clock = _rig()
    reader.chip.address = 0x2B  # nothing answers there: NACK
    _run(reader, clock, 0.2)
    assert reader.health is ReaderHealth.FAULT and "0x2b" in reader.last_error
    assert reader.counters.bus_errors >= 2
