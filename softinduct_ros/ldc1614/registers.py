"""LDC1614 register map (TI SNOSCY9A, section 7.6): addresses, bit fields, reset values.

Every register is 16 bits wide and transferred MSB first. Bit positions live here only; the rest
of the package uses the names below instead of shifting by hand.
"""

from __future__ import annotations

from enum import IntEnum, IntFlag
from typing import NamedTuple

__all__ = [
    "CHANNEL_REGISTERS",
    "CLOCK_FIN_DIVIDER",
    "CLOCK_FREF_DIVIDER",
    "CONFIG_ACTIVE_CHAN",
    "CONFIG_RESERVED",
    "CONFIG_RESERVED_VALUE",
    "DATA_BITS",
    "DATA_MAX",
    "DATA_MSB_ERRORS",
    "DATA_MSB_VALUE",
    "DEVICE_ID_VALUE",
    "DRIVE_IDRIVE",
    "DRIVE_INIT_IDRIVE",
    "I2C_ADDRESSES",
    "MANUFACTURER_ID_VALUE",
    "MUX_DEGLITCH",
    "MUX_RESERVED",
    "MUX_RESERVED_VALUE",
    "MUX_RR_SEQUENCE",
    "N_CHANNELS",
    "READ_ONLY_REGISTERS",
    "RESET_VALUES",
    "STATUS_ERR_CHAN",
    "BitField",
    "ChannelError",
    "ChannelRegisters",
    "ConfigFlag",
    "DataErrorFlag",
    "Deglitch",
    "ErrorConfig",
    "MuxFlag",
    "RRSequence",
    "Register",
    "ResetFlag",
    "Status",
    "data_error_to_channel_error",
    "unread_conversion_flag",
]

I2C_ADDRESSES: tuple[int, int] = (0x2A, 0x2B)
"""7-bit I2C address with the ADDR pin low / high."""
MANUFACTURER_ID_VALUE = 0x5449  # "TI"
DEVICE_ID_VALUE = 0x3055  # LDC1612 and LDC1614
N_CHANNELS = 4
DATA_BITS = 28
DATA_MAX = (1 << DATA_BITS) - 1
"""0xFFFFFFF: over-range (also what an open coil gives); 0 is under-range."""


class Register(IntEnum):
    """Register addresses."""

    DATA_MSB_CH0 = 0x00
    DATA_LSB_CH0 = 0x01
    DATA_MSB_CH1 = 0x02
    DATA_LSB_CH1 = 0x03
    DATA_MSB_CH2 = 0x04
    DATA_LSB_CH2 = 0x05
    DATA_MSB_CH3 = 0x06
    DATA_LSB_CH3 = 0x07
    RCOUNT_CH0 = 0x08
    RCOUNT_CH1 = 0x09
    RCOUNT_CH2 = 0x0A
    RCOUNT_CH3 = 0x0B
    OFFSET_CH0 = 0x0C
    OFFSET_CH1 = 0x0D
    OFFSET_CH2 = 0x0E
    OFFSET_CH3 = 0x0F
    SETTLECOUNT_CH0 = 0x10
    SETTLECOUNT_CH1 = 0x11
    SETTLECOUNT_CH2 = 0x12
    SETTLECOUNT_CH3 = 0x13
    CLOCK_DIVIDERS_CH0 = 0x14
    CLOCK_DIVIDERS_CH1 = 0x15
    CLOCK_DIVIDERS_CH2 = 0x16
    CLOCK_DIVIDERS_CH3 = 0x17
    STATUS = 0x18
    ERROR_CONFIG = 0x19
    CONFIG = 0x1A
    MUX_CONFIG = 0x1B
    RESET_DEV = 0x1C
    DRIVE_CURRENT_CH0 = 0x1E
    DRIVE_CURRENT_CH1 = 0x1F
    DRIVE_CURRENT_CH2 = 0x20
    DRIVE_CURRENT_CH3 = 0x21
    MANUFACTURER_ID = 0x7E
    DEVICE_ID = 0x7F


