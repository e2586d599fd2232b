"""Register-level LDC1614 emulator driven by an injected clock.

The emulator answers register reads and writes like the chip (TI SNOSCY9A) so the same driver
code runs on hardware and in simulation. Behaviour modelled:

- Reset values of every register; RESET_DEV (or :meth:`Ldc1614Emulator.inject_reset`) restores
  them and puts the chip to sleep (CONFIG = 0x2801 has SLEEP_MODE_EN = 1).
- Conversions only while awake. Waking (CONFIG write with SLEEP_MODE_EN = 0) starts the sequence;
  any configuration write while awake restarts it with the new values (the datasheet asks for
  changes in sleep mode; the emulator honours them immediately instead of misbehaving).
- Timing from :mod:`timing`: single channel = first result after t_SD + t_S + t_C, then every t_C;
  autoscan of channels 0..N-1 = one t_SD + t_S + t_C slot per channel. Conversions are evaluated
  lazily on each register access from ``clock()``; only the latest result per channel is kept
  (as in the chip's registers). The coil is sampled at the middle of the conversion window.
- 28-bit quantisation: DATA = round(2^28 (f / (FIN f_REF) - OFFSET / 2^16)), f = 1 / (2 pi sqrt(LC)),
  C = tank + parasitic, white noise on L (default 0.24 nH RMS, the seed's Smart Braid figure).
- Shadow registers: reading DATAx_MSB latches DATAx_LSB; reading LSB without MSB returns the value
  latched by the previous MSB read (stale).
- STATUS: UNREADCONVx set by a new result on channel x and cleared by reading DATAx_MSB; DRDY set
  when the last channel of the sequence (every result in single-channel mode) completes, cleared
  with the error bits and ERR_CHAN by reading STATUS. STATUS error bits are reported regardless
  of ERROR_CONFIG; the DATA_MSB error bits only when the matching *_ERR2OUT bit is set.
- Errors: open coil (inductance <= 0 or NaN) -> DATA 0xFFFFFFF with over-range and amplitude-low;
  f_IN >= f_REF / 4 or f > 10 MHz or DATA > 0xFFFFFFF -> over-range (DATA 0xFFFFFFF);
  f < 1 kHz or DATA < 0 -> under-range (DATA 0). Amplitude R_p I_DRIVE outside 1.2..1.8 V with a
  fixed IDRIVE (RP_OVERRIDE_EN = 1) -> amplitude high/low; with automatic drive the emulator
  tracks the best code for the present R_p (amplitude correction), so amplitude errors only occur
  when no code fits. Watchdog and zero-count errors are never produced.
- INIT_IDRIVE: at wake-up with RP_OVERRIDE_EN = 0 each active channel reports the lowest IDRIVE
  reaching 1.2 V for its R_p = L / (R_s C) (31 for an open coil).
- Channels with a reserved divider (FIN or FREF = 0) or RCOUNT <= 8, or REF_CLK_SRC = 1 without an
  external clock, stop the sequence (no conversions).

Fault injection: :meth:`inject_nack`, :meth:`inject_eio`, :meth:`inject_stuck_bus`,
:meth:`inject_reset`. Faulty transfers raise :class:`BusError` with the matching errno.

Per-access cost: the sequence's per-channel constants (register addresses, FIN, f_REF, OFFSET,
fixed IDRIVE, R_s C) are taken from the registers once when the sequence starts (every register
write restarts or stops it), a register access returns at once while no conversion can have
completed (``_next_result_s``, a conservative bound; the exact test runs past it), and
conversions are computed on Python floats in the same order as the vectorised
:mod:`~softinduct_ros.ldc1614.conversion` functions, so codes and flags are bitwise the same.
"""

from __future__ import annotations

