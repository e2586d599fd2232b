"""Inductance of the coil circuits on a bellows-driven continuum joint (seed Ch VI, §6.2-6.3).

Geometry (seed §6.2): four bellows with centres at ``b = 4.9 cm`` from a central cable of length
``h = 19.7 cm``; bellows ``i`` (1..4) lies at azimuth ``(i - 1) 90 deg`` from the x-axis (x towards
bellows 1, y towards bellows 2, §6.3.1). Each bellows has 26 major diameters between the plates
(6.7 cm) and, between them, 25 minor diameters (4.9 cm); with the end majors at the plates the
minor diameters sit at cable arc lengths ``(k + 1/2) p``, ``p = h / 25 = 7.88 mm``, k = 0..24.
A circuit is wire wound on the 12 minor diameters of one half (proximal half ``b``: k = 0..11;
distal half ``a``: k = 13..24; the middle minor diameter is not wound), 2 turns per minor
diameter and 1 at the circuit ends, tinsel wire of 1.14 mm outer diameter. Coils are modelled as
circular filaments of the minor radius (Eq 6.5 uses the conductor radius ``a = 0.57 mm``).

Kinematics: each half is a constant-curvature section (Eqs 6.1-6.3) with the rotation vector
``omega = [u, v, 0] = [-theta sin(phi), theta cos(phi), 0]`` of its end plate relative to its base;
``phi`` is the azimuth of the bending direction (``phi = 0``: towards bellows 1, which then
shortens, Eq 6.3), ``theta`` the bend angle of the half. A coil at arc ``s`` of a section of
length ``l`` sits in the frame ``g(u s / l, v s / l, s)`` of Eq 6.2, offset by ``b`` towards its
bellows, its plane normal to the cable. Because an inductance does not change under rigid
motion, a circuit in half ``a`` depends on ``(u_a, v_a)`` only (and half ``b`` on ``(u_b, v_b)``).
The lateral-displacement case of §6.3.4 places the same coils on the guided-cantilever profile of
Eq 6.13 instead.

Three evaluation paths:

- :func:`bent_circuit_inductance` / :func:`joint_inductances`: the fast vectorised Neumann path
  (:func:`softinduct_ros.models.coils.circuit_inductance`), for design and for building tables.
- :class:`JointInductanceTable`: bicubic splines over ``(u, v)`` of one half, built once, a few
  microseconds per pose, for the 1 kHz plant simulator. By the four-fold symmetry of the joint,
  bellows ``i`` sees the table of bellows 1 at the rotation vector turned by ``-(i - 1) 90 deg``.
- :func:`softinduct_ros.models.coils.mutual_inductance_neumann` on the same loops
  (:func:`bent_coil_loops`) as the adaptive reference.

Units: m, rad, H.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize
from scipy.interpolate import RectBivariateSpline

from softinduct_ros.models import coils
from softinduct_ros.models.errors import InfeasibleDesignError, ModelError

__all__ = [
    "SEED_CHANNELS",
    "SEED_JOINT",
    "BellowsCircuit",
    "BellowsJointGeometry",
    "CircuitInductanceTable",
    "Half",
    "JointInductanceTable",
    "JointPose",
    "SensorChannel",
    "bellows_azimuth_rad",
    "bellows_lengths",
    "bend_inductance_and_sensitivity",
    "bent_circuit_inductance",
    "bent_coil_loops",
    "cantilever_circuit_inductance",
    "cantilever_frames",
    "cantilever_span",
    "coil_loops_from_frames",
    "joint_inductances",
    "section_transform",
    "seed_turns",
]

FloatArray = NDArray[np.float64]
_POSE_CHUNK = 64
"""Poses per vectorised batch of the fast path (bounds the temporary arrays to ~100 MB)."""


def seed_turns(n_coils: int) -> tuple[int, ...]:
    """The seed's winding: 2 turns per minor diameter, 1 at both circuit ends (§6.2)."""
    if n_coils < 2:
        msg = f"a circuit needs at least 2 coils, got {n_coils}"
        raise ModelError(msg)
    return (1,) + (2,) * (n_coils - 2) + (1,)


