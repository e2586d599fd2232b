"""Driver over the emulated bus: round trips, configuration order, identity, reset recovery, faults."""

import errno

import numpy as np
import pytest
from ldc_testkit import (
    FOUR_CHANNELS,
    build_rig,
    four_channel_config,
    single_channel_config,
    with_channel_settings,
)

from softinduct_ros.ldc1614.bus import EmulatedBus
from softinduct_ros.ldc1614.conversion import inductance_per_code_h
from softinduct_ros.ldc1614.driver import (
    ChipState,
    Ldc1614,
    configuration_writes,
    mux_config_word,
)
from softinduct_ros.ldc1614.errors import BusError, LDCIdentityError
from softinduct_ros.ldc1614.registers import (
    ChannelError,
    ConfigFlag,
    Deglitch,
    ErrorConfig,
    Register,
)
from softinduct_ros.ldc1614.timing import ChannelConfig, Ldc1614Config

TRUE_L_H = np.array([l for l, _, _ in FOUR_CHANNELS])
CAPACITANCE_F = np.array([c + 4e-12 for _, c, _ in FOUR_CHANNELS])


def quantisation_bound_h(config: Ldc1614Config) -> np.ndarray:
    """Half a code step in inductance, per channel."""
    fin = np.array([c.fin_divider for c in config.channels])
    return 0.5 * inductance_per_code_h(TRUE_L_H, CAPACITANCE_F, fin, config.f_ref_all_hz)


def test_round_trip_noise_free_within_half_a_code() -> None:
    rig = build_rig(four_channel_config(), noise_rms_h=0.0)
    rig.wait_first_scan()
    scan = rig.driver.read_scan()
    assert np.all(np.abs(scan.inductance_h - TRUE_L_H) <= quantisation_bound_h(rig.driver.config) * (1 + 1e-6))
    assert scan.fresh.all() and scan.valid.all()


def test_round_trip_with_seed_noise_within_quantisation_plus_5_sigma() -> None:
    rig = build_rig(four_channel_config())
    rig.wait_first_scan()
    scan = rig.driver.read_scan()
    bound = quantisation_bound_h(rig.driver.config) + 5 * 0.24e-9
    assert np.all(np.abs(scan.inductance_h - TRUE_L_H) <= bound)


def test_codes_and_frequencies_follow_the_datasheet_formula() -> None:
    rig = build_rig(four_channel_config(), noise_rms_h=0.0)
    rig.wait_first_scan()
    scan = rig.driver.read_scan()
    f_true = 1.0 / (2 * np.pi * np.sqrt(TRUE_L_H * CAPACITANCE_F))
    fin = np.array([c.fin_divider for c in rig.driver.config.channels])
    f_ref = 43.4e6
    np.testing.assert_array_equal(scan.codes, np.round(f_true / (fin * f_ref) * 2**28))
    np.testing.assert_allclose(scan.frequency_hz, fin * f_ref * scan.codes.astype(float) / 2**28, rtol=1e-15)


def test_scan_uses_status_plus_msb_and_lsb_per_channel() -> None:
    rig = build_rig(four_channel_config())
    rig.wait_first_scan()
    before = rig.bus.transfer_count
    rig.driver.read_scan()
    assert rig.bus.transfer_count - before == 2 * 4 + 1 == rig.driver.transfers_per_scan


def test_repeated_scan_without_new_conversion_is_not_fresh() -> None:
    rig = build_rig(four_channel_config())
    rig.wait_first_scan()
    rig.driver.read_scan()
    assert not rig.driver.read_scan().fresh.any()


def test_scan_arrays_are_read_only() -> None:
    rig = build_rig(single_channel_config())
    rig.wait_first_scan()
    with pytest.raises(ValueError, match="read-only"):
        rig.driver.read_scan().inductance_h[0] = 1.0


def test_open_coil_gives_nan_and_flags() -> None:
    rig = build_rig(four_channel_config())
    rig.chip.set_inductance(3, -1.0)
    rig.wait_first_scan()
    scan = rig.driver.read_scan()
    assert scan.error_flags[3] == ChannelError.OVER_RANGE | ChannelError.AMPLITUDE
    assert np.isnan(scan.inductance_h[3]) and np.isfinite(scan.inductance_h[:3]).all()
    assert scan.error_channel == 3


def test_configuration_is_written_in_datasheet_order() -> None:
    writes = configuration_writes(four_channel_config())
    (first_reg, first), (last_reg, last) = writes[0], writes[-1]
    assert first_reg == last_reg == Register.CONFIG
    assert first & ConfigFlag.SLEEP_MODE_EN and not last & ConfigFlag.SLEEP_MODE_EN
    assert [reg for reg, _ in writes[1:-1]].count(Register.CONFIG) == 0
    assert dict(writes)[Register.ERROR_CONFIG] & ErrorConfig.UR_ERR2OUT


