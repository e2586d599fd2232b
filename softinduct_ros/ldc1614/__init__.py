"""TI LDC1614 inductance-to-digital converter: registers, timing, conversion, bus, driver, emulator.

Pure Python (no rclpy). Typical use::

    config = derive_config([SensorSpec(tank_capacitance_f=390e-12,
                                       inductance_range_h=(2.9e-6, 7.0e-6), quality_factor=100)],
                           sample_rate_hz=1000.0)
    bus = SMBusI2CBus(1)                                   # or EmulatedBus([Ldc1614Emulator(...)])
    chip = Ldc1614(bus, config)
    chip.configure()
    scan = chip.read_scan()                                # Scan.inductance_h, .error_flags, ...
    chip.sleep()
"""

from softinduct_ros.ldc1614.bus import EmulatedBus, I2CBus
from softinduct_ros.ldc1614.driver import ChipState, DriveCurrent, Ldc1614, Scan
from softinduct_ros.ldc1614.emulator import Ldc1614Emulator, SimulatedClock
from softinduct_ros.ldc1614.errors import (
    BusError,
    LDCConfigError,
    LDCError,
    LDCIdentityError,
)
from softinduct_ros.ldc1614.registers import ChannelError, Deglitch
from softinduct_ros.ldc1614.smbus_bus import SMBusI2CBus
from softinduct_ros.ldc1614.timing import (
    ChannelConfig,
    ChannelSuggestion,
    Ldc1614Config,
    ReferenceClock,
    SensorSpec,
    derive_config,
    suggest_channel_settings,
)

__all__ = [
    "BusError",
    "ChannelConfig",
    "ChannelError",
    "ChannelSuggestion",
    "ChipState",
    "Deglitch",
    "DriveCurrent",
    "EmulatedBus",
    "I2CBus",
    "LDCConfigError",
    "LDCError",
    "LDCIdentityError",
    "Ldc1614",
    "Ldc1614Config",
    "Ldc1614Emulator",
    "ReferenceClock",
    "SMBusI2CBus",
    "Scan",
    "SensorSpec",
    "SimulatedClock",
    "derive_config",
    "suggest_channel_settings",
]