def _require_positive(**values: float) -> None:
    for name, value in values.items():
        if not np.isfinite(value) or value <= 0.0:
            msg = f"{name} = {value} must be a positive finite number"
            raise ModelError(msg)


@dataclass(frozen=True)
class BellowsCircuit:
    """Coils in series on one bellows, inside one constant-curvature section.

    Attributes:
        coil_radius_m: Radius of every coil (the minor radius of the bellows), m.
        pitch_m: Arc distance between neighbouring coils along the straight bellows, m.
        turns: Turns per coil, one entry per coil.
        wire_radius_m: Conductor radius ``a`` of Eq 6.5, m.
        bellows_offset_m: Distance ``b`` of the bellows axis from the cable (neutral axis), m.
        section_length_m: Cable arc length of the constant-curvature section, m.
        first_coil_arc_m: Arc position of the first coil from the section base, m.
    """

    coil_radius_m: float
    pitch_m: float
    turns: tuple[int, ...]
    wire_radius_m: float
    bellows_offset_m: float
    section_length_m: float
    first_coil_arc_m: float

    def __post_init__(self) -> None:
        _require_positive(
            coil_radius_m=self.coil_radius_m, pitch_m=self.pitch_m,
            wire_radius_m=self.wire_radius_m, section_length_m=self.section_length_m,
        )
        if len(self.turns) < 2 or any(int(n) != n or n < 1 for n in self.turns):
            msg = f"turns = {self.turns}: give at least 2 coils, each with a whole number >= 1 of turns"
            raise ModelError(msg)
        if 2.0 * self.wire_radius_m >= self.pitch_m:
            msg = (
                f"wire diameter {2 * self.wire_radius_m} m is not below the pitch {self.pitch_m} m: "
                "neighbouring coils would overlap; use a thinner wire or a larger pitch"
            )
            raise InfeasibleDesignError(msg)
        if self.wire_radius_m >= self.coil_radius_m:
            msg = f"wire radius {self.wire_radius_m} m must be below the coil radius {self.coil_radius_m} m"
            raise InfeasibleDesignError(msg)
        if self.bellows_offset_m < 0.0 or self.first_coil_arc_m < 0.0:
            msg = (
                f"bellows_offset_m = {self.bellows_offset_m} and first_coil_arc_m = "
                f"{self.first_coil_arc_m} must be >= 0"
            )
            raise ModelError(msg)
        last = self.first_coil_arc_m + (len(self.turns) - 1) * self.pitch_m
        if last > self.section_length_m * (1.0 + 1e-12):
            msg = (
                f"the last coil at arc {last} m lies beyond the section length {self.section_length_m} m: "
                "use fewer coils, a smaller pitch or a longer section"
            )
            raise InfeasibleDesignError(msg)

    @property
    def n_coils(self) -> int:
        """Number of coils in the circuit."""
        return len(self.turns)

    @property
    def coil_arcs_m(self) -> FloatArray:
        """Arc positions of the coils from the section base, m, shape ``(n_coils,)``."""
        return self.first_coil_arc_m + self.pitch_m * np.arange(self.n_coils)

    def max_bend_rad(self) -> float:
        """Largest section bend angle at which neighbouring coils still clear each other.

        On the inner side of a bend the gap between neighbouring coil planes shrinks to
        ``p (1 - kappa (b + r))``; it must stay above one wire diameter.
        """
        reach = self.bellows_offset_m + self.coil_radius_m
        return (1.0 - 2.0 * self.wire_radius_m / self.pitch_m) * self.section_length_m / reach


class Half(enum.Enum):
    """Half of the joint a circuit is on (seed §6.3.1: ``a`` distal, ``b`` proximal)."""

    DISTAL = "a"
    PROXIMAL = "b"