def test_four_channel_mux_word_matches_the_datasheet_example() -> None:
    config = Ldc1614Config(channels=(ChannelConfig(tank_capacitance_f=390e-12),) * 4, deglitch=Deglitch.MHZ_3_3)
    assert mux_config_word(config) == 0xC20C


def test_identity_failure_names_bus_and_address() -> None:
    class OtherChip:
        address = 0x2A

        def read_register(self, register: int) -> int:
            return 0x1234

        def write_register(self, register: int, value: int) -> None:
            """Accept and ignore."""

    driver = Ldc1614(EmulatedBus([OtherChip()], name="/dev/i2c-3"), single_channel_config())
    with pytest.raises(LDCIdentityError, match=r"address 0x2a on /dev/i2c-3 .* MANUFACTURER_ID = 0x1234"):
        driver.configure()


def test_absent_chip_is_a_bus_error_naming_the_address() -> None:
    driver = Ldc1614(EmulatedBus([], name="bus-x"), single_channel_config(address=0x2B))
    with pytest.raises(BusError, match=r"bus-x: no ACK from address 0x2b") as info:
        driver.configure()
    assert info.value.errno == errno.EREMOTEIO


def test_fixed_drive_current_is_written_and_reported() -> None:
    rig = build_rig(with_channel_settings(four_channel_config(), idrive=4))
    assert rig.chip.peek(Register.CONFIG) & ConfigFlag.RP_OVERRIDE_EN
    reports = rig.driver.reported_drive_currents()
    assert [r.idrive for r in reports] == [4] * 4
    assert reports[0].current_a == pytest.approx(28e-6)


def test_auto_drive_current_reports_init_idrive() -> None:
    rig = build_rig(four_channel_config())
    rig.wait_first_scan()
    reports = rig.driver.reported_drive_currents()
    assert all(r.idrive is None for r in reports)
    assert not rig.chip.peek(Register.CONFIG) & ConfigFlag.RP_OVERRIDE_EN
    assert reports[1].init_idrive == rig.chip.peek(Register.DRIVE_CURRENT_CH1) >> 6 & 0x1F


def test_chip_state_after_configure_sleep_and_foreign_write() -> None:
    rig = build_rig(four_channel_config())
    assert rig.driver.chip_state() is ChipState.CONFIGURED
    rig.chip.write_register(Register.MUX_CONFIG, 0x020F | 0x8000)
    assert rig.driver.chip_state() is ChipState.CHANGED
    rig.driver.sleep()
    assert rig.driver.chip_state() is ChipState.ASLEEP


def test_sleep_stops_conversions() -> None:
    rig = build_rig(four_channel_config())
    rig.wait_first_scan()
    rig.driver.read_scan()
    rig.driver.sleep()
    rig.clock.advance(0.1)
    assert not rig.driver.read_scan().fresh.any()


def test_chip_reset_is_detected_and_reinitialised() -> None:
    rig = build_rig(four_channel_config())
    rig.wait_first_scan()
    rig.chip.inject_reset()
    stale = rig.driver.read_scan()
    assert not stale.fresh.any() and (stale.error_flags & ChannelError.UNDER_RANGE).all()
    assert rig.driver.chip_state() is ChipState.RESET
    rig.driver.configure()
    rig.wait_first_scan()
    assert rig.driver.chip_state() is ChipState.CONFIGURED
    assert rig.driver.read_scan().valid.all()


def test_software_reset_is_detected() -> None:
    rig = build_rig(single_channel_config())
    rig.driver.reset()
    assert rig.driver.chip_state() is ChipState.RESET


@pytest.mark.parametrize(
    ("inject", "argument", "code"),
    [("inject_nack", 1, errno.EREMOTEIO), ("inject_eio", 3, errno.EIO), ("inject_stuck_bus", 0.05, errno.ETIMEDOUT)],
)
def test_fault_hooks_surface_as_bus_errors_from_read_scan(inject: str, argument: float, code: int) -> None:
    rig = build_rig(four_channel_config())
    rig.wait_first_scan()
    getattr(rig.chip, inject)(argument)
    with pytest.raises(BusError) as info:
        rig.driver.read_scan()
    assert info.value.errno == code


def test_scan_recovers_after_an_eio_burst() -> None:
    rig = build_rig(four_channel_config())
    rig.chip.inject_eio(2)
    for _ in range(2):
        with pytest.raises(BusError, match="I/O error"):
            rig.driver.read_scan()
    rig.wait_first_scan()
    assert rig.driver.read_scan().valid.all()