import errno
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from softinduct_ros.ldc1614.conversion import (
    DEFAULT_PARASITIC_CAPACITANCE_F,
    parallel_resistance_ohm,
)
from softinduct_ros.ldc1614.errors import BusError
from softinduct_ros.ldc1614.registers import (
    CHANNEL_REGISTERS,
    CLOCK_FIN_DIVIDER,
    CLOCK_FREF_DIVIDER,
    CONFIG_ACTIVE_CHAN,
    DATA_BITS,
    DATA_MAX,
    DRIVE_IDRIVE,
    DRIVE_INIT_IDRIVE,
    I2C_ADDRESSES,
    MUX_RR_SEQUENCE,
    N_CHANNELS,
    READ_ONLY_REGISTERS,
    RESET_VALUES,
    STATUS_ERR_CHAN,
    ConfigFlag,
    DataErrorFlag,
    ErrorConfig,
    MuxFlag,
    Register,
    ResetFlag,
    RRSequence,
    Status,
    unread_conversion_flag,
)
from softinduct_ros.ldc1614.timing import (
    AMPLITUDE_MAX_V,
    AMPLITUDE_MIN_V,
    IDRIVE_CURRENT_A,
    INTERNAL_OSCILLATOR_TYP_HZ,
    RCOUNT_MIN,
    SENSOR_FREQUENCY_MAX_HZ,
    SENSOR_FREQUENCY_MIN_HZ,
    conversion_time_s,
    recommended_idrive_code,
    settle_time_s,
    switch_delay_s,
)

__all__ = ["DEFAULT_NOISE_RMS_H", "InductanceSource", "Ldc1614Emulator", "SimulatedClock"]

InductanceSource = Callable[[int, float], float]
"""``source(channel, t_s) -> inductance_h``; a value <= 0 or NaN is an open coil."""

DEFAULT_NOISE_RMS_H = 0.24e-9
"""RMS inductance noise of the seed's Smart Braid readings (Ch IV), H."""

_DATA_LSB_MASK = 0xFFFF
_DATA_SCALE = float(1 << DATA_BITS)
_OFFSET_SCALE = float(1 << 16)
_TWO_PI = 2.0 * math.pi
_RESULT_MARGIN_S = 1e-6
"""How far before the exact next result time :meth:`Ldc1614Emulator._update` starts checking, s
(float rounding of the result times is below 1e-9 s even after years of ``time.monotonic``)."""
# Hot-path masks as plain ints (IntFlag arithmetic costs about 1 us per operation).
_ERR_UR, _ERR_OR, _ERR_AHE, _ERR_ALE = int(Status.ERR_UR), int(Status.ERR_OR), int(Status.ERR_AHE), int(Status.ERR_ALE)
_DRDY = int(Status.DRDY)
_STATUS = int(Register.STATUS)
_UNREAD = tuple(int(unread_conversion_flag(ch)) for ch in range(N_CHANNELS))
_SLEEP, _RP_OVERRIDE = int(ConfigFlag.SLEEP_MODE_EN), int(ConfigFlag.RP_OVERRIDE_EN)
_DATA_MSB_CHANNEL = {int(regs.data_msb): ch for ch, regs in enumerate(CHANNEL_REGISTERS)}
_DATA_LSB_CHANNEL = {int(regs.data_lsb): ch for ch, regs in enumerate(CHANNEL_REGISTERS)}
_DATA_MSB_REGISTER = tuple(int(regs.data_msb) for regs in CHANNEL_REGISTERS)
_DATA_LSB_REGISTER = tuple(int(regs.data_lsb) for regs in CHANNEL_REGISTERS)


class SimulatedClock:
    """A manually advanced clock, callable like ``time.monotonic`` (s)."""

    def __init__(self, start_s: float = 0.0) -> None:
        self.now_s = float(start_s)

    def __call__(self) -> float:
        return self.now_s

    def advance(self, dt_s: float) -> float:
        """Move time forward by ``dt_s`` (>= 0) and return the new time, s."""
        if dt_s < 0:
            raise ValueError(f"dt_s = {dt_s} must be >= 0")
        self.now_s += dt_s
        return self.now_s


@dataclass(frozen=True)
class _Slot:
    """Schedule of one channel in the running sequence (times relative to the sequence start) and
    the register settings its conversions use (fixed while the sequence runs)."""

    channel: int
    first_end_s: float
    period_s: float
    conversion_s: float
    f_ref_hz: float
    last_in_sequence: bool
    data_msb: int
    data_lsb: int
    fin: int
    fin_f_ref_hz: float  # FIN_DIVIDER * f_REF
    offset_ratio: float  # OFFSET / 2^16
    fixed_idrive: int | None  # IDRIVE with RP_OVERRIDE_EN = 1, else None (automatic amplitude)
    capacitance_f: float
    rs_c: float  # R_s C of the tank, s


_Conversion = tuple[int, int]
"""``(DATA, STATUS error bits)`` of one conversion before ERR2OUT gating."""


