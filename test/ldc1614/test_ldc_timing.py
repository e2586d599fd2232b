"""Timing model, validation of impossible configurations and derivation of settings."""

import math

import pytest

from softinduct_ros.ldc1614.errors import LDCConfigError
from softinduct_ros.ldc1614.registers import Deglitch
from softinduct_ros.ldc1614.timing import (
    IDRIVE_CURRENT_A,
    ChannelConfig,
    Ldc1614Config,
    ReferenceClock,
    SensorSpec,
    conversion_time_s,
    derive_config,
    idrive_codes_for_rp,
    resolution_bits,
    scan_period_s,
    settle_time_s,
    suggest_channel_settings,
    switch_delay_s,
)

BRAID = {"tank_capacitance_f": 390e-12, "inductance_range_h": (2.96e-6, 6.88e-6)}


def single(**channel: object) -> Ldc1614Config:
    return Ldc1614Config(channels=(ChannelConfig(**{"fref_divider": 2, **BRAID, **channel}),))  # type: ignore[arg-type]


# ---------------------------------------------------------------- timing formulas


def test_conversion_time_formula() -> None:
    assert conversion_time_s(0x0080, 40e6) == pytest.approx((0x80 * 16 + 4) / 40e6)


@pytest.mark.parametrize("settlecount", [0, 1, 2])
def test_settle_time_of_small_settlecounts_is_32_cycles(settlecount: int) -> None:
    assert settle_time_s(settlecount, 40e6) == pytest.approx(32 / 40e6)


def test_switch_delay_formula() -> None:
    assert switch_delay_s(40e6) == pytest.approx(692e-9 + 5 / 40e6)


def test_autoscan_period_sums_switch_settle_and_conversion() -> None:
    f_ref = 43.4e6
    expected = sum(692e-9 + 5 / f_ref + s * 16 / f_ref + (r * 16 + 4) / f_ref for r, s in [(100, 10), (200, 20)])
    assert scan_period_s([100, 200], [10, 20], [f_ref, f_ref], autoscan=True) == pytest.approx(expected)


def test_single_channel_period_is_the_conversion_time() -> None:
    assert scan_period_s([1000], [500], [21.7e6], autoscan=False) == pytest.approx((16000 + 4) / 21.7e6)


def test_resolution_grows_with_rcount() -> None:
    assert resolution_bits(0xFFFF) == pytest.approx(math.log2(16 * 0xFFFF))


# ---------------------------------------------------------------- validation


def test_single_channel_fref_limit() -> None:
    with pytest.raises(LDCConfigError, match=r"f_REF = 43.4 MHz exceeds the single-channel limit of 35 MHz by 8.4 MHz"):
        single(fref_divider=1)


def test_single_channel_fref_limit_with_external_clock() -> None:
    with pytest.raises(LDCConfigError, match=r"single-channel limit of 35 MHz by 5 MHz"):
        Ldc1614Config(channels=(ChannelConfig(**BRAID),), reference_clock=ReferenceClock.EXTERNAL,  # type: ignore[arg-type]
                      reference_clock_hz=40e6)


def test_internal_clock_outside_its_range() -> None:
    with pytest.raises(LDCConfigError, match=r"internal reference clock 60 MHz is outside 35..55 MHz"):
        Ldc1614Config(channels=(ChannelConfig(**BRAID),) * 2, reference_clock_hz=60e6)  # type: ignore[arg-type]


def test_fin_must_keep_fin_below_quarter_fref() -> None:
    # 21.7 MHz f_REF: f_IN must stay below 5.425 MHz; a 100 pF tank with 6 uH runs at about 6.3 MHz.
    with pytest.raises(LDCConfigError, match=r"f_IN = f_sensor / fin_divider = .* must be below f_REF / 4 = 5.425 MHz"):
        single(tank_capacitance_f=100e-12, inductance_range_h=(6e-6, 6e-6))


def test_fin_divider_2_required_above_8_75_mhz() -> None:
    with pytest.raises(LDCConfigError, match=r"at or above 8.75 MHz .* needs fin_divider >= 2"):
        Ldc1614Config(channels=(ChannelConfig(tank_capacitance_f=30e-12, inductance_range_h=(9e-6, 9e-6)),) * 2)