class BitField(NamedTuple):
    """A contiguous field of a 16-bit register.

    Attributes:
        shift: Position of the field's least significant bit.
        width: Number of bits.
    """

    shift: int
    width: int

    @property
    def mask(self) -> int:
        """The field's bits in register position."""
        return ((1 << self.width) - 1) << self.shift

    @property
    def max_value(self) -> int:
        """Largest value the field can hold."""
        return (1 << self.width) - 1

    def get(self, word: int) -> int:
        """Extract the field from a register word."""
        return (word & self.mask) >> self.shift

    def put(self, word: int, value: int) -> int:
        """Return ``word`` with the field replaced by ``value`` (which must fit)."""
        if not 0 <= value <= self.max_value:
            raise ValueError(f"value {value} does not fit a {self.width}-bit field")
        return (word & ~self.mask & 0xFFFF) | (value << self.shift)


class ChannelRegisters(NamedTuple):
    """The per-channel register addresses of one channel."""

    data_msb: Register
    data_lsb: Register
    rcount: Register
    offset: Register
    settlecount: Register
    clock_dividers: Register
    drive_current: Register


CHANNEL_REGISTERS: tuple[ChannelRegisters, ...] = tuple(
    ChannelRegisters(
        data_msb=Register(0x00 + 2 * ch),
        data_lsb=Register(0x01 + 2 * ch),
        rcount=Register(0x08 + ch),
        offset=Register(0x0C + ch),
        settlecount=Register(0x10 + ch),
        clock_dividers=Register(0x14 + ch),
        drive_current=Register(0x1E + ch),
    )
    for ch in range(N_CHANNELS)
)


class DataErrorFlag(IntFlag):
    """Error bits 15..12 of DATA_MSB_CHx (only set if the matching *_ERR2OUT bit is set)."""

    UNDER_RANGE = 1 << 15
    OVER_RANGE = 1 << 14
    WATCHDOG = 1 << 13
    AMPLITUDE = 1 << 12


class ChannelError(IntFlag):
    """Per-channel error bits as published in ``InductanceArray.error_flags``."""

    NONE = 0
    UNDER_RANGE = 1 << 0
    OVER_RANGE = 1 << 1
    WATCHDOG = 1 << 2
    AMPLITUDE = 1 << 3


_DATA_TO_CHANNEL_ERROR: tuple[tuple[int, int], ...] = tuple(
    (int(data_flag), int(channel_flag))
    for data_flag, channel_flag in (
        (DataErrorFlag.UNDER_RANGE, ChannelError.UNDER_RANGE),
        (DataErrorFlag.OVER_RANGE, ChannelError.OVER_RANGE),
        (DataErrorFlag.WATCHDOG, ChannelError.WATCHDOG),
        (DataErrorFlag.AMPLITUDE, ChannelError.AMPLITUDE),
    )
)


def data_error_to_channel_error(data_msb: int) -> int:
    """Map the error bits of a DATA_MSB word (bit 15 UR ... bit 12 AE) to :class:`ChannelError` bits.

    Returns a plain ``int`` (wrap in ``ChannelError`` for names); it runs once per channel per scan.
    """
    result = 0
    for data_flag, channel_flag in _DATA_TO_CHANNEL_ERROR:
        if data_msb & data_flag:
            result |= channel_flag
    return result


class Status(IntFlag):
    """STATUS (0x18) flags. Note the reversed order of UNREADCONV0..3 (bits 3..0)."""

    ERR_UR = 1 << 13
    ERR_OR = 1 << 12
    ERR_WD = 1 << 11
    ERR_AHE = 1 << 10
    ERR_ALE = 1 << 9
    ERR_ZC = 1 << 8
    DRDY = 1 << 6
    UNREADCONV0 = 1 << 3
    UNREADCONV1 = 1 << 2
    UNREADCONV2 = 1 << 1
    UNREADCONV3 = 1 << 0


def unread_conversion_flag(channel: int) -> Status:
    """The UNREADCONVx flag of ``channel`` (0..3)."""
    return Status(1 << (3 - channel))


class ErrorConfig(IntFlag):
    """ERROR_CONFIG (0x19): errors reported in DATA_MSB (*_ERR2OUT) and on INTB (*_ERR2INT)."""

    UR_ERR2OUT = 1 << 15
    OR_ERR2OUT = 1 << 14
    WD_ERR2OUT = 1 << 13
    AH_ERR2OUT = 1 << 12
    AL_ERR2OUT = 1 << 11
    UR_ERR2INT = 1 << 7
    OR_ERR2INT = 1 << 6
    WD_ERR2INT = 1 << 5
    AH_ERR2INT = 1 << 4
    AL_ERR2INT = 1 << 3
    ZC_ERR2INT = 1 << 2
    DRDY_2INT = 1 << 0


