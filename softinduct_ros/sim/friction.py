"""Hysteretic friction: the elastic-plastic play element (Prandtl / Maxwell-slip, one element).

The friction force sticks elastically with stiffness ``k`` until it reaches the sliding limit
``F_c``, then slides at ``F_c``; reversing the motion sticks again. For a slowly reversing input
this traces a hysteresis loop of width ``2 F_c`` in force, like the braid and spine friction
behind the pressure-angle hysteresis of the seed's continuum manipulator (Fig 5.15). The update
is unconditionally stable at any time step (no stiff ODE):

    F_{k+1} = clip(F_k + k dx, -F_c, F_c)

:func:`play_friction` is vectorised; :func:`play_friction_scalar` is the same update on Python floats for
the beds' per-step path. ``F_c`` may change from step to step (e.g. proportional to load).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["play_friction", "play_friction_scalar"]


def play_friction(
    force: ArrayLike, displacement_increment: ArrayLike, stiffness: ArrayLike, limit: ArrayLike
) -> NDArray[np.float64]:
    """New friction force after a displacement increment (N or N m; opposes the motion).

    Args:
        force: friction force before the increment (the element's state).
        displacement_increment: motion since the last update (m or rad).
        stiffness: pre-sliding stiffness (N/m or N m/rad), > 0.
        limit: sliding (Coulomb) force, >= 0.

    Returns:
        The updated force, in ``[-limit, limit]``; positive opposes positive motion.
    """
    limit_array = np.asarray(limit, dtype=float)
    trial = np.asarray(force, dtype=float) + np.multiply(stiffness, displacement_increment)
    return np.maximum(np.minimum(trial, limit_array), -limit_array)


def play_friction_scalar(force: float, displacement_increment: float, stiffness: float, limit: float) -> float:
    """:func:`play_friction` of one element on Python floats (same operations, same result)."""
    trial = force + stiffness * displacement_increment
    return max(min(trial, limit), -limit)
