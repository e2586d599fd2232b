"""Per-backend parameter checks: a list only one backend uses is checked only with that backend."""

from __future__ import annotations

from typing import Any

from softinduct_ros.nodes import ldc1614_reader, pneumatics
from softinduct_ros.nodes.parameters import ParameterSpec


def _defaults(specs: tuple[ParameterSpec, ...], **overrides: Any) -> dict[str, Any]:
    return {**{spec.name: spec.default for spec in specs}, **overrides}


def test_reader_checks_sim_inductance_length_only_with_the_sim_backend() -> None:
    values = _defaults(ldc1614_reader.PARAMETERS, sim_inductance_h=[1e-5, 1e-5, 1e-5])
    assert "sim_inductance_h has 3 entries" in (ldc1614_reader._same_lengths(values) or "")
    assert ldc1614_reader._same_lengths({**values, "backend": "i2c"}) is None


def test_pneumatics_checks_adc_channels_only_with_the_ads1115_backend() -> None:
    values = _defaults(pneumatics.PARAMETERS, adc_channels=[0, 1, 2])
    assert pneumatics._check(values) is None  # pressure_backend none: the ADC is not used
    assert "adc_channels needs" in (pneumatics._check({**values, "pressure_backend": "ads1115"}) or "")
