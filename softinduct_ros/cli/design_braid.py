"""``softinduct design braid``: inductance, resistance, Q and sensitivity of a Smart Braid (Ch III-IV).

The inductance is computed from the fiber geometry with the filament model of
:mod:`softinduct_ros.models.braid`; resistance with skin effect (Eqs 3.4-3.6), Q (Eq 3.7), the
long-solenoid estimate (Eq 4.1) and ``dL/dl`` are reported alongside. With ``--capacitance`` the
excitation frequency is the tank's resonance (tank capacitor plus the LDC1614 pin's parasitic
capacitance) and LDC1614 channel settings are suggested for it; otherwise the figures are given at
``--frequency`` (default: the seed's LCR meter, 30 kHz).

The defaults are the seed's prototype (§3.4.4): eta = 1, b = 34 cm, 3.375 turns, 8 fibers per
family of 22 AWG wire (a = 0.42 mm, 1.346 mm outer diameter) in series. Example::

    softinduct design braid --beta-deg -31.47 --capacitance 390e-12
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from softinduct_ros.cli.output import emit
from softinduct_ros.ldc1614.conversion import DEFAULT_PARASITIC_CAPACITANCE_F
from softinduct_ros.ldc1614.timing import suggest_channel_settings
from softinduct_ros.models import braid

__all__ = ["add_subcommands"]

_SEED_PROTOTYPE = {
    "eta": 1.0, "b_beta": 0.34, "turns": 3.375, "fibers": 8,
    "wire_radius": 0.42e-3, "fiber_diameter": 1.346e-3,
}
_SEED_BETA_DEG = -math.degrees(math.acos(0.29 / 0.34))
"""The seed's McKibben muscle fully extended (29 cm active length, Ch IV)."""


def _geometry(args: argparse.Namespace) -> braid.BraidGeometry:
    return braid.BraidGeometry(
        eta=args.eta,
        b_beta_m=args.b_beta,
        turns_0=args.turns,
        fibers_per_family=args.fibers,
        wire_radius_m=args.wire_radius,
        wiring=braid.Wiring(args.wiring),
        fiber_diameter_m=args.fiber_diameter,
        layout=braid.BraidLayout(args.layout),
        conductor_area_m2=args.conductor_area,
        resistivity_ohm_m=args.resistivity,
        segments_per_turn=args.segments_per_turn,
    )


def _ldc_settings(design: braid.BraidDesign, tank_f: float, args: argparse.Namespace) -> dict:
    """LDC1614 settings for the tank: dividers, RCOUNT, SETTLECOUNT and IDRIVE range."""
    rp_ohm = design.inductance_h / (design.resistance_ohm * tank_f)
    suggestion = suggest_channel_settings(
        design.resonant_frequency_hz, design.quality_factor,
        sample_rate_hz=args.sample_rate, n_channels=args.channels, rp_ohm=rp_ohm,
    )
    return {"rp_ohm": rp_ohm, **suggestion.as_dict()}


def design_braid(args: argparse.Namespace) -> dict[str, Any]:
    """Compute the figures printed by ``softinduct design braid`` as one flat-ish dict."""
    geometry = _geometry(args)
    beta = math.radians(args.beta_deg)
    tank_f = None if args.capacitance is None else args.capacitance + args.parasitic_capacitance
    design = braid.braid_design(geometry, beta, capacitance_f=tank_f, frequency_hz=args.frequency)
    result: dict[str, Any] = {
        "beta_deg": args.beta_deg,
        "alpha_deg": math.degrees(design.state.alpha_rad),
        "length_m": design.state.length_m,
        "diameter_m": design.state.diameter_m,
        "inductance_h": design.inductance_h,
        "solenoid_inductance_h": design.solenoid_inductance_h,
        "chi": design.chi,
        "sensitivity_h_per_m": design.sensitivity_h_per_m,
        "dc_resistance_ohm": design.dc_resistance_ohm,
        "resistance_ohm": design.resistance_ohm,
        "excitation_frequency_hz": design.excitation_frequency_hz,
        "quality_factor": design.quality_factor,
    }
    if tank_f is not None:
        result["tank_capacitance_f"] = tank_f
        result["resonant_frequency_hz"] = design.resonant_frequency_hz
        result["ldc1614"] = _ldc_settings(design, tank_f, args)
    return result


def _handler(args: argparse.Namespace) -> int:
    emit(design_braid(args), args.json, "Smart Braid sensor (Ch III-IV)")
    return 0


def _add_geometry_options(parser: argparse.ArgumentParser) -> None:
    seed = _SEED_PROTOTYPE
    parser.add_argument("--eta", type=float, default=seed["eta"], help="b_beta / b_alpha (Eq 2.5)")
    parser.add_argument("--b-beta", type=float, default=seed["b_beta"], metavar="M",
                        help="unwound beta-fiber length (m)")
    parser.add_argument("--turns", type=float, default=seed["turns"], metavar="N0",
                        help="beta-fiber turns at D0 (Eq 2.7)")
    parser.add_argument("--fibers", type=int, default=seed["fibers"], metavar="M",
                        help="fibers per family")
    parser.add_argument("--wire-radius", type=float, default=seed["wire_radius"], metavar="M",
                        help="conductor radius a (m)")
    parser.add_argument("--fiber-diameter", type=float, default=seed["fiber_diameter"],
                        metavar="M", help="insulated fiber outer diameter (m)")
    parser.add_argument("--conductor-area", type=float, default=None, metavar="M2",
                        help="conductor cross-section for the resistance (default pi a^2)")
    parser.add_argument("--resistivity", type=float, default=braid.COPPER_RESISTIVITY_OHM_M,
                        metavar="OHM_M", help="conductor resistivity (default annealed copper)")
    parser.add_argument("--wiring", choices=[w.value for w in braid.Wiring], default="series")
    parser.add_argument("--layout", choices=[v.value for v in braid.BraidLayout], default="woven")
    parser.add_argument("--segments-per-turn", type=int, default=braid.DEFAULT_SEGMENTS_PER_TURN)


def _add_circuit_options(parser: argparse.ArgumentParser) -> None:
    excitation = parser.add_mutually_exclusive_group()
    excitation.add_argument("--capacitance", type=float, default=None, metavar="F",
                            help="tank capacitor (F): resonance and LDC1614 settings")
    excitation.add_argument("--frequency", type=float, default=None, metavar="HZ",
                            help="excitation frequency without a tank (default 30 kHz)")
    parser.add_argument("--parasitic-capacitance", type=float,
                        default=DEFAULT_PARASITIC_CAPACITANCE_F, metavar="F",
                        help="added to the tank capacitor (LDC1614 pin, default 4 pF)")
    parser.add_argument("--sample-rate", type=float, default=1000.0, metavar="HZ",
                        help="LDC1614 sample rate to plan for (seed Ch V: 1 kHz)")
    parser.add_argument("--channels", type=int, default=1, help="LDC1614 channels scanned")


def add_subcommands(design_subparsers: argparse._SubParsersAction) -> None:
    """Add ``braid`` to the ``design`` sub-parsers."""
    help_text = "Smart Braid sensor: L, R, Q, dL/dl, resonance and LDC1614 settings (Ch III-IV)"
    parser = design_subparsers.add_parser("braid", help=help_text, description=help_text)
    _add_geometry_options(parser)
    parser.add_argument("--beta-deg", type=float, default=_SEED_BETA_DEG, metavar="B",
                        help="state angle beta (deg; < 0 for McKibben); default l = 29 cm")
    _add_circuit_options(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=_handler)