def test_rcount_of_8_rejected() -> None:
    with pytest.raises(LDCConfigError, match=r"rcount = 8 is outside 9..65535; the datasheet requires RCOUNT > 8"):
        ChannelConfig(tank_capacitance_f=100e-12, rcount=8)


def test_settlecount_too_small_for_q() -> None:
    # Q f_REF / (16 f_min) with f_min from 6.88 uH on 394 pF and f_REF = 21.7 MHz.
    f_min = 1 / (2 * math.pi * math.sqrt(6.88e-6 * 394e-12))
    needed = math.ceil(100 * 21.7e6 / (16 * f_min))
    with pytest.raises(LDCConfigError, match=rf"needs >= Q f_REF / \(16 f_sensor\) = {needed}, short by {needed - 10}"):
        single(settlecount=10, quality_factor=100)


def test_sensor_frequency_above_10_mhz() -> None:
    with pytest.raises(LDCConfigError, match=r"above the 10 MHz maximum by"):
        Ldc1614Config(channels=(ChannelConfig(tank_capacitance_f=20e-12, fin_divider=4,
                                              inductance_range_h=(8e-6, 8e-6)),) * 2)


def test_sensor_frequency_below_1_khz() -> None:
    with pytest.raises(LDCConfigError, match=r"below the 1 kHz minimum by"):
        single(inductance_range_h=(100.0, 100.0))


def test_sample_rate_above_what_settings_allow() -> None:
    with pytest.raises(LDCConfigError, match=r"sample_rate_hz = 5000 Hz exceeds the .* Hz these settings allow"):
        Ldc1614Config(channels=(ChannelConfig(fref_divider=2, rcount=0xFFFF, **BRAID),), sample_rate_hz=5000.0)  # type: ignore[arg-type]


def test_high_current_drive_rejected_with_autoscan() -> None:
    with pytest.raises(LDCConfigError, match=r"high_current_drive .* only in single-channel mode on channel 0"):
        Ldc1614Config(channels=(ChannelConfig(**BRAID),) * 2, high_current_drive=True)  # type: ignore[arg-type]


def test_deglitch_below_sensor_frequency_rejected() -> None:
    # 2.96 uH on 394 pF resonates at about 4.7 MHz, above the 3.3 MHz filter.
    with pytest.raises(LDCConfigError, match=r"deglitch 3.3 MHz is below the highest sensor frequency .* use MHZ_10"):
        Ldc1614Config(channels=(ChannelConfig(**BRAID),) * 2, deglitch=Deglitch.MHZ_3_3)  # type: ignore[arg-type]


def test_mixed_fixed_and_auto_drive_rejected() -> None:
    with pytest.raises(LDCConfigError, match=r"RP_OVERRIDE_EN is one bit"):
        Ldc1614Config(channels=(ChannelConfig(idrive=5, **BRAID), ChannelConfig(**BRAID)))  # type: ignore[arg-type]


def test_invalid_address_rejected() -> None:
    with pytest.raises(LDCConfigError, match=r"address = 0x2c is not 0x2A"):
        Ldc1614Config(channels=(ChannelConfig(**BRAID),) * 2, address=0x2C)  # type: ignore[arg-type]


def test_automatic_deglitch_is_lowest_above_sensor_frequency() -> None:
    config = Ldc1614Config(channels=(ChannelConfig(**BRAID),) * 2)  # type: ignore[arg-type]
    assert config.effective_deglitch is Deglitch.MHZ_10  # f_max about 4.7 MHz


# ---------------------------------------------------------------- derivation


SEED_SENSORS = [SensorSpec(tank_capacitance_f=390e-12, inductance_range_h=(2.96e-6, 6.88e-6), quality_factor=60.0),
                SensorSpec(tank_capacitance_f=100e-12, inductance_range_h=(9e-6, 11e-6), quality_factor=40.0),
                SensorSpec(tank_capacitance_f=390e-12, inductance_range_h=(2.96e-6, 6.88e-6), quality_factor=60.0),
                SensorSpec(tank_capacitance_f=220e-12, inductance_range_h=(18e-6, 22e-6), quality_factor=80.0)]


