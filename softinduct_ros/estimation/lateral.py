"""Lateral displacement of the bellows joint's distal plate from the two halves (seed §6.3.4, §6.4.2).

The seed's "split-joint" estimate (§6.3.4, Fig 6.3, Fig 6.10): each half's bending ``(u_h, v_h)``
comes from that half's circuits through the Table 6.3 calibration (§6.4.1); the halves are
composed as two constant-curvature sections of ``h/2`` each, ``g(u_b, v_b, h/2) g(u_a, v_a, h/2)``
(Eq 6.2), and the plate's displacement is the translation column of that pose (``x`` towards
bellows 1, ``y`` towards bellows 2, §6.3.1). A level but displaced joint bends one half against
the other (Fig 6.10), which this composition sees.

The orientation-only estimate the seed compares against (§6.4.2, "the lateral displacement
predicted by the IMU ... assumes the joint has a constant curvature across its entire length")
is the translation of ``g(u, v, h)`` (Eq 6.2) for the measured tip rotation vector ``(u, v)``
(Eq 6.1): it tends to zero as the plate levels, whatever the real displacement (the seed's IMU
missed the 14 mm by 14.1 mm; the split-joint estimate by 1.27 mm, Table 6.4).

How well the split-joint estimate does depends on the per-half calibration targets
(:mod:`softinduct_ros.estimation.halves`): the seed's IMU split ``u_a = u_b = u_imu / 2`` biases
each half's map wherever the halves bent unevenly during the calibration.

Pure vectorised functions; angles in rad, lengths in m.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.estimation.halves import plate_pose
from softinduct_ros.models.bellows import SEED_JOINT, section_transform

__all__ = ["constant_curvature_offset_m", "split_joint_offset_m"]

FloatArray = NDArray[np.float64]


def split_joint_offset_m(u_a: ArrayLike, v_a: ArrayLike, u_b: ArrayLike, v_b: ArrayLike,
                         cable_length_m: float = SEED_JOINT.cable_length_m) -> FloatArray:
    """Plate displacement ``(x, y)`` (m) from both halves' bending (§6.4.2, Eq 6.2 composed).

    Args:
        u_a, v_a: distal half ``a``'s rotation-vector components (rad, Eq 6.1), shape (N,) or scalar.
        u_b, v_b: proximal half ``b``'s (rad), broadcastable with the above.
        cable_length_m: cable length ``h`` (m); each half spans ``h/2``.

    Returns:
        ``(..., 2)``: x (towards bellows 1) and y (towards bellows 2) of the distal plate (m).
    """
    halves = np.stack(np.broadcast_arrays(*(np.asarray(q, dtype=float) for q in (u_a, v_a, u_b, v_b))), axis=-1)
    return plate_pose(halves, cable_length_m)[..., :2, 3]


def constant_curvature_offset_m(u: ArrayLike, v: ArrayLike,
                                cable_length_m: float = SEED_JOINT.cable_length_m) -> FloatArray:
    """Plate displacement ``(x, y)`` (m) implied by the tip orientation alone (Eq 6.2 over ``h``).

    Args:
        u, v: tip rotation-vector components (rad, Eq 6.1), e.g. the IMU's, shape (N,) or scalar.
        cable_length_m: cable length ``h`` (m).

    Returns:
        ``(..., 2)``: x and y (m): ``(-gamma h v, gamma h u)`` of Eq 6.2.
    """
    return section_transform(u, v, cable_length_m)[..., :2, 3]