class SensorChannel(NamedTuple):
    """One sensing circuit: on bellows ``bellows`` (1..4) in half ``half``."""

    bellows: int
    half: Half

    @property
    def name(self) -> str:
        """The seed's name of the circuit inductance, e.g. ``"L_1a"``."""
        return f"L_{self.bellows}{self.half.value}"


SEED_CHANNELS: tuple[SensorChannel, ...] = (
    SensorChannel(1, Half.DISTAL),
    SensorChannel(2, Half.DISTAL),
    SensorChannel(3, Half.PROXIMAL),
    SensorChannel(4, Half.PROXIMAL),
)
"""The experimental joint's four circuits L_1a, L_2a, L_3b, L_4b (§6.2, §6.4.1)."""


class JointPose(NamedTuple):
    """Rotation-vector components of both halves (Eq 6.1), rad."""

    u_a: float
    v_a: float
    u_b: float
    v_b: float


@dataclass(frozen=True)
class BellowsJointGeometry:
    """The four-bellows, two-halves joint of seed §6.2 (defaults: the Pneubotics joint).

    Attributes:
        cable_length_m: Cable length ``h`` between the plates, m.
        bellows_offset_m: Distance ``b`` of the bellows centres from the cable, m.
        minor_diameter_m: Minor diameter of the bellows (coil diameter), m.
        major_diameter_m: Major diameter of the bellows, m (geometry record only).
        n_major_diameters: Major diameters between the plates (end ones at the plates).
        coils_per_circuit: Wound minor diameters per half.
        wire_diameter_m: Outer diameter of the wire, m (conductor radius = half of it).
        turns: Turns per coil of each circuit; default :func:`seed_turns`.
    """

    cable_length_m: float = 0.197
    bellows_offset_m: float = 0.049
    minor_diameter_m: float = 0.049
    major_diameter_m: float = 0.067
    n_major_diameters: int = 26
    coils_per_circuit: int = 12
    wire_diameter_m: float = 1.14e-3
    turns: tuple[int, ...] = field(default=())

    def __post_init__(self) -> None:
        _require_positive(
            cable_length_m=self.cable_length_m, bellows_offset_m=self.bellows_offset_m,
            minor_diameter_m=self.minor_diameter_m, wire_diameter_m=self.wire_diameter_m,
        )
        if self.major_diameter_m < self.minor_diameter_m:
            msg = f"major diameter {self.major_diameter_m} m is below the minor diameter {self.minor_diameter_m} m"
            raise ModelError(msg)
        if not 1 <= self.coils_per_circuit <= (self.n_major_diameters - 1) // 2:
            msg = (
                f"coils_per_circuit = {self.coils_per_circuit} must be between 1 and "
                f"{(self.n_major_diameters - 1) // 2} (the minor diameters of one half)"
            )
            raise ModelError(msg)
        if not self.turns:
            object.__setattr__(self, "turns", seed_turns(self.coils_per_circuit))
        self.circuit(Half.DISTAL)  # validates turns, pitch and wire

    @property
    def pitch_m(self) -> float:
        """Distance between minor diameters along the straight cable, ``h / (n_major - 1)``, m."""
        return self.cable_length_m / (self.n_major_diameters - 1)

    def circuit(self, half: Half) -> BellowsCircuit:
        """The circuit of one half in that half's section frame (base at the half's start)."""
        n_minor = self.n_major_diameters - 1
        first_minor = 0 if half is Half.PROXIMAL else n_minor - self.coils_per_circuit
        section_start = 0.0 if half is Half.PROXIMAL else self.cable_length_m / 2.0
        return BellowsCircuit(
            coil_radius_m=self.minor_diameter_m / 2.0,
            pitch_m=self.pitch_m,
            turns=tuple(self.turns),
            wire_radius_m=self.wire_diameter_m / 2.0,
            bellows_offset_m=self.bellows_offset_m,
            section_length_m=self.cable_length_m / 2.0,
            first_coil_arc_m=(first_minor + 0.5) * self.pitch_m - section_start,
        )