@pytest.mark.parametrize("n_channels", [1, 2, 4])
@pytest.mark.parametrize("rate_hz", [250.0, 1000.0, 4000.0])
def test_derived_config_meets_rate_with_the_largest_rcount(n_channels: int, rate_hz: float) -> None:
    config = derive_config(SEED_SENSORS[:n_channels], rate_hz)
    assert config.scan_rate_hz >= rate_hz
    rcounts = [c.rcount + 1 for c in config.channels]
    period = scan_period_s(rcounts, [c.settlecount for c in config.channels], config.f_ref_all_hz,
                           autoscan=config.autoscan)
    assert period > 1.0 / rate_hz


def test_derived_single_channel_uses_the_35_mhz_limit() -> None:
    config = derive_config(SEED_SENSORS[:1], 1000.0)
    assert config.f_ref_hz(0) == pytest.approx(43.4e6 / 2)


def test_unreachable_rate_names_the_reason() -> None:
    with pytest.raises(LDCConfigError, match=r"sample_rate_hz = 40000 Hz is unreachable with 4 channel\(s\): even RCOUNT = 9"):
        derive_config(SEED_SENSORS, 40000.0)


def test_suggestion_for_seed_braid_at_1_khz() -> None:
    suggestion = suggest_channel_settings(3.0e6, 100.0, sample_rate_hz=1000.0)
    assert suggestion.f_ref_hz == pytest.approx(21.7e6)
    assert suggestion.rcount == math.floor((21.7e6 / 1000.0 - 4) / 16)
    assert suggestion.settlecount == math.ceil(100 * 21.7e6 / (16 * 3.0e6))
    assert suggestion.scan_rate_hz >= 1000.0
    assert suggestion.idrive_codes is None
    assert set(suggestion.as_dict()) >= {"fin_divider", "fref_divider", "f_ref_hz", "rcount", "settlecount",
                                         "scan_rate_hz", "resolution_bits", "idrive_codes"}


def test_suggestion_reports_idrive_range_for_rp() -> None:
    low, high = suggest_channel_settings(3.0e6, 100.0, rp_ohm=46e3).idrive_codes  # type: ignore[misc]
    # Datasheet Rp-vs-IDRIVE table: 42.8..49.7 kOhm -> code 4 (28 uA).
    assert low == 4
    assert 46e3 * IDRIVE_CURRENT_A[high] <= 1.8 < 46e3 * IDRIVE_CURRENT_A[high + 1]


def test_idrive_range_impossible_rp() -> None:
    with pytest.raises(LDCConfigError, match=r"cannot reach a 1.2-1.8 V amplitude"):
        idrive_codes_for_rp(500e3)


def test_suggestion_needs_fin_divider_above_8_75_mhz() -> None:
    assert suggest_channel_settings(9.0e6, 30.0, n_channels=4).fin_divider == 2


def test_derive_applies_channel_overrides_and_chip_settings() -> None:
    config = derive_config(SEED_SENSORS[:2], 1000.0, channel_overrides={"idrive": 12}, address=0x2B,
                           deglitch=Deglitch.MHZ_33)
    assert [c.idrive for c in config.channels] == [12, 12]
    assert (config.address, config.deglitch) == (0x2B, Deglitch.MHZ_33)


def test_derive_rejects_overrides_that_miss_the_rate() -> None:
    with pytest.raises(LDCConfigError, match=r"sample_rate_hz = 1000 Hz exceeds"):
        derive_config(SEED_SENSORS[:2], 1000.0, channel_overrides={"rcount": 0xFFFF})


def test_derive_rejects_unknown_settings() -> None:
    with pytest.raises(LDCConfigError, match=r"unknown channel settings \['rcnt'\]"):
        derive_config(SEED_SENSORS[:1], 1000.0, channel_overrides={"rcnt": 100})
