"""``softinduct design bellows``: inductance and bend sensitivity of a bellows coil circuit (Ch VI).

Every option defaults to the seed's circuit (§6.2): 12 coils on the 4.9 cm minor diameters at a
pitch of h / 25 = 7.88 mm, 1-2-...-2-1 turns of 1.14 mm tinsel wire (538 ohm/km), bellows 4.9 cm
from the neutral axis. The circuit's section is a constant-curvature section (Eqs 6.1-6.3) of
length ``--section-length`` (default: coils x pitch, first coil at half a pitch); ``--bend-deg`` is
its bend angle and ``--bend-dir-deg`` the bending direction ``phi`` (0: towards the bellows, which
shortens it). With ``--capacitance`` the LC tank's resonant frequency and quality factor (Eq 6.8)
are reported, plus LDC1614 channel settings when :mod:`softinduct_ros.ldc1614.timing` is present.

Examples::

    softinduct design bellows
    softinduct design bellows --coils 8 --turns 1,2,2,2,2,2,2,1 --bend-deg 20 --capacitance 100e-12 --json
"""

from __future__ import annotations

import argparse
import importlib
import math
from typing import Any

import numpy as np

from softinduct_ros.cli.output import emit
from softinduct_ros.models import bellows
from softinduct_ros.models.errors import InfeasibleDesignError, ModelError

__all__ = ["add_subcommands", "design_bellows"]

_SEED = bellows.SEED_JOINT
_SEED_CIRCUIT = _SEED.circuit(bellows.Half.PROXIMAL)
_TINSEL_OHM_PER_M = 0.538
_LDC_TIMING_MODULE = "softinduct_ros.ldc1614.timing"


def _turns(text: str) -> tuple[int, ...]:
    """Parse ``"1,2,2,1"`` into a tuple of whole numbers of turns."""
    try:
        return tuple(int(item) for item in text.split(","))
    except ValueError as err:
        msg = f"--turns {text!r}: give whole numbers separated by commas, e.g. 1,2,2,1"
        raise argparse.ArgumentTypeError(msg) from err


