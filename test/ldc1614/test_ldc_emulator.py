"""Register-level behaviour of the LDC1614 emulator (timing, STATUS, latching, errors, faults)."""

import errno
import math

import numpy as np
import pytest
from ldc_testkit import (
    FOUR_CHANNELS,
    build_rig,
    four_channel_config,
    single_channel_config,
    with_channel_settings,
)

from softinduct_ros.ldc1614.emulator import Ldc1614Emulator, SimulatedClock
from softinduct_ros.ldc1614.errors import BusError
from softinduct_ros.ldc1614.registers import (
    CHANNEL_REGISTERS,
    CLOCK_FIN_DIVIDER,
    CLOCK_FREF_DIVIDER,
    DATA_MAX,
    DRIVE_INIT_IDRIVE,
    RESET_VALUES,
    STATUS_ERR_CHAN,
    DataErrorFlag,
    ErrorConfig,
    Register,
    Status,
    unread_conversion_flag,
)
from softinduct_ros.ldc1614.timing import IDRIVE_CURRENT_A, first_conversion_delay_s

CH0 = CHANNEL_REGISTERS[0]


def read_data(chip: Ldc1614Emulator, channel: int) -> int:
    regs = CHANNEL_REGISTERS[channel]
    msb = chip.read_register(regs.data_msb)
    return ((msb & 0x0FFF) << 16) | chip.read_register(regs.data_lsb)


def test_power_on_values_are_the_reset_values() -> None:
    chip = Ldc1614Emulator(clock=SimulatedClock())
    assert all(chip.peek(reg) == value for reg, value in RESET_VALUES.items())
    assert chip.asleep


def test_no_conversions_while_asleep() -> None:
    clock = SimulatedClock()
    chip = Ldc1614Emulator(clock=clock, inductance_h=[6.88e-6] * 4)
    clock.advance(1.0)
    assert chip.read_register(Register.STATUS) == 0
    assert chip.read_register(CH0.data_msb) == 0


def test_single_channel_first_result_after_switch_settle_and_conversion() -> None:
    rig = build_rig(single_channel_config())
    ch = rig.driver.config.channels[0]
    first = first_conversion_delay_s(ch.rcount, ch.settlecount, rig.driver.config.f_ref_hz(0))
    rig.clock.advance(first * 0.999)
    assert not rig.chip.peek(Register.STATUS) & Status.UNREADCONV0
    rig.clock.advance(first * 0.002)
    assert rig.chip.peek(Register.STATUS) & Status.UNREADCONV0


def test_single_channel_results_follow_every_conversion_time() -> None:
    rig = build_rig(single_channel_config())
    rig.wait_first_scan()
    rig.chip.read_register(CH0.data_msb)  # clears UNREADCONV0
    period = rig.driver.config.scan_period_s
    rig.clock.advance(0.4 * period)
    assert not rig.chip.peek(Register.STATUS) & Status.UNREADCONV0
    rig.clock.advance(0.2 * period)
    assert rig.chip.peek(Register.STATUS) & Status.UNREADCONV0


def test_autoscan_sets_drdy_only_after_the_last_channel() -> None:
    rig = build_rig(four_channel_config())
    config = rig.driver.config
    ch0 = config.channels[0]
    rig.clock.advance(first_conversion_delay_s(ch0.rcount, ch0.settlecount, config.f_ref_hz(0)) * 1.001)
    status = rig.chip.read_register(Register.STATUS)
    assert status & Status.UNREADCONV0 and not status & Status.UNREADCONV1 and not status & Status.DRDY
    rig.clock.advance(config.scan_period_s)
    status = rig.chip.read_register(Register.STATUS)
    assert status & Status.DRDY
    assert all(status & unread_conversion_flag(ch) for ch in range(4))


def test_status_read_clears_drdy_but_not_unreadconv() -> None:
    rig = build_rig(single_channel_config())
    rig.wait_first_scan()
    assert rig.chip.read_register(Register.STATUS) & Status.DRDY
    second = rig.chip.read_register(Register.STATUS)
    assert not second & Status.DRDY and second & Status.UNREADCONV0


def test_data_msb_read_clears_unreadconv() -> None:
    rig = build_rig(single_channel_config())
    rig.wait_first_scan()
    rig.chip.read_register(CH0.data_msb)
    assert not rig.chip.peek(Register.STATUS) & Status.UNREADCONV0


