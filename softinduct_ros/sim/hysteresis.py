"""Rate-independent sensor hysteresis: the 2-D play (backlash, vector stop) operator.

The output ``y`` follows the input ``x`` only once they are more than the radius ``w`` apart: it
stays put while ``|x - y| <= w`` and is otherwise dragged along to distance ``w`` behind ``x``,

    y_{k+1} = y_k                                        if |x_{k+1} - y_k| <= w
    y_{k+1} = x_{k+1} + w (y_k - x_{k+1}) / |y_k - x_{k+1}|   otherwise

In one dimension this is the classic backlash: a reversal moves ``x`` by ``2 w`` before ``y``
moves, so a slow up-and-down sweep traces a loop of width ``2 w``. The bellows bed uses it
between a half's true rotation vector and the one its coil windings see (wire on elastomer
convolutions lags and slips): a single-valued calibration polynomial cannot model it.
"""

from __future__ import annotations

import math

__all__ = ["vector_play"]


def vector_play(seen_u: float, seen_v: float, true_u: float, true_v: float, radius: float) -> tuple[float, float]:
    """The play operator's new output ``(u, v)`` for input ``(true_u, true_v)`` (module docstring).

    Python floats, for the beds' per-step path.

    Args:
        seen_u, seen_v: output before the update (the operator's state).
        true_u, true_v: new input.
        radius: play radius ``w`` (same unit), >= 0; 0 returns the input.

    Returns:
        The output, within ``radius`` of the input.
    """
    du, dv = seen_u - true_u, seen_v - true_v
    distance = math.hypot(du, dv)
    if distance <= radius:
        return seen_u, seen_v
    scale = radius / distance
    return true_u + scale * du, true_v + scale * dv
