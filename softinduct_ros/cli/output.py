"""Printing results of CLI commands: one JSON object (``--json``) or an aligned table."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

__all__ = ["emit", "format_table"]


def _format_value(value: Any) -> str:
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.6g}"
    if isinstance(value, (list, tuple)):
        return ", ".join(_format_value(v) for v in value)
    return str(value)


def format_table(result: Mapping[str, Any], title: str = "") -> str:
    """Return ``result`` as a two-column ``key  value`` table (nested mappings are indented)."""
    width = max((len(key) for key in result), default=0)
    lines = [title] if title else []
    for key, value in result.items():
        if isinstance(value, Mapping):
            lines.append(f"{key}:")
            lines.extend("  " + line for line in format_table(value).splitlines())
        else:
            lines.append(f"{key:<{width}}  {_format_value(value)}")
    return "\n".join(lines)


def emit(result: Mapping[str, Any], as_json: bool, title: str = "") -> None:
    """Print ``result`` as one JSON object on stdout (``as_json``) or as a table."""
    if as_json:
        print(json.dumps(result, allow_nan=True, default=float))
    else:
        print(format_table(result, title))
