"""Helpers shared by the LDC1614 tests: tank cases, derived configurations, a driver+emulator rig."""

from __future__ import annotations

import dataclasses
from typing import NamedTuple

from softinduct_ros.ldc1614 import (
    EmulatedBus,
    Ldc1614,
    Ldc1614Config,
    Ldc1614Emulator,
    SensorSpec,
    SimulatedClock,
    derive_config,
)
from softinduct_ros.ldc1614.timing import first_conversion_delay_s

# (inductance H, tank F, series resistance ohm): seed braid 6.88 uH / 390 pF, bellows 10 uH / 100 pF,
# seed braid relaxed 2.96 uH / 390 pF, and a 20 uH coil on 220 pF.
FOUR_CHANNELS: tuple[tuple[float, float, float], ...] = (
    (6.88e-6, 390e-12, 0.3),
    (10e-6, 100e-12, 2.0),
    (2.96e-6, 390e-12, 0.3),
    (20e-6, 220e-12, 1.5),
)


class Rig(NamedTuple):
    """A configured driver with its emulated chip, bus and simulated clock."""

    driver: Ldc1614
    chip: Ldc1614Emulator
    bus: EmulatedBus
    clock: SimulatedClock

    def wait_first_scan(self) -> None:
        """Advance the clock past the first complete scan plus half a period."""
        config = self.driver.config
        first = first_conversion_delay_s(config.channels[0].rcount, config.channels[0].settlecount,
                                         config.f_ref_hz(0))
        self.clock.advance(max(first, config.scan_period_s) + 0.5 * config.scan_period_s)


def four_channel_config(sample_rate_hz: float = 1000.0, **overrides: object) -> Ldc1614Config:
    """Derived 4-channel autoscan configuration for :data:`FOUR_CHANNELS` (inductance +-10 %, Q 50)."""
    sensors = [SensorSpec(tank_capacitance_f=c, inductance_range_h=(0.9 * l, 1.1 * l), quality_factor=50.0)
               for l, c, _ in FOUR_CHANNELS]
    config = derive_config(sensors, sample_rate_hz)
    return dataclasses.replace(config, **overrides) if overrides else config


def single_channel_config(sample_rate_hz: float = 1000.0, **overrides: object) -> Ldc1614Config:
    """Derived single-channel configuration for channel 0 of :data:`FOUR_CHANNELS`."""
    l, c, _ = FOUR_CHANNELS[0]
    config = derive_config([SensorSpec(tank_capacitance_f=c, inductance_range_h=(0.9 * l, 1.1 * l),
                                       quality_factor=50.0)], sample_rate_hz)
    return dataclasses.replace(config, **overrides) if overrides else config


def build_rig(config: Ldc1614Config, *, configure: bool = True, **emulator_kwargs: object) -> Rig:
    """Driver + emulator (clock at 100 s, :data:`FOUR_CHANNELS` tanks) on an emulated bus."""
    clock = SimulatedClock(100.0)
    emulator_kwargs.setdefault("tank_capacitance_f", [c for _, c, _ in FOUR_CHANNELS])
    emulator_kwargs.setdefault("series_resistance_ohm", [r for _, _, r in FOUR_CHANNELS])
    emulator_kwargs.setdefault("inductance_h", [l for l, _, _ in FOUR_CHANNELS])
    emulator_kwargs.setdefault("rng", 1234)
    chip = Ldc1614Emulator(address=config.address, clock=clock, **emulator_kwargs)  # type: ignore[arg-type]
    bus = EmulatedBus([chip])
    driver = Ldc1614(bus, config, clock=clock)
    if configure:
        driver.configure()
    return Rig(driver, chip, bus, clock)


def with_channel_settings(config: Ldc1614Config, **changes: object) -> Ldc1614Config:
    """``config`` with ``changes`` applied to every channel (re-validated)."""
    channels = tuple(dataclasses.replace(channel, **changes) for channel in config.channels)
    return dataclasses.replace(config, channels=channels)