def test_msb_read_latches_the_lsb_of_the_same_conversion() -> None:
    rig = build_rig(single_channel_config(), noise_rms_h=0.0)
    rig.wait_first_scan()
    rig.chip.read_register(CH0.data_msb)
    latched = rig.chip.peek(CH0.data_lsb)
    rig.chip.set_inductance(0, 7.2e-6)
    rig.clock.advance(rig.driver.config.scan_period_s)
    assert rig.chip.peek(CH0.data_lsb) != latched  # a newer conversion is in the register
    assert rig.chip.read_register(CH0.data_lsb) == latched  # ... but the read returns the latched one


def test_lsb_without_msb_read_is_stale() -> None:
    rig = build_rig(single_channel_config(), noise_rms_h=0.0)
    rig.wait_first_scan()
    assert rig.chip.peek(CH0.data_lsb) != 0
    assert rig.chip.read_register(CH0.data_lsb) == 0  # nothing latched since power-on


def test_code_is_the_28_bit_quantised_frequency_ratio() -> None:
    rig = build_rig(single_channel_config(), noise_rms_h=0.0)
    rig.wait_first_scan()
    l, c, _ = FOUR_CHANNELS[0]
    f = 1.0 / (2.0 * math.pi * math.sqrt(l * (c + 4e-12)))
    assert read_data(rig.chip, 0) == round(f / (43.4e6 / 2) * 2**28)


def test_open_coil_gives_over_range_and_amplitude_error() -> None:
    rig = build_rig(four_channel_config())
    rig.chip.set_inductance(2, math.nan)
    rig.wait_first_scan()
    msb = rig.chip.read_register(CHANNEL_REGISTERS[2].data_msb)
    assert msb & 0xF000 == DataErrorFlag.OVER_RANGE | DataErrorFlag.AMPLITUDE
    assert ((msb & 0x0FFF) << 16) | rig.chip.read_register(CHANNEL_REGISTERS[2].data_lsb) == DATA_MAX
    status = rig.chip.read_register(Register.STATUS)
    assert status & Status.ERR_OR and status & Status.ERR_ALE and STATUS_ERR_CHAN.get(status) == 2


@pytest.mark.parametrize(
    ("error_config", "expected_bits"),
    [(ErrorConfig(0), 0), (ErrorConfig.OR_ERR2OUT, DataErrorFlag.OVER_RANGE),
     (ErrorConfig.AL_ERR2OUT, DataErrorFlag.AMPLITUDE), (ErrorConfig.AH_ERR2OUT, 0)],
)
def test_err2out_gates_the_data_msb_error_bits(error_config: ErrorConfig, expected_bits: int) -> None:
    rig = build_rig(four_channel_config(error_config=error_config))
    rig.chip.set_inductance(1, 0.0)
    rig.wait_first_scan()
    assert rig.chip.read_register(CHANNEL_REGISTERS[1].data_msb) & 0xF000 == expected_bits
    assert rig.chip.read_register(Register.STATUS) & Status.ERR_OR  # STATUS reports regardless


def test_offset_above_the_frequency_ratio_is_under_range() -> None:
    rig = build_rig(with_channel_settings(single_channel_config(), offset=0xF000))
    rig.wait_first_scan()
    assert rig.chip.read_register(CH0.data_msb) & DataErrorFlag.UNDER_RANGE
    assert read_data(rig.chip, 0) == 0


def test_f_in_above_quarter_fref_is_over_range() -> None:
    rig = build_rig(single_channel_config(), configure=False)
    rig.chip.write_register(CH0.rcount, 1000)
    rig.chip.write_register(CH0.clock_dividers, CLOCK_FREF_DIVIDER.put(CLOCK_FIN_DIVIDER.put(0, 1), 8))  # 5.4 MHz
    rig.chip.write_register(Register.ERROR_CONFIG, ErrorConfig.OR_ERR2OUT)
    rig.chip.write_register(Register.CONFIG, 0x0001)  # awake, channel 0, internal clock
    rig.clock.advance(0.01)
    assert rig.chip.read_register(CH0.data_msb) & DataErrorFlag.OVER_RANGE  # 3 MHz > 5.4 MHz / 4


def test_fixed_idrive_too_strong_is_an_amplitude_error() -> None:
    rig = build_rig(with_channel_settings(single_channel_config(), idrive=31))
    rig.wait_first_scan()
    assert rig.chip.read_register(CH0.data_msb) & DataErrorFlag.AMPLITUDE
    assert rig.chip.read_register(Register.STATUS) & Status.ERR_AHE


