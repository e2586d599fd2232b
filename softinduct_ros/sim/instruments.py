"""Ground-truth instruments of the test beds: sampled, noisy, quantised readings.

Seed instruments: the revolute joint's incremental encoder (Koyo TRDA-2E2500VD, 0.036 deg
quadrature resolution, §5.2.4), the continuum manipulator's 120 fps camera (§5.3.4), the
bellows joint's IMU (3-Space Micro USB, §6.2) and motion capture (Optitrack V120 Trio, §6.4.2).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.sim.checks import require_non_negative, require_positive

__all__ = ["InstrumentConfig", "SampledInstrument", "quantize"]

FloatArray = NDArray[np.float64]


def quantize(value: ArrayLike, resolution: float) -> FloatArray:
    """Round to the nearest multiple of ``resolution`` (an encoder count)."""
    return np.round(np.asarray(value, dtype=float) / resolution) * resolution


@dataclass(frozen=True)
class InstrumentConfig:
    """A sampled instrument.

    Attributes:
        rate_hz: sample rate (readings are held between samples).
        noise_rms: white noise per sample (unit of the quantity).
        resolution: quantisation step (0: none).
    """

    rate_hz: float
    noise_rms: float = 0.0
    resolution: float = 0.0

    def __post_init__(self) -> None:
        require_positive("InstrumentConfig", rate_hz=self.rate_hz)
        require_non_negative("InstrumentConfig", noise_rms=self.noise_rms, resolution=self.resolution)


class SampledInstrument:
    """Sample-and-hold reading of a true quantity vector, taken at the instrument's rate.

    Readings are tuples of Python floats (the beds assemble them into their observations); the
    noise is one ``rng.standard_normal(size)`` draw per sample and the quantisation is
    :func:`quantize` on floats.
    """

    def __init__(self, config: InstrumentConfig, size: int) -> None:
        self.config = config
        self.size = size
        self.reading: tuple[float, ...] = (math.nan,) * size
        self._next_sample_s = 0.0
        self._period_s = 1.0 / config.rate_hz

    def reset(self) -> None:
        """Forget the held reading; the next :meth:`update` samples."""
        self.reading = (math.nan,) * self.size
        self._next_sample_s = 0.0

    def update(self, time_s: float, true_value: Callable[[], Sequence[float]],
               rng: np.random.Generator) -> tuple[float, ...]:
        """Sample ``true_value()`` (``size`` floats) if a sample is due at ``time_s``; return the held reading.

        ``true_value`` is only called when a sample is due (it may be costly, e.g. kinematics).
        """
        if time_s + 1e-12 >= self._next_sample_s:
            noise_rms, resolution = self.config.noise_rms, self.config.resolution
            noisy = [v + noise_rms * z for v, z in zip(true_value(), rng.standard_normal(self.size).tolist(),
                                                        strict=True)]
            self.reading = tuple([round(x / resolution) * resolution for x in noisy] if resolution else noisy)
            period = self._period_s
            self._next_sample_s = max(self._next_sample_s + period, time_s + 0.5 * period)
        return self.reading
