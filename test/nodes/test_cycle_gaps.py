"""CycleGaps: the gaps between a periodic cycle's calls, late ones counted."""

from __future__ import annotations

import pytest

from softinduct_ros.nodes.cycle_gaps import CycleGaps


def test_gaps_above_the_bound_are_late_and_the_longest_is_reported_once() -> None:
    gaps = CycleGaps(late_after_s=0.05)
    assert gaps.tick(10.000) is None  # the first call has no gap
    assert gaps.tick(10.004) is None
    assert gaps.tick(11.004) == pytest.approx(1.0)  # a 1 s stall
    assert gaps.tick(11.008) is None
    assert gaps.late_cycles == 1
    assert gaps.take_longest() == pytest.approx(1.0)
    assert gaps.take_longest() == 0.0  # reported: starts over
    assert gaps.tick(11.012) is None and gaps.take_longest() == pytest.approx(0.004)


def test_a_gap_equal_to_the_bound_is_on_time() -> None:
    gaps = CycleGaps(late_after_s=0.5)
    gaps.tick(0.0)
    assert gaps.tick(0.5) is None and gaps.late_cycles == 0


@pytest.mark.parametrize("bound", [0.0, -1.0, float("nan")])
def test_the_bound_must_be_positive(bound: float) -> None:
    with pytest.raises(ValueError, match="late_after_s"):
        CycleGaps(bound)