def test_auto_calibration_reports_the_lowest_idrive_reaching_1_2_v() -> None:
    rig = build_rig(four_channel_config())
    for ch, (l, c, r) in enumerate(FOUR_CHANNELS):
        rp = l / (r * (c + 4e-12))
        code = DRIVE_INIT_IDRIVE.get(rig.chip.peek(CHANNEL_REGISTERS[ch].drive_current))
        assert rp * IDRIVE_CURRENT_A[code] >= 1.2 > (rp * IDRIVE_CURRENT_A[code - 1] if code else 0.0)


def test_inductance_noise_has_the_requested_rms() -> None:
    rig = build_rig(single_channel_config())
    rig.wait_first_scan()
    samples = []
    for _ in range(1500):
        rig.clock.advance(rig.driver.config.scan_period_s)
        samples.append(rig.driver.read_scan().inductance_h[0])
    assert np.std(samples) == pytest.approx(0.24e-9, rel=0.1)
    assert np.mean(samples) == pytest.approx(6.88e-6, abs=0.05e-9)


def test_callable_source_is_sampled_mid_conversion() -> None:
    rig = build_rig(single_channel_config(), noise_rms_h=0.0)
    rig.chip.set_inductance_source(lambda ch, t: 6.0e-6 + 1e-7 * (t - 100.0))
    rig.wait_first_scan()
    scan_time = rig.clock()
    period = rig.driver.config.scan_period_s
    # The last conversion ended at the latest result time before now and is sampled t_C / 2 earlier.
    elapsed = scan_time - 100.0 - first_conversion_delay_s(
        rig.driver.config.channels[0].rcount, rig.driver.config.channels[0].settlecount, rig.driver.config.f_ref_hz(0))
    t_end = scan_time - (elapsed - math.floor(elapsed / period) * period)
    expected = 6.0e-6 + 1e-7 * (t_end - 0.5 * period - 100.0)
    assert rig.driver.read_scan().inductance_h[0] == pytest.approx(expected, abs=1e-13)


def test_same_seed_gives_the_same_codes() -> None:
    codes = []
    for _ in range(2):
        rig = build_rig(four_channel_config(), rng=7)
        rig.wait_first_scan()
        codes.append(rig.driver.read_scan().codes.tolist())
    assert codes[0] == codes[1]


def test_reset_dev_restores_reset_values_and_sleeps() -> None:
    rig = build_rig(four_channel_config())
    rig.chip.write_register(Register.RESET_DEV, 0x8000)
    assert rig.chip.asleep
    assert rig.chip.peek(Register.MUX_CONFIG) == RESET_VALUES[Register.MUX_CONFIG]
    assert rig.chip.peek(CH0.rcount) == RESET_VALUES[CH0.rcount]


def test_read_only_registers_ignore_writes() -> None:
    chip = Ldc1614Emulator(clock=SimulatedClock())
    chip.write_register(Register.DEVICE_ID, 0x1234)
    assert chip.read_register(Register.DEVICE_ID) == 0x3055


def test_injected_reset_mid_run_stops_conversions() -> None:
    rig = build_rig(four_channel_config())
    rig.wait_first_scan()
    rig.chip.inject_reset()
    rig.clock.advance(0.1)
    assert rig.chip.asleep and rig.chip.read_register(Register.STATUS) == 0
    assert rig.chip.read_register(CH0.data_msb) == 0


@pytest.mark.parametrize(("inject", "code"), [("inject_nack", errno.EREMOTEIO), ("inject_eio", errno.EIO)])
def test_counted_faults_fail_exactly_n_transfers(inject: str, code: int) -> None:
    chip = Ldc1614Emulator(clock=SimulatedClock())
    getattr(chip, inject)(2)
    for _ in range(2):
        with pytest.raises(BusError, match=r"at 0x2a") as info:
            chip.read_register(Register.DEVICE_ID)
        assert info.value.errno == code
    assert chip.read_register(Register.DEVICE_ID) == 0x3055


def test_stuck_bus_times_out_for_its_duration() -> None:
    clock = SimulatedClock()
    chip = Ldc1614Emulator(clock=clock)
    chip.inject_stuck_bus(0.5)
    with pytest.raises(BusError, match="timed out") as info:
        chip.write_register(Register.CONFIG, 0x2801)
    assert info.value.errno == errno.ETIMEDOUT
    clock.advance(0.5)
    assert chip.read_register(Register.MANUFACTURER_ID) == 0x5449
