"""Per-channel inductance -> actuator length with validity (Eq 4.2; Eq 5.2 is the same line).

Each calibrated channel maps its inductance ``L`` (H) to a length ``l = a L + b`` (m), the seed's
Eq 4.2 (``l = -14.68e6 L + 0.333628`` in m for the Ch IV muscle). A length is valid only when
its channel is present in the scan, has no LDC1614 error flag, its inductance is finite, and it
lies inside the calibrated inductance range (widened by ``range_margin_fraction`` of the span).
Invalid lengths are NaN; every reason is reported as a :class:`LengthStatus` flag.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.estimation.errors import EstimationConfigError
from softinduct_ros.estimation.fits import CalibrationModel, ModelKind

__all__ = [
    "SEED_EQ_4_2",
    "LengthCalibration",
    "LengthEstimate",
    "LengthStatus",
    "lengths_from_scan",
]

FloatArray = NDArray[np.float64]


class LengthStatus(enum.IntFlag):
    """Why a length is invalid (0 = valid)."""

    OK = 0
    SENSOR_ERROR = 1
    OUT_OF_RANGE = 2
    NON_FINITE = 4
    MISSING_CHANNEL = 8


@dataclass(frozen=True)
class LengthCalibration:
    """Linear length calibrations of a set of channels (parallel tuples, one per actuator).

    Attributes:
        channel_names: inductance channel of each actuator (``InductanceArray.channel_names``).
        actuator_names: name of each actuator (``ActuatorLengthArray.names``).
        slope_m_per_h: ``a`` of ``l = a L + b`` (m/H).
        offset_m: ``b`` (m).
        min_inductance_h, max_inductance_h: calibrated inductance range (H).
        range_margin_fraction: tolerance outside the range, as a fraction of its span.
    """

    channel_names: tuple[str, ...]
    actuator_names: tuple[str, ...]
    slope_m_per_h: tuple[float, ...]
    offset_m: tuple[float, ...]
    min_inductance_h: tuple[float, ...]
    max_inductance_h: tuple[float, ...]
    range_margin_fraction: float = 0.02

    def __post_init__(self) -> None:
        n = len(self.channel_names)
        for name in ("actuator_names", "slope_m_per_h", "offset_m", "min_inductance_h", "max_inductance_h"):
            if len(getattr(self, name)) != n:
                raise EstimationConfigError(
                    f"length calibration: {name} has {len(getattr(self, name))} entries for {n} "
                    "channel_names; give one per channel")
        if n == 0 or len(set(self.channel_names)) != n:
            raise EstimationConfigError(f"channel_names must be non-empty and unique, got {self.channel_names}")
        numbers = self.slope_m_per_h + self.offset_m + self.min_inductance_h + self.max_inductance_h
        if not all(math.isfinite(v) for v in numbers) or 0.0 in self.slope_m_per_h:
            raise EstimationConfigError("length calibration: slopes must be finite and non-zero, offsets finite")
        for name, low, high in zip(self.channel_names, self.min_inductance_h, self.max_inductance_h):
            if not 0.0 < low < high:
                raise EstimationConfigError(
                    f"channel {name}: calibrated range {low:g}-{high:g} H must satisfy 0 < min < max")
        if not 0.0 <= self.range_margin_fraction <= 1.0:
            raise EstimationConfigError(
                f"range_margin_fraction = {self.range_margin_fraction} must be in [0, 1]")

    @classmethod
    def from_models(
        cls, actuator_names: Sequence[str], models: Sequence[CalibrationModel], range_margin_fraction: float = 0.02
    ) -> LengthCalibration:
        """Build from LINEAR fits (input: a channel's inductance in H, target: length in m)."""
        for model in models:
            if model.kind is not ModelKind.LINEAR or model.input_units != ("H",) or model.target_unit != "m":
                raise EstimationConfigError(
                    f"model of {model.target_name} is {model.kind.value} {model.input_units} -> "
                    f"{model.target_unit}; lengths need a linear H -> m model (Eq 4.2)")
        return cls(
            channel_names=tuple(m.input_names[0] for m in models), actuator_names=tuple(actuator_names),
            slope_m_per_h=tuple(m.coefficients[0] for m in models), offset_m=tuple(m.coefficients[1] for m in models),
            min_inductance_h=tuple(m.input_min[0] for m in models),
            max_inductance_h=tuple(m.input_max[0] for m in models), range_margin_fraction=range_margin_fraction,
        )

    def to_parameters(self) -> dict[str, Any]:
        """The ``calibration`` node's parameters (flat lists)."""
        return {
            "channel_names": list(self.channel_names), "actuator_names": list(self.actuator_names),
            "slope_m_per_h": [float(v) for v in self.slope_m_per_h], "offset_m": [float(v) for v in self.offset_m],
            "min_inductance_h": [float(v) for v in self.min_inductance_h],
            "max_inductance_h": [float(v) for v in self.max_inductance_h],
            "range_margin_fraction": float(self.range_margin_fraction),
        }

    @classmethod
    def from_parameters(cls, values: Mapping[str, Any]) -> LengthCalibration:
        """Inverse of :meth:`to_parameters`; extra keys are ignored."""
        try:
            return cls(
                tuple(values["channel_names"]), tuple(values["actuator_names"]),
                *(tuple(float(v) for v in values[k]) for k in
                  ("slope_m_per_h", "offset_m", "min_inductance_h", "max_inductance_h")),
                range_margin_fraction=float(values.get("range_margin_fraction", 0.02)),
            )
        except KeyError as err:
            raise EstimationConfigError(f"length calibration parameters lack {err.args[0]!r}") from err


#: Eq 4.2 of the Ch IV muscle over its measured range 2.96-6.88 uH (§4.3).
SEED_EQ_4_2 = LengthCalibration(
    channel_names=("muscle_1",), actuator_names=("muscle_1",), slope_m_per_h=(-14.68e6 * 1e-3,),
    offset_m=(0.333628,), min_inductance_h=(2.96e-6,), max_inductance_h=(6.88e-6,),
)


class LengthEstimate(NamedTuple):
    """Lengths (m, NaN when invalid), validity and reasons, one per calibrated actuator."""

    length_m: FloatArray
    valid: NDArray[np.bool_]
    status: tuple[LengthStatus, ...]


def _flat(values: ArrayLike, dtype: type) -> list:
    array = values if isinstance(values, np.ndarray) else np.asarray(values, dtype=dtype)
    return array.reshape(-1).tolist()


_STATUSES = tuple(LengthStatus(code) for code in range(16))


def _channel(calibration: LengthCalibration, k: int, inductance: float, flags: int, present: bool) -> tuple[float, int]:
    """Length (m, NaN when invalid) and status code of calibrated channel ``k`` (Eq 4.2)."""
    low, high = calibration.min_inductance_h[k], calibration.max_inductance_h[k]
    margin = calibration.range_margin_fraction * (high - low)
    finite = math.isfinite(inductance)
    code = 0 if present else LengthStatus.MISSING_CHANNEL.value
    if flags != 0:
        code |= LengthStatus.SENSOR_ERROR.value
    if present and not finite:
        code |= LengthStatus.NON_FINITE.value
    if finite and not (low - margin <= inductance <= high + margin):
        code |= LengthStatus.OUT_OF_RANGE.value
    if code:
        return math.nan, code
    return calibration.slope_m_per_h[k] * inductance + calibration.offset_m[k], code


def lengths_from_scan(
    calibration: LengthCalibration,
    channel_names: Sequence[str],
    inductance_h: ArrayLike,
    error_flags: ArrayLike,
) -> LengthEstimate:
    """Lengths of the calibrated actuators from one ``InductanceArray`` scan (Eq 4.2).

    Real-time safe: never raises on data. Channels are matched by name, so the scan may hold
    more channels or another order; a calibrated channel missing from it is invalid. Computed
    per channel on Python floats (numpy's per-call cost dominated on a few channels).
    """
    scan_l, scan_flags = _flat(inductance_h, float), _flat(error_flags, np.int64)
    available = min(len(scan_l), len(scan_flags))
    index = {name: i for i, name in enumerate(channel_names)}
    lengths, codes = [], []
    for k, name in enumerate(calibration.channel_names):
        i = index.get(name, -1)
        present = 0 <= i < available
        length, code = _channel(calibration, k, float(scan_l[i]) if present else math.nan,
                                int(scan_flags[i]) if present else 0, present)
        lengths.append(length)
        codes.append(code)
    return LengthEstimate(np.array(lengths), np.array([c == 0 for c in codes]), tuple(_STATUSES[c] for c in codes))
