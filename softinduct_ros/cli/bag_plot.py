"""``softinduct bag plot``: draw time series of message fields from a bag into an image file.

A series is ``/topic:field`` or ``/topic:field[index]`` (dotted paths for nested fields, an
index for array fields), e.g. ``/inductance:inductance_h[0]`` or ``/joint_states:position[1]``.
Series that share a unit share one axis; each axis is labelled with its unit, inferred from the
field name (``_h`` -> H, ``_pa`` -> Pa, ``_m`` -> m, ``position`` -> rad, ...). Time is the log
(receive) time in s since the earliest plotted message. Drawing uses matplotlib's
object API (``Figure`` + Agg canvas), so no GUI backend or global pyplot state is involved.
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
from matplotlib.figure import Figure

from softinduct_ros.bags.reader import read_topic_arrays
from softinduct_ros.errors import ConfigurationError

__all__ = ["Series", "add_plot", "draw_series", "field_unit", "parse_series", "plot_series"]

_SERIES = re.compile(r"^(?P<topic>/[^:\s]+):(?P<field>[A-Za-z_]\w*(?:\.[A-Za-z_]\w*)*)"
                     r"(?:\[(?P<index>\d+)\])?$")
_SUFFIX_UNITS = {"_h": "H", "_hz": "Hz", "_pa": "Pa", "_m": "m", "_rad": "rad", "_s": "s",
                 "_n": "N", "_nm": "N·m", "_ns": "ns", "_rad_s": "rad/s", "_m_s": "m/s"}
_NAME_UNITS = {"position": "rad", "velocity": "rad/s", "effort": "N·m", "sec": "s",
               "nanosec": "ns"}
_NS_PER_S = 1e9


class Series(NamedTuple):
    """One line to draw: a field (and element) of a topic."""

    topic: str
    field: str
    index: int | None

    @property
    def label(self) -> str:
        """``/topic:field[index]`` as given."""
        suffix = "" if self.index is None else f"[{self.index}]"
        return f"{self.topic}:{self.field}{suffix}"


def parse_series(spec: str) -> Series:
    """Parse ``/topic:field[index]``.

    Raises:
        ConfigurationError: the text does not have that form.
    """
    match = _SERIES.match(spec)
    if match is None:
        raise ConfigurationError(
            f"series {spec!r} must look like /topic:field or /topic:field[index], "
            "e.g. /inductance:inductance_h[0]")
    index = match.group("index")
    return Series(match.group("topic"), match.group("field"), None if index is None else int(index))


def field_unit(field: str) -> str:
    """SI unit inferred from a field path's last name ('' when unknown)."""
    name = field.rsplit(".", 1)[-1].lower()
    if name in _NAME_UNITS:
        return _NAME_UNITS[name]
    for suffix in sorted(_SUFFIX_UNITS, key=len, reverse=True):
        if name.endswith(suffix):
            return _SUFFIX_UNITS[suffix]
    return ""


def _values(bag: Path, series: Series) -> tuple[np.ndarray, np.ndarray]:
    """(log times in ns, values) of one series; ConfigurationError for a bad index/shape."""
    arrays = read_topic_arrays(bag, series.topic, [series.field])
    column = np.asarray(arrays.values[series.field])
    if column.ndim == 2 and series.index is None:
        raise ConfigurationError(
            f"{series.label} is an array of {column.shape[1]} values per message; add an index, "
            f"e.g. {series.label}[0]")
    if series.index is not None:
        if column.ndim != 2 or series.index >= column.shape[1]:
            width = column.shape[1] if column.ndim == 2 else 0
            raise ConfigurationError(
                f"{series.label}: index {series.index} is out of range (the field has {width} "
                "element(s) per message); use a smaller index")
        column = column[:, series.index]
    if column.dtype.kind not in "biuf":
        raise ConfigurationError(f"{series.label} is not numeric ({column.dtype}); pick a number")
    return arrays.log_time_ns, column.astype(float)


def draw_series(bag: Path, series: Sequence[Series]) -> Figure:
    """Draw ``series`` from ``bag`` into a new figure with one axis per unit (caller closes it).

    Raises:
        ConfigurationError: bad series (index, non-numeric); BagConfigError: missing topic or
        field; BagReadError: unreadable bag.
    """
    data = [(s, *_values(bag, s)) for s in series]
    origin = min((int(t[0]) for _, t, _ in data if t.size), default=0)
    units = list(dict.fromkeys(field_unit(s.field) for s in series))
    figure = Figure(figsize=(9, 2.8 * len(units) + 0.6), layout="tight")
    axes = figure.subplots(len(units), 1, sharex=True, squeeze=False)[:, 0]
    for s, times, values in data:
        axis = axes[units.index(field_unit(s.field))]
        axis.plot((times - origin) / _NS_PER_S, values, label=s.label, linewidth=1.0)
    for unit, axis in zip(units, axes, strict=True):
        axis.set_ylabel(f"value [{unit}]" if unit else "value")
        axis.grid(True, alpha=0.3)
        axis.legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("time [s]")
    return figure


def plot_series(bag: Path, series: Sequence[Series], output: Path) -> Path:
    """Draw ``series`` (see :func:`draw_series`) into ``output`` (PNG, SVG, PDF by extension)."""
    draw_series(bag, series).savefig(output)
    return output


def _plot(args: argparse.Namespace) -> int:
    series = [parse_series(spec) for spec in args.series]
    print(f"wrote {plot_series(args.bag, series, args.output)}")
    return 0


def add_plot(bag_subparsers: argparse._SubParsersAction) -> None:
    """Add ``bag plot``."""
    text = "plot message fields of a bag over time into an image (PNG by default)"
    parser = bag_subparsers.add_parser("plot", help=text, description=text)
    parser.add_argument("bag", type=Path, help="bag folder or .mcap file")
    parser.add_argument("--series", nargs="+", required=True, metavar="/TOPIC:FIELD[INDEX]",
                        help="series to draw, e.g. /inductance:inductance_h[0]")
    parser.add_argument("-o", "--output", type=Path, default=Path("plot.png"),
                        help="image file (default plot.png)")
    parser.set_defaults(func=_plot)
