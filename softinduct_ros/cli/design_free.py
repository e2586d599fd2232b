"""``softinduct design free|free-range|free-spec``: FREE kinematics and design (seed Ch II).

- ``free``: the state of a FREE at one fiber angle (Eqs 2.6-2.19).
- ``free-range``: the range of beta free of fiber interference (Eqs 2.26-2.29, Table 2.1).
- ``free-spec``: a FREE that contracts and rotates as specified (§2.3.1, Eqs 2.20-2.25).

Angles are given and printed in degrees (names end in ``_deg``), lengths in metres.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import Any, NamedTuple

from softinduct_ros.cli.output import emit
from softinduct_ros.models import free

__all__ = ["add_subcommands"]


def _state(args: argparse.Namespace) -> dict[str, Any]:
    beta = math.radians(args.beta_deg)
    geometry = free.free_geometry(args.eta, beta, args.b_beta, args.d0)
    result: dict[str, Any] = {"eta": args.eta, "beta_deg": args.beta_deg}
    result["alpha_deg"] = math.degrees(float(geometry.alpha_rad))
    for key in ("length_m", "diameter_m", "rotation_turns", "volume_m3", "surface_area_m2"):
        result[key] = float(getattr(geometry, key))
    result["dvolume_dbeta_m3_per_rad"] = float(geometry.volume_derivative_m3_per_rad)
    result["beta_lm_deg"] = math.degrees(float(free.locked_beta_rad(args.eta)))
    return result


def _range(args: argparse.Namespace) -> dict[str, Any]:
    feasible = free.feasible_beta_range(args.eta, args.m_alpha, args.m_beta, args.d_fiber, args.d0)
    return {
        "g_alpha": feasible.g_alpha,
        "g_beta": feasible.g_beta,
        "beta_min_deg": math.degrees(feasible.beta_min_rad),
        "beta_max_deg": math.degrees(feasible.beta_max_rad),
        "limiting_family": feasible.limiting_family.value,
    }


def _spec(args: argparse.Namespace) -> dict[str, Any]:
    design = free.design_from_spec(
        args.l1, args.l2, args.turns, args.d2, math.radians(args.lm_margin_deg)
    )
    return {
        "eta": design.eta,
        "b_beta_m": design.b_beta_m,
        "d0_m": design.d0_m,
        "beta1_deg": math.degrees(design.beta1_rad),
        "beta2_deg": math.degrees(design.beta2_rad),
        "beta_lm_deg": math.degrees(design.beta_lm_rad),
        "d1_m": design.d1_m,
    }


class _Option(NamedTuple):
    flag: str
    kind: type
    help: str


class _Command(NamedTuple):
    compute: Callable[[argparse.Namespace], dict[str, Any]]
    title: str
    help: str
    options: tuple[_Option, ...]


_ETA = _Option("--eta", float, "b_beta / b_alpha, 0 < eta <= 1")

_COMMANDS: dict[str, _Command] = {
    "free": _Command(
        _state,
        "FREE state (Ch II, Eqs 2.6-2.19)",
        "length, diameter, rotation and volume of a FREE",
        (
            _ETA,
            _Option("--beta-deg", float, "beta fiber angle (deg)"),
            _Option("--b-beta", float, "beta fiber length b_beta (m)"),
            _Option("--d0", float, "diameter D0 at beta = -90 deg (m)"),
        ),
    ),
    "free-range": _Command(
        _range,
        "fiber-interference range of beta (Eqs 2.26-2.29)",
        "beta range without fiber interference",
        (
            _ETA,
            _Option("--m-alpha", int, "number of alpha fibers"),
            _Option("--m-beta", int, "number of beta fibers"),
            _Option("--d0", float, "diameter D0 (m)"),
            _Option("--d-fiber", float, "fiber diameter (m)"),
        ),
    ),
    "free-spec": _Command(
        _spec,
        "FREE design from a motion spec (§2.3.1)",
        "design a FREE for a stroke and rotation",
        (
            _Option("--l1", float, "unpressurised length l1 (m)"),
            _Option("--l2", float, "contracted length l2 (m)"),
            _Option("--turns", float, "rotation from l1 to l2 (turns)"),
            _Option("--d2", float, "contracted diameter D2 (m)"),
            _Option("--lm-margin-deg", float, "beta2 - beta_LM (deg), e.g. 10"),
        ),
    ),
}


def _handler(args: argparse.Namespace) -> int:
    command = _COMMANDS[args.free_command]
    emit(command.compute(args), args.json, command.title)
    return 0


def add_subcommands(design_subparsers: argparse._SubParsersAction) -> None:
    """Add ``free``, ``free-range`` and ``free-spec`` to the ``design`` sub-parsers."""
    for name, command in _COMMANDS.items():
        parser = design_subparsers.add_parser(name, help=command.help, description=command.help)
        for option in command.options:
            parser.add_argument(option.flag, type=option.kind, required=True, help=option.help)
        parser.add_argument("--json", action="store_true", help="print one JSON object")
        parser.set_defaults(func=_handler, free_command=name)
