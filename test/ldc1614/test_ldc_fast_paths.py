"""The per-scan fast paths (plain-float decode, emulator conversion, result-time skip) against references.

References are the vectorised functions of :mod:`softinduct_ros.ldc1614.conversion` and numpy
versions written here; equality is bitwise (float bit patterns, NaN included).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from ldc_testkit import FOUR_CHANNELS, build_rig, four_channel_config, single_channel_config, with_channel_settings

from softinduct_ros.ldc1614 import BusError, EmulatedBus, Ldc1614, Ldc1614Config, Ldc1614Emulator, SimulatedClock
from softinduct_ros.ldc1614.conversion import (
    code_to_frequency_hz,
    frequency_to_code,
    frequency_to_inductance_h,
    inductance_to_frequency_hz,
)
from softinduct_ros.ldc1614.driver import channel_decoders, decode_scan
from softinduct_ros.ldc1614.registers import DATA_MAX, Register, data_error_to_channel_error
from softinduct_ros.ldc1614.timing import (
    AMPLITUDE_MIN_V,
    IDRIVE_CURRENT_A,
    conversion_time_s,
    recommended_idrive_code,
    settle_time_s,
    switch_delay_s,
)


def _bits(values: object) -> np.ndarray:
    return np.asarray(values, dtype=np.float64).view(np.uint64)


def _reference_decode(config: Ldc1614Config, words: list[tuple[int, int]]
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The vectorised decode the driver used before the plain-float path."""
    codes = np.array([((msb & 0xFFF) << 16) | lsb for msb, lsb in words], dtype=np.uint32)
    flags = np.array([data_error_to_channel_error(msb) | (1 if code == 0 else 2 if code == DATA_MAX else 0)
                      for (msb, _), code in zip(words, codes.tolist(), strict=True)], dtype=np.uint8)
    fin = np.array([c.fin_divider for c in config.channels], dtype=float)
    offset = np.array([c.offset for c in config.channels], dtype=float)
    capacitance = np.array([c.capacitance_f for c in config.channels])
    frequency = code_to_frequency_hz(codes, fin, config.f_ref_all_hz, offset)
    inductance = np.where(flags == 0, frequency_to_inductance_h(frequency, capacitance), np.nan)
    return codes, flags, frequency, inductance


_WORD = st.tuples(st.integers(0, 0xFFFF), st.integers(0, 0xFFFF))
_SPECIAL_WORDS = [(0x0000, 0x0000), (0x0FFF, 0xFFFF), (0xFFFF, 0xFFFF), (0x8000, 0x0001), (0x1ABC, 0x1234)]


@settings(max_examples=300, deadline=None)
@given(words=st.lists(st.one_of(_WORD, st.sampled_from(_SPECIAL_WORDS)), min_size=4, max_size=4),
       offset=st.integers(0, 65535), fin=st.integers(1, 15), status=st.integers(0, 0xFFFF))
def test_decode_is_bitwise_the_vectorised_conversion(words: list[tuple[int, int]], offset: int, fin: int,
                                                      status: int) -> None:
    config = with_channel_settings(four_channel_config(), offset=offset, fin_divider=fin)
    scan = decode_scan(channel_decoders(config), 7, 1.5, config.physical_channels, status, words)
    codes, flags, frequency, inductance = _reference_decode(config, words)
    assert scan.code_values == tuple(codes.tolist()) and scan.error_flag_values == tuple(flags.tolist())
    np.testing.assert_array_equal(_bits(scan.frequency_values_hz), _bits(frequency))
    np.testing.assert_array_equal(_bits(scan.inductance_values_h), _bits(inductance))
    assert scan.fresh_values == tuple(bool(status & (1 << (3 - ch))) for ch in range(4))


def test_scan_arrays_are_read_only_copies_of_its_values() -> None:
    rig = build_rig(four_channel_config())
    rig.wait_first_scan()
    scan = rig.driver.read_scan()
    pairs = ((scan.codes, scan.code_values, np.uint32), (scan.frequency_hz, scan.frequency_values_hz, np.float64),
             (scan.inductance_h, scan.inductance_values_h, np.float64),
             (scan.error_flags, scan.error_flag_values, np.uint8), (scan.fresh, scan.fresh_values, np.bool_))
    for array, values, dtype in pairs:
        assert array.dtype == dtype and array.shape == (4,) and not array.flags.writeable
        assert array.tolist() == list(values)
    assert scan.codes is scan.codes  # built once


def _reference_code(inductance_h: float, capacitance_f: float, fin: int, f_ref_hz: float, offset: int) -> int:
    f_sensor = float(inductance_to_frequency_hz(inductance_h, capacitance_f))
    return round(float(frequency_to_code(f_sensor, fin, f_ref_hz, offset)))