SEED_JOINT = BellowsJointGeometry()
"""The seed's joint (§6.2): h = 19.7 cm, b = 4.9 cm, 4.9/6.7 cm bellows, 12 coils of 1-2-...-2-1 turns."""


def bellows_azimuth_rad(bellows: int) -> float:
    """Azimuth of bellows ``bellows`` (1..4) about the cable, from the x-axis (§6.3.1), rad."""
    if bellows not in (1, 2, 3, 4):
        msg = f"bellows index {bellows} is not one of 1, 2, 3, 4"
        raise ModelError(msg)
    return (bellows - 1) * np.pi / 2.0


def bellows_lengths(u: ArrayLike, v: ArrayLike, section_length_m: float, offset_m: float) -> FloatArray:
    """Centre-line lengths of the four bellows in one section, ``l/2 + b [-v, u, v, -u]`` (Eq 6.3).

    Args:
        u: Rotation-vector x component of the section (rad), any shape.
        v: Rotation-vector y component (rad), same shape.
        section_length_m: Cable length of the section (``h / 2`` for a half), m.
        offset_m: Bellows offset ``b``, m.

    Returns:
        Lengths (m), shape ``(..., 4)`` for bellows 1..4.
    """
    u_arr, v_arr = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(v, dtype=float))
    return section_length_m + offset_m * np.stack([-v_arr, u_arr, v_arr, -u_arr], axis=-1)


def section_transform(u: ArrayLike, v: ArrayLike, arc_m: ArrayLike) -> FloatArray:
    """Homogeneous transform ``g(u, v, h)`` to arc ``h`` of a constant-curvature section (Eq 6.2).

    ``zeta = sin(theta) / theta`` and ``gamma = (cos(theta) - 1) / theta^2`` are evaluated through
    ``sinc`` so that the straight pose (``theta = 0``) is exact.

    Args:
        u: Rotation-vector x component accumulated up to the arc (rad).
        v: Rotation-vector y component (rad).
        arc_m: Cable arc length ``h`` (m).

    Returns:
        Transforms, shape ``broadcast(u, v, arc) + (4, 4)``.
    """
    u_arr, v_arr, h = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (u, v, arc_m)))
    theta = np.hypot(u_arr, v_arr)
    zeta = np.sinc(theta / np.pi)
    gamma = -0.5 * np.sinc(theta / (2.0 * np.pi)) ** 2
    g = np.zeros(u_arr.shape + (4, 4))
    g[..., 0, :] = np.stack([gamma * v_arr**2 + 1.0, -gamma * u_arr * v_arr, zeta * v_arr, -gamma * h * v_arr], -1)
    g[..., 1, :] = np.stack([-gamma * u_arr * v_arr, gamma * u_arr**2 + 1.0, -zeta * u_arr, gamma * h * u_arr], -1)
    g[..., 2, :] = np.stack([-zeta * v_arr, zeta * u_arr, np.cos(theta), zeta * h], -1)
    g[..., 3, 3] = 1.0
    return g


def coil_loops_from_frames(
    positions_m: ArrayLike, rotations: ArrayLike, offset_m: float, azimuth_rad: float
) -> tuple[FloatArray, FloatArray]:
    """Coil centres and normals from cable frames: ``p + R [b cos psi, b sin psi, 0]`` and ``R e_z``.

    Args:
        positions_m: Cable points at the coil arcs (m), ``(..., n, 3)``.
        rotations: Cable frames there (columns: frame axes), ``(..., n, 3, 3)``.
        offset_m: Bellows offset ``b`` (m).
        azimuth_rad: Bellows azimuth ``psi`` (rad), :func:`bellows_azimuth_rad`.

    Returns:
        ``(centres, normals)``, each ``(..., n, 3)``.
    """
    rot = np.asarray(rotations, dtype=float)
    local = offset_m * np.array([np.cos(azimuth_rad), np.sin(azimuth_rad), 0.0])
    return np.asarray(positions_m, dtype=float) + rot @ local, rot[..., :, 2]