class Ldc1614Emulator:
    """A register-accurate LDC1614 on an injected clock.

    Args:
        address: 7-bit I2C address (0x2A or 0x2B).
        clock: Time source in s (``time.monotonic`` or a :class:`SimulatedClock`).
        tank_capacitance_f: Tank capacitor per channel, F (scalar or 4 values).
        parasitic_capacitance_f: Added to each tank, F.
        series_resistance_ohm: Coil series resistance per channel (scalar or 4), ohm (seed: 0.3).
        inductance_h: Initial constant inductance per channel, H (default: all open coils).
        noise_rms_h: White noise added to the inductance at every conversion, H RMS.
        rng: numpy Generator or seed for the noise.
        internal_oscillator_hz: Frequency of the internal reference oscillator, Hz.
        external_clock_hz: Frequency on CLKIN, Hz, or None if nothing is connected.
    """

    def __init__(
        self,
        *,
        address: int = I2C_ADDRESSES[0],
        clock: Callable[[], float] = time.monotonic,
        tank_capacitance_f: float | Sequence[float] = 390e-12,
        parasitic_capacitance_f: float = DEFAULT_PARASITIC_CAPACITANCE_F,
        series_resistance_ohm: float | Sequence[float] = 0.3,
        inductance_h: Sequence[float] | None = None,
        noise_rms_h: float = DEFAULT_NOISE_RMS_H,
        rng: np.random.Generator | int | None = None,
        internal_oscillator_hz: float = INTERNAL_OSCILLATOR_TYP_HZ,
        external_clock_hz: float | None = None,
    ) -> None:
        self.address = address
        self._clock = clock
        self._capacitance_f = np.broadcast_to(np.asarray(tank_capacitance_f, float), (N_CHANNELS,)) + parasitic_capacitance_f
        self._series_resistance_ohm = np.broadcast_to(np.asarray(series_resistance_ohm, float), (N_CHANNELS,)).copy()
        self._constants_h = np.full(N_CHANNELS, np.nan)
        if inductance_h is not None:
            self.set_inductances(inductance_h)
        self._source: InductanceSource | None = None
        self._noise_rms_h = float(noise_rms_h)
        self._rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self._internal_oscillator_hz = internal_oscillator_hz
        self._external_clock_hz = external_clock_hz
        self._nack_remaining = 0
        self._eio_remaining = 0
        self._stuck_until_s = -math.inf
        self.reset_count = 0
        self._power_on()

    # ------------------------------------------------------------------ coil inputs

    def set_inductance(self, channel: int, inductance_h: float) -> None:
        """Set a constant coil inductance for ``channel``, H (<= 0 or NaN = open coil)."""
        self._constants_h[channel] = inductance_h

    def set_inductances(self, inductances_h: Sequence[float]) -> None:
        """Set constant inductances for channels 0..len-1, H."""
        if len(inductances_h) > N_CHANNELS:
            raise ValueError(f"{len(inductances_h)} inductances given for {N_CHANNELS} channels")
        self._constants_h[: len(inductances_h)] = inductances_h

    def set_inductance_source(self, source: InductanceSource | None) -> None:
        """Take inductances from ``source(channel, t_s)`` (None: back to the constants)."""
        self._source = source

    def inductance_h(self, channel: int, t_s: float) -> float:
        """True (noise-free) coil inductance of ``channel`` at time ``t_s``, H."""
        if self._source is not None:
            return float(self._source(channel, t_s))
        return float(self._constants_h[channel])

    # ------------------------------------------------------------------ fault injection

    def inject_nack(self, n_transfers: int = 1) -> None:
        """The next ``n_transfers`` transfers are not acknowledged (BusError, EREMOTEIO)."""
        self._nack_remaining = int(n_transfers)

    def inject_eio(self, n_transfers: int = 1) -> None:
        """The next ``n_transfers`` transfers fail with an I/O error (BusError, EIO)."""
        self._eio_remaining = int(n_transfers)

    def inject_stuck_bus(self, duration_s: float) -> None:
        """Every transfer during the next ``duration_s`` times out (BusError, ETIMEDOUT)."""
        self._stuck_until_s = self._clock() + duration_s

    def inject_reset(self) -> None:
        """The chip resets itself now (brown-out): reset values, asleep."""
        self._power_on()
        self.reset_count += 1

    def _check_faults(self, now: float, kind: str, register: int) -> None:
        """Raise the injected fault of this transfer, if any (``kind`` "read" / "write")."""
        if not (now < self._stuck_until_s or self._nack_remaining > 0 or self._eio_remaining > 0):
            return
        action = f"{kind} of register {register:#04x} at {self.address:#x}"
        if now < self._stuck_until_s:
            raise BusError(f"{action}: bus stuck, transfer timed out", errno.ETIMEDOUT)
        if self._nack_remaining > 0:
            self._nack_remaining -= 1
            raise BusError(f"{action}: no ACK from device", errno.EREMOTEIO)
        self._eio_remaining -= 1
        raise BusError(f"{action}: I/O error", errno.EIO)

    # ------------------------------------------------------------------ register interface

    def read_register(self, register: int) -> int:
        """One 16-bit register read as the I2C master sees it (with the chip's side effects)."""
        now = self._clock()
        self._check_faults(now, "read", register)
        if now >= self._next_result_s:
            self._update(now)
        if register == _STATUS:
            return self._read_status()
        channel = _DATA_MSB_CHANNEL.get(register)
        if channel is not None:
            return self._read_data_msb(channel)
        channel = _DATA_LSB_CHANNEL.get(register)
        if channel is not None:
            return self._latched_lsb[channel]
        return self._regs.get(register, 0)

    def write_register(self, register: int, value: int) -> None:
        """One 16-bit register write (read-only and unknown registers ignore writes)."""
        now = self._clock()
        self._check_faults(now, "write", register)
        self._update(now)
        value &= 0xFFFF
        if register == Register.RESET_DEV:
            if value & ResetFlag.RESET_DEV:
                self._power_on()
            return
        if register not in self._regs or register in READ_ONLY_REGISTERS:
            return
        if register in _DRIVE_CURRENT_REGISTERS:
            value = DRIVE_INIT_IDRIVE.put(value & DRIVE_IDRIVE.mask, DRIVE_INIT_IDRIVE.get(self._regs[register]))
        was_asleep = self.asleep
        self._regs[register] = value
        self._on_config_write(now, was_asleep)

    def peek(self, register: int) -> int:
        """Register content without read side effects (for tests and diagnostics)."""
        self._update(self._clock())
        if register == Register.STATUS:
            return self._status_word()
        return self._regs.get(register, 0)

    @property
    def asleep(self) -> bool:
        """True while CONFIG.SLEEP_MODE_EN = 1."""
        return bool(self._regs[Register.CONFIG] & _SLEEP)

    # ------------------------------------------------------------------ internals: state

    def _power_on(self) -> None:
        self._regs: dict[int, int] = {int(reg): value for reg, value in RESET_VALUES.items()}
        self._latched_lsb = [0] * N_CHANNELS
        self._unread_bits = 0  # UNREADCONVx of STATUS
        self._drdy = False
        self._status_errors = 0
        self._err_chan = 0
        self._slots: tuple[_Slot, ...] = ()
        self._start_s = 0.0
        self._last_index = [-1] * N_CHANNELS
        self._next_result_s = math.inf  # no conversion before this time (see _update)

    def _on_config_write(self, now: float, was_asleep: bool) -> None:
        if self.asleep:
            self._slots = ()
            self._next_result_s = math.inf
            return
        self._start_sequence(now, calibrate=was_asleep)

    def _start_sequence(self, now: float, *, calibrate: bool) -> None:
        self._start_s = now
        self._last_index = [-1] * N_CHANNELS
        self._slots = self._build_slots()
        self._next_result_s = self._earliest_next_result_s()
        if calibrate and not self._regs[Register.CONFIG] & _RP_OVERRIDE:
            for slot in self._slots:
                self._store_init_idrive(slot.channel, now)

    def _active_channels(self) -> tuple[int, ...]:
        if self._regs[Register.MUX_CONFIG] & MuxFlag.AUTOSCAN_EN:
            return tuple(range(RRSequence.decode(MUX_RR_SEQUENCE.get(self._regs[Register.MUX_CONFIG])).n_channels))
        return (CONFIG_ACTIVE_CHAN.get(self._regs[Register.CONFIG]),)

    def _reference_clock_hz(self) -> float | None:
        if self._regs[Register.CONFIG] & ConfigFlag.REF_CLK_SRC:
            return self._external_clock_hz
        return self._internal_oscillator_hz

    def _build_slots(self) -> tuple[_Slot, ...]:
        clock_hz = self._reference_clock_hz()
        channels = self._active_channels()
        if clock_hz is None or not all(self._channel_valid(ch) for ch in channels):
            return ()
        autoscan = len(channels) > 1
        timings = [self._channel_timing(ch, clock_hz) for ch in channels]
        slot_ends = np.cumsum([sd + ts + tc for sd, ts, tc, _ in timings])
        period = float(slot_ends[-1]) if autoscan else timings[0][2]
        return tuple(
            self._slot(ch, float(end), period, tc, f_ref, last_in_sequence=(i == len(channels) - 1))
            for i, (ch, end, (_, _, tc, f_ref)) in enumerate(zip(channels, slot_ends, timings, strict=True))
        )

    def _slot(self, ch: int, first_end_s: float, period_s: float, conversion_s: float, f_ref_hz: float, *,
              last_in_sequence: bool) -> _Slot:
        regs = CHANNEL_REGISTERS[ch]
        fin = CLOCK_FIN_DIVIDER.get(self._regs[regs.clock_dividers])
        fixed = DRIVE_IDRIVE.get(self._regs[regs.drive_current]) if self._regs[Register.CONFIG] & _RP_OVERRIDE else None
        capacitance_f = float(self._capacitance_f[ch])
        return _Slot(ch, first_end_s, period_s, conversion_s, f_ref_hz, last_in_sequence, int(regs.data_msb),
                     int(regs.data_lsb), fin, float(fin) * f_ref_hz, float(self._regs[regs.offset]) / _OFFSET_SCALE,
                     fixed, capacitance_f, float(self._series_resistance_ohm[ch]) * capacitance_f)

    def _channel_valid(self, ch: int) -> bool:
        regs = CHANNEL_REGISTERS[ch]
        dividers = self._regs[regs.clock_dividers]
        return (CLOCK_FIN_DIVIDER.get(dividers) > 0 and CLOCK_FREF_DIVIDER.get(dividers) > 0
                and self._regs[regs.rcount] >= RCOUNT_MIN)

    def _channel_timing(self, ch: int, clock_hz: float) -> tuple[float, float, float, float]:
        regs = CHANNEL_REGISTERS[ch]
        f_ref = clock_hz / CLOCK_FREF_DIVIDER.get(self._regs[regs.clock_dividers])
        return (float(switch_delay_s(f_ref)), float(settle_time_s(self._regs[regs.settlecount], f_ref)),
                float(conversion_time_s(self._regs[regs.rcount], f_ref)), f_ref)

    def _store_init_idrive(self, ch: int, now: float) -> None:
        inductance = self.inductance_h(ch, now)
        if math.isfinite(inductance) and inductance > 0:
            rp = float(parallel_resistance_ohm(inductance, self._capacitance_f[ch], self._series_resistance_ohm[ch]))
            code = recommended_idrive_code(rp)
        else:
            code = DRIVE_INIT_IDRIVE.max_value
        reg = CHANNEL_REGISTERS[ch].drive_current
        self._regs[reg] = DRIVE_INIT_IDRIVE.put(self._regs[reg], code)

    # ------------------------------------------------------------------ internals: conversions

    def _update(self, now: float) -> None:
        """Complete every conversion that ended by ``now`` (the latest one per channel)."""
        start_s = self._start_s
        for slot in self._slots:
            elapsed = now - start_s - slot.first_end_s
            if elapsed < 0:
                continue
            index = math.floor(elapsed / slot.period_s)
            if index > self._last_index[slot.channel]:
                self._last_index[slot.channel] = index
                end_s = start_s + slot.first_end_s + index * slot.period_s
                self._complete(slot, end_s - 0.5 * slot.conversion_s)
        self._next_result_s = self._earliest_next_result_s()

    def _earliest_next_result_s(self) -> float:
        """A time before which no slot can complete a result it has not completed yet, s.

        The next result of a slot ends at start + first_end + (last index + 1) period; the bound
        sits :data:`_RESULT_MARGIN_S` earlier so that float rounding in :meth:`_update` can never
        make a result due before it. Accesses before the bound skip :meth:`_update`.
        """
        return min((self._start_s + slot.first_end_s + (self._last_index[slot.channel] + 1) * slot.period_s
                    - _RESULT_MARGIN_S for slot in self._slots), default=math.inf)

    def _complete(self, slot: _Slot, t_mid_s: float) -> None:
        data, status_errors = self._convert(slot, t_mid_s)
        msb_errors = self._gate_errors(status_errors) if status_errors else 0
        self._regs[slot.data_msb] = msb_errors | (data >> 16)  # DATA[27:16]: data <= 0xFFFFFFF
        self._regs[slot.data_lsb] = data & _DATA_LSB_MASK
        self._unread_bits |= _UNREAD[slot.channel]
        if status_errors:
            self._status_errors |= status_errors
            self._err_chan = slot.channel
        if slot.last_in_sequence:
            self._drdy = True

    def _convert(self, slot: _Slot, t_mid_s: float) -> _Conversion:
        inductance = self.inductance_h(slot.channel, t_mid_s)
        if not (math.isfinite(inductance) and inductance > 0):
            return DATA_MAX, _ERR_OR | _ERR_ALE
        noisy = max(inductance + self._noise_rms_h * float(self._rng.standard_normal()), inductance * 1e-3)
        f_sensor = 1.0 / (_TWO_PI * math.sqrt(noisy * slot.capacitance_f))  # inductance_to_frequency_hz
        return self._quantise(slot, f_sensor, self._amplitude_errors(slot, noisy))

    @staticmethod
    def _quantise(slot: _Slot, f_sensor: float, extra: int) -> _Conversion:
        """DATA = round(2^28 (f / (FIN f_REF) - OFFSET / 2^16)) with range errors (frequency_to_code)."""
        f_ref = slot.f_ref_hz
        if f_sensor / slot.fin >= f_ref / 4.0 or f_sensor > SENSOR_FREQUENCY_MAX_HZ:
            return DATA_MAX, _ERR_OR | extra
        if f_sensor < SENSOR_FREQUENCY_MIN_HZ:
            return 0, _ERR_UR | extra
        code = round((f_sensor / slot.fin_f_ref_hz - slot.offset_ratio) * _DATA_SCALE)
        if code < 0:
            return 0, _ERR_UR | extra
        if code > DATA_MAX:
            return DATA_MAX, _ERR_OR | extra
        return code, extra

    @staticmethod
    def _amplitude_errors(slot: _Slot, inductance: float) -> int:
        """Amplitude error bit of a conversion: fixed IDRIVE as written, auto drive as corrected."""
        rp = inductance / slot.rs_c  # parallel_resistance_ohm: R_p = L / (R_s C)
        code = slot.fixed_idrive if slot.fixed_idrive is not None else recommended_idrive_code(rp)
        amplitude_v = rp * IDRIVE_CURRENT_A[code]
        if amplitude_v > AMPLITUDE_MAX_V:
            return _ERR_AHE
        if amplitude_v < AMPLITUDE_MIN_V:
            return _ERR_ALE
        return 0

    def _gate_errors(self, errors: int) -> int:
        """DATA_MSB error bits of a conversion's STATUS errors, as enabled by *_ERR2OUT."""
        enabled = self._regs[Register.ERROR_CONFIG]
        flags = 0
        for status_bit, enable_bit, data_bit in _ERR2OUT_GATES:
            if errors & status_bit and enabled & enable_bit:
                flags |= data_bit
        return flags

    # ------------------------------------------------------------------ internals: reads

    def _status_word(self) -> int:
        word = self._status_errors | (self._err_chan << STATUS_ERR_CHAN.shift) | self._unread_bits
        if self._drdy:
            word |= _DRDY
        return word

    def _read_status(self) -> int:
        word = self._status_word()
        self._status_errors = 0
        self._err_chan = 0
        self._drdy = False
        return word

    def _read_data_msb(self, ch: int) -> int:
        self._latched_lsb[ch] = self._regs[_DATA_LSB_REGISTER[ch]]
        self._unread_bits &= ~_UNREAD[ch]
        return self._regs[_DATA_MSB_REGISTER[ch]]


_DRIVE_CURRENT_REGISTERS = frozenset(int(regs.drive_current) for regs in CHANNEL_REGISTERS)

_ERR2OUT_GATES: tuple[tuple[int, int, int], ...] = tuple(
    (int(status_bit), int(enable_bit), int(data_bit))
    for status_bit, enable_bit, data_bit in (
        (Status.ERR_UR, ErrorConfig.UR_ERR2OUT, DataErrorFlag.UNDER_RANGE),
        (Status.ERR_OR, ErrorConfig.OR_ERR2OUT, DataErrorFlag.OVER_RANGE),
        (Status.ERR_WD, ErrorConfig.WD_ERR2OUT, DataErrorFlag.WATCHDOG),
        (Status.ERR_AHE, ErrorConfig.AH_ERR2OUT, DataErrorFlag.AMPLITUDE),
        (Status.ERR_ALE, ErrorConfig.AL_ERR2OUT, DataErrorFlag.AMPLITUDE),
    )
)