@pytest.mark.parametrize("offset", [0, 3000])
def test_emulator_codes_are_bitwise_the_vectorised_model_with_the_same_noise(offset: int) -> None:
    config = with_channel_settings(single_channel_config(), offset=offset)
    rig = build_rig(config, rng=99)
    noise = np.random.default_rng(99).standard_normal(60)
    inductance, capacitance = FOUR_CHANNELS[0][0], FOUR_CHANNELS[0][1] + 4e-12
    channel = config.channels[0]
    rig.wait_first_scan()
    rig.driver.read_scan()  # the first conversion, drawn noise[0]
    for z in noise[1:]:
        rig.clock.advance(config.scan_period_s)
        noisy = max(inductance + 0.24e-9 * float(z), inductance * 1e-3)
        expected = _reference_code(noisy, capacitance, channel.fin_divider, config.f_ref_hz(0), offset)
        assert rig.driver.read_scan().code_values == (expected,)


def _reference_idrive(rp_ohm: float) -> int:
    reaching = np.flatnonzero(np.asarray(IDRIVE_CURRENT_A) * rp_ohm >= AMPLITUDE_MIN_V)
    return int(reaching[0]) if reaching.size else 31


@settings(max_examples=500, deadline=None)
@given(rp_ohm=st.one_of(st.floats(min_value=-1e300, max_value=1e300),
                        st.sampled_from([AMPLITUDE_MIN_V / i for i in IDRIVE_CURRENT_A])))
def test_recommended_idrive_code_matches_the_array_search(rp_ohm: float) -> None:
    for value in (rp_ohm, math.nextafter(rp_ohm, math.inf), math.nextafter(rp_ohm, -math.inf), math.nan, math.inf):
        assert recommended_idrive_code(value) == _reference_idrive(value)


def _result_times_s(config: Ldc1614Config, start_s: float, n_periods: int) -> list[float]:
    """Exact result times of every channel (the emulator's schedule, recomputed), +- 0..2 ulps."""
    timings = [(float(switch_delay_s(config.f_ref_hz(i))), float(settle_time_s(c.settlecount, config.f_ref_hz(i))),
                float(conversion_time_s(c.rcount, config.f_ref_hz(i)))) for i, c in enumerate(config.channels)]
    ends = np.cumsum([sd + ts + tc for sd, ts, tc in timings])
    period = float(ends[-1]) if config.autoscan else timings[0][2]
    times = []
    for k in range(n_periods):
        for end in ends:
            exact = start_s + float(end) + k * period
            times += [exact, *(float(t) for t in (np.nextafter(exact, 0), np.nextafter(np.nextafter(exact, 0), 0),
                                                   np.nextafter(exact, math.inf)))]
    return sorted(times)


def _trace(config: Ldc1614Config, times: list[float], *, peek_first: bool) -> list[tuple[int, ...]]:
    clock = SimulatedClock(1.0e5)
    chip = Ldc1614Emulator(clock=clock, inductance_h=[l for l, _, _ in FOUR_CHANNELS], rng=5)
    driver = Ldc1614(EmulatedBus([chip]), config, clock=clock)
    driver.configure()  # the sequence starts at 1e5 s
    trace = []
    for t in times:
        clock.now_s = t
        if peek_first:
            chip.peek(Register.STATUS)  # always brings the conversions up to date
        trace.append((chip.read_register(Register.STATUS),
                      *(chip.read_register(r) for ch in config.physical_channels for r in (2 * ch, 2 * ch + 1))))
    return trace


@pytest.mark.parametrize("config", [single_channel_config(), four_channel_config()], ids=["1ch", "4ch"])
def test_skipping_updates_before_the_next_result_never_hides_a_result(config: Ldc1614Config) -> None:
    times = _result_times_s(config, 1.0e5, 40)
    assert _trace(config, times, peek_first=False) == _trace(config, times, peek_first=True)


def test_fault_messages_name_the_transfer() -> None:
    chip = Ldc1614Emulator(clock=SimulatedClock())
    chip.inject_nack(1)
    with pytest.raises(BusError, match=r"^read of register 0x18 at 0x2a: no ACK from device"):
        chip.read_register(Register.STATUS)
    chip.inject_eio(1)
    with pytest.raises(BusError, match=r"^write of register 0x1a at 0x2a: I/O error"):
        chip.write_register(Register.CONFIG, 0x0001)
    with pytest.raises(BusError, match=r"no ACK from address 0x2b \(read 0x7f\)"):
        EmulatedBus([chip]).read_register(0x2B, Register.DEVICE_ID)
