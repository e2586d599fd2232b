"""Per-half calibration targets of the bellows joint from a measured tip pose (seed §6.3.4, §6.4.1, Eq 6.2).

The Table 6.3 polynomials map each half's circuits to that half's bending ``(u_h, v_h)`` (Eq 6.1),
so their calibration needs per-half targets. Two ways to get them from the instruments:

- :attr:`HalfTargets.IMU_SPLIT`, the seed's (§6.4.1): ``u_a = u_b = u_imu / 2``,
  ``v_a = v_b = v_imu / 2``, the IMU's tip orientation read as one constant-curvature section.
  Exact when both halves bend alike; biased when they do not (an end mass on the 38 cm arm
  bends the halves unevenly), and then each half's polynomial learns a biased map: the
  split-joint lateral estimate of §6.4.2 inherits the bias.
- :attr:`HalfTargets.POSE` (ours): the tip pose measured by the IMU (orientation) *and* a
  motion-capture marker on the distal plate (position, as the seed's §6.4.2 Optitrack) fixes
  both halves: the plate pose is ``g(u_b, v_b, h/2) g(u_a, v_a, h/2)`` (Eq 6.2), five measured
  components (tip axis: 2, position: 3) for four unknowns. :func:`halves_from_pose` solves them
  per sample by weighted Gauss-Newton (vectorised over the samples), started from the IMU split.

The problem is well posed down to the straight joint: to first order the tip axis gives
``u_a + u_b`` and ``v_a + v_b`` while the plate position gives ``x = h/2 (v_a/2 + 3 v_b/2)``,
``y = -h/2 (u_a/2 + 3 u_b/2)``, so the Jacobian keeps full rank at ``theta = 0``; residuals are
taken on the tip axis and the position (never on a rotation vector extracted from them, whose
``1 / sinc`` is what degenerates near straight). Each measured component is weighted by its
noise; the one redundant component gives a consistency residual, and samples whose residual
exceeds ``max_residual_sigma`` (a marker glitch, instruments out of step) get NaN targets, as
do samples that did not converge or had a non-finite input.

Pure vectorised numpy; angles in rad, lengths in m; positions in the joint's base frame of Eq 6.2
(origin at the proximal plate's centre, z along the straight cable, x towards bellows 1).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.estimation.bellows import BELLOWS_TARGETS
from softinduct_ros.estimation.errors import EstimationConfigError
from softinduct_ros.models.bellows import SEED_JOINT, section_transform

__all__ = [
    "HalfTargets",
    "HalvesSolution",
    "PoseSolverConfig",
    "calibration_halves",
    "halves_from_pose",
    "imu_split_halves",
    "plate_pose",
]

FloatArray = NDArray[np.float64]

_FD_STEP_RAD = 1e-7
_MAX_STEP_RAD = 0.2


class HalfTargets(enum.Enum):
    """Where the per-half calibration targets come from (module docstring)."""

    IMU_SPLIT = "imu-split"
    POSE = "pose"


@dataclass(frozen=True)
class PoseSolverConfig:
    """Settings of :func:`halves_from_pose`.

    Attributes:
        cable_length_m: cable length ``h`` (m); each half spans ``h/2``.
        orientation_noise_rad: noise of the measured tip axis per component (rad; the bed's IMU:
            0.05 deg assumed, the seed gives none).
        position_noise_m: noise of the measured plate position per axis (m; 0.2 mm assumed for the
            Optitrack V120 Trio of §6.4.2).
        max_iterations: Gauss-Newton iterations at most.
        tolerance_rad: converged when the largest step of a sample is below this (rad).
        max_residual_sigma: samples whose RMS weighted residual exceeds this many noise SDs are rejected.
    """

    cable_length_m: float = SEED_JOINT.cable_length_m
    orientation_noise_rad: float = math.radians(0.05)
    position_noise_m: float = 0.2e-3
    max_iterations: int = 30
    tolerance_rad: float = 1e-9
    max_residual_sigma: float = 10.0

    def __post_init__(self) -> None:
        positive = {"cable_length_m": self.cable_length_m, "orientation_noise_rad": self.orientation_noise_rad,
                    "position_noise_m": self.position_noise_m, "tolerance_rad": self.tolerance_rad,
                    "max_residual_sigma": self.max_residual_sigma}
        for name, value in positive.items():
            if not (math.isfinite(value) and value > 0.0):
                raise EstimationConfigError(f"PoseSolverConfig.{name} must be a finite value > 0, got {value}")
        if self.max_iterations < 1:
            raise EstimationConfigError(f"PoseSolverConfig.max_iterations must be >= 1, got {self.max_iterations}")


class HalvesSolution(NamedTuple):
    """Per-sample half bending solved from the tip pose.

    Attributes:
        halves_rad: ``(N, 4)`` ``u_a, v_a, u_b, v_b`` (rad), NaN where rejected.
        residual_sigma: ``(N,)`` RMS of the weighted residual (noise SDs) at the solution (NaN: input not finite).
        converged: ``(N,)`` the iteration met ``tolerance_rad``.
    """

    halves_rad: FloatArray
    residual_sigma: FloatArray
    converged: NDArray[np.bool_]

    @property
    def valid(self) -> NDArray[np.bool_]:
        """Samples with finite targets."""
        return np.all(np.isfinite(self.halves_rad), axis=1)


def plate_pose(halves_rad: ArrayLike, cable_length_m: float = SEED_JOINT.cable_length_m) -> FloatArray:
    """Distal plate pose ``g(u_b, v_b, h/2) g(u_a, v_a, h/2)`` (Eq 6.2) per sample.

    Args:
        halves_rad: ``(..., 4)`` ``u_a, v_a, u_b, v_b`` (rad).
        cable_length_m: ``h`` (m).

    Returns:
        ``(..., 4, 4)`` homogeneous transforms (base frame).
    """
    q = np.asarray(halves_rad, dtype=float)
    half = cable_length_m / 2.0
    return section_transform(q[..., 2], q[..., 3], half) @ section_transform(q[..., 0], q[..., 1], half)


def imu_split_halves(u_imu_rad: ArrayLike, v_imu_rad: ArrayLike) -> FloatArray:
    """The seed's targets ``u_a = u_b = u_imu / 2``, ``v_a = v_b = v_imu / 2`` (§6.4.1), ``(N, 4)`` (rad)."""
    u, v = np.broadcast_arrays(np.asarray(u_imu_rad, dtype=float) / 2.0, np.asarray(v_imu_rad, dtype=float) / 2.0)
    return np.stack([u, v, u, v], axis=-1)


