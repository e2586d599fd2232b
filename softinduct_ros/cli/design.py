"""``softinduct design``: sensor and actuator design from the seed's models (Ch II, III, VI).

The sub-commands live in :mod:`design_free` (FREE kinematics), :mod:`design_braid` (Smart Braid
McKibben sensors) and :mod:`design_bellows` (bellows coil circuits); each exposes
``add_subcommands(subparsers)``.
"""

from __future__ import annotations

import argparse

from softinduct_ros.cli import design_bellows, design_braid, design_free

__all__ = ["register"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``design`` and its sub-commands to the top-level parser."""
    parser = subparsers.add_parser(
        "design", help="design FREEs, Smart Braid sensors and bellows coils from the seed's models"
    )
    design_subparsers = parser.add_subparsers(dest="design_command", metavar="DESIGN", required=True)
    for module in (design_free, design_braid, design_bellows):
        module.add_subcommands(design_subparsers)
