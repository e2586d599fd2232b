"""Figures of the reliability tests, collected by ``tools/reliability_report.py``.

A test calls :func:`record_figure` with the fault, what the system did and the measured figure;
when ``SOFTINDUCT_RELIABILITY_FIGURES`` names a file (the report tool sets it) the record is
appended to it as one JSON line, else nothing happens.
"""

from __future__ import annotations

import json
import os

__all__ = ["FIGURES_ENV", "record_figure"]

FIGURES_ENV = "SOFTINDUCT_RELIABILITY_FIGURES"


def record_figure(fault: str, behaviour: str, figure: str, group: str = "") -> None:
    """Append one table row (all plain text) to the figures file, if one is configured."""
    path = os.environ.get(FIGURES_ENV)
    if not path:
        return
    with open(path, "a", encoding="utf-8") as handle:
        handle.write(json.dumps({"group": group, "fault": fault, "behaviour": behaviour, "figure": figure}) + "\n")