def _weighted_measurement(pose: FloatArray, config: PoseSolverConfig) -> FloatArray:
    """``(N, 6)``: tip axis / orientation noise and plate position / position noise."""
    return np.concatenate([pose[:, :3, 2] / config.orientation_noise_rad, pose[:, :3, 3] / config.position_noise_m],
                          axis=1)


def _shifted_sections(u: FloatArray, v: FloatArray, half_m: float) -> FloatArray:
    """``(3, N, 4, 4)``: ``g(u, v)``, ``g(u + d, v)``, ``g(u, v + d)`` of one half (Eq 6.2)."""
    d = _FD_STEP_RAD
    return section_transform(np.stack([u, u + d, u]), np.stack([v, v, v + d]), half_m)


def _gauss_newton_step(q: FloatArray, target: FloatArray, config: PoseSolverConfig) -> FloatArray:
    """One Gauss-Newton step ``(N, 4)`` for every sample (forward-difference Jacobian, clipped)."""
    half = config.cable_length_m / 2.0
    g_a, g_b = _shifted_sections(q[:, 0], q[:, 1], half), _shifted_sections(q[:, 2], q[:, 3], half)
    poses = np.concatenate([g_b[0] @ g_a, g_b[1:] @ g_a[0]])  # base, d u_a, d v_a, d u_b, d v_b
    measured = _weighted_measurement(poses.reshape(-1, 4, 4), config).reshape(5, len(q), 6)
    residual = measured[0] - target
    jacobian = np.moveaxis((measured[1:] - measured[0]) / _FD_STEP_RAD, 0, 2)
    normal = np.einsum("nmi,nmj->nij", jacobian, jacobian)
    gradient = np.einsum("nmi,nm->ni", jacobian, residual)
    step = -np.linalg.solve(normal + 1e-12 * np.eye(4), gradient[..., None])[..., 0]
    return np.clip(step, -_MAX_STEP_RAD, _MAX_STEP_RAD)