def add_subcommands(design_subparsers: argparse._SubParsersAction) -> None:
    """Add ``bellows`` to the ``softinduct design`` sub-commands."""
    parser = design_subparsers.add_parser(
        "bellows", help="inductance and bend sensitivity of a coil circuit on a bellows (seed Ch VI)",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add = parser.add_argument
    add("--coil-radius", type=float, default=_SEED_CIRCUIT.coil_radius_m, metavar="M", help="coil radius (m)")
    add("--pitch", type=float, default=_SEED.pitch_m, metavar="M", help="distance between coils (m)")
    add("--coils", type=int, default=_SEED.coils_per_circuit, metavar="N", help="number of coils")
    add("--turns", type=_turns, default=None, metavar="T1,T2,...", help="turns per coil (default 1,2,...,2,1)")
    add("--wire-radius", type=float, default=_SEED_CIRCUIT.wire_radius_m, metavar="M", help="wire radius (m)")
    add("--offset", type=float, default=_SEED.bellows_offset_m, metavar="M",
        help="bellows axis distance from the neutral axis, b (m)")
    add("--section-length", type=float, default=None, metavar="M",
        help="constant-curvature section length (m; default coils x pitch)")
    add("--bend-deg", type=float, default=0.0, metavar="DEG", help="section bend angle theta (deg)")
    add("--bend-dir-deg", type=float, default=0.0, metavar="DEG", help="bending direction phi (deg; 0 = towards)")
    add("--capacitance", type=float, default=None, metavar="F", help="tank capacitance (F)")
    add("--resistance-per-m", type=float, default=_TINSEL_OHM_PER_M, metavar="OHM",
        help="wire resistance per length (ohm/m; default tinsel 0.538)")
    add("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=_handle)


def _circuit(args: argparse.Namespace) -> bellows.BellowsCircuit:
    """Build and validate the circuit from the options."""
    turns = bellows.seed_turns(args.coils) if args.turns is None else args.turns
    if len(turns) != args.coils:
        msg = f"--turns lists {len(turns)} coils but --coils is {args.coils}: give one number of turns per coil"
        raise ModelError(msg)
    section = args.coils * args.pitch if args.section_length is None else args.section_length
    return bellows.BellowsCircuit(
        coil_radius_m=args.coil_radius, pitch_m=args.pitch, turns=turns, wire_radius_m=args.wire_radius,
        bellows_offset_m=args.offset, section_length_m=section, first_coil_arc_m=args.pitch / 2.0,
    )


def _ldc_suggestion(frequency_hz: float, quality_factor: float, rp_ohm: float) -> Any:
    """LDC1614 channel settings from the timing module, or a note that it is not available."""
    try:
        timing = importlib.import_module(_LDC_TIMING_MODULE)
    except ImportError:
        return f"unavailable ({_LDC_TIMING_MODULE} is not installed): resonant frequency only"
    suggestion = timing.suggest_channel_settings(frequency_hz, quality_factor, rp_ohm=rp_ohm)
    return suggestion.as_dict()


def _tank(inductance_h: float, resistance_ohm: float, capacitance_f: float) -> dict[str, Any]:
    """Resonant frequency, Q (Eq 6.8) and equivalent parallel resistance of the LC tank."""
    if not math.isfinite(capacitance_f) or capacitance_f <= 0.0:
        msg = f"--capacitance {capacitance_f} F must be positive (the seed used 100e-12)"
        raise ModelError(msg)
    frequency = 1.0 / (2.0 * math.pi * math.sqrt(inductance_h * capacitance_f))
    quality = 2.0 * math.pi * frequency * inductance_h / resistance_ohm
    rp_ohm = inductance_h / (resistance_ohm * capacitance_f)
    return {
        "capacitance_f": capacitance_f,
        "resonant_frequency_hz": frequency,
        "quality_factor": quality,
        "parallel_resistance_ohm": rp_ohm,
        "ldc1614": _ldc_suggestion(frequency, quality, rp_ohm),
    }


def design_bellows(args: argparse.Namespace) -> dict[str, Any]:
    """Compute the design figures for the options in ``args`` (see the module docstring)."""
    circuit = _circuit(args)
    bend, direction = math.radians(args.bend_deg), math.radians(args.bend_dir_deg)
    if abs(bend) > circuit.max_bend_rad():
        msg = (
            f"--bend-deg {args.bend_deg} exceeds {math.degrees(circuit.max_bend_rad()):.4g} deg, where "
            "neighbouring coils would touch on the inside of the bend: bend less or use a longer section"
        )
        raise InfeasibleDesignError(msg)
    if args.resistance_per_m <= 0.0:
        msg = f"--resistance-per-m {args.resistance_per_m} must be positive"
        raise ModelError(msg)
    inductance, sensitivity = bellows.bend_inductance_and_sensitivity(circuit, bend, direction)
    wire_length = float(2.0 * np.pi * circuit.coil_radius_m * sum(circuit.turns))
    resistance = wire_length * args.resistance_per_m
    result: dict[str, Any] = {
        "coils": circuit.n_coils,
        "turns": list(circuit.turns),
        "section_length_m": circuit.section_length_m,
        "bend_rad": bend,
        "bend_direction_rad": direction,
        "max_bend_rad": circuit.max_bend_rad(),
        "inductance_h": inductance,
        "dl_dtheta_h_per_rad": sensitivity,
        "relative_sensitivity_per_rad": sensitivity / inductance,
        "coil_wire_length_m": wire_length,
        "coil_resistance_ohm": resistance,
    }
    if args.capacitance is not None:
        result.update(_tank(inductance, resistance, args.capacitance))
    return result


def _handle(args: argparse.Namespace) -> int:
    emit(design_bellows(args), args.json, title="bellows coil circuit (seed Ch VI)")
    return 0