def bent_coil_loops(
    circuit: BellowsCircuit, u: ArrayLike, v: ArrayLike, azimuth_rad: float = 0.0
) -> tuple[FloatArray, FloatArray]:
    """Coil centres and normals of a circuit bent with its section's ``(u, v)`` (Eqs 6.1-6.2).

    Args:
        circuit: The circuit.
        u: Section rotation-vector x component (rad), any shape ``S``.
        v: Section rotation-vector y component (rad), shape ``S``.
        azimuth_rad: Azimuth of the circuit's bellows (rad).

    Returns:
        ``(centres, normals)``, each ``S + (n_coils, 3)``, in the section base frame.
    """
    fraction = circuit.coil_arcs_m / circuit.section_length_m
    u_arr = np.asarray(u, dtype=float)[..., None] * fraction
    v_arr = np.asarray(v, dtype=float)[..., None] * fraction
    g = section_transform(u_arr, v_arr, circuit.coil_arcs_m)
    return coil_loops_from_frames(g[..., :3, 3], g[..., :3, :3], circuit.bellows_offset_m, azimuth_rad)


def _circuit_inductance_of_loops(
    circuit: BellowsCircuit, centres: FloatArray, normals: FloatArray, n_nodes: int
) -> FloatArray:
    """Eq 6.4 over a batch of loop sets ``(..., n, 3)``, in chunks of poses."""
    batch_shape = centres.shape[:-2]
    flat_c = centres.reshape((-1,) + centres.shape[-2:])
    flat_n = normals.reshape((-1,) + normals.shape[-2:])
    radii = np.full(circuit.n_coils, circuit.coil_radius_m)
    out = np.empty(flat_c.shape[0])
    for start in range(0, flat_c.shape[0], _POSE_CHUNK):
        chunk = slice(start, start + _POSE_CHUNK)
        out[chunk] = coils.circuit_inductance(
            flat_c[chunk], flat_n[chunk], radii, circuit.turns, circuit.wire_radius_m, n_nodes=n_nodes
        )
    return out.reshape(batch_shape)


def bent_circuit_inductance(
    circuit: BellowsCircuit,
    u: ArrayLike,
    v: ArrayLike,
    azimuth_rad: float = 0.0,
    *,
    n_nodes: int = coils.DEFAULT_N_NODES,
) -> FloatArray:
    """Inductance of a circuit under constant-curvature bending of its section (fast path).

    Args:
        circuit: The circuit.
        u: Section rotation-vector x component (rad), any shape ``S``.
        v: Section rotation-vector y component (rad), shape ``S``.
        azimuth_rad: Azimuth of the circuit's bellows (rad): 0 for bellows 1.
        n_nodes: Trapezoid nodes per coil pair.

    Returns:
        Circuit inductance (H), shape ``S``. Poses beyond :meth:`BellowsCircuit.max_bend_rad`
        are computed all the same (overlapping wires); check the range where it matters.
    """
    centres, normals = bent_coil_loops(circuit, u, v, azimuth_rad)
    return _circuit_inductance_of_loops(circuit, centres, normals, n_nodes)


def bend_inductance_and_sensitivity(
    circuit: BellowsCircuit,
    bend_rad: float,
    bend_direction_rad: float = 0.0,
    *,
    n_nodes: int = coils.DEFAULT_N_NODES,
) -> tuple[float, float]:
    """Inductance and its sensitivity ``dL/dtheta`` to the section bend angle (fast path).

    The circuit's bellows is bellows 1 (azimuth 0); ``bend_direction_rad`` is ``phi`` of Eq 6.1
    (0: bending towards the bellows, which shortens it). ``dL/dtheta`` is a central difference
    with a step of 1e-5 rad in signed ``theta`` (so ``theta = 0`` is fine).

    Returns:
        ``(L in H, dL/dtheta in H/rad)``.
    """
    step = 1e-5
    theta = bend_rad + np.array([0.0, -step, step])
    values = bent_circuit_inductance(
        circuit, -theta * np.sin(bend_direction_rad), theta * np.cos(bend_direction_rad), n_nodes=n_nodes
    )
    return float(values[0]), float((values[2] - values[1]) / (2.0 * step))


