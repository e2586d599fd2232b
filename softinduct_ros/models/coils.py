"""Inductance of circular wire coils: self, mutual and series-circuit inductance (seed §6.3.2).

The bellows sensors of the seed are circuits of ``n`` circular coils in series; the circuit
inductance is the sum of the inductance matrix (Eq 6.4), whose diagonal is the self-inductance of
an ``N``-turn coil (Eq 6.5) and whose off-diagonal terms are ``N_i N_j`` times the mutual
inductance of two single-turn loops, the Neumann double integral (Eq 6.7).

Two ways to evaluate Eq 6.7 for arbitrary loops (centre, unit normal, radius):

- :func:`mutual_inductance_neumann`, the reference: the double integral of Eq 6.7 itself with
  adaptive quadrature (:func:`scipy.integrate.dblquad`), one loop pair per call (slow: tens of
  milliseconds to seconds for closely spaced loops).
- :func:`mutual_inductance`, the fast vectorised path used everywhere else: the inner integral of
  Eq 6.7 over the first loop is done in closed form (it is that loop's vector potential,
  :func:`loop_vector_potential_over_rho`, a complete elliptic integral), and the remaining
  integral of ``A · dl`` around the second loop is a periodic trapezoid rule with ``n_nodes``
  equally spaced nodes. The trapezoid rule is spectrally accurate for smooth periodic integrands
  (its error falls like ``exp(-n c)``, ``c`` the distance of the nearest complex singularity from
  the real axis), while a Gauss-Legendre rule on a periodic integrand is only as good as for any
  smooth function and wastes nodes at the interval ends. Doing the inner integral analytically
  matters more still: the raw double integrand ``1/|r1 - r2|`` peaks with a width of about the
  gap ``d`` between the loops, so a fixed tensor rule needs ``n >> 2 pi R / d`` nodes per
  dimension, whereas ``A`` only carries a logarithmic singularity on the first loop's wire, which
  a nearly coaxial second loop approaches slowly. Measured against the adaptive reference
  (R = 24.5 mm): the seed's bellows neighbours, straight or bent by 0.075 rad per pitch, agree to
  1e-15 with 32 nodes (4e-12 with 16); coaxial loops 0.01 D apart tilted by 0.5 deg, 2e-16 with
  32 nodes. Loops that are close *and* laterally offset converge slowly (offset 0.5 R, gap
  0.05 D: 3e-8 with 64 nodes; gap 0.01 D: 4e-8 only with 256): raise ``n_nodes`` there.

Complete elliptic integrals are evaluated in Carlson's symmetric form,
``K(k1) - E(k1) = (k1**2 / 3) R_D(0, 1 - k1**2, 1)`` (DLMF 19.25.1) after Landen's transformation
``k1 = (1 - k') / (1 + k')``, with ``k'**2 = 1 - m`` computed directly from the geometry. That
avoids both failure modes of the textbook ``(2/k - k) K(m) - (2/k) E(m)`` with scipy's parameter
``m = k**2``: the cancellation of order ``m**2`` in the far field and the loss of ``1 - m`` in
the near field, where ``M -> mu R (ln(8 R / d) - 2)`` for equal loops at a small distance ``d``.

All lengths in m, inductances in H, permeability in H/m.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import integrate, special

from softinduct_ros.models.errors import ModelError
from softinduct_ros.models.filaments import MU0_H_PER_M

__all__ = [
    "DEFAULT_N_NODES",
    "MU0_H_PER_M",
    "circuit_inductance",
    "coaxial_mutual_inductance",
    "coil_self_inductance",
    "inductance_matrix",
    "loop_vector_potential_over_rho",
    "mutual_inductance",
    "mutual_inductance_neumann",
]


DEFAULT_N_NODES: int = 32
"""Trapezoid nodes per loop pair of the fast path (~1e-15 relative for nearly coaxial coils)."""

FloatArray = NDArray[np.float64]


def coil_self_inductance(
    radius_m: ArrayLike, wire_radius_m: ArrayLike, turns: ArrayLike = 1, mu_h_per_m: float = MU0_H_PER_M
) -> FloatArray:
    """Self-inductance of an ``N``-turn circular coil, ``mu N^2 r (ln(8 r / a) - 2)`` (Eq 6.5).

    Args:
        radius_m: Coil radius ``r`` (m), any shape.
        wire_radius_m: Conductor radius ``a`` (m), ``0 < a < r``.
        turns: Turns ``N`` (broadcast with the radii).
        mu_h_per_m: Permeability of the surroundings (H/m).

    Returns:
        Self-inductance (H), the broadcast shape of the inputs.

    Raises:
        ModelError: if ``a <= 0`` or ``a >= r`` (the thin-wire approximation needs ``a << r``).
    """
    radius = np.asarray(radius_m, dtype=float)
    wire = np.asarray(wire_radius_m, dtype=float)
    if np.any(wire <= 0.0) or np.any(wire >= radius):
        msg = (
            f"wire radius {wire} m must be > 0 and below the coil radius {radius} m "
            "(Eq 6.5 assumes a thin wire, a << r)"
        )
        raise ModelError(msg)
    n = np.asarray(turns, dtype=float)
    return mu_h_per_m * n**2 * radius * (np.log(8.0 * radius / wire) - 2.0)


def loop_vector_potential_over_rho(
    loop_radius_m: ArrayLike, rho_m: ArrayLike, z_m: ArrayLike, mu_h_per_m: float = MU0_H_PER_M
) -> FloatArray:
    """Azimuthal vector potential of a unit-current loop divided by ``rho``, ``A_phi / rho``.

    The loop of radius ``R`` lies in the plane ``z = 0`` centred on the axis. In the classic form
    ``A_phi = mu / (pi k) sqrt(R / rho) ((1 - m/2) K(m) - E(m))`` with ``m = k^2 = 4 R rho / D^2``,
    ``D^2 = (R + rho)^2 + z^2``; here rewritten through Landen's transformation and Carlson's
    ``R_D`` (module docstring) as
    ``A_phi / rho = 8 mu R^2 / (3 pi D^3 (1 + k')^3) R_D(0, 4 k' / (1 + k')^2, 1)``,
    which is finite on the axis (``rho = 0``: ``mu / (4 R)`` at the centre) and accurate from the
    far field to the wire. It is the inner integral of the Neumann formula (Eq 6.7):
    ``2 pi rho^2 A_phi / rho`` is the mutual inductance of coaxial loops of radii ``R`` and
    ``rho`` at distance ``z``.

    Args:
        loop_radius_m: Loop radius ``R`` (m).
        rho_m: Distance of the field point from the loop axis (m).
        z_m: Axial coordinate of the field point (m).
        mu_h_per_m: Permeability (H/m).

    Returns:
        ``A_phi / rho`` per ampere (H/m^2), the broadcast shape; infinite on the wire itself.
    """
    radius = np.asarray(loop_radius_m, dtype=float)
    rho = np.asarray(rho_m, dtype=float)
    z = np.asarray(z_m, dtype=float)
    d_squared = (radius + rho) ** 2 + z**2
    k_prime = np.sqrt(((radius - rho) ** 2 + z**2) / d_squared)
    carlson = special.elliprd(0.0, 4.0 * k_prime / (1.0 + k_prime) ** 2, 1.0)
    return 8.0 * mu_h_per_m * radius**2 / (3.0 * np.pi * d_squared**1.5 * (1.0 + k_prime) ** 3) * carlson


def coaxial_mutual_inductance(
    radius_1_m: ArrayLike, radius_2_m: ArrayLike, distance_m: ArrayLike, mu_h_per_m: float = MU0_H_PER_M
) -> FloatArray:
    """Mutual inductance of two coaxial circular loops in closed form (Maxwell's formula).

    ``M = mu sqrt(R1 R2) ((2/k - k) K(m) - (2/k) E(m))``, ``m = k^2 = 4 R1 R2 / ((R1+R2)^2 + h^2)``,
    evaluated in the cancellation-free form of :func:`loop_vector_potential_over_rho`. For equal
    loops at ``h << R`` it tends to ``mu R (ln(8 R / h) - 2)``.

    Args:
        radius_1_m: Radius of the first loop (m).
        radius_2_m: Radius of the second loop (m).
        distance_m: Axial distance ``h'`` between the loop planes (m).
        mu_h_per_m: Permeability (H/m).

    Returns:
        Mutual inductance (H), broadcast shape of the inputs.
    """
    radius_2 = np.asarray(radius_2_m, dtype=float)
    kernel = loop_vector_potential_over_rho(radius_1_m, radius_2, distance_m, mu_h_per_m)
    return 2.0 * np.pi * radius_2**2 * kernel


def _unit(vectors: FloatArray) -> FloatArray:
    """Normalise the last axis; a zero vector is an error."""
    norm = np.linalg.norm(vectors, axis=-1, keepdims=True)
    if np.any(norm == 0.0):
        msg = "a loop normal is the zero vector: give a non-zero normal for every loop"
        raise ModelError(msg)
    return vectors / norm


def _in_plane_basis(normal: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Two unit vectors ``(e1, e2)`` with ``(e1, e2, normal)`` right-handed, shape ``(..., 3)``."""
    helper = np.where(np.abs(normal[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    e1 = _unit(np.cross(normal, helper))
    return e1, np.cross(normal, e1)


def mutual_inductance(
    centre_1_m: ArrayLike,
    normal_1: ArrayLike,
    radius_1_m: ArrayLike,
    centre_2_m: ArrayLike,
    normal_2: ArrayLike,
    radius_2_m: ArrayLike,
    *,
    n_nodes: int = DEFAULT_N_NODES,
    mu_h_per_m: float = MU0_H_PER_M,
) -> FloatArray:
    """Mutual inductance of two arbitrary circular loops, fast vectorised path of Eq 6.7.

    ``M = oint_2 A_1 . dl_2`` with the closed-form vector potential of loop 1 and the periodic
    trapezoid rule over loop 2 (module docstring). Each loop's current circulates right-handed
    about its normal, so coaxial loops with parallel normals have ``M > 0``. Inputs broadcast:
    vectors ``(..., 3)``, radii ``(...)``, so many pairs (and many poses) go in one call.

    Args:
        centre_1_m: Centre of loop 1 (m), ``(..., 3)``.
        normal_1: Normal of loop 1 (any length, not zero), ``(..., 3)``.
        radius_1_m: Radius of loop 1 (m), ``(...)``.
        centre_2_m: Centre of loop 2 (m), ``(..., 3)``.
        normal_2: Normal of loop 2, ``(..., 3)``.
        radius_2_m: Radius of loop 2 (m), ``(...)``.
        n_nodes: Trapezoid nodes around loop 2 (>= 4; module docstring for accuracy).
        mu_h_per_m: Permeability (H/m).

    Returns:
        Mutual inductance (H), the broadcast batch shape ``(...)``. Loops that touch give inf/nan.
    """
    if n_nodes < 4:
        msg = f"n_nodes = {n_nodes} is too few for the trapezoid rule: use at least 4 (default 32)"
        raise ModelError(msg)
    n1 = _unit(np.asarray(normal_1, dtype=float))[..., None, :]
    n2 = _unit(np.asarray(normal_2, dtype=float))
    e1, e2 = (e[..., None, :] for e in _in_plane_basis(n2))
    radius_2 = np.asarray(radius_2_m, dtype=float)[..., None, None]
    angle = 2.0 * np.pi * np.arange(n_nodes) / n_nodes
    cos_t, sin_t = np.cos(angle)[:, None], np.sin(angle)[:, None]
    offset = np.asarray(centre_2_m, dtype=float) - np.asarray(centre_1_m, dtype=float)
    rel = offset[..., None, :] + radius_2 * (cos_t * e1 + sin_t * e2)
    tangent = radius_2 * (cos_t * e2 - sin_t * e1)
    z = np.sum(rel * n1, axis=-1)
    rho = np.linalg.norm(rel - z[..., None] * n1, axis=-1)
    flux_weight = np.sum(np.cross(n1, rel) * tangent, axis=-1)
    radius_1 = np.asarray(radius_1_m, dtype=float)[..., None]
    kernel = loop_vector_potential_over_rho(radius_1, rho, z, mu_h_per_m)
    return 2.0 * np.pi / n_nodes * np.sum(kernel * flux_weight, axis=-1)


def _loop_point(
    centre: FloatArray, e1: FloatArray, e2: FloatArray, radius: float, s: float
) -> tuple[FloatArray, FloatArray]:
    """Point and derivative d/ds of a loop parametrised by ``s`` in [0, 1] (Eq 6.6)."""
    angle = 2.0 * np.pi * s
    point = centre + radius * (np.cos(angle) * e1 + np.sin(angle) * e2)
    derivative = 2.0 * np.pi * radius * (np.cos(angle) * e2 - np.sin(angle) * e1)
    return point, derivative


def mutual_inductance_neumann(
    centre_1_m: ArrayLike,
    normal_1: ArrayLike,
    radius_1_m: float,
    centre_2_m: ArrayLike,
    normal_2: ArrayLike,
    radius_2_m: float,
    *,
    rtol: float = 1e-10,
    mu_h_per_m: float = MU0_H_PER_M,
) -> float:
    """Reference mutual inductance of one loop pair: Eq 6.7 by adaptive quadrature (dblquad).

    ``M = mu / (4 pi) int_0^1 int_0^1 C1'(s1) . C2'(s2) / |C1 - C2| ds1 ds2`` (Eqs 6.6-6.7).
    Slow (the integrand peaks with a width of the gap between the loops); use it to check
    :func:`mutual_inductance`, not in loops.

    Args:
        centre_1_m: Centre of loop 1 (m), shape (3,).
        normal_1: Normal of loop 1, shape (3,).
        radius_1_m: Radius of loop 1 (m).
        centre_2_m: Centre of loop 2 (m), shape (3,).
        normal_2: Normal of loop 2, shape (3,).
        radius_2_m: Radius of loop 2 (m).
        rtol: Relative tolerance requested from the quadrature.
        mu_h_per_m: Permeability (H/m).

    Returns:
        Mutual inductance (H).
    """
    c1, c2 = np.asarray(centre_1_m, dtype=float), np.asarray(centre_2_m, dtype=float)
    basis_1 = _in_plane_basis(_unit(np.asarray(normal_1, dtype=float)))
    basis_2 = _in_plane_basis(_unit(np.asarray(normal_2, dtype=float)))

    def integrand(s2: float, s1: float) -> float:
        p1, d1 = _loop_point(c1, *basis_1, radius_1_m, s1)
        p2, d2 = _loop_point(c2, *basis_2, radius_2_m, s2)
        return float(np.dot(d1, d2) / np.linalg.norm(p1 - p2))

    value, _ = integrate.dblquad(integrand, 0.0, 1.0, 0.0, 1.0, epsabs=0.0, epsrel=rtol)
    return mu_h_per_m / (4.0 * np.pi) * value


def inductance_matrix(
    centres_m: ArrayLike,
    normals: ArrayLike,
    radii_m: ArrayLike,
    turns: ArrayLike,
    wire_radius_m: float,
    *,
    n_nodes: int = DEFAULT_N_NODES,
    mu_h_per_m: float = MU0_H_PER_M,
) -> FloatArray:
    """Inductance matrix of ``n`` coils (Eq 6.4), for one or a batch of geometries.

    Diagonal: Eq 6.5 with ``N_i`` turns; off-diagonal: ``N_i N_j M_ij`` with ``M_ij`` the
    single-turn mutual inductance (the seed's approximation, accurate when the turns of a coil are
    close compared with the distance between coils).

    Args:
        centres_m: Coil centres (m), ``(..., n, 3)``.
        normals: Coil normals, ``(..., n, 3)``.
        radii_m: Coil radii (m), ``(..., n)``.
        turns: Turns per coil, ``(n,)``.
        wire_radius_m: Conductor radius (m).
        n_nodes: Trapezoid nodes of the fast mutual-inductance path.
        mu_h_per_m: Permeability (H/m).

    Returns:
        Symmetric matrix ``(..., n, n)`` in H.
    """
    centres = np.asarray(centres_m, dtype=float)
    normals_arr = np.asarray(normals, dtype=float)
    radii = np.asarray(radii_m, dtype=float)
    n_turns = np.asarray(turns, dtype=float)
    i, j = np.triu_indices(n_turns.shape[-1], k=1)
    mutual = mutual_inductance(
        centres[..., i, :], normals_arr[..., i, :], radii[..., i],
        centres[..., j, :], normals_arr[..., j, :], radii[..., j],
        n_nodes=n_nodes, mu_h_per_m=mu_h_per_m,
    ) * (n_turns[i] * n_turns[j])
    shape = np.broadcast_shapes(centres.shape[:-1], normals_arr.shape[:-1], radii.shape)
    matrix = np.zeros(shape + shape[-1:])
    matrix[..., i, j] = mutual
    matrix[..., j, i] = mutual
    diagonal = np.arange(shape[-1])
    matrix[..., diagonal, diagonal] = coil_self_inductance(radii, wire_radius_m, n_turns, mu_h_per_m)
    return matrix


def circuit_inductance(
    centres_m: ArrayLike,
    normals: ArrayLike,
    radii_m: ArrayLike,
    turns: ArrayLike,
    wire_radius_m: float,
    *,
    n_nodes: int = DEFAULT_N_NODES,
    mu_h_per_m: float = MU0_H_PER_M,
) -> FloatArray:
    """Inductance of coils in series: the sum of the inductance matrix, ``L = sum_ij L[i, j]`` (Eq 6.4).

    Args: as :func:`inductance_matrix`.

    Returns:
        Circuit inductance (H), batch shape ``(...)``.
    """
    matrix = inductance_matrix(
        centres_m, normals, radii_m, turns, wire_radius_m, n_nodes=n_nodes, mu_h_per_m=mu_h_per_m
    )
    return np.sum(matrix, axis=(-2, -1))
