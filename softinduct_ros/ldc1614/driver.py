"""LDC1614 driver: identity check, datasheet-ordered configuration, scans, reset detection.

The driver only sees an :class:`~softinduct_ros.ldc1614.bus.I2CBus`, so it runs unchanged on
``/dev/i2c-N`` (:class:`~softinduct_ros.ldc1614.smbus_bus.SMBusI2CBus`) and on emulated chips
(:class:`~softinduct_ros.ldc1614.bus.EmulatedBus`).

Transfers per scan: the chip has no documented auto-increment and reading DATAx_MSB is what
latches DATAx_LSB, so one complete reading of N channels needs at least ``2 N`` register
transfers (MSB then LSB per channel). :meth:`Ldc1614.read_scan` adds one STATUS read before the
data (``2 N + 1``) to learn which channels converted since the last scan (UNREADCONVx) and the
error channel; that is the minimum for a scan that also reports freshness.

Per-scan cost: everything that depends only on the configuration (register addresses, UNREADCONVx
masks, FIN f_REF, OFFSET / 2^16, tank capacitance) is computed once in the constructor, and a scan
is decoded on Python ints and floats (numpy costs microseconds per call on 1-4 element arrays).
The arithmetic is the same as the vectorised :mod:`~softinduct_ros.ldc1614.conversion` functions,
operation for operation, so the values are bitwise equal (tested); :class:`Scan` builds its
read-only numpy arrays only when they are asked for.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum
from functools import cached_property
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from softinduct_ros.ldc1614.bus import I2CBus
from softinduct_ros.ldc1614.errors import LDCIdentityError
from softinduct_ros.ldc1614.registers import (
    CHANNEL_REGISTERS,
    CLOCK_FIN_DIVIDER,
    CLOCK_FREF_DIVIDER,
    CONFIG_ACTIVE_CHAN,
    CONFIG_RESERVED,
    CONFIG_RESERVED_VALUE,
    DATA_BITS,
    DATA_MAX,
    DATA_MSB_ERRORS,
    DATA_MSB_VALUE,
    DEVICE_ID_VALUE,
    DRIVE_IDRIVE,
    DRIVE_INIT_IDRIVE,
    MANUFACTURER_ID_VALUE,
    MUX_DEGLITCH,
    MUX_RESERVED,
    MUX_RESERVED_VALUE,
    MUX_RR_SEQUENCE,
    RESET_VALUES,
    STATUS_ERR_CHAN,
    ChannelError,
    ConfigFlag,
    MuxFlag,
    Register,
    ResetFlag,
    RRSequence,
    Status,
    data_error_to_channel_error,
    unread_conversion_flag,
)
from softinduct_ros.ldc1614.timing import (
    IDRIVE_CURRENT_A,
    Ldc1614Config,
    ReferenceClock,
)

__all__ = [
    "ChannelDecoder",
    "ChipState",
    "DriveCurrent",
    "Ldc1614",
    "Scan",
    "channel_decoders",
    "config_word",
    "configuration_writes",
    "decode_scan",
    "minimum_transfers_per_scan",
    "mux_config_word",
]


class ChipState(Enum):
    """What :meth:`Ldc1614.chip_state` found in CONFIG / MUX_CONFIG."""

    CONFIGURED = "configured"  # registers as written, converting
    RESET = "reset"  # both registers back at their reset values: the chip reset itself
    ASLEEP = "asleep"  # SLEEP_MODE_EN set (e.g. after sleep())
    CHANGED = "changed"  # awake but different from what the driver wrote


class DriveCurrent(NamedTuple):
    """Sensor drive current of one channel as read back from DRIVE_CURRENT_CHx.

    Attributes:
        channel: Chip channel 0..3.
        idrive: Fixed IDRIVE code in use (RP_OVERRIDE_EN = 1), or None when auto-calibrated.
        init_idrive: INIT_IDRIVE, the code the chip's auto-calibration chose.
        current_a: Nominal current of the code in use (idrive, else init_idrive), A.
    """

    channel: int
    idrive: int | None
    init_idrive: int
    current_a: float


def _frozen(array: NDArray) -> NDArray:
    array.setflags(write=False)
    return array


def _array_of(values_field: str, dtype: type[np.generic], doc: str) -> cached_property:
    """A property giving ``values_field`` (a tuple) as a read-only array, built on first access."""
    def build(scan: Scan) -> NDArray:
        return _frozen(np.array(getattr(scan, values_field), dtype=dtype))

    build.__doc__ = doc
    return cached_property(build)


@dataclass(frozen=True, eq=False)
class Scan:
    """One reading of every active channel.

    The values are stored as tuples of Python numbers (what a message needs); the array
    properties (read-only, shape (N,)) are built on first access.

    Attributes:
        sequence: Scan counter of this driver (0, 1, ...).
        stamp_s: Driver clock at the start of the read, s.
        channels: Chip channel numbers.
        code_values: 28-bit DATA codes.
        frequency_values_hz: Sensor frequency, Hz.
        inductance_values_h: Inductance, H; NaN where the error flags are non-zero.
        error_flag_values: Bit 0 under-range, 1 over-range, 2 watchdog, 3 amplitude (from the
            DATA_MSB error bits, plus under/over-range for codes 0 / 0xFFFFFFF).
        fresh_values: True where the channel converted since the previous scan (UNREADCONVx).
        status_word: Raw STATUS register read before the data.
    """

    sequence: int
    stamp_s: float
    channels: tuple[int, ...]
    code_values: tuple[int, ...]
    frequency_values_hz: tuple[float, ...]
    inductance_values_h: tuple[float, ...]
    error_flag_values: tuple[int, ...]
    fresh_values: tuple[bool, ...]
    status_word: int

    codes = _array_of("code_values", np.uint32, "28-bit DATA codes, uint32, shape (N,), read-only.")
    frequency_hz = _array_of("frequency_values_hz", np.float64, "Sensor frequency, Hz, shape (N,), read-only.")
    inductance_h = _array_of("inductance_values_h", np.float64,
                             "Inductance, H, shape (N,), read-only; NaN where ``error_flags`` is non-zero.")
    error_flags = _array_of("error_flag_values", np.uint8, "ChannelError bits, uint8, shape (N,), read-only.")
    fresh = _array_of("fresh_values", np.bool_, "True where the channel converted since the previous scan, (N,).")

    @property
    def status(self) -> Status:
        """STATUS flags (error summary, DRDY, UNREADCONVx)."""
        return Status(self.status_word & ~STATUS_ERR_CHAN.mask)

    @property
    def data_ready(self) -> bool:
        """STATUS.DRDY: a complete new sequence was ready."""
        return bool(self.status_word & Status.DRDY)

    @property
    def error_channel(self) -> int:
        """STATUS.ERR_CHAN: channel of the last error reported in STATUS."""
        return STATUS_ERR_CHAN.get(self.status_word)

    @property
    def valid(self) -> NDArray[np.bool_]:
        """True where the channel has no error flag."""
        return self.error_flags == 0


def config_word(config: Ldc1614Config, *, sleep: bool) -> int:
    """CONFIG (0x1A) value for ``config``; ``sleep`` sets SLEEP_MODE_EN."""
    word = CONFIG_RESERVED.put(0, CONFIG_RESERVED_VALUE)
    word = CONFIG_ACTIVE_CHAN.put(word, 0 if config.autoscan else config.active_channel)
    flags = ConfigFlag(0)
    flag_conditions = (
        (ConfigFlag.SLEEP_MODE_EN, sleep),
        (ConfigFlag.RP_OVERRIDE_EN, config.channels[0].idrive is not None),
        (ConfigFlag.SENSOR_ACTIVATE_SEL, config.sensor_activate_low_power),
        (ConfigFlag.AUTO_AMP_DIS, config.auto_amplitude_disable),
        (ConfigFlag.REF_CLK_SRC, config.reference_clock is ReferenceClock.EXTERNAL),
        (ConfigFlag.INTB_DIS, not config.intb_enabled),
        (ConfigFlag.HIGH_CURRENT_DRV, config.high_current_drive),
    )
    for flag, condition in flag_conditions:
        if condition:
            flags |= flag
    return word | int(flags)


def mux_config_word(config: Ldc1614Config) -> int:
    """MUX_CONFIG (0x1B) value: autoscan sequence, fixed bits, deglitch (e.g. 0xC20C for 4 ch, 3.3 MHz)."""
    word = MUX_RESERVED.put(0, MUX_RESERVED_VALUE)
    word = MUX_DEGLITCH.put(word, int(config.effective_deglitch))
    if config.autoscan:
        word = MUX_RR_SEQUENCE.put(word, int(RRSequence.for_channel_count(config.n_channels))) | MuxFlag.AUTOSCAN_EN
    return int(word)


def _channel_writes(config: Ldc1614Config) -> list[tuple[Register, int]]:
    writes: list[tuple[Register, int]] = []
    for channel, settings in zip(config.physical_channels, config.channels, strict=True):
        regs = CHANNEL_REGISTERS[channel]
        dividers = CLOCK_FREF_DIVIDER.put(CLOCK_FIN_DIVIDER.put(0, settings.fin_divider), settings.fref_divider)
        drive = DRIVE_IDRIVE.put(0, settings.idrive) if settings.idrive is not None else 0
        writes += [
            (regs.rcount, settings.rcount),
            (regs.offset, settings.offset),
            (regs.settlecount, settings.settlecount),
            (regs.clock_dividers, dividers),
            (regs.drive_current, drive),
        ]
    return writes


def configuration_writes(config: Ldc1614Config) -> tuple[tuple[Register, int], ...]:
    """The register writes of a configuration in datasheet order.

    Sleep first (CONFIG with SLEEP_MODE_EN = 1), then per-channel settings, ERROR_CONFIG and
    MUX_CONFIG, and CONFIG last with SLEEP_MODE_EN = 0, which starts conversions.
    """
    return (
        (Register.CONFIG, config_word(config, sleep=True)),
        *_channel_writes(config),
        (Register.ERROR_CONFIG, int(config.error_config)),
        (Register.MUX_CONFIG, mux_config_word(config)),
        (Register.CONFIG, config_word(config, sleep=False)),
    )


def minimum_transfers_per_scan(n_channels: int) -> int:
    """Least register transfers that read every channel's DATA: MSB + LSB each (no auto-increment)."""
    return 2 * n_channels


