"""``softinduct design free|free-range|free-spec`` (seed Ch II)."""

from __future__ import annotations

import argparse
import json
import math

import pytest

from softinduct_ros.cli import design_free
from softinduct_ros.models.errors import InfeasibleDesignError, ModelError

FREE_ARGS = ["free", "--eta", "1", "--beta-deg", "-30", "--b-beta", "0.34", "--d0", "0.032"]
RANGE_ARGS = [
    "free-range",
    "--eta",
    "0.125",
    "--m-alpha",
    "32",
    "--m-beta",
    "64",
    "--d0",
    "0.1",
    "--d-fiber",
    "0.001",
]
SPEC_ARGS = [
    "free-spec",
    "--l1",
    "0.05",
    "--l2",
    "0.04",
    "--turns",
    "0.25",
    "--d2",
    "0.025",
    "--lm-margin-deg",
    "10",
]


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> dict[str, object]:
    """Parse ``argv`` with a parser holding only these sub-commands; return the JSON output."""
    parser = argparse.ArgumentParser()
    design_free.add_subcommands(parser.add_subparsers(dest="design_command", required=True))
    args = parser.parse_args([*argv, "--json"])
    assert args.func(args) == 0
    return json.loads(capsys.readouterr().out)


def test_free_prints_mckibben_state(capsys: pytest.CaptureFixture[str]) -> None:
    result = _run(FREE_ARGS, capsys)
    assert set(result) >= {
        "alpha_deg",
        "length_m",
        "diameter_m",
        "rotation_turns",
        "volume_m3",
        "surface_area_m2",
        "beta_lm_deg",
    }
    assert result["alpha_deg"] == pytest.approx(30.0)
    assert result["length_m"] == pytest.approx(0.34 * math.cos(math.radians(30)))
    assert result["diameter_m"] == pytest.approx(0.032 * math.sin(math.radians(30)))
    assert result["rotation_turns"] == pytest.approx(0.0, abs=1e-12)
    assert result["beta_lm_deg"] == pytest.approx(-54.7356, abs=1e-4)


def test_free_range_prints_table_2_1_row(capsys: pytest.CaptureFixture[str]) -> None:
    result = _run(RANGE_ARGS, capsys)
    assert result["g_alpha"] == pytest.approx(0.815, abs=6e-4)
    assert result["g_beta"] == pytest.approx(0.204, abs=6e-4)
    assert result["beta_min_deg"] == pytest.approx(-30.0, abs=0.5)
    assert result["beta_max_deg"] == pytest.approx(17.0, abs=0.5)
    assert result["limiting_family"] == "alpha"


def test_free_spec_prints_case_study(capsys: pytest.CaptureFixture[str]) -> None:
    result = _run(SPEC_ARGS, capsys)
    assert set(result) >= {"eta", "b_beta_m", "d0_m", "beta1_deg", "beta2_deg"}
    assert result["eta"] == pytest.approx(0.714, abs=5e-4)
    assert result["b_beta_m"] == pytest.approx(0.0505, abs=5e-5)
    assert result["d0_m"] == pytest.approx(0.034, abs=5e-5)
    assert result["beta1_deg"] == pytest.approx(-8.2, abs=0.05)


def test_table_output_without_json(capsys: pytest.CaptureFixture[str]) -> None:
    parser = argparse.ArgumentParser()
    design_free.add_subcommands(parser.add_subparsers(dest="design_command", required=True))
    args = parser.parse_args(SPEC_ARGS)
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert "§2.3.1" in out.splitlines()[0]
    assert any(line.split()[:1] == ["beta1_deg"] for line in out.splitlines())


def test_impossible_spec_raises_model_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(InfeasibleDesignError, match=r"out of reach"):
        _run([*SPEC_ARGS[:6], "3", *SPEC_ARGS[7:]], capsys)


def test_out_of_domain_state_raises_model_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(ModelError, match=r"eta = 1.5 is outside"):
        _run(["free", "--eta", "1.5", *FREE_ARGS[3:]], capsys)


def test_main_reports_error_and_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("softinduct_ros.cli.design_braid")
    pytest.importorskip("softinduct_ros.cli.design_bellows")
    from softinduct_ros.cli.main import main

    assert main(["design", *RANGE_ARGS[:8], "0.001", "--d-fiber", "0.001"]) == 1
    assert capsys.readouterr().err.startswith("ERROR: max(G_alpha, G_beta)")


def test_main_runs_free_spec(capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("softinduct_ros.cli.design_braid")
    pytest.importorskip("softinduct_ros.cli.design_bellows")
    from softinduct_ros.cli.main import main

    assert main(["design", *SPEC_ARGS, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["eta"] == pytest.approx(0.714, abs=5e-4)
