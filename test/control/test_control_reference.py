"""Tests of softinduct_ros.control.reference."""

import math

import numpy as np
import pytest

from softinduct_ros.control.errors import ReferenceFileError
from softinduct_ros.control.reference import (
    BELLOWS_STEPS_0KG_DEG,
    BELLOWS_STEPS_9KG_DEG,
    REVOLUTE_LEVELS_DEG,
    REVOLUTE_STEPS_DEG,
    BellowsLoadCase,
    ReferenceSequence,
    bellows_protocol_sequence,
    draw_levels,
    load_reference_yaml,
    revolute_protocol_sequence,
)


def test_revolute_constant_matches_documented_generator():
    assert draw_levels(521, 21, REVOLUTE_LEVELS_DEG) == REVOLUTE_STEPS_DEG


@pytest.mark.parametrize(
    ("seed", "levels", "frozen"),
    [
        (6140, (0.0, 30.0, 60.0), BELLOWS_STEPS_0KG_DEG),
        (6149, (0.0, 12.5, 25.0), BELLOWS_STEPS_9KG_DEG),
    ],
)
def test_bellows_constants_match_documented_generator(seed, levels, frozen):
    pairs = tuple((u, v) for u in levels for v in levels)
    assert draw_levels(seed, 10, pairs) == frozen
    assert {component for pair in frozen for component in pair} <= set(levels)


def test_minstd_generator_first_value():
    # MINSTD: 48271 * 1 mod (2^31 - 1) = 48271 -> candidates[48271 % 3] = index 1
    assert draw_levels(1, 1, ("a", "b", "c")) == ("b",)


def test_revolute_protocol_follows_seed():
    sequence = revolute_protocol_sequence()
    degrees = np.degrees(np.asarray(sequence.values)[:, 0])
    assert len(sequence.values) == 21
    assert set(sequence.durations_s) == {10.0}
    assert np.all(np.abs(degrees) <= 30.0 + 1e-9)
    assert np.all(np.isclose(np.mod(degrees, 5.0), 0.0) | np.isclose(np.mod(degrees, 5.0), 5.0))
    assert np.all(np.diff(degrees) != 0.0)
    assert sequence.total_duration_s == 210.0


@pytest.mark.parametrize("load", list(BellowsLoadCase))
def test_bellows_protocol_has_ten_distinct_consecutive_steps(load):
    sequence = bellows_protocol_sequence(load)
    values = np.asarray(sequence.values)
    assert values.shape == (10, 2)
    assert sequence.names == ("u", "v")
    assert np.all(np.any(np.diff(values, axis=0) != 0.0, axis=1))
    assert sequence.repeated(3).total_duration_s == 300.0


def test_sample_and_finished():
    sequence = ReferenceSequence(((0.1,), (0.2,)), (1.0, 2.0))
    np.testing.assert_allclose(sequence.sample(-1.0), [0.1])
    np.testing.assert_allclose(sequence.sample(0.999), [0.1])
    np.testing.assert_allclose(sequence.sample(1.0), [0.2])
    np.testing.assert_allclose(sequence.sample([0.5, 2.5, 10.0]), [[0.1], [0.2], [0.2]])
    assert not sequence.finished(2.99)
    assert sequence.finished(3.0)


def test_windows_split_each_step_in_halves():
    windows = ReferenceSequence(((0.1,), (0.2,)), (10.0, 4.0)).windows()
    assert windows[1].transient_s == (10.0, 12.0)
    assert windows[1].steady_s == (12.0, 14.0)
    assert windows[0].value == (0.1,)


def test_yaml_degrees_radians_and_repeat(tmp_path):
    path = tmp_path / "ref.yaml"
    path.write_text(
        "steps:\n  - {position_deg: 10, duration_s: 2}\n  - {position_rad: -0.5, duration_s: 3}\nrepeat: 2\n"
    )
    sequence = load_reference_yaml(path)
    np.testing.assert_allclose(np.asarray(sequence.values)[:, 0], [math.radians(10), -0.5] * 2)
    assert sequence.durations_s == (2.0, 3.0, 2.0, 3.0)


def test_yaml_uv_list(tmp_path):
    path = tmp_path / "uv.yaml"
    path.write_text("- {u_deg: 30, v_rad: 0.1, duration_s: 10}\n")
    sequence = load_reference_yaml(path)
    assert sequence.names == ("u", "v")
    np.testing.assert_allclose(sequence.values[0], [math.radians(30), 0.1])


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("steps: [", "invalid YAML"),
        ("42", "<top level>: must be a list of steps"),
        ("steps: []", "steps: is empty"),
        ("steps: [{position_deg: 1}]", r"steps\[0\]: duration_s is missing"),
        ("steps: [{position_deg: 1, duration_s: -2}]", r"steps\[0\].duration_s: -2.0 must be > 0"),
        (
            "steps: [{position_deg: x, duration_s: 1}]",
            r"steps\[0\].position_deg: 'x' must be a finite number",
        ),
        (
            "steps: [{position_deg: 1, position_rad: 1, duration_s: 1}]",
            "exactly one of position_rad",
        ),
        ("steps: [{u_deg: 1, duration_s: 1}]", r"steps\[0\]: keys"),
        ("steps: [{position_deg: 1, speed: 2, duration_s: 1}]", r"steps\[0\]: keys"),
        (
            "steps: [{position_deg: 1, duration_s: 1}, {u_deg: 1, v_deg: 1, duration_s: 1}]",
            "mixes step kinds",
        ),
        ("steps: [3]", r"steps\[0\]: must be a mapping"),
        (
            "steps: [{position_deg: 1, duration_s: 1}]\nrepeat: 0",
            "repeat: 0 must be an integer >= 1",
        ),
        ("steps: [{position_deg: 1, duration_s: 1}]\nloop: true", r"unknown keys \['loop'\]"),
    ],
)
def test_yaml_errors_name_file_and_key(tmp_path, text, match):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ReferenceFileError, match=match) as info:
        load_reference_yaml(path)
    assert str(path) in str(info.value)


def test_missing_file_is_reported(tmp_path):
    with pytest.raises(ReferenceFileError, match="cannot be read"):
        load_reference_yaml(tmp_path / "absent.yaml")