def joint_inductances(
    pose: JointPose,
    geometry: BellowsJointGeometry = SEED_JOINT,
    channels: tuple[SensorChannel, ...] = SEED_CHANNELS,
    *,
    n_nodes: int = coils.DEFAULT_N_NODES,
) -> FloatArray:
    """Inductances of the joint's circuits at a pose by the fast Neumann path (no symmetry used).

    Args:
        pose: Rotation vectors of both halves (rad); fields may be arrays of one shape ``S``.
        geometry: The joint.
        channels: Circuits to evaluate (default L_1a, L_2a, L_3b, L_4b).
        n_nodes: Trapezoid nodes per coil pair.

    Returns:
        Inductances (H), shape ``S + (len(channels),)``.
    """
    values = []
    for channel in channels:
        u, v = (pose.u_a, pose.v_a) if channel.half is Half.DISTAL else (pose.u_b, pose.v_b)
        values.append(bent_circuit_inductance(
            geometry.circuit(channel.half), u, v, bellows_azimuth_rad(channel.bellows), n_nodes=n_nodes
        ))
    return np.stack(values, axis=-1)


def _cantilever_profile(z: FloatArray, displacement_m: float, span_m: float) -> tuple[FloatArray, FloatArray]:
    """``x(z) = d z^2 (3 l - 2 z) / l^3`` (Eq 6.13) and its slope ``6 d z (l - z) / l^3``."""
    x = displacement_m * z**2 * (3.0 * span_m - 2.0 * z) / span_m**3
    slope = 6.0 * displacement_m * z * (span_m - z) / span_m**3
    return x, slope


def _cantilever_arc(z: ArrayLike, displacement_m: float, span_m: float) -> FloatArray:
    """Arc length of the Eq 6.13 profile from 0 to ``z`` (Gauss-Legendre, 40 nodes)."""
    nodes, weights = np.polynomial.legendre.leggauss(40)
    z_arr = np.asarray(z, dtype=float)[..., None]
    zq = 0.5 * z_arr * (nodes + 1.0)
    _, slope = _cantilever_profile(zq, displacement_m, span_m)
    return 0.5 * z_arr[..., 0] * np.sum(weights * np.sqrt(1.0 + slope**2), axis=-1)


def cantilever_span(displacement_m: float, cable_length_m: float) -> float:
    """Axial span ``l`` of Eq 6.13 for which the cable keeps its length ``h`` (§6.3.4), m."""
    if abs(displacement_m) >= cable_length_m / 2.0:
        msg = f"lateral displacement {displacement_m} m must be below half the cable length {cable_length_m} m"
        raise ModelError(msg)
    return float(optimize.brentq(
        lambda span: _cantilever_arc(span, displacement_m, span) - cable_length_m,
        1e-3 * cable_length_m, 1.5 * cable_length_m, xtol=1e-15,
    ))


