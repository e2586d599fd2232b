"""The play friction element: bounded, and a hysteresis loop of width 2 F_c."""

from __future__ import annotations

from softinduct_ros.sim.friction import play_friction


def test_force_never_exceeds_the_limit() -> None:
    assert play_friction(0.9, 10.0, 100.0, 1.0) == 1.0


def test_reversal_traces_a_loop_of_twice_the_limit() -> None:
    force, forward, backward = 0.0, [], []
    for _ in range(100):
        force = play_friction(force, 0.01, 1000.0, 0.5)
        forward.append(float(force))
    for _ in range(100):
        force = play_friction(force, -0.01, 1000.0, 0.5)
        backward.append(float(force))
    assert forward[50] - backward[49] == 1.0