class ConfigFlag(IntFlag):
    """Single-bit fields of CONFIG (0x1A)."""

    SLEEP_MODE_EN = 1 << 13
    RP_OVERRIDE_EN = 1 << 12
    SENSOR_ACTIVATE_SEL = 1 << 11
    AUTO_AMP_DIS = 1 << 10
    REF_CLK_SRC = 1 << 9
    INTB_DIS = 1 << 7
    HIGH_CURRENT_DRV = 1 << 6


class MuxFlag(IntFlag):
    """Single-bit fields of MUX_CONFIG (0x1B)."""

    AUTOSCAN_EN = 1 << 15


class ResetFlag(IntFlag):
    """RESET_DEV (0x1C)."""

    RESET_DEV = 1 << 15


class Deglitch(IntEnum):
    """MUX_CONFIG.DEGLITCH input filter bandwidth codes."""

    MHZ_1_0 = 0b001
    MHZ_3_3 = 0b100
    MHZ_10 = 0b101
    MHZ_33 = 0b111

    @property
    def bandwidth_hz(self) -> float:
        """Filter bandwidth in Hz."""
        return _DEGLITCH_BANDWIDTH_HZ[self]


_DEGLITCH_BANDWIDTH_HZ = {
    Deglitch.MHZ_1_0: 1.0e6,
    Deglitch.MHZ_3_3: 3.3e6,
    Deglitch.MHZ_10: 10.0e6,
    Deglitch.MHZ_33: 33.0e6,
}


class RRSequence(IntEnum):
    """MUX_CONFIG.RR_SEQUENCE: channels converted in autoscan (0b11 also gives ch0, ch1)."""

    CH0_CH1 = 0b00
    CH0_CH1_CH2 = 0b01
    CH0_CH1_CH2_CH3 = 0b10

    @property
    def n_channels(self) -> int:
        """Number of channels in the sequence."""
        return {RRSequence.CH0_CH1: 2, RRSequence.CH0_CH1_CH2: 3}.get(self, 4)

    @classmethod
    def decode(cls, field_value: int) -> RRSequence:
        """Sequence selected by a RR_SEQUENCE field value (0b11 behaves as 0b00)."""
        return cls(field_value) if field_value in cls._value2member_map_ else cls.CH0_CH1

    @classmethod
    def for_channel_count(cls, n_channels: int) -> RRSequence:
        """The sequence converting channels 0..n_channels-1 (n_channels in 2..4)."""
        return {2: cls.CH0_CH1, 3: cls.CH0_CH1_CH2, 4: cls.CH0_CH1_CH2_CH3}[n_channels]


DATA_MSB_VALUE = BitField(0, 12)  # DATA[27:16]
DATA_MSB_ERRORS = BitField(12, 4)
CLOCK_FIN_DIVIDER = BitField(12, 4)
CLOCK_FREF_DIVIDER = BitField(0, 10)
STATUS_ERR_CHAN = BitField(14, 2)
CONFIG_ACTIVE_CHAN = BitField(14, 2)
CONFIG_RESERVED = BitField(0, 6)
CONFIG_RESERVED_VALUE = 0b000001
MUX_RR_SEQUENCE = BitField(13, 2)
MUX_RESERVED = BitField(3, 10)
MUX_RESERVED_VALUE = 0b0001000001
MUX_DEGLITCH = BitField(0, 3)
DRIVE_IDRIVE = BitField(11, 5)
DRIVE_INIT_IDRIVE = BitField(6, 5)  # read-only

RESET_VALUES: dict[Register, int] = {
    **{reg: 0x0000 for reg in Register},
    **{CHANNEL_REGISTERS[ch].rcount: 0x0080 for ch in range(N_CHANNELS)},
    Register.CONFIG: 0x2801,
    Register.MUX_CONFIG: 0x020F,
    Register.MANUFACTURER_ID: MANUFACTURER_ID_VALUE,
    Register.DEVICE_ID: DEVICE_ID_VALUE,
}
"""Power-on value of every register."""

READ_ONLY_REGISTERS: frozenset[Register] = frozenset(
    {
        *(CHANNEL_REGISTERS[ch].data_msb for ch in range(N_CHANNELS)),
        *(CHANNEL_REGISTERS[ch].data_lsb for ch in range(N_CHANNELS)),
        Register.STATUS,
        Register.MANUFACTURER_ID,
        Register.DEVICE_ID,
    }
)