class Ldc1614:
    """Driver of one LDC1614 on an I2C bus.

    Args:
        bus: The bus (real or emulated).
        config: Validated chip configuration (its ``address`` selects the chip).
        clock: Time source for :attr:`Scan.stamp_s`, s.
    """

    def __init__(self, bus: I2CBus, config: Ldc1614Config, *, clock: Callable[[], float] = time.monotonic) -> None:
        self.bus = bus
        self.config = config
        self.address = config.address
        self._clock = clock
        self._sequence = 0
        self._channels = config.physical_channels
        self._expected = (config_word(config, sleep=False), mux_config_word(config))
        self._status_register = int(Register.STATUS)
        self._last_unread_mask = int(unread_conversion_flag(self._channels[-1]))
        self._decoders = channel_decoders(config)

    @property
    def transfers_per_scan(self) -> int:
        """Register transfers one :meth:`read_scan` makes (2 N + 1)."""
        return minimum_transfers_per_scan(len(self._channels)) + 1

    def _read(self, register: Register) -> int:
        return self.bus.read_register(self.address, register)

    def _write(self, register: Register, value: int) -> None:
        self.bus.write_register(self.address, register, value)

    def check_identity(self) -> None:
        """Verify MANUFACTURER_ID / DEVICE_ID.

        Raises:
            LDCIdentityError: If the IDs differ, naming bus, address and the values read.
            BusError: If the device does not answer.
        """
        manufacturer = self._read(Register.MANUFACTURER_ID)
        device = self._read(Register.DEVICE_ID)
        if (manufacturer, device) != (MANUFACTURER_ID_VALUE, DEVICE_ID_VALUE):
            raise LDCIdentityError(
                f"device at address {self.address:#04x} on {self.bus.name} is not an LDC1612/LDC1614: "
                f"MANUFACTURER_ID = {manufacturer:#06x}, DEVICE_ID = {device:#06x} (expected "
                f"{MANUFACTURER_ID_VALUE:#06x}, {DEVICE_ID_VALUE:#06x}); check wiring, the ADDR pin "
                "(0x2A low / 0x2B high) and the bus number"
            )

    def configure(self) -> None:
        """Check identity, then write the configuration in datasheet order (ends awake, converting).

        Also the way to re-initialise after :meth:`chip_state` reported a reset.
        """
        self.check_identity()
        for register, value in configuration_writes(self.config):
            self._write(register, value)

    def sleep(self) -> None:
        """Stop conversions (CONFIG with SLEEP_MODE_EN = 1), e.g. at shutdown; settings are kept."""
        self._write(Register.CONFIG, config_word(self.config, sleep=True))

    def reset(self) -> None:
        """Software reset (RESET_DEV): all registers to reset values, chip asleep."""
        self._write(Register.RESET_DEV, int(ResetFlag.RESET_DEV))

    def chip_state(self) -> ChipState:
        """Read CONFIG and MUX_CONFIG (2 transfers) and classify them; re-configure unless CONFIGURED."""
        found = (self._read(Register.CONFIG), self._read(Register.MUX_CONFIG))
        if found == self._expected:
            return ChipState.CONFIGURED
        if found == (RESET_VALUES[Register.CONFIG], RESET_VALUES[Register.MUX_CONFIG]):
            return ChipState.RESET
        if found[0] & ConfigFlag.SLEEP_MODE_EN:
            return ChipState.ASLEEP
        return ChipState.CHANGED

    def reported_drive_currents(self) -> tuple[DriveCurrent, ...]:
        """Read DRIVE_CURRENT_CHx of the active channels (1 transfer each).

        INIT_IDRIVE holds the auto-calibrated code once the chip has activated the sensor
        (after the first conversion).
        """
        reports = []
        for channel, settings in zip(self._channels, self.config.channels, strict=True):
            word = self._read(CHANNEL_REGISTERS[channel].drive_current)
            init_code = DRIVE_INIT_IDRIVE.get(word)
            used = settings.idrive if settings.idrive is not None else init_code
            reports.append(DriveCurrent(channel, settings.idrive, init_code, IDRIVE_CURRENT_A[used]))
        return tuple(reports)

    def read_scan(self) -> Scan:
        """Read STATUS, then DATA MSB and LSB of every active channel (2 N + 1 transfers).

        Raises:
            BusError: If any transfer fails (no partial scan is returned).
        """
        stamp = self._clock()
        return self._read_data(stamp, self._read(Register.STATUS))

    def read_scan_if_ready(self) -> Scan | None:
        """Read STATUS; if the last channel of the sequence has an unread conversion, read the scan.

        For polling faster than the scan rate: a poll without a complete new scan costs one
        transfer, a complete one 2 N + 1. Conversions run in channel order, so an unread result
        on the last active channel means every channel was converted since the previous scan.

        Raises:
            BusError: If any transfer fails.
        """
        stamp = self._clock()
        status = self.bus.read_register(self.address, self._status_register)
        if not status & self._last_unread_mask:
            return None
        return self._read_data(stamp, status)

    def _read_data(self, stamp: float, status: int) -> Scan:
        read, address = self.bus.read_register, self.address
        words = [(read(address, d.msb_register), read(address, d.lsb_register)) for d in self._decoders]
        scan = decode_scan(self._decoders, self._sequence, stamp, self._channels, status, words)
        self._sequence += 1
        return scan


