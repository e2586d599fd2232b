"""``softinduct bag plot``: a PNG with one line per series and units on the axes; clean errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from bag_cli_testkit import COUNT, PERIOD_NS, only_bag_command_fixture, write_joint_bag  # noqa: F401

import softinduct_ros.cli.main as cli_main
from softinduct_ros.cli.bag_plot import Series, draw_series, field_unit, parse_series
from softinduct_ros.errors import ConfigurationError

pytestmark = pytest.mark.usefixtures("only_bag_command")


@pytest.fixture
def bag(tmp_path: Path) -> Path:
    return write_joint_bag(tmp_path / "joints")


@pytest.mark.parametrize(("field", "unit"), [
    ("inductance_h", "H"), ("pressure_pa", "Pa"), ("length_m", "m"), ("position", "rad"),
    ("frequency_hz", "Hz"), ("header.stamp.sec", "s"), ("sequence", ""),
])
def test_unit_from_field_name(field: str, unit: str) -> None:
    assert field_unit(field) == unit


def test_series_spec_with_index() -> None:
    assert parse_series("/joint_states:position[1]") == Series("/joint_states", "position", 1)


@pytest.mark.parametrize("spec", ["joint_states:position", "/joint_states", "/a:b[x]", "/a:1b"])
def test_bad_series_spec_is_rejected(spec: str) -> None:
    with pytest.raises(ConfigurationError, match="must look like /topic:field"):
        parse_series(spec)


def test_figure_has_one_line_per_series_and_an_axis_per_unit(bag: Path) -> None:
    specs = ["/joint_states:position[0]", "/joint_states:position[1]", "/pressures:pressure_pa[0]"]
    figure = draw_series(bag, [parse_series(s) for s in specs])
    labels = [ax.get_ylabel() for ax in figure.axes]
    lines = [len(ax.get_lines()) for ax in figure.axes]
    assert (labels, lines) == (["value [rad]", "value [Pa]"], [2, 1])
    np.testing.assert_allclose(figure.axes[0].get_lines()[1].get_ydata(), -np.arange(COUNT))
    np.testing.assert_allclose(figure.axes[1].get_lines()[0].get_xdata(),
                               np.arange(COUNT) * PERIOD_NS / 1e9)


def test_cli_plot_exits_zero(bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cli.png"
    status = cli_main.main(["bag", "plot", str(bag), "--series", "/pressures:pressure_pa[0]",
                            "-o", str(out)])
    assert (status, out.read_bytes()[:8]) == (0, b"\x89PNG\r\n\x1a\n")
    assert f"wrote {out}" in capsys.readouterr().out


@pytest.mark.parametrize(("spec", "message"), [
    ("/joint_states:position", "add an index"),
    ("/joint_states:position[5]", "index 5 is out of range"),
    ("/nope:position[0]", "are not in bag"),
    ("/joint_states:nope[0]", "have no field 'nope'"),
    ("/joint_states:name[0]", "is not numeric"),
    ("joint_states", "must look like /topic:field"),
])
def test_cli_plot_error_is_one_line(bag: Path, tmp_path: Path, spec: str, message: str,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    status = cli_main.main(["bag", "plot", str(bag), "--series", spec, "-o",
                            str(tmp_path / "x.png")])
    err = capsys.readouterr().err.strip()
    assert (status, len(err.splitlines()), err.startswith("ERROR: ")) == (1, 1, True)
    assert message in err
    assert not (tmp_path / "x.png").exists()