def _iterate(q: FloatArray, target: FloatArray, config: PoseSolverConfig) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Gauss-Newton from ``q`` (N, 4) until every sample's step is below the tolerance: ``(q, converged)``."""
    converged, active = np.zeros(len(q), dtype=bool), np.arange(len(q))
    for _ in range(config.max_iterations):
        step = _gauss_newton_step(q[active], target[active], config)
        q[active] += step
        done = np.max(np.abs(step), axis=1) < config.tolerance_rad
        converged[active[done]] = True
        active = active[~done]
        if active.size == 0:
            break
    return q, converged


def halves_from_pose(u_imu_rad: ArrayLike, v_imu_rad: ArrayLike, plate_position_m: ArrayLike,
                     config: PoseSolverConfig = PoseSolverConfig()) -> HalvesSolution:
    """Both halves' bending from the measured tip orientation and plate position (Eq 6.2 inverted).

    Args:
        u_imu_rad, v_imu_rad: the tip orientation as one constant-curvature rotation vector (the
            IMU's reading, §6.4.1), shape (N,) (rad).
        plate_position_m: distal plate position in the base frame, shape (N, 3) (m).
        config: noise weights, iteration limits, rejection threshold.

    Returns:
        The solution (module docstring): rejected samples are NaN.

    Raises:
        EstimationConfigError: the shapes do not match.
    """
    u, v = np.asarray(u_imu_rad, dtype=float).reshape(-1), np.asarray(v_imu_rad, dtype=float).reshape(-1)
    position = np.asarray(plate_position_m, dtype=float)
    if u.shape != v.shape or position.shape != (u.size, 3):
        raise EstimationConfigError(f"halves_from_pose needs u, v of shape (N,) and positions (N, 3); got "
                                    f"{u.shape}, {v.shape}, {position.shape}")
    halves, sigma = np.full((u.size, 4), np.nan), np.full(u.size, np.nan)
    converged = np.zeros(u.size, dtype=bool)
    rows = np.flatnonzero(np.isfinite(u) & np.isfinite(v) & np.all(np.isfinite(position), axis=1))
    measured = section_transform(u[rows], v[rows], config.cable_length_m)
    measured[:, :3, 3] = position[rows]
    target = _weighted_measurement(measured, config)
    q, converged[rows] = _iterate(imu_split_halves(u[rows], v[rows]), target, config)
    residual = _weighted_measurement(plate_pose(q, config.cable_length_m), config) - target
    sigma[rows] = np.sqrt(np.mean(residual**2, axis=1))
    accept = converged[rows] & (sigma[rows] <= config.max_residual_sigma)
    halves[rows[accept]] = q[accept]
    return HalvesSolution(halves, sigma, converged)


def calibration_halves(kind: HalfTargets, u_imu_rad: ArrayLike, v_imu_rad: ArrayLike,
                       plate_position_m: ArrayLike | None = None,
                       config: PoseSolverConfig = PoseSolverConfig()) -> dict[str, FloatArray]:
    """The Table 6.3 calibration targets ``u_a, v_a, u_b, v_b`` (rad, each (N,)) of ``kind``.

    The one target derivation shared by the in-process checks and ``softinduct calibrate``.

    Args:
        kind: :attr:`HalfTargets.IMU_SPLIT` (the seed's, §6.4.1) or :attr:`HalfTargets.POSE`.
        u_imu_rad, v_imu_rad: the IMU's tip rotation vector, (N,) (rad).
        plate_position_m: (N, 3) plate position (m); required for ``POSE``.
        config: the pose solver's settings (``POSE``).

    Raises:
        EstimationConfigError: ``POSE`` without positions, or mismatched shapes.
    """
    if kind is HalfTargets.IMU_SPLIT:
        halves = imu_split_halves(u_imu_rad, v_imu_rad).reshape(-1, 4)
    elif plate_position_m is None:
        raise EstimationConfigError("pose-derived half targets need the plate position (motion capture x, y, z); "
                                    "record it or use the IMU split")
    else:
        halves = halves_from_pose(u_imu_rad, v_imu_rad, plate_position_m, config).halves_rad
    return {name: halves[:, k] for k, name in enumerate(BELLOWS_TARGETS)}