class ChannelDecoder(NamedTuple):
    """Per-configuration constants that turn one channel's DATA words into values.

    Attributes:
        msb_register: DATAx_MSB address (read first: it latches DATAx_LSB).
        lsb_register: DATAx_LSB address.
        unread_mask: The channel's UNREADCONVx bit of STATUS.
        scale_hz: FIN_DIVIDER * f_REF, Hz.
        offset_ratio: OFFSET / 2^16.
        capacitance_f: Tank + parasitic capacitance, F.
    """

    msb_register: int
    lsb_register: int
    unread_mask: int
    scale_hz: float
    offset_ratio: float
    capacitance_f: float


def channel_decoders(config: Ldc1614Config) -> tuple[ChannelDecoder, ...]:
    """The :class:`ChannelDecoder` of every active channel of ``config``, in scan order."""
    return tuple(
        ChannelDecoder(int(CHANNEL_REGISTERS[ch].data_msb), int(CHANNEL_REGISTERS[ch].data_lsb),
                       int(unread_conversion_flag(ch)), float(settings.fin_divider) * config.f_ref_hz(index),
                       float(settings.offset) / _OFFSET_SCALE, float(settings.capacitance_f))
        for index, (ch, settings) in enumerate(zip(config.physical_channels, config.channels, strict=True))
    )


