"""Register map: addresses, bit fields and reset values against the datasheet (SNOSCY9A 7.6)."""

import pytest

from softinduct_ros.ldc1614.registers import (
    CHANNEL_REGISTERS,
    DRIVE_IDRIVE,
    DRIVE_INIT_IDRIVE,
    RESET_VALUES,
    BitField,
    ChannelError,
    DataErrorFlag,
    Register,
    RRSequence,
    Status,
    data_error_to_channel_error,
    unread_conversion_flag,
)


@pytest.mark.parametrize(
    ("register", "value"),
    [(Register.CONFIG, 0x2801), (Register.MUX_CONFIG, 0x020F), (Register.RCOUNT_CH2, 0x0080),
     (Register.MANUFACTURER_ID, 0x5449), (Register.DEVICE_ID, 0x3055), (Register.STATUS, 0x0000)],
)
def test_reset_value_matches_datasheet(register: Register, value: int) -> None:
    assert RESET_VALUES[register] == value


def test_every_register_has_a_reset_value() -> None:
    assert set(RESET_VALUES) == set(Register)


@pytest.mark.parametrize("channel", range(4))
def test_channel_register_addresses(channel: int) -> None:
    regs = CHANNEL_REGISTERS[channel]
    assert (regs.data_msb, regs.data_lsb) == (2 * channel, 2 * channel + 1)
    assert (regs.rcount, regs.offset, regs.settlecount) == (0x08 + channel, 0x0C + channel, 0x10 + channel)
    assert (regs.clock_dividers, regs.drive_current) == (0x14 + channel, 0x1E + channel)


@pytest.mark.parametrize(("channel", "bit"), [(0, 3), (1, 2), (2, 1), (3, 0)])
def test_unread_conversion_bits_are_in_reversed_order(channel: int, bit: int) -> None:
    assert unread_conversion_flag(channel) == 1 << bit


def test_bitfield_put_and_get_round_trip() -> None:
    word = DRIVE_INIT_IDRIVE.put(DRIVE_IDRIVE.put(0, 0b10101), 0b00111)
    assert word == (0b10101 << 11) | (0b00111 << 6)
    assert (DRIVE_IDRIVE.get(word), DRIVE_INIT_IDRIVE.get(word)) == (0b10101, 0b00111)


def test_bitfield_rejects_value_that_does_not_fit() -> None:
    with pytest.raises(ValueError, match="does not fit a 5-bit field"):
        BitField(11, 5).put(0, 32)


def test_data_error_bits_map_to_message_bits() -> None:
    msb = DataErrorFlag.UNDER_RANGE | DataErrorFlag.AMPLITUDE | 0x0ABC
    assert data_error_to_channel_error(msb) == ChannelError.UNDER_RANGE | ChannelError.AMPLITUDE


@pytest.mark.parametrize(("field", "n_channels"), [(0b00, 2), (0b01, 3), (0b10, 4), (0b11, 2)])
def test_rr_sequence_channel_count(field: int, n_channels: int) -> None:
    assert RRSequence.decode(field).n_channels == n_channels


def test_status_error_bit_positions() -> None:
    assert (Status.ERR_UR, Status.ERR_OR, Status.ERR_WD) == (1 << 13, 1 << 12, 1 << 11)
    assert (Status.ERR_AHE, Status.ERR_ALE, Status.ERR_ZC, Status.DRDY) == (1 << 10, 1 << 9, 1 << 8, 1 << 6)
