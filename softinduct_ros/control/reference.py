"""Reference step sequences of the seed's protocol, and YAML-defined sequences.

Protocol (Ch V §5.2.4, §5.3.4; Ch VI §6.4.3): a fixed pseudo-random sequence of steps held for
10 s each; the first half of each step is "transient", the second half "steady state".

The seed does not list its step values, so this module defines its own and freezes them:

- revolute joint / continuum manipulator: 21 angles from the 13 levels -30°, -25°, ..., 30°
  (5° apart), no level repeated consecutively (:data:`REVOLUTE_STEPS_DEG`);
- bellows joint: ten (u, v) pairs per load case, each component from the seed's levels
  (0°, 30°, 60° for 0 kg; 0°, 12.5°, 25° for 9 kg), no pair repeated consecutively
  (:data:`BELLOWS_STEPS_0KG_DEG`, :data:`BELLOWS_STEPS_9KG_DEG`). The seed names only these
  non-negative levels, so no negative component is used.

They were drawn once with :func:`draw_levels` (the MINSTD Lehmer generator
``x <- 48271 x mod (2^31 - 1)``, each step choosing ``candidates[x mod len(candidates)]``
among the levels that differ from the previous step; seeds 521, 6140, 6149) and are stored
as literal tuples so they can never change between versions; a test re-derives them.

YAML schema (:func:`load_reference_yaml`)::

    # a list of steps, or a mapping {steps: [...], repeat: 3}
    steps:
      - {position_deg: 10.0, duration_s: 10.0}     # or position_rad
      - {position_rad: -0.1, duration_s: 5.0}
    # two-component (bellows) steps instead:
    #   - {u_deg: 30, v_deg: 0, duration_s: 10}    # or u_rad / v_rad
    repeat: 1                                     # optional, integer >= 1

All steps of a file must be of one kind; unknown keys are errors.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple, TypeVar

import numpy as np
import yaml
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.control.errors import (
    ControlConfigError,
    ControlError,
    ReferenceFileError,
)

__all__ = [
    "BELLOWS_STEPS_0KG_DEG",
    "BELLOWS_STEPS_9KG_DEG",
    "PROTOCOL_STEP_DURATION_S",
    "REVOLUTE_LEVELS_DEG",
    "REVOLUTE_STEPS_DEG",
    "BellowsLoadCase",
    "ReferenceSequence",
    "StepWindow",
    "bellows_protocol_sequence",
    "draw_levels",
    "load_reference_yaml",
    "revolute_protocol_sequence",
]

FloatArray = NDArray[np.float64]
T = TypeVar("T")

#: Step duration of every protocol in the seed, s.
PROTOCOL_STEP_DURATION_S = 10.0
#: Levels of the revolute/continuum protocol, degrees (±30° in 5° steps).
REVOLUTE_LEVELS_DEG: tuple[float, ...] = tuple(float(v) for v in range(-30, 31, 5))
#: The frozen 21-step revolute/continuum sequence, degrees (``draw_levels(521, 21, ...)``).
REVOLUTE_STEPS_DEG: tuple[float, ...] = (
    -20.0, 25.0, 30.0, 15.0, -5.0, 0.0, 20.0, -10.0, -15.0, 25.0, -25.0,
    25.0, 0.0, -20.0, -25.0, -20.0, -25.0, 15.0, -25.0, 25.0, -20.0,
)  # fmt: skip
#: The frozen ten (u, v) steps for the 0 kg case, degrees (seed 6140, levels 0/30/60°).
BELLOWS_STEPS_0KG_DEG: tuple[tuple[float, float], ...] = (
    (60.0, 60.0), (0.0, 60.0), (30.0, 60.0), (60.0, 30.0), (30.0, 0.0),
    (0.0, 0.0), (60.0, 0.0), (60.0, 60.0), (0.0, 60.0), (0.0, 30.0),
)  # fmt: skip
#: The frozen ten (u, v) steps for the 9 kg case, degrees (seed 6149, levels 0/12.5/25°).
BELLOWS_STEPS_9KG_DEG: tuple[tuple[float, float], ...] = (
    (25.0, 25.0), (12.5, 12.5), (25.0, 25.0), (12.5, 0.0), (12.5, 25.0),
    (25.0, 0.0), (12.5, 0.0), (12.5, 25.0), (25.0, 25.0), (25.0, 0.0),
)  # fmt: skip

_MINSTD_MULTIPLIER = 48271
_MINSTD_MODULUS = 2**31 - 1


def draw_levels(seed: int, n_steps: int, levels: Sequence[T]) -> tuple[T, ...]:
    """Draw ``n_steps`` levels with no consecutive repeat (MINSTD generator, see module doc)."""
    if not 0 < seed < _MINSTD_MODULUS or n_steps < 1 or len(levels) < 2:
        raise ControlConfigError(
            f"draw_levels: need 0 < seed < 2^31-1 (got {seed}), n_steps >= 1 (got {n_steps}) "
            f"and >= 2 levels (got {len(levels)})"
        )
    state, drawn = seed, []
    for _ in range(n_steps):
        state = (_MINSTD_MULTIPLIER * state) % _MINSTD_MODULUS
        candidates = [level for level in levels if not drawn or level != drawn[-1]]
        drawn.append(candidates[state % len(candidates)])
    return tuple(drawn)


class StepWindow(NamedTuple):
    """Time window of one step (for metrics: transient = first half, steady = second half)."""

    index: int
    start_s: float
    mid_s: float
    end_s: float
    value: tuple[float, ...]  #: reference value(s), rad

    @property
    def transient_s(self) -> tuple[float, float]:
        """``[start, mid)``: the first half of the step."""
        return self.start_s, self.mid_s

    @property
    def steady_s(self) -> tuple[float, float]:
        """``[mid, end)``: the second half of the step (steady state in the seed's metric)."""
        return self.mid_s, self.end_s


@dataclass(frozen=True)
class ReferenceSequence:
    """A piecewise-constant reference: step ``k`` holds ``values[k]`` for ``durations_s[k]``.

    Attributes:
        values: Step values, one tuple of ``len(names)`` components per step, rad.
        durations_s: Step durations, s (> 0 each).
        names: Component names (``("position",)`` or ``("u", "v")``).

    Before ``t = 0`` the first value is returned; from the end on, the last value is held and
    :meth:`finished` is True.
    """

    values: tuple[tuple[float, ...], ...]
    durations_s: tuple[float, ...]
    names: tuple[str, ...] = ("position",)

    def __post_init__(self) -> None:
        values = np.asarray(self.values, dtype=float)
        durations = np.asarray(self.durations_s, dtype=float)
        if (
            values.ndim != 2
            or values.shape != (durations.size, len(self.names))
            or durations.size == 0
        ):
            raise ControlConfigError(
                f"ReferenceSequence: values shape {values.shape} must be (n_steps, {len(self.names)}) "
                f"with n_steps = len(durations_s) = {durations.size} >= 1"
            )
        if not (
            np.all(np.isfinite(values)) and np.all(np.isfinite(durations)) and np.all(durations > 0)
        ):
            raise ControlConfigError(
                "ReferenceSequence: values must be finite and durations finite and > 0"
            )
        object.__setattr__(self, "values", tuple(tuple(float(x) for x in row) for row in values))
        object.__setattr__(self, "durations_s", tuple(float(d) for d in durations))
        ends = np.cumsum(durations)
        ends.flags.writeable = False
        object.__setattr__(self, "_ends_s", ends)

    @property
    def total_duration_s(self) -> float:
        """Sum of the step durations, s."""
        return float(self._ends_s[-1])  # type: ignore[attr-defined]

    def step_index(self, t_s: ArrayLike) -> NDArray[np.int64]:
        """Index of the step active at ``t_s`` (clipped to the first/last step)."""
        t = np.asarray(t_s, dtype=float)
        if not np.all(np.isfinite(t)):
            raise ControlError(f"ReferenceSequence: time {t_s!r} must be finite")
        index = np.searchsorted(self._ends_s, t, side="right")  # type: ignore[attr-defined]
        return np.minimum(index, len(self.durations_s) - 1)

    def sample(self, t_s: ArrayLike) -> FloatArray:
        """Reference at ``t_s``: shape (n_components,) for a scalar time, (m, n) for m times, rad."""
        return np.asarray(self.values)[self.step_index(t_s)]

    def finished(self, t_s: float) -> bool:
        """True once ``t_s`` has reached the end of the last step."""
        return bool(t_s >= self.total_duration_s)

    def windows(self) -> tuple[StepWindow, ...]:
        """The step boundaries, for transient/steady-state metrics."""
        starts = np.concatenate(([0.0], self._ends_s[:-1]))  # type: ignore[attr-defined]
        return tuple(
            StepWindow(k, float(s), float(s + d / 2.0), float(s + d), self.values[k])
            for k, (s, d) in enumerate(zip(starts, self.durations_s, strict=True))
        )

    def repeated(self, times: int) -> ReferenceSequence:
        """The sequence played ``times`` times in a row (the bellows protocol used 3)."""
        if isinstance(times, bool) or not isinstance(times, int) or times < 1:
            raise ControlConfigError(
                f"ReferenceSequence.repeated: times = {times!r} must be an integer >= 1"
            )
        return ReferenceSequence(self.values * times, self.durations_s * times, self.names)


class BellowsLoadCase(enum.Enum):
    """Load cases of the bellows protocol (Ch VI §6.4.3)."""

    NO_LOAD_0KG = "0kg"
    LOAD_9KG = "9kg"


def revolute_protocol_sequence(
    step_duration_s: float = PROTOCOL_STEP_DURATION_S,
) -> ReferenceSequence:
    """The frozen 21-step ±30° joint-angle protocol (rad), 10 s per step by default."""
    values = tuple((math.radians(v),) for v in REVOLUTE_STEPS_DEG)
    return ReferenceSequence(values, (step_duration_s,) * len(values))


def bellows_protocol_sequence(
    load: BellowsLoadCase, step_duration_s: float = PROTOCOL_STEP_DURATION_S
) -> ReferenceSequence:
    """The frozen ten-step (u, v) protocol for a load case (rad); ``.repeated(3)`` as in the seed."""
    steps = BELLOWS_STEPS_0KG_DEG if load is BellowsLoadCase.NO_LOAD_0KG else BELLOWS_STEPS_9KG_DEG
    values = tuple((math.radians(u), math.radians(v)) for u, v in steps)
    return ReferenceSequence(values, (step_duration_s,) * len(values), ("u", "v"))


#: Component names of the step kinds a YAML file may use.
_KINDS: frozenset[tuple[str, ...]] = frozenset({("position",), ("u", "v")})


class _StepParser:
    """Parses and validates the steps of one YAML file, naming file and key in errors."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, key: str, problem: str) -> ReferenceFileError:
        return ReferenceFileError(f"reference file '{self.path}': {key}: {problem}")

    def number(self, key: str, value: Any) -> float:
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not math.isfinite(value)
        ):
            raise self.fail(key, f"{value!r} must be a finite number")
        return float(value)

    def angle(self, where: str, step: Mapping[str, Any], name: str) -> float:
        present = [unit for unit in ("rad", "deg") if f"{name}_{unit}" in step]
        if len(present) != 1:
            raise self.fail(where, f"give exactly one of {name}_rad or {name}_deg")
        key = f"{name}_{present[0]}"
        value = self.number(f"{where}.{key}", step[key])
        return value if present[0] == "rad" else math.radians(value)

    def kind(self, where: str, step: Mapping[str, Any]) -> tuple[str, ...]:
        stems = tuple(sorted({key.rsplit("_", 1)[0] for key in step if key != "duration_s"}))
        if stems not in _KINDS:
            raise self.fail(
                where,
                f"keys {sorted(step)} must be position_rad|position_deg or u_*/v_* plus duration_s",
            )
        allowed = {f"{s}_{u}" for s in stems for u in ("rad", "deg")} | {"duration_s"}
        unknown = sorted(set(step) - allowed)
        if unknown:
            raise self.fail(where, f"unknown keys {unknown}; allowed: {sorted(allowed)}")
        return stems

    def step(self, index: int, step: Any) -> tuple[tuple[str, ...], tuple[float, ...], float]:
        where = f"steps[{index}]"
        if not isinstance(step, Mapping):
            raise self.fail(where, f"must be a mapping, got {type(step).__name__}")
        kind = self.kind(where, step)
        if "duration_s" not in step:
            raise self.fail(where, "duration_s is missing")
        duration = self.number(f"{where}.duration_s", step["duration_s"])
        if duration <= 0.0:
            raise self.fail(f"{where}.duration_s", f"{duration!r} must be > 0 (seconds)")
        return kind, tuple(self.angle(where, step, name) for name in kind), duration


def _read_yaml(path: Path) -> Any:
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise ReferenceFileError(
            f"reference file '{path}': cannot be read ({err.strerror})"
        ) from err
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise ReferenceFileError(f"reference file '{path}': invalid YAML ({err})") from err


def _steps_and_repeat(parser: _StepParser, document: Any) -> tuple[list[Any], int]:
    if isinstance(document, list):
        return document, 1
    if not isinstance(document, Mapping) or "steps" not in document:
        raise parser.fail("<top level>", "must be a list of steps or a mapping with a 'steps' list")
    unknown = sorted(set(document) - {"steps", "repeat"})
    if unknown:
        raise parser.fail("<top level>", f"unknown keys {unknown}; allowed: ['repeat', 'steps']")
    repeat = document.get("repeat", 1)
    if isinstance(repeat, bool) or not isinstance(repeat, int) or repeat < 1:
        raise parser.fail("repeat", f"{repeat!r} must be an integer >= 1")
    if not isinstance(document["steps"], list):
        raise parser.fail("steps", "must be a list")
    return document["steps"], repeat


def load_reference_yaml(path: str | Path) -> ReferenceSequence:
    """Load a reference sequence from YAML (schema in the module docstring).

    Raises:
        ReferenceFileError: The file is missing, unreadable, not YAML or breaks the schema; the
            message names the file and the offending key.
    """
    parser = _StepParser(Path(path))
    steps, repeat = _steps_and_repeat(parser, _read_yaml(parser.path))
    if not steps:
        raise parser.fail("steps", "is empty; give at least one step")
    parsed = [parser.step(i, step) for i, step in enumerate(steps)]
    kinds = {kind for kind, _, _ in parsed}
    if len(kinds) != 1:
        raise parser.fail("steps", f"mixes step kinds {sorted(kinds)}; use one kind per file")
    names = kinds.pop()
    sequence = ReferenceSequence(
        tuple(v for _, v, _ in parsed), tuple(d for _, _, d in parsed), names
    )
    return sequence.repeated(repeat)
