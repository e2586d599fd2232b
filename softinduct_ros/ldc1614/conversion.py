"""Conversion between LDC1614 data codes, sensor frequency and inductance (vectorised).

Datasheet (TI SNOSCY9A, section 7.3.3)::

    f_sensor = FIN_DIVIDER * f_REF * (DATA / 2**28 + OFFSET / 2**16)
    f_sensor = 1 / (2 * pi * sqrt(L * C)),   so   L = 1 / ((2 * pi * f_sensor)**2 * C)

with ``C`` the tank capacitor plus the parasitic capacitance of the sensor pins (about 4 pF).
The seed (Ch IV, p. "TI LDC1612/4") reads its Smart Braid sensors this way with a 390 pF tank,
and the bellows joint (Ch VI) with 100 pF.

All functions accept scalars or numpy arrays (broadcasting) and return ``float``/``ndarray``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.ldc1614.registers import DATA_BITS

__all__ = [
    "DEFAULT_PARASITIC_CAPACITANCE_F",
    "code_to_frequency_hz",
    "code_to_inductance_h",
    "frequency_to_code",
    "frequency_to_inductance_h",
    "inductance_per_code_h",
    "inductance_to_code",
    "inductance_to_frequency_hz",
    "parallel_resistance_ohm",
    "quality_factor",
]

DEFAULT_PARASITIC_CAPACITANCE_F = 4e-12
"""Sensor-pin parasitic capacitance added to the tank capacitor (datasheet: about 4 pF)."""

_DATA_SCALE = float(1 << DATA_BITS)
_OFFSET_SCALE = float(1 << 16)
_TWO_PI = 2.0 * np.pi


def code_to_frequency_hz(
    code: ArrayLike, fin_divider: ArrayLike, f_ref_hz: ArrayLike, offset: ArrayLike = 0
) -> NDArray[np.float64]:
    """Sensor frequency from a 28-bit DATA code.

    Args:
        code: DATA[27:0] (error bits removed).
        fin_divider: CLOCK_DIVIDERS.FIN_DIVIDER (1..15).
        f_ref_hz: Channel reference frequency f_REF = clock / FREF_DIVIDER, Hz.
        offset: OFFSET register value (0..65535).

    Returns:
        f_sensor in Hz, broadcast shape of the inputs.
    """
    ratio = np.asarray(code, dtype=float) / _DATA_SCALE + np.asarray(offset, dtype=float) / _OFFSET_SCALE
    return np.asarray(fin_divider, dtype=float) * np.asarray(f_ref_hz, dtype=float) * ratio


def frequency_to_code(
    f_sensor_hz: ArrayLike, fin_divider: ArrayLike, f_ref_hz: ArrayLike, offset: ArrayLike = 0
) -> NDArray[np.float64]:
    """Inverse of :func:`code_to_frequency_hz` before quantisation and range clipping.

    Returns:
        The ideal (real-valued) DATA code; round it for the chip's output. Values below 0 are
        under-range and values above 0xFFFFFFF over-range.
    """
    ratio = np.asarray(f_sensor_hz, dtype=float) / (
        np.asarray(fin_divider, dtype=float) * np.asarray(f_ref_hz, dtype=float)
    )
    return (ratio - np.asarray(offset, dtype=float) / _OFFSET_SCALE) * _DATA_SCALE


def frequency_to_inductance_h(f_sensor_hz: ArrayLike, capacitance_f: ArrayLike) -> NDArray[np.float64]:
    """L = 1 / ((2 pi f)^2 C) in H; ``capacitance_f`` is the total tank capacitance (F)."""
    f = np.asarray(f_sensor_hz, dtype=float)
    with np.errstate(divide="ignore"):
        return 1.0 / ((_TWO_PI * f) ** 2 * np.asarray(capacitance_f, dtype=float))


def inductance_to_frequency_hz(inductance_h: ArrayLike, capacitance_f: ArrayLike) -> NDArray[np.float64]:
    """f = 1 / (2 pi sqrt(L C)) in Hz; ``capacitance_f`` is the total tank capacitance (F)."""
    lc = np.asarray(inductance_h, dtype=float) * np.asarray(capacitance_f, dtype=float)
    return 1.0 / (_TWO_PI * np.sqrt(lc))


def code_to_inductance_h(
    code: ArrayLike,
    capacitance_f: ArrayLike,
    fin_divider: ArrayLike,
    f_ref_hz: ArrayLike,
    offset: ArrayLike = 0,
) -> NDArray[np.float64]:
    """Inductance (H) from a DATA code; ``capacitance_f`` = tank + parasitic (F)."""
    return frequency_to_inductance_h(code_to_frequency_hz(code, fin_divider, f_ref_hz, offset), capacitance_f)


def inductance_to_code(
    inductance_h: ArrayLike,
    capacitance_f: ArrayLike,
    fin_divider: ArrayLike,
    f_ref_hz: ArrayLike,
    offset: ArrayLike = 0,
) -> NDArray[np.float64]:
    """Expected ideal (unrounded, unclipped) DATA code for an inductance (H)."""
    return frequency_to_code(inductance_to_frequency_hz(inductance_h, capacitance_f), fin_divider, f_ref_hz, offset)


def inductance_per_code_h(
    inductance_h: ArrayLike, capacitance_f: ArrayLike, fin_divider: ArrayLike, f_ref_hz: ArrayLike
) -> NDArray[np.float64]:
    """Magnitude of the inductance change for one DATA code step (H/code), the 28-bit quantum.

    From L = 1/((2 pi f)^2 C): |dL/df| = 2 L / f, and df/dcode = FIN * f_REF / 2^28.
    """
    f = inductance_to_frequency_hz(inductance_h, capacitance_f)
    df_per_code = np.asarray(fin_divider, dtype=float) * np.asarray(f_ref_hz, dtype=float) / _DATA_SCALE
    return 2.0 * np.asarray(inductance_h, dtype=float) / f * df_per_code


def parallel_resistance_ohm(inductance_h: ArrayLike, capacitance_f: ArrayLike, series_resistance_ohm: ArrayLike) -> NDArray[np.float64]:
    """Equivalent parallel resistance of the tank, R_p = L / (R_s C), in ohm (datasheet 7.3.1)."""
    return np.asarray(inductance_h, dtype=float) / (
        np.asarray(series_resistance_ohm, dtype=float) * np.asarray(capacitance_f, dtype=float)
    )


def quality_factor(inductance_h: ArrayLike, capacitance_f: ArrayLike, series_resistance_ohm: ArrayLike) -> NDArray[np.float64]:
    """Tank quality factor Q = 2 pi f L / R_s (seed Eq 3.7) at resonance, i.e. sqrt(L / C) / R_s."""
    ratio = np.asarray(inductance_h, dtype=float) / np.asarray(capacitance_f, dtype=float)
    return np.sqrt(ratio) / np.asarray(series_resistance_ohm, dtype=float)
