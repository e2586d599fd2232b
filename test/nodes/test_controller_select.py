"""The controller node's cached input selection against its earlier per-message name table.

``reference_select`` is the node's former ``_select`` (a name -> position table built per message);
each call site is checked in the form it had: joint positions by ``joint_names`` (or the first
values when empty), actuator forces / pressures by ``actuator_names`` only when the message names
its values, and actuator lengths masked by their ``valid`` flags.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pytest

from softinduct_ros.nodes.controller import _Selector

POOL = ["muscle_1", "muscle_2", "alpha", "u", "v", "muscle_1"]  # one duplicate name


def reference_select(names: Sequence[str], values: Sequence[float], wanted: Sequence[str], count: int) -> np.ndarray:
    """The controller's ``_select`` before the cached picker."""
    if wanted:
        index = {name: i for i, name in enumerate(names)}
        return np.array([values[index[n]] if n in index and index[n] < len(values) else math.nan for n in wanted])
    picked = np.full(count, math.nan)
    picked[: min(count, len(values))] = np.asarray(values[:count], dtype=float)
    return picked


def reference_lengths(names: Sequence[str], lengths: Sequence[float], valid: Sequence[bool],
                      wanted: Sequence[str]) -> np.ndarray:
    """The controller's former ``_on_lengths``."""
    picked = reference_select(names, lengths, wanted if names else [], 2)
    flags = reference_select(names, [float(v) for v in valid], wanted if names else [], 2)
    return np.where(flags == 1.0, picked, math.nan)


def _message(rng: np.random.Generator) -> tuple[list[str], list[float], list[bool]]:
    """Names drawn from ``POOL`` (sometimes none), values and flags of that length +-1 (malformed)."""
    names = list(rng.choice(POOL, size=rng.integers(0, 6))) if rng.random() > 0.1 else []
    values = rng.standard_normal(max(0, len(names) + int(rng.integers(-1, 2)))).tolist()
    valid = (rng.random(max(0, len(names) + int(rng.integers(-1, 2)))) < 0.8).tolist()
    return names, values, valid


def _wanted(rng: np.random.Generator) -> list[str]:
    return list(rng.choice(["muscle_1", "muscle_2", "alpha", "missing"], size=rng.integers(0, 4), replace=False))


@pytest.mark.parametrize("seed", range(4))
def test_joint_selection_matches_the_per_message_table(seed: int) -> None:
    rng = np.random.default_rng(seed)
    wanted, count = _wanted(rng), int(rng.integers(1, 3))
    select = _Selector(wanted, count)
    for _ in range(400):
        names, values, _ = _message(rng)
        np.testing.assert_array_equal(select(names, values), reference_select(names, values, wanted, count))


@pytest.mark.parametrize("seed", range(4))
def test_actuator_selection_reads_unnamed_messages_by_position(seed: int) -> None:
    rng = np.random.default_rng(10 + seed)
    wanted = ["muscle_1", "muscle_2"] if seed % 2 else ["muscle_2", "missing", "muscle_1"]
    select = _Selector(wanted, 2, positional_if_unnamed=True)
    for _ in range(400):
        names, values, _ = _message(rng)
        np.testing.assert_array_equal(select(names, values), reference_select(names, values, wanted if names else [], 2))


@pytest.mark.parametrize("seed", range(4))
def test_lengths_are_masked_by_their_valid_flags(seed: int) -> None:
    rng = np.random.default_rng(20 + seed)
    wanted = ["muscle_1", "muscle_2"]
    select = _Selector(wanted, 2, positional_if_unnamed=True)
    for _ in range(400):
        names, values, valid = _message(rng)
        np.testing.assert_array_equal(select(names, values, valid), reference_lengths(names, values, valid, wanted))


def test_empty_wanted_takes_the_first_values_whatever_their_names() -> None:
    """Unlike InputPicker([]) (which picks nothing), no joint_names means the first positions."""
    select = _Selector([], 2)
    np.testing.assert_array_equal(select(["u", "v", "w"], [0.1, 0.2, 0.3]), [0.1, 0.2])
    np.testing.assert_array_equal(select([], [0.5]), [0.5, math.nan])


def test_a_name_whose_last_occurrence_has_no_value_is_missing() -> None:
    select = _Selector(["a"], 1)
    np.testing.assert_array_equal(select(["a", "b", "a"], [1.0, 2.0]), [math.nan])
    np.testing.assert_array_equal(select(["a", "b", "a"], [1.0, 2.0, 3.0]), [3.0])