def decode_scan(decoders: tuple[ChannelDecoder, ...], sequence: int, stamp_s: float, channels: tuple[int, ...],
                status: int, words: list[tuple[int, int]]) -> Scan:
    """A :class:`Scan` from STATUS and the (MSB, LSB) words of each channel.

    f = FIN f_REF (DATA / 2^28 + OFFSET / 2^16) and L = 1 / ((2 pi f)^2 C) (datasheet 7.3.3; seed
    Ch IV), evaluated in the same order as :func:`~softinduct_ros.ldc1614.conversion.code_to_frequency_hz`
    and :func:`~softinduct_ros.ldc1614.conversion.frequency_to_inductance_h`.
    """
    codes, frequencies, inductances, flags = [], [], [], []
    for decoder, (msb, lsb) in zip(decoders, words, strict=True):
        code = ((msb & _DATA_MSB_VALUE_MASK) << 16) | lsb
        error = _MSB_ERROR_FLAGS[msb >> _DATA_MSB_ERRORS_SHIFT]
        if code == 0:
            error |= _UNDER_RANGE
        elif code == DATA_MAX:
            error |= _OVER_RANGE
        frequency = decoder.scale_hz * (code / _DATA_SCALE + decoder.offset_ratio)
        omega = _TWO_PI * frequency
        codes.append(code)
        frequencies.append(frequency)
        inductances.append(1.0 / (omega * omega * decoder.capacitance_f) if error == 0 else math.nan)
        flags.append(error)
    return Scan(sequence=sequence, stamp_s=stamp_s, channels=channels, code_values=tuple(codes),
                frequency_values_hz=tuple(frequencies), inductance_values_h=tuple(inductances),
                error_flag_values=tuple(flags), fresh_values=tuple(bool(status & d.unread_mask) for d in decoders),
                status_word=status)


_UNDER_RANGE, _OVER_RANGE = int(ChannelError.UNDER_RANGE), int(ChannelError.OVER_RANGE)
_DATA_MSB_VALUE_MASK = DATA_MSB_VALUE.mask
_DATA_MSB_ERRORS_SHIFT = DATA_MSB_ERRORS.shift
_MSB_ERROR_FLAGS = tuple(data_error_to_channel_error(bits << DATA_MSB_ERRORS.shift)
                         for bits in range(DATA_MSB_ERRORS.max_value + 1))
"""ChannelError bits of each value of the DATA_MSB error field (bits 15..12)."""
_DATA_SCALE = float(1 << DATA_BITS)
_OFFSET_SCALE = float(1 << 16)
_TWO_PI = 2.0 * math.pi
