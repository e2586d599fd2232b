"""LDC1614 settings, timing model, validation and derivation of settings (TI SNOSCY9A).

Timing (datasheet 7.4.x; all times in s, f_REF = reference clock / FREF_DIVIDER)::

    t_C  = (RCOUNT * 16 + 4) / f_REF           conversion time
    t_S  = SETTLECOUNT * 16 / f_REF            settle time (SETTLECOUNT 0 and 1 both give 32 / f_REF)
    t_SD = 692 ns + 5 / f_REF                  channel switch delay
    SETTLECOUNT >= Q * f_REF / (16 * f_sensor) settling needed for a tank of quality factor Q

Single-channel continuous mode (AUTOSCAN_EN = 0) keeps the sensor oscillating and converts back
to back, so the sample period is t_C (switch delay and settling occur once, after wake-up).
Autoscan (AUTOSCAN_EN = 1) visits channels 0..N-1 and pays t_SD + t_S + t_C for every channel.

Limits enforced by :class:`Ldc1614Config` (construction raises :class:`LDCConfigError`):
f_REF <= 35 MHz with one channel and <= 55 MHz with several; f_IN = f_sensor / FIN_DIVIDER
< f_REF / 4; FIN_DIVIDER >= 2 when f_sensor >= 8.75 MHz; RCOUNT > 8; sensor 1 kHz..10 MHz;
SETTLECOUNT large enough for Q; requested sample rate within reach; HIGH_CURRENT_DRV only in
single-channel mode on channel 0; DEGLITCH bandwidth above the highest sensor frequency. A deglitch
filter at or below the sensor frequency is *rejected* (not just warned about): it would suppress
the sensor signal and corrupt every conversion.

Resolution model: a conversion counts ``16 * RCOUNT`` reference cycles, so the count-limited
resolution is ``log2(16 * RCOUNT)`` bits (capped at the 28-bit output width). It is an
approximation of the datasheet's resolution-vs-RCOUNT guidance, not a noise measurement.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field, fields
from enum import Enum
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.ldc1614.conversion import (
    DEFAULT_PARASITIC_CAPACITANCE_F,
    inductance_to_frequency_hz,
)
from softinduct_ros.ldc1614.errors import LDCConfigError
from softinduct_ros.ldc1614.registers import (
    DATA_BITS,
    DRIVE_IDRIVE,
    I2C_ADDRESSES,
    N_CHANNELS,
    Deglitch,
    ErrorConfig,
)

__all__ = [
    "AMPLITUDE_MAX_V",
    "AMPLITUDE_MIN_V",
    "DEFAULT_ERROR_CONFIG",
    "EXTERNAL_CLOCK_MAX_HZ",
    "EXTERNAL_CLOCK_MIN_HZ",
    "FIN_DIVIDER_2_FREQUENCY_HZ",
    "F_REF_MAX_MULTI_CHANNEL_HZ",
    "F_REF_MAX_SINGLE_CHANNEL_HZ",
    "IDRIVE_CURRENT_A",
    "INTERNAL_OSCILLATOR_MAX_HZ",
    "INTERNAL_OSCILLATOR_MIN_HZ",
    "INTERNAL_OSCILLATOR_TYP_HZ",
    "RCOUNT_MAX",
    "RCOUNT_MIN",
    "SENSOR_FREQUENCY_MAX_HZ",
    "SENSOR_FREQUENCY_MIN_HZ",
    "SETTLECOUNT_MAX",
    "ChannelConfig",
    "ChannelSuggestion",
    "Ldc1614Config",
    "ReferenceClock",
    "SensorSpec",
    "channel_slot_s",
    "conversion_time_s",
    "derive_config",
    "first_conversion_delay_s",
    "idrive_codes_for_rp",
    "lowest_deglitch_above",
    "max_rcount_for_rate",
    "minimum_settlecount",
    "recommended_idrive_code",
    "resolution_bits",
    "scan_period_s",
    "settle_time_s",
    "suggest_channel_settings",
    "switch_delay_s",
]

INTERNAL_OSCILLATOR_MIN_HZ = 35e6
INTERNAL_OSCILLATOR_TYP_HZ = 43.4e6
INTERNAL_OSCILLATOR_MAX_HZ = 55e6
EXTERNAL_CLOCK_MIN_HZ = 2e6
EXTERNAL_CLOCK_MAX_HZ = 40e6
F_REF_MAX_SINGLE_CHANNEL_HZ = 35e6
F_REF_MAX_MULTI_CHANNEL_HZ = 55e6
SENSOR_FREQUENCY_MIN_HZ = 1e3
SENSOR_FREQUENCY_MAX_HZ = 10e6
FIN_DIVIDER_2_FREQUENCY_HZ = 8.75e6
RCOUNT_MIN = 9  # the datasheet requires RCOUNT > 8
RCOUNT_MAX = 0xFFFF
SETTLECOUNT_MAX = 0xFFFF
FIN_DIVIDER_MAX = 15
FREF_DIVIDER_MAX = 1023
SWITCH_DELAY_FIXED_S = 692e-9
SWITCH_DELAY_REF_CYCLES = 5
AMPLITUDE_MIN_V = 1.2
AMPLITUDE_MAX_V = 1.8

IDRIVE_CURRENT_A: tuple[float, ...] = tuple(
    i * 1e-6
    for i in (16, 18, 20, 23, 28, 32, 40, 46, 52, 59, 72, 82, 95, 110, 127, 146,
              169, 195, 212, 244, 297, 342, 424, 489, 551, 635, 763, 880, 1017, 1173, 1355, 1563)
)
"""Nominal sensor drive current of IDRIVE codes 0..31 (datasheet Rp-vs-IDRIVE table), A."""

DEFAULT_ERROR_CONFIG = (
    ErrorConfig.UR_ERR2OUT | ErrorConfig.OR_ERR2OUT | ErrorConfig.WD_ERR2OUT
    | ErrorConfig.AH_ERR2OUT | ErrorConfig.AL_ERR2OUT
)
"""Report every conversion error in the DATA_MSB bits the driver decodes."""


class ReferenceClock(Enum):
    """Source of the reference clock (CONFIG.REF_CLK_SRC)."""

    INTERNAL = "internal"
    EXTERNAL = "external"


# --------------------------------------------------------------------------- timing (pure)


def conversion_time_s(rcount: ArrayLike, f_ref_hz: ArrayLike) -> NDArray[np.float64]:
    """t_C = (RCOUNT * 16 + 4) / f_REF, s."""
    return (np.asarray(rcount, dtype=float) * 16.0 + 4.0) / np.asarray(f_ref_hz, dtype=float)


def settle_time_s(settlecount: ArrayLike, f_ref_hz: ArrayLike) -> NDArray[np.float64]:
    """t_S = SETTLECOUNT * 16 / f_REF, s (SETTLECOUNT 0 or 1 behaves as 2, i.e. 32 cycles)."""
    cycles = np.maximum(np.asarray(settlecount, dtype=float), 2.0) * 16.0
    return cycles / np.asarray(f_ref_hz, dtype=float)


def switch_delay_s(f_ref_hz: ArrayLike) -> NDArray[np.float64]:
    """t_SD = 692 ns + 5 / f_REF, s."""
    return SWITCH_DELAY_FIXED_S + SWITCH_DELAY_REF_CYCLES / np.asarray(f_ref_hz, dtype=float)


def channel_slot_s(rcount: ArrayLike, settlecount: ArrayLike, f_ref_hz: ArrayLike) -> NDArray[np.float64]:
    """Time one channel occupies in an autoscan sequence, t_SD + t_S + t_C, s."""
    return switch_delay_s(f_ref_hz) + settle_time_s(settlecount, f_ref_hz) + conversion_time_s(rcount, f_ref_hz)


def scan_period_s(rcount: ArrayLike, settlecount: ArrayLike, f_ref_hz: ArrayLike, *, autoscan: bool) -> float:
    """Time between successive results of every active channel, s.

    Args:
        rcount, settlecount, f_ref_hz: Per active channel, shape (N,) (or scalars for N = 1).
        autoscan: True for the multi-channel sequence, False for single-channel continuous mode.
    """
    if autoscan:
        return float(np.sum(channel_slot_s(rcount, settlecount, f_ref_hz)))
    return float(np.max(conversion_time_s(rcount, f_ref_hz)))


def first_conversion_delay_s(rcount: float, settlecount: float, f_ref_hz: float) -> float:
    """Time from wake-up to the first result of the first channel, t_SD + t_S + t_C, s."""
    return float(channel_slot_s(rcount, settlecount, f_ref_hz))


def minimum_settlecount(quality_factor: ArrayLike, f_ref_hz: ArrayLike, f_sensor_hz: ArrayLike) -> NDArray[np.int64]:
    """Smallest valid SETTLECOUNT, ceil(Q * f_REF / (16 * f_sensor)), at least 2."""
    needed = np.asarray(quality_factor, dtype=float) * np.asarray(f_ref_hz, dtype=float) / (
        16.0 * np.asarray(f_sensor_hz, dtype=float)
    )
    return np.maximum(np.ceil(needed - 1e-9), 2).astype(np.int64)


def resolution_bits(rcount: ArrayLike) -> NDArray[np.float64]:
    """Count-limited resolution log2(16 * RCOUNT), bits, capped at 28 (see module docstring)."""
    return np.minimum(np.log2(16.0 * np.asarray(rcount, dtype=float)), float(DATA_BITS))


def max_rcount_for_rate(
    sample_rate_hz: float, settlecounts: Sequence[int], f_ref_hz: float, *, autoscan: bool
) -> int:
    """Largest equal RCOUNT for all channels whose scan period is at most 1 / sample_rate_hz.

    Returns:
        The RCOUNT (capped at 65535); may be below :data:`RCOUNT_MIN` if the rate is unreachable.
    """
    n = len(settlecounts)
    budget_s = 1.0 / sample_rate_hz
    if autoscan:
        budget_s -= float(np.sum(switch_delay_s(f_ref_hz) + settle_time_s(settlecounts, f_ref_hz)))
    rcount = math.floor((budget_s * f_ref_hz - 4.0 * n) / (16.0 * n)) if autoscan else math.floor(
        (budget_s * f_ref_hz - 4.0) / 16.0
    )
    rcount = min(rcount, RCOUNT_MAX)

    def period(rc: int) -> float:
        return scan_period_s([rc] * n, settlecounts, [f_ref_hz] * n, autoscan=autoscan)

    while rcount > 0 and period(rcount) > 1.0 / sample_rate_hz:  # guard float rounding
        rcount -= 1
    return rcount


# --------------------------------------------------------------------------- drive current


def idrive_codes_for_rp(rp_ohm: float) -> tuple[int, int]:
    """IDRIVE codes whose amplitude R_p * I_DRIVE lies in the 1.2..1.8 V window.

    The datasheet's Rp-vs-IDRIVE table implements this rule (each row starts at about 1.2 V).

    Raises:
        LDCConfigError: If no code gives a valid amplitude for ``rp_ohm``.
    """
    amplitudes_v = np.asarray(IDRIVE_CURRENT_A) * rp_ohm
    codes = np.flatnonzero((amplitudes_v >= AMPLITUDE_MIN_V) & (amplitudes_v <= AMPLITUDE_MAX_V))
    if codes.size == 0:
        lo_ohm = AMPLITUDE_MIN_V / IDRIVE_CURRENT_A[-1]
        hi_ohm = AMPLITUDE_MAX_V / IDRIVE_CURRENT_A[0]
        raise LDCConfigError(
            f"sensor Rp = {rp_ohm:.4g} ohm cannot reach a {AMPLITUDE_MIN_V}-{AMPLITUDE_MAX_V} V amplitude "
            f"with any IDRIVE code (usable Rp {lo_ohm:.4g}..{hi_ohm:.4g} ohm); change the tank "
            "capacitor or coil resistance"
        )
    return int(codes[0]), int(codes[-1])


def recommended_idrive_code(rp_ohm: float) -> int:
    """The lowest IDRIVE code giving at least 1.2 V amplitude (clamped to 0..31).

    Runs once per emulated conversion, so it bisects the increasing current table on Python
    floats (the amplitude ``current * rp_ohm`` is monotonic in the code) instead of building arrays.
    """
    if not IDRIVE_CURRENT_A[-1] * rp_ohm >= AMPLITUDE_MIN_V:  # also NaN
        return DRIVE_IDRIVE.max_value
    return bisect.bisect_left(IDRIVE_CURRENT_A, AMPLITUDE_MIN_V, key=lambda current_a: current_a * rp_ohm)


def lowest_deglitch_above(f_sensor_max_hz: float) -> Deglitch:
    """Lowest DEGLITCH setting whose bandwidth exceeds the highest sensor frequency (datasheet rule)."""
    for setting in sorted(Deglitch, key=lambda d: d.bandwidth_hz):
        if setting.bandwidth_hz > f_sensor_max_hz:
            return setting
    raise LDCConfigError(
        f"sensor frequency {f_sensor_max_hz / 1e6:.4g} MHz is above every deglitch bandwidth (max 33 MHz)"
    )


# --------------------------------------------------------------------------- configuration values


def _check_int(name: str, value: int, low: int, high: int, fix: str) -> None:
    if not isinstance(value, int | np.integer) or not low <= value <= high:
        raise LDCConfigError(f"{name} = {value!r} is outside {low}..{high}; {fix}")


def _check_positive(name: str, value: float) -> None:
    if not (isinstance(value, int | float | np.floating) and math.isfinite(value) and value > 0):
        raise LDCConfigError(f"{name} = {value!r} must be a positive finite number")


@dataclass(frozen=True, kw_only=True)
class ChannelConfig:
    """Settings of one LDC1614 channel (register values plus the tank it measures).

    Attributes:
        tank_capacitance_f: Tank capacitor in parallel with the coil, F (seed: 390 pF / 100 pF).
        rcount: RCOUNT, 9..65535 (conversion time, resolution).
        settlecount: SETTLECOUNT, 0..65535.
        offset: OFFSET subtracted from the frequency ratio (DATA = 2^28 (f/(FIN f_REF) - OFFSET/2^16)).
        fin_divider: FIN_DIVIDER, 1..15.
        fref_divider: FREF_DIVIDER, 1..1023 (f_REF = clock / fref_divider).
        idrive: Fixed IDRIVE code 0..31 (RP_OVERRIDE_EN = 1) or None for the chip's auto-calibration.
        parasitic_capacitance_f: Added to the tank capacitor, F (default 4 pF).
        quality_factor: Tank Q, if known; used to check SETTLECOUNT.
        inductance_range_h: (min, max) expected coil inductance, H, if known; used to check the
            frequency limits and the deglitch filter.
    """

    tank_capacitance_f: float
    rcount: int = 0x0080
    settlecount: int = 0x000A
    offset: int = 0
    fin_divider: int = 1
    fref_divider: int = 1
    idrive: int | None = None
    parasitic_capacitance_f: float = DEFAULT_PARASITIC_CAPACITANCE_F
    quality_factor: float | None = None
    inductance_range_h: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        _check_positive("tank_capacitance_f", self.tank_capacitance_f)
        if not (math.isfinite(self.parasitic_capacitance_f) and self.parasitic_capacitance_f >= 0):
            raise LDCConfigError(f"parasitic_capacitance_f = {self.parasitic_capacitance_f!r} must be >= 0")
        _check_int("rcount", self.rcount, RCOUNT_MIN, RCOUNT_MAX, "the datasheet requires RCOUNT > 8")
        _check_int("settlecount", self.settlecount, 0, SETTLECOUNT_MAX, "use a 16-bit value")
        _check_int("offset", self.offset, 0, 0xFFFF, "use a 16-bit value")
        _check_int("fin_divider", self.fin_divider, 1, FIN_DIVIDER_MAX, "FIN_DIVIDER is a 4-bit field, 0 is reserved")
        _check_int("fref_divider", self.fref_divider, 1, FREF_DIVIDER_MAX, "FREF_DIVIDER is 10 bits, 0 is reserved")
        if self.idrive is not None:
            _check_int("idrive", self.idrive, 0, DRIVE_IDRIVE.max_value, "use None for auto-calibration")
        if self.quality_factor is not None:
            _check_positive("quality_factor", self.quality_factor)
        if self.inductance_range_h is not None:
            self._check_inductance_range()

    def _check_inductance_range(self) -> None:
        low, high = self.inductance_range_h  # type: ignore[misc]
        _check_positive("inductance_range_h[0]", low)
        _check_positive("inductance_range_h[1]", high)
        if low > high:
            raise LDCConfigError(f"inductance_range_h = ({low!r}, {high!r}) must be ordered (min, max)")

    @property
    def capacitance_f(self) -> float:
        """Total tank capacitance (tank + parasitic), F."""
        return self.tank_capacitance_f + self.parasitic_capacitance_f

    @property
    def frequency_range_hz(self) -> tuple[float, float] | None:
        """(min, max) expected sensor frequency from ``inductance_range_h``, Hz, or None."""
        if self.inductance_range_h is None:
            return None
        low_h, high_h = self.inductance_range_h
        return (
            float(inductance_to_frequency_hz(high_h, self.capacitance_f)),
            float(inductance_to_frequency_hz(low_h, self.capacitance_f)),
        )


@dataclass(frozen=True, kw_only=True)
class Ldc1614Config:
    """Whole-chip configuration; construction validates it against the datasheet limits.

    Attributes:
        channels: Settings of the active channels. One entry = single-channel continuous mode on
            ``active_channel``; 2..4 entries = autoscan of channels 0..N-1 (the chip's only
            sequences).
        active_channel: Channel converted in single-channel mode (0..3).
        reference_clock: Internal oscillator or external CLKIN.
        reference_clock_hz: Its frequency, Hz (internal: 43.4 MHz typical, 35..55 MHz).
        deglitch: Input deglitch filter; None picks the lowest above the highest expected sensor
            frequency (33 MHz if the frequency is unknown).
        high_current_drive: HIGH_CURRENT_DRV (> 1.5 mA on channel 0; single-channel mode only).
        error_config: ERROR_CONFIG value (which errors reach DATA_MSB and INTB).
        address: 7-bit I2C address, 0x2A or 0x2B.
        sample_rate_hz: Requested scan rate, Hz; rejected if the settings cannot reach it.
        sensor_activate_low_power: SENSOR_ACTIVATE_SEL = 1 (low-power activation) if True.
        auto_amplitude_disable: AUTO_AMP_DIS.
        intb_enabled: INTB pin enabled (INTB_DIS = 0) if True.
    """

    channels: tuple[ChannelConfig, ...]
    active_channel: int = 0
    reference_clock: ReferenceClock = ReferenceClock.INTERNAL
    reference_clock_hz: float = INTERNAL_OSCILLATOR_TYP_HZ
    deglitch: Deglitch | None = None
    high_current_drive: bool = False
    error_config: ErrorConfig = DEFAULT_ERROR_CONFIG
    address: int = I2C_ADDRESSES[0]
    sample_rate_hz: float | None = None
    sensor_activate_low_power: bool = False
    auto_amplitude_disable: bool = False
    intb_enabled: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "channels", tuple(self.channels))
        self._check_structure()
        self._check_clock()
        for index, channel in enumerate(self.channels):
            self._check_channel(index, channel)
        self._check_deglitch()
        self._check_rate()

    # ---- derived values

    @property
    def n_channels(self) -> int:
        """Number of active channels."""
        return len(self.channels)

    @property
    def autoscan(self) -> bool:
        """True if more than one channel is active (AUTOSCAN_EN = 1)."""
        return self.n_channels > 1

    @property
    def physical_channels(self) -> tuple[int, ...]:
        """Chip channel number of each entry of ``channels``."""
        return (self.active_channel,) if not self.autoscan else tuple(range(self.n_channels))

    def f_ref_hz(self, index: int) -> float:
        """Reference frequency of ``channels[index]``, Hz."""
        return self.reference_clock_hz / self.channels[index].fref_divider

    @property
    def f_ref_all_hz(self) -> NDArray[np.float64]:
        """Reference frequency of every active channel, shape (N,), Hz."""
        return np.array([self.f_ref_hz(i) for i in range(self.n_channels)])

    @property
    def scan_period_s(self) -> float:
        """Datasheet time between complete scans, s."""
        return scan_period_s(
            [c.rcount for c in self.channels], [c.settlecount for c in self.channels],
            self.f_ref_all_hz, autoscan=self.autoscan,
        )

    @property
    def scan_rate_hz(self) -> float:
        """Datasheet scan rate, 1 / scan_period_s, Hz."""
        return 1.0 / self.scan_period_s

    @property
    def effective_deglitch(self) -> Deglitch:
        """``deglitch`` or the automatic choice."""
        if self.deglitch is not None:
            return self.deglitch
        f_max = self._max_sensor_frequency_hz()
        return Deglitch.MHZ_33 if f_max is None else lowest_deglitch_above(f_max)

    def _max_sensor_frequency_hz(self) -> float | None:
        ranges = [c.frequency_range_hz for c in self.channels if c.frequency_range_hz is not None]
        return max(r[1] for r in ranges) if ranges else None

    # ---- validation

    def _check_structure(self) -> None:
        if not 1 <= self.n_channels <= N_CHANNELS:
            raise LDCConfigError(f"{self.n_channels} channels configured; the LDC1614 has 1..{N_CHANNELS}")
        _check_int("active_channel", self.active_channel, 0, N_CHANNELS - 1, "choose a channel 0..3")
        if self.address not in I2C_ADDRESSES:
            raise LDCConfigError(f"address = {self.address:#x} is not 0x2A (ADDR low) or 0x2B (ADDR high)")
        if self.high_current_drive and (self.autoscan or self.active_channel != 0):
            raise LDCConfigError(
                "high_current_drive (HIGH_CURRENT_DRV) works only in single-channel mode on channel 0; "
                f"this configuration has {self.n_channels} channels / active channel {self.active_channel}"
            )
        if self.sample_rate_hz is not None:
            _check_positive("sample_rate_hz", self.sample_rate_hz)
        fixed = [c.idrive is not None for c in self.channels]
        if any(fixed) and not all(fixed):
            raise LDCConfigError(
                f"idrive is fixed on some channels and automatic on others ({fixed}); RP_OVERRIDE_EN is one "
                "bit for the whole chip: give every channel an IDRIVE code or none"
            )

    def _check_clock(self) -> None:
        _check_positive("reference_clock_hz", self.reference_clock_hz)
        if self.reference_clock is ReferenceClock.INTERNAL:
            low, high = INTERNAL_OSCILLATOR_MIN_HZ, INTERNAL_OSCILLATOR_MAX_HZ
        else:
            low, high = EXTERNAL_CLOCK_MIN_HZ, EXTERNAL_CLOCK_MAX_HZ
        if not low <= self.reference_clock_hz <= high:
            raise LDCConfigError(
                f"{self.reference_clock.value} reference clock {self.reference_clock_hz / 1e6:.4g} MHz is "
                f"outside {low / 1e6:g}..{high / 1e6:g} MHz"
            )

    def _check_channel(self, index: int, channel: ChannelConfig) -> None:
        name = f"channel {self.physical_channels[index]}"
        f_ref = self.f_ref_hz(index)
        limit = F_REF_MAX_MULTI_CHANNEL_HZ if self.autoscan else F_REF_MAX_SINGLE_CHANNEL_HZ
        if f_ref > limit:
            mode = "multi-channel" if self.autoscan else "single-channel"
            raise LDCConfigError(
                f"{name}: f_REF = {f_ref / 1e6:.4g} MHz exceeds the {mode} limit of {limit / 1e6:g} MHz by "
                f"{(f_ref - limit) / 1e6:.4g} MHz; set fref_divider >= {math.ceil(self.reference_clock_hz / limit)}"
            )
        if channel.frequency_range_hz is not None:
            _check_sensor_frequency(name, channel, f_ref)

    def _check_deglitch(self) -> None:
        f_max = self._max_sensor_frequency_hz()
        if self.deglitch is not None and f_max is not None and self.deglitch.bandwidth_hz <= f_max:
            raise LDCConfigError(
                f"deglitch {self.deglitch.bandwidth_hz / 1e6:g} MHz is below the highest sensor frequency "
                f"{f_max / 1e6:.4g} MHz by {(f_max - self.deglitch.bandwidth_hz) / 1e6:.4g} MHz; use "
                f"{lowest_deglitch_above(f_max).name} or None (automatic)"
            )

    def _check_rate(self) -> None:
        if self.sample_rate_hz is None:
            return
        achievable = self.scan_rate_hz
        if self.sample_rate_hz > achievable * (1.0 + 1e-12):
            raise LDCConfigError(
                f"sample_rate_hz = {self.sample_rate_hz:g} Hz exceeds the {achievable:.6g} Hz these settings allow "
                f"(scan period {self.scan_period_s * 1e6:.4g} us) by {self.sample_rate_hz - achievable:.4g} Hz; "
                "lower rcount/settlecount or derive the settings with derive_config()"
            )


def _check_sensor_frequency(name: str, channel: ChannelConfig, f_ref: float) -> None:
    f_min, f_max = channel.frequency_range_hz  # type: ignore[misc]
    if f_min < SENSOR_FREQUENCY_MIN_HZ:
        raise LDCConfigError(
            f"{name}: sensor frequency {f_min:.4g} Hz is below the 1 kHz minimum by {SENSOR_FREQUENCY_MIN_HZ - f_min:.4g} Hz"
        )
    if f_max > SENSOR_FREQUENCY_MAX_HZ:
        raise LDCConfigError(
            f"{name}: sensor frequency {f_max / 1e6:.4g} MHz is above the 10 MHz maximum by "
            f"{(f_max - SENSOR_FREQUENCY_MAX_HZ) / 1e6:.4g} MHz; use a larger tank capacitor"
        )
    if f_max >= FIN_DIVIDER_2_FREQUENCY_HZ and channel.fin_divider < 2:
        raise LDCConfigError(
            f"{name}: sensor frequency {f_max / 1e6:.4g} MHz is at or above 8.75 MHz (by "
            f"{(f_max - FIN_DIVIDER_2_FREQUENCY_HZ) / 1e6:.4g} MHz) and needs fin_divider >= 2 (got {channel.fin_divider})"
        )
    f_in = f_max / channel.fin_divider
    if f_in >= f_ref / 4.0:
        raise LDCConfigError(
            f"{name}: f_IN = f_sensor / fin_divider = {f_in / 1e6:.4g} MHz must be below f_REF / 4 = "
            f"{f_ref / 4e6:.4g} MHz (over by {(f_in - f_ref / 4.0) / 1e6:.4g} MHz); raise fin_divider to "
            f"{math.floor(4.0 * f_max / f_ref) + 1}"
        )
    if channel.quality_factor is not None:
        needed = int(minimum_settlecount(channel.quality_factor, f_ref, f_min))
        if channel.settlecount < needed:
            raise LDCConfigError(
                f"{name}: settlecount = {channel.settlecount} is too small for Q = {channel.quality_factor:g} at "
                f"{f_min / 1e6:.4g} MHz (needs >= Q f_REF / (16 f_sensor) = {needed}, short by "
                f"{needed - channel.settlecount})"
            )


# --------------------------------------------------------------------------- derivation


@dataclass(frozen=True, kw_only=True)
class SensorSpec:
    """What is known about one sensor tank, input to :func:`derive_config`.

    Attributes:
        tank_capacitance_f: Tank capacitor, F.
        inductance_range_h: (min, max) expected coil inductance, H.
        quality_factor: Tank Q (seed Eq 3.7).
        parasitic_capacitance_f: Added to the tank capacitor, F.
    """

    tank_capacitance_f: float
    inductance_range_h: tuple[float, float]
    quality_factor: float
    parasitic_capacitance_f: float = DEFAULT_PARASITIC_CAPACITANCE_F

    @property
    def frequency_range_hz(self) -> tuple[float, float]:
        """(min, max) sensor frequency, Hz."""
        c = self.tank_capacitance_f + self.parasitic_capacitance_f
        low_h, high_h = self.inductance_range_h
        return float(inductance_to_frequency_hz(high_h, c)), float(inductance_to_frequency_hz(low_h, c))


@dataclass(frozen=True)
class _DerivedTiming:
    fref_divider: int
    f_ref_hz: float
    fin_dividers: tuple[int, ...]
    settlecounts: tuple[int, ...]
    rcount: int


def _check_derivable_frequency(f_min: float, f_max: float) -> None:
    if f_min < SENSOR_FREQUENCY_MIN_HZ or f_max > SENSOR_FREQUENCY_MAX_HZ:
        raise LDCConfigError(
            f"sensor frequency range {f_min:.4g}..{f_max:.4g} Hz leaves the 1 kHz..10 MHz the LDC1614 supports; "
            "change the tank capacitor"
        )


def _fin_divider_for(f_max: float, f_ref: float) -> int:
    fin = max(math.floor(4.0 * f_max / f_ref) + 1, 2 if f_max >= FIN_DIVIDER_2_FREQUENCY_HZ else 1)
    if fin > FIN_DIVIDER_MAX:
        raise LDCConfigError(f"sensor frequency {f_max / 1e6:.4g} MHz needs fin_divider {fin} > {FIN_DIVIDER_MAX}")
    return fin


def _derive_timing(
    ranges_hz: Sequence[tuple[float, float]], qs: Sequence[float], sample_rate_hz: float, clock_hz: float
) -> _DerivedTiming:
    """Highest-resolution timing (equal RCOUNT on all channels) meeting ``sample_rate_hz``."""
    _check_positive("sample_rate_hz", sample_rate_hz)
    autoscan = len(ranges_hz) > 1
    limit = F_REF_MAX_MULTI_CHANNEL_HZ if autoscan else F_REF_MAX_SINGLE_CHANNEL_HZ
    fref_divider = max(1, math.ceil(clock_hz / limit - 1e-12))
    f_ref = clock_hz / fref_divider
    for f_min, f_max in ranges_hz:
        _check_derivable_frequency(f_min, f_max)
    fins = tuple(_fin_divider_for(f_max, f_ref) for _, f_max in ranges_hz)
    settles = tuple(int(minimum_settlecount(q, f_ref, f_min)) for q, (f_min, _) in zip(qs, ranges_hz, strict=True))
    if max(settles) > SETTLECOUNT_MAX:
        raise LDCConfigError(f"Q needs settlecount {max(settles)} > {SETTLECOUNT_MAX}; lower Q or raise f_sensor")
    rcount = max_rcount_for_rate(sample_rate_hz, settles, f_ref, autoscan=autoscan)
    if rcount < RCOUNT_MIN:
        overhead_s = 0.0 if not autoscan else float(np.sum(switch_delay_s(f_ref) + settle_time_s(settles, f_ref)))
        fastest = scan_period_s([RCOUNT_MIN] * len(settles), settles, [f_ref] * len(settles), autoscan=autoscan)
        raise LDCConfigError(
            f"sample_rate_hz = {sample_rate_hz:g} Hz is unreachable with {len(settles)} channel(s): even RCOUNT = "
            f"{RCOUNT_MIN} gives a {fastest * 1e6:.4g} us scan ({overhead_s * 1e6:.4g} us of it switch delay + "
            f"settling for Q) > {1e6 / sample_rate_hz:.4g} us (max {1.0 / fastest:.5g} Hz); lower the rate or "
            "the number of channels"
        )
    return _DerivedTiming(fref_divider, f_ref, fins, settles, rcount)


def derive_config(
    sensors: Sequence[SensorSpec],
    sample_rate_hz: float,
    *,
    reference_clock: ReferenceClock = ReferenceClock.INTERNAL,
    reference_clock_hz: float = INTERNAL_OSCILLATOR_TYP_HZ,
    channel_overrides: Mapping[str, int | None] | None = None,
    **chip_settings: Any,
) -> Ldc1614Config:
    """Derive a validated configuration: the largest RCOUNT that still meets ``sample_rate_hz``.

    f_REF is the highest the mode allows (FREF_DIVIDER = ceil(clock / limit)), FIN_DIVIDER the
    smallest meeting f_IN < f_REF / 4 and the 8.75 MHz rule, SETTLECOUNT the minimum for Q at the
    lowest sensor frequency, DEGLITCH the lowest above the highest frequency, drive current auto.

    Args:
        sensors: One per active channel (1 = single-channel mode, 2..4 = autoscan of ch 0..N-1).
        sample_rate_hz: Required scan rate, Hz (also stored, so overrides that miss it are rejected).
        reference_clock, reference_clock_hz: Clock source and frequency, Hz.
        channel_overrides: :class:`ChannelConfig` fields applied to every channel after derivation
            (e.g. ``{"idrive": 12}`` or an explicit ``"rcount"``); the result is re-validated.
        **chip_settings: Further :class:`Ldc1614Config` fields (address, active_channel, deglitch,
            error_config, high_current_drive, ...).

    Raises:
        LDCConfigError: If the rate or the sensors cannot be served, naming the reason.
    """
    if not 1 <= len(sensors) <= N_CHANNELS:
        raise LDCConfigError(f"{len(sensors)} sensors given; the LDC1614 has 1..{N_CHANNELS} channels")
    ranges = [s.frequency_range_hz for s in sensors]
    timing = _derive_timing(ranges, [s.quality_factor for s in sensors], sample_rate_hz, reference_clock_hz)
    overrides = dict(channel_overrides or {})
    unknown = set(overrides) - {f.name for f in fields(ChannelConfig)}
    if unknown:
        raise LDCConfigError(f"unknown channel settings {sorted(unknown)}; valid: {[f.name for f in fields(ChannelConfig)]}")
    channels = tuple(
        ChannelConfig(**{
            "tank_capacitance_f": s.tank_capacitance_f, "parasitic_capacitance_f": s.parasitic_capacitance_f,
            "rcount": timing.rcount, "settlecount": settle, "fin_divider": fin, "fref_divider": timing.fref_divider,
            "quality_factor": s.quality_factor, "inductance_range_h": s.inductance_range_h, **overrides,
        })
        for s, fin, settle in zip(sensors, timing.fin_dividers, timing.settlecounts, strict=True)
    )
    try:
        return Ldc1614Config(channels=channels, reference_clock=reference_clock,
                             reference_clock_hz=reference_clock_hz, sample_rate_hz=sample_rate_hz, **chip_settings)
    except TypeError as err:
        raise LDCConfigError(f"unknown chip setting: {err}") from err


@dataclass(frozen=True)
class ChannelSuggestion:
    """Settings suggested by :func:`suggest_channel_settings` for identical channels.

    Attributes:
        fin_divider, fref_divider, rcount, settlecount: Register values.
        f_ref_hz: Reference frequency, Hz.
        scan_rate_hz: Datasheet scan rate with these settings (>= the requested rate), Hz.
        resolution_bits: Count-limited resolution log2(16 RCOUNT), bits.
        conversion_time_s, settle_time_s: t_C and t_S, s.
        deglitch_hz: Lowest valid deglitch bandwidth, Hz.
        idrive_codes: (min, max) IDRIVE codes giving a 1.2..1.8 V amplitude, or None without rp_ohm.
    """

    fin_divider: int
    fref_divider: int
    f_ref_hz: float
    rcount: int
    settlecount: int
    scan_rate_hz: float
    resolution_bits: float
    conversion_time_s: float
    settle_time_s: float
    deglitch_hz: float
    idrive_codes: tuple[int, int] | None = field(default=None)

    def as_dict(self) -> dict:
        """Plain-dict view for YAML/JSON output (``idrive_codes`` as a list or None)."""
        data = asdict(self)
        data["idrive_codes"] = None if self.idrive_codes is None else list(self.idrive_codes)
        return data


def suggest_channel_settings(
    f_sensor_hz: float,
    quality_factor: float,
    *,
    sample_rate_hz: float = 1000.0,
    n_channels: int = 1,
    reference_clock_hz: float = INTERNAL_OSCILLATOR_TYP_HZ,
    rp_ohm: float | None = None,
) -> ChannelSuggestion:
    """Highest-resolution settings for ``n_channels`` identical sensors at ``f_sensor_hz``.

    Raises:
        LDCConfigError: If the rate, frequency, Q or Rp cannot be served (message says why).
    """
    _check_positive("f_sensor_hz", f_sensor_hz)
    _check_positive("quality_factor", quality_factor)
    _check_int("n_channels", n_channels, 1, N_CHANNELS, "the LDC1614 has 4 channels")
    timing = _derive_timing([(f_sensor_hz, f_sensor_hz)] * n_channels, [quality_factor] * n_channels,
                            sample_rate_hz, reference_clock_hz)
    settles = list(timing.settlecounts)
    period = scan_period_s([timing.rcount] * n_channels, settles, [timing.f_ref_hz] * n_channels,
                           autoscan=n_channels > 1)
    return ChannelSuggestion(
        fin_divider=timing.fin_dividers[0], fref_divider=timing.fref_divider, f_ref_hz=timing.f_ref_hz,
        rcount=timing.rcount, settlecount=settles[0], scan_rate_hz=1.0 / period,
        resolution_bits=float(resolution_bits(timing.rcount)),
        conversion_time_s=float(conversion_time_s(timing.rcount, timing.f_ref_hz)),
        settle_time_s=float(settle_time_s(settles[0], timing.f_ref_hz)),
        deglitch_hz=lowest_deglitch_above(f_sensor_hz).bandwidth_hz,
        idrive_codes=None if rp_ohm is None else idrive_codes_for_rp(rp_ohm),
    )
