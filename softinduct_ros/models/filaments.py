"""Inductance of circuits of piecewise-straight round wires (partial-inductance / Neumann method).

The seed computed Smart Braid inductances with FastHenry2 (§3.4.1). This module is the numerical
model that replaces it: every wire ("path") is a polyline of straight segments, and the partial
inductance between segments ``i`` and ``j`` is the Neumann integral

    M_ij = mu0 / (4 pi) (t_i . t_j) int_i int_j ds dt / |r_i(s) - r_j(t)|

(``t`` the unit directions). Its inner integral over segment ``j`` is done in closed form
(``asinh(x1 / rho) - asinh(x0 / rho)``, written without cancellation), the outer one with
Gauss-Legendre quadrature: a high order for near pairs (midpoints closer than
``near_distance_factor`` segment lengths), a low order for the far field, where the integrand
is smooth.

Finite wire radius ``a`` (thin-wire approximation, ``a`` much smaller than the radius of
curvature and than the distance to other wires):

- Self term of a segment of length ``l`` (exact mutual inductance of two parallel filaments of
  length ``l`` a distance ``a`` apart, plus the internal inductance):
  ``L_self = mu0 / (2 pi) [l asinh(l / a) - sqrt(l^2 + a^2) + a + Y l / 2]``, which tends to
  Eq 3.1 ``mu0 l / (2 pi) [ln(2 l / a) - 1 + Y / 2]`` for ``l >> a``; ``Y = 0.5`` for uniform
  current (DC), ``Y -> 0`` when the skin effect dominates.
- Pairs of segments of the same wire whose distance is at least half their distance along the
  wire (the wire does not fold back between them: neighbouring segments, a whole circle, but not
  the next turn of a coil) use the kernel ``1 / sqrt(|r_i - r_j|^2 + a^2)``: the axis against a
  filament on the wire surface, the same model as the self term. That makes the sum consistent (splitting a straight
  segment in two leaves its inductance unchanged) and gives the thin-wire loop inductance
  ``mu0 R (ln(8 R / a) - 2 + Y / 2)`` for a circle. All other pairs, including different wires,
  use the bare centre-line kernel (the mutual inductance of two round wires with uniform current
  is that of their axes), except interwoven wires drawn on one surface, whose kernel is
  regularised with their contact distance (``contact_m`` of :func:`filament_paths`).

Circuits: each path is a branch; :func:`network_inductance` connects branches in parallel groups
and the groups in series, with ideal (zero-impedance) junctions and currents split by the
inductance matrix alone (``omega L >> R``).

All lengths in m, inductances in H.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from softinduct_ros.models.errors import ModelError

__all__ = [
    "DEFAULT_QUADRATURE",
    "MU0_H_PER_M",
    "UNIFORM_CURRENT_Y",
    "FilamentPaths",
    "Quadrature",
    "branch_inductance_matrix",
    "branch_inductance_rows",
    "filament_paths",
    "internal_inductance_h",
    "loop_inductance",
    "network_inductance",
    "partial_inductance_rows",
    "segment_self_inductance",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

MU0_H_PER_M: float = 4e-7 * np.pi
"""Permeability of vacuum as the seed uses it (§3.4.1), H/m."""

UNIFORM_CURRENT_Y: float = 0.5
"""Current-distribution factor ``Y`` of Eq 3.1 for a uniform (DC) current density."""

_REGULARIZED_CHORD_FRACTION = 0.5
"""Same-wire pairs whose chord is at least this fraction of their arc use the regularised kernel."""

_PAIR_CHUNK = 65536
"""Segment pairs evaluated per vectorised batch (bounds temporary memory to tens of MB)."""


@dataclass(frozen=True)
class Quadrature:
    """Gauss-Legendre orders of the outer Neumann integral.

    Attributes:
        near_order: order for pairs whose midpoints are closer than ``near_distance_factor``
            times the longer segment (always including adjacent segments).
        far_order: order for all other pairs.
        near_distance_factor: near/far threshold in segment lengths.
    """

    near_order: int = 16
    far_order: int = 2
    near_distance_factor: float = 3.0

    def __post_init__(self) -> None:
        if self.near_order < 1 or self.far_order < 1:
            raise ModelError(
                f"quadrature orders must be >= 1, got near {self.near_order}, far {self.far_order}"
            )
        if not self.near_distance_factor > 0.0:
            raise ModelError(
                f"near_distance_factor must be > 0, got {self.near_distance_factor}"
            )


DEFAULT_QUADRATURE = Quadrature()
"""Default orders: near 16, far 2 (within 1e-6 of near 32 / far 8 for the seed's Smart Braid)."""


@dataclass(frozen=True)
class FilamentPaths:
    """Segments of a set of wires, flattened; build with :func:`filament_paths`.

    Attributes:
        starts_m, ends_m: segment end points, ``(N, 3)``.
        path_index: wire of each segment, ``(N,)``.
        position: index of each segment within its wire, ``(N,)``.
        path_segments: segments per wire, ``(P,)``.
        closed: whether each wire is a closed loop (last point equals first), ``(P,)``.
        wire_radius_m: conductor radius of each wire, ``(P,)``.
        contact_m: distance added in quadrature between the axes of two different wires,
            ``(P, P)``, zero on the diagonal (see :func:`filament_paths`).
    """

    starts_m: FloatArray
    ends_m: FloatArray
    path_index: IntArray
    position: IntArray
    path_segments: IntArray
    closed: NDArray[np.bool_]
    wire_radius_m: FloatArray
    contact_m: FloatArray

    @property
    def lengths_m(self) -> FloatArray:
        """Segment lengths, ``(N,)``."""
        return np.linalg.norm(self.ends_m - self.starts_m, axis=1)


def _polyline(index: int, points: ArrayLike) -> FloatArray:
    array = np.asarray(points, dtype=float)
    if array.ndim != 2 or array.shape[1] != 3 or array.shape[0] < 2:
        raise ModelError(f"path {index} must be an (n >= 2, 3) array of points, got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ModelError(f"path {index} has non-finite coordinates")
    if np.any(np.linalg.norm(np.diff(array, axis=0), axis=1) == 0.0):
        raise ModelError(f"path {index} has a zero-length segment (repeated point)")
    return array


def filament_paths(
    paths: Sequence[ArrayLike], wire_radius_m: ArrayLike, contact_m: ArrayLike = 0.0
) -> FilamentPaths:
    """Flatten polylines into segments.

    Args:
        paths: one ``(K + 1, 3)`` array of points per wire, in the direction of the current; a
            wire whose last point equals its first is a closed loop.
        wire_radius_m: conductor radius, one value or one per wire (m, > 0).
        contact_m: for interwoven wires drawn on one surface, the axis distance where they cross
            (one insulated wire diameter), scalar or ``(P, P)``: their mutual kernel becomes
            ``1 / sqrt(r^2 + c^2)``, exact where they touch and negligible (``c^2 / 2 r^2``)
            away from the crossings. Default 0 (bare kernel); the diagonal is ignored.

    Raises:
        ModelError: a path is malformed, a radius is not > 0 or a contact distance is < 0.
    """
    polylines = [_polyline(i, p) for i, p in enumerate(paths)]
    if not polylines:
        raise ModelError("at least one path is needed")
    radii = np.broadcast_to(np.asarray(wire_radius_m, dtype=float), (len(polylines),)).copy()
    if not np.all(radii > 0.0):
        raise ModelError(f"wire radius must be > 0 m, got {radii.min():g}")
    contact = np.broadcast_to(np.asarray(contact_m, dtype=float), (len(polylines),) * 2).copy()
    if not np.all(contact >= 0.0):
        raise ModelError(f"contact distance must be >= 0 m, got {contact.min():g}")
    np.fill_diagonal(contact, 0.0)
    closed = np.array([np.allclose(p[0], p[-1], rtol=0.0, atol=1e-12) for p in polylines])
    counts = np.array([p.shape[0] - 1 for p in polylines], dtype=np.int64)
    return FilamentPaths(
        starts_m=np.concatenate([p[:-1] for p in polylines]),
        ends_m=np.concatenate([p[1:] for p in polylines]),
        path_index=np.repeat(np.arange(len(polylines), dtype=np.int64), counts),
        position=np.concatenate([np.arange(c, dtype=np.int64) for c in counts]),
        path_segments=counts,
        closed=closed,
        wire_radius_m=radii,
        contact_m=contact,
    )


def internal_inductance_h(length_m: ArrayLike, current_distribution: float) -> FloatArray:
    """Internal inductance ``mu0 Y l / (4 pi)`` of a wire of length ``l`` (the ``Y/2`` of Eq 3.1)."""
    return MU0_H_PER_M / (4.0 * np.pi) * current_distribution * np.asarray(length_m, dtype=float)


def segment_self_inductance(
    length_m: ArrayLike, wire_radius_m: ArrayLike, current_distribution: float = UNIFORM_CURRENT_Y
) -> FloatArray:
    """Partial self-inductance of a straight round wire (Eq 3.1 without the ``l >> a`` limit).

    ``mu0 / (2 pi) [l asinh(l / a) - sqrt(l^2 + a^2) + a] + mu0 Y l / (4 pi)``.

    Args:
        length_m: segment length ``l`` (m).
        wire_radius_m: conductor radius ``a`` (m).
        current_distribution: ``Y`` of Eq 3.1 (0.5 uniform current, 0 at high frequency).

    Returns:
        Inductance (H), broadcast shape of the inputs.
    """
    length = np.asarray(length_m, dtype=float)
    radius = np.asarray(wire_radius_m, dtype=float)
    external = length * np.arcsinh(length / radius) - np.hypot(length, radius) + radius
    return MU0_H_PER_M / (2.0 * np.pi) * external + internal_inductance_h(length, current_distribution)


def _line_integral(
    points: FloatArray, starts: FloatArray, units: FloatArray, lengths: FloatArray,
    regularization_m2: FloatArray,
) -> FloatArray:
    """``int_0^l dt / sqrt(|s + t u - p|^2 + c)`` for points ``p`` and segments ``(s, u, l)``.

    Equal to ``asinh(x1 / rho) - asinh(x0 / rho)`` with ``x`` the axial coordinates of the
    segment ends relative to ``p`` and ``rho^2`` the squared distance from the line plus ``c``;
    mirrored so that the segment's midpoint lies ahead of ``p`` and evaluated with sums of
    positive terms only. Shapes broadcast; the last axis of the vectors is 3.
    """
    offset = starts - points
    x0 = np.einsum("...k,...k->...", offset, units)
    x1 = x0 + lengths
    rho2 = np.maximum(np.einsum("...k,...k->...", offset, offset) - x0 * x0, 0.0) + regularization_m2
    flip = x0 + x1 < 0.0
    near_x, far_x = np.where(flip, -x1, x0), np.where(flip, -x0, x1)
    near_r, far_r = np.sqrt(near_x * near_x + rho2), np.sqrt(far_x * far_x + rho2)
    with np.errstate(divide="ignore", invalid="ignore"):
        denominator = np.where(near_x >= 0.0, near_r + near_x, rho2 / (near_r - near_x))
        return np.log((far_r + far_x) / denominator)


def _gauss(order: int) -> tuple[FloatArray, FloatArray]:
    """Gauss-Legendre nodes and weights on [0, 1]."""
    nodes, weights = np.polynomial.legendre.leggauss(order)
    return 0.5 * (nodes + 1.0), 0.5 * weights


def _pair_mutual(
    paths: FilamentPaths, rows: IntArray, cols: IntArray, regularization_m2: FloatArray, order: int
) -> FloatArray:
    """Neumann partial mutual inductance (H) of segment pairs ``(rows[k], cols[k])``, ``(K,)``."""
    nodes, weights = _gauss(order)
    vectors = paths.ends_m - paths.starts_m
    lengths = np.linalg.norm(vectors, axis=1)
    units = vectors / lengths[:, None]
    points = paths.starts_m[rows][:, None, :] + nodes[None, :, None] * vectors[rows][:, None, :]
    inner = _line_integral(
        points, paths.starts_m[cols][:, None, :], units[cols][:, None, :], lengths[cols][:, None],
        regularization_m2[:, None],
    )
    cosine = np.einsum("pk,pk->p", units[rows], units[cols])
    return MU0_H_PER_M / (4.0 * np.pi) * (inner @ weights) * lengths[rows] * cosine


def _dense_mutual(
    paths: FilamentPaths, rows: IntArray, regularization_m2: FloatArray, order: int
) -> FloatArray:
    """Neumann partial mutual inductance (H) of every row segment with every segment, ``(R, N)``.

    Self pairs come out infinite; the caller replaces them (and the near pairs).
    """
    nodes, weights = _gauss(order)
    vectors = paths.ends_m - paths.starts_m
    lengths = np.linalg.norm(vectors, axis=1)
    units = vectors / lengths[:, None]
    out = np.empty((rows.shape[0], lengths.shape[0]))
    step = max(1, _PAIR_CHUNK // (order * lengths.shape[0]))
    for start in range(0, rows.shape[0], step):
        block = rows[start:start + step]
        points = paths.starts_m[block][:, None, :] + nodes[None, :, None] * vectors[block][:, None, :]
        inner = _line_integral(
            points[:, :, None, :], paths.starts_m, units, lengths,
            regularization_m2[start:start + step, None, :],
        )
        out[start:start + step] = np.einsum("rqn,q->rn", inner, weights) * (units[block] @ units.T)
    return MU0_H_PER_M / (4.0 * np.pi) * out * lengths[rows][:, None]


def _arc_positions(paths: FilamentPaths) -> tuple[FloatArray, FloatArray]:
    """Arc length from its wire's start to each segment midpoint ``(N,)``, and wire lengths ``(P,)``."""
    lengths = paths.lengths_m
    cumulative = np.cumsum(lengths) - 0.5 * lengths
    wire_length = np.bincount(paths.path_index, weights=lengths)
    wire_start = np.concatenate([[0.0], np.cumsum(wire_length)[:-1]])
    return cumulative - wire_start[paths.path_index], wire_length


def _regularized_pairs(paths: FilamentPaths, rows: IntArray, chord_m: FloatArray) -> NDArray[np.bool_]:
    """Same-wire pairs (not self) whose chord is at least half their distance along the wire."""
    arc, wire_length = _arc_positions(paths)
    row_path = paths.path_index[rows][:, None]
    delta = np.abs(arc[rows][:, None] - arc[None, :])
    total = wire_length[row_path]
    along = np.where(paths.closed[row_path], np.minimum(delta, total - delta), delta)
    same = row_path == paths.path_index[None, :]
    not_self = rows[:, None] != np.arange(paths.starts_m.shape[0])[None, :]
    return same & not_self & (chord_m >= _REGULARIZED_CHORD_FRACTION * along)


def partial_inductance_rows(
    paths: FilamentPaths,
    rows: ArrayLike | None = None,
    *,
    current_distribution: float = UNIFORM_CURRENT_Y,
    quadrature: Quadrature = DEFAULT_QUADRATURE,
) -> FloatArray:
    """Rows of the segment partial-inductance matrix.

    Args:
        paths: the segments (:func:`filament_paths`).
        rows: indices of the segments whose rows are wanted (default: all).
        current_distribution: ``Y`` of Eq 3.1 for the self terms.
        quadrature: Gauss-Legendre orders.

    Returns:
        ``(len(rows), N)`` matrix in H; entry ``[r, j]`` couples segment ``rows[r]`` and ``j``
        with the orientations of the paths.
    """
    row_index = np.arange(paths.starts_m.shape[0]) if rows is None else np.asarray(rows, np.int64)
    is_self = row_index[:, None] == np.arange(paths.starts_m.shape[0])[None, :]
    lengths = paths.lengths_m
    mid = 0.5 * (paths.starts_m + paths.ends_m)
    distance = np.linalg.norm(mid[row_index][:, None, :] - mid[None, :, :], axis=2)
    regularized = _regularized_pairs(paths, row_index, distance)
    scale = np.maximum(lengths[row_index][:, None], lengths[None, :])
    near = (distance < quadrature.near_distance_factor * scale) & ~is_self
    radius2 = paths.wire_radius_m[paths.path_index] ** 2
    contact2 = paths.contact_m[paths.path_index[row_index]][:, paths.path_index] ** 2
    regularization = np.where(regularized, radius2[None, :], contact2)
    with np.errstate(divide="ignore", invalid="ignore"):
        result = _dense_mutual(paths, row_index, regularization, quadrature.far_order)
    r, j = np.nonzero(near)
    result[r, j] = _pair_mutual(paths, row_index[r], j, regularization[r, j], quadrature.near_order)
    r, j = np.nonzero(is_self)
    result[r, j] = segment_self_inductance(
        lengths[j], paths.wire_radius_m[paths.path_index[j]], current_distribution
    )
    return result


def branch_inductance_rows(
    paths: FilamentPaths,
    branches: ArrayLike,
    *,
    current_distribution: float = UNIFORM_CURRENT_Y,
    quadrature: Quadrature = DEFAULT_QUADRATURE,
) -> FloatArray:
    """Rows of the wire-level inductance matrix for the wires ``branches``: ``(len(branches), P)`` H.

    Entry ``[b, q]`` is the sum of the partial inductances between the segments of wire
    ``branches[b]`` and those of wire ``q`` (self-inductance on ``q == branches[b]``).
    """
    wanted = np.asarray(branches, dtype=np.int64)
    segment_rows = np.nonzero(np.isin(paths.path_index, wanted))[0]
    rows = partial_inductance_rows(
        paths, segment_rows, current_distribution=current_distribution, quadrature=quadrature
    )
    n_paths = paths.path_segments.shape[0]
    by_column = np.zeros((segment_rows.shape[0], n_paths))
    np.add.at(by_column.T, paths.path_index, rows.T)
    row_of = {int(b): k for k, b in enumerate(wanted)}
    out = np.zeros((wanted.shape[0], n_paths))
    np.add.at(out, [row_of[int(p)] for p in paths.path_index[segment_rows]], by_column)
    return out


def branch_inductance_matrix(
    paths: FilamentPaths,
    *,
    current_distribution: float = UNIFORM_CURRENT_Y,
    quadrature: Quadrature = DEFAULT_QUADRATURE,
) -> FloatArray:
    """Wire-level inductance matrix ``(P, P)`` in H, symmetrised (quadrature is not symmetric)."""
    matrix = branch_inductance_rows(
        paths, np.arange(paths.path_segments.shape[0]),
        current_distribution=current_distribution, quadrature=quadrature,
    )
    return 0.5 * (matrix + matrix.T)


def _incidence(groups: Sequence[Sequence[int]], n_branches: int) -> FloatArray:
    incidence = np.zeros((n_branches, len(groups)))
    for g, members in enumerate(groups):
        for branch in members:
            if not 0 <= int(branch) < n_branches:
                raise ModelError(f"branch {branch} of group {g} is not in 0..{n_branches - 1}")
            incidence[int(branch), g] += 1.0
    if not np.array_equal(incidence.sum(axis=1), np.ones(n_branches)):
        raise ModelError(
            "every branch must belong to exactly one group; got counts "
            f"{incidence.sum(axis=1).astype(int).tolist()}"
        )
    return incidence


def network_inductance(branch_matrix: ArrayLike, groups: Sequence[Sequence[int]]) -> float:
    """Equivalent inductance of parallel groups of branches connected in series.

    Each group's branches share their terminal voltage and split the group current so that
    ``M i = G v`` (inductive splitting, ideal junctions, ``omega L >> R``); the groups carry the
    same current in series. With ``G`` the branch-to-group incidence, ``L = 1^T (G^T M^-1 G)^-1 1``:
    the sum of ``M`` when every group is one branch (series), ``1 / (1^T M^-1 1)`` for one group
    (parallel). Branch orientations are those of the paths.

    Args:
        branch_matrix: symmetric ``(P, P)`` inductance matrix (H).
        groups: partition of ``0..P-1`` into groups.

    Raises:
        ModelError: the matrix is not square or the groups are not a partition.
    """
    matrix = np.asarray(branch_matrix, dtype=float)
    if matrix.ndim != 2 or matrix.shape[0] != matrix.shape[1]:
        raise ModelError(f"branch matrix must be square, got shape {matrix.shape}")
    incidence = _incidence(groups, matrix.shape[0])
    if np.all(incidence.sum(axis=0) == 1.0):
        return float(matrix.sum())
    group_matrix = incidence.T @ np.linalg.solve(matrix, incidence)
    return float(np.sum(np.linalg.inv(group_matrix)))


def loop_inductance(
    points: ArrayLike,
    wire_radius_m: float,
    *,
    current_distribution: float = UNIFORM_CURRENT_Y,
    quadrature: Quadrature = DEFAULT_QUADRATURE,
) -> float:
    """Self-inductance (H) of one wire given as a polyline (closed if its ends coincide)."""
    paths = filament_paths([points], wire_radius_m)
    rows = partial_inductance_rows(
        paths, current_distribution=current_distribution, quadrature=quadrature
    )
    return float(0.5 * (rows + rows.T).sum())