def cantilever_frames(
    displacement_m: float, cable_length_m: float, arc_m: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Cable frames at arc lengths ``arc_m`` for the guided-cantilever displacement of Eq 6.13.

    The cable, of length ``h``, bends in the xz-plane towards +x (bellows 1) so that its far end
    is displaced by ``d`` without rotation; cross-sections stay normal to the cable.

    Args:
        displacement_m: Lateral tip displacement ``d`` (m), ``|d| < h / 2``.
        cable_length_m: Cable length ``h`` (m).
        arc_m: Cable arc lengths (m), shape ``(n,)``, within ``[0, h]``.

    Returns:
        ``(positions (n, 3), rotations (n, 3, 3))`` in the base frame.
    """
    span = cantilever_span(displacement_m, cable_length_m)
    arcs = np.asarray(arc_m, dtype=float)
    z = np.array([
        optimize.brentq(lambda zz, s=s: _cantilever_arc(zz, displacement_m, span) - s, 0.0, 1.5 * span, xtol=1e-15)
        for s in arcs
    ])
    x, slope = _cantilever_profile(z, displacement_m, span)
    angle = np.arctan(slope)
    c, s = np.cos(angle), np.sin(angle)
    zeros, ones = np.zeros_like(c), np.ones_like(c)
    rotations = np.stack([np.stack([c, zeros, s], -1), np.stack([zeros, ones, zeros], -1),
                          np.stack([-s, zeros, c], -1)], axis=-2)
    return np.stack([x, zeros, z], axis=-1), rotations


def cantilever_circuit_inductance(
    circuit: BellowsCircuit,
    displacement_m: float,
    cable_length_m: float,
    section_start_m: float,
    azimuth_rad: float = 0.0,
    *,
    n_nodes: int = coils.DEFAULT_N_NODES,
) -> float:
    """Inductance of a circuit whose section starts at cable arc ``section_start_m``, under Eq 6.13.

    Args:
        circuit: The circuit (its coil arcs are relative to its section start).
        displacement_m: Lateral tip displacement ``d`` towards +x (m).
        cable_length_m: Cable length ``h`` (m).
        section_start_m: Cable arc of the circuit's section base (m).
        azimuth_rad: Azimuth of the circuit's bellows (rad).
        n_nodes: Trapezoid nodes per coil pair.

    Returns:
        Circuit inductance (H).
    """
    positions, rotations = cantilever_frames(displacement_m, cable_length_m, section_start_m + circuit.coil_arcs_m)
    centres, normals = coil_loops_from_frames(positions, rotations, circuit.bellows_offset_m, azimuth_rad)
    return float(_circuit_inductance_of_loops(circuit, centres, normals, n_nodes))


@dataclass(frozen=True)
class CircuitInductanceTable:
    """Bicubic interpolating spline of a circuit's inductance over its section's ``(u, v)``.

    Tabulates the circuit on bellows 1 (azimuth 0) on a square grid ``|u|, |v| <= half_range``;
    :class:`JointInductanceTable` serves any bellows from it by rotating the pose.

    Attributes:
        half_range_rad: Half-width of the tabulated square, rad.
        spline: The interpolant, ``L(u, v)`` in H.
    """

    half_range_rad: float
    spline: RectBivariateSpline

    @classmethod
    def build(
        cls,
        circuit: BellowsCircuit,
        half_range_rad: float = np.pi / 4.0,
        n_grid: int = 41,
        *,
        n_nodes: int = coils.DEFAULT_N_NODES,
    ) -> CircuitInductanceTable:
        """Tabulate ``circuit`` by the fast path on an ``n_grid x n_grid`` grid (~0.3 s for 41).

        Raises:
            InfeasibleDesignError: if the square's corners (bend ``sqrt(2) half_range``) bend the
                circuit so far that neighbouring coils would overlap.
            ModelError: if ``n_grid < 4`` or the range is not positive.
        """
        _require_positive(half_range_rad=half_range_rad)
        if n_grid < 4:
            msg = f"n_grid = {n_grid}: a bicubic table needs at least 4 points per axis"
            raise ModelError(msg)
        if np.sqrt(2.0) * half_range_rad > circuit.max_bend_rad():
            msg = (
                f"a table over |u|, |v| <= {half_range_rad:.4g} rad bends the section by up to "
                f"{np.sqrt(2.0) * half_range_rad:.4g} rad at its corners, beyond the "
                f"{circuit.max_bend_rad():.4g} rad at which coils would overlap: reduce half_range_rad"
            )
            raise InfeasibleDesignError(msg)
        axis = np.linspace(-half_range_rad, half_range_rad, n_grid)
        u, v = np.meshgrid(axis, axis, indexing="ij")
        values = bent_circuit_inductance(circuit, u, v, n_nodes=n_nodes)
        return cls(half_range_rad, RectBivariateSpline(axis, axis, values, kx=3, ky=3, s=0.0))

    def evaluate(self, u: FloatArray, v: FloatArray) -> FloatArray:
        """Inductance (H) at section rotation vectors ``(u, v)`` (rad) of the tabulated bellows.

        Outside the tabulated square the result is NaN (no exception: real-time safe).
        """
        values = self.spline.ev(u, v)
        outside = (np.abs(u) > self.half_range_rad) | (np.abs(v) > self.half_range_rad)
        return np.where(outside, np.nan, values)


def _rotation_rows(channel: SensorChannel) -> FloatArray:
    """Rows mapping a pose ``[u_a, v_a, u_b, v_b]`` to the channel's bellows-1 frame ``(u', v')``.

    Rotating the joint by ``psi`` about the cable maps bellows 1 onto the bellows at azimuth
    ``psi`` and the rotation vector ``omega`` onto ``Rot(psi) omega``, so the circuit there has
    ``L_psi(omega) = L_0(Rot(-psi) omega)``.
    """
    psi = bellows_azimuth_rad(channel.bellows)
    rows = np.zeros((2, 4))
    col = 0 if channel.half is Half.DISTAL else 2
    rows[:, col:col + 2] = [[np.cos(psi), np.sin(psi)], [-np.sin(psi), np.cos(psi)]]
    return rows


class JointInductanceTable:
    """Real-time inductances of the joint's circuits from precomputed tables (one per half).

    Build once (about 1.3 s with the defaults: both halves share one table), then call :meth:`inductances` per pose::

        table = JointInductanceTable()                  # seed joint, L_1a, L_2a, L_3b, L_4b
        l_h = table.inductances(u_a, v_a, u_b, v_b)     # ndarray (4,), H; NaN outside the table

    Accuracy of the defaults (41 x 41 grid over |u|, |v| <= 45 deg per half, against the fast path)
    is measured by ``softinduct_ros.bench.bellows``.
    """

    def __init__(
        self,
        geometry: BellowsJointGeometry = SEED_JOINT,
        channels: tuple[SensorChannel, ...] = SEED_CHANNELS,
        half_range_rad: float = np.pi / 4.0,
        n_grid: int = 41,
        *,
        n_nodes: int = coils.DEFAULT_N_NODES,
    ) -> None:
        """Tabulate each half that carries a channel.

        Args:
            geometry: The joint.
            channels: Circuits to report, in output order.
            half_range_rad: Table half-width in ``u`` and ``v`` of each half, rad.
            n_grid: Grid points per axis.
            n_nodes: Trapezoid nodes per coil pair when tabulating.
        """
        if not channels:
            msg = "give at least one sensor channel"
            raise ModelError(msg)
        self.channels = tuple(channels)
        self.names = tuple(channel.name for channel in self.channels)
        # Under constant curvature only relative coil positions matter: equal circuits share a table.
        circuits = [replace(geometry.circuit(channel.half), first_coil_arc_m=0.0) for channel in self.channels]
        self.tables = {
            circuit: CircuitInductanceTable.build(circuit, half_range_rad, n_grid, n_nodes=n_nodes)
            for circuit in dict.fromkeys(circuits)
        }
        self._groups = []
        for circuit, table in self.tables.items():
            index = np.array([i for i, c in enumerate(circuits) if c == circuit])
            rows = np.concatenate([_rotation_rows(self.channels[i]) for i in index])
            self._groups.append((table, index, rows))

    def inductances(self, u_a: float, v_a: float, u_b: float, v_b: float) -> FloatArray:
        """Inductances of the channels at one pose (rad), H, shape ``(n_channels,)``; NaN out of range."""
        pose = np.array([u_a, v_a, u_b, v_b])
        out = np.empty(len(self.channels))
        for table, index, rows in self._groups:
            rotated = rows @ pose
            out[index] = table.evaluate(rotated[0::2], rotated[1::2])
        return out
