"""``softinduct bag play``: runs the player in-process and exits 0 when the bag is played."""

from __future__ import annotations

import argparse
import random
from pathlib import Path

import pytest
from bag_cli_testkit import only_bag_command_fixture, write_joint_bag  # noqa: F401

import softinduct_ros.cli.main as cli_main
from softinduct_ros.cli.bag_play import player_arguments

pytestmark = pytest.mark.usefixtures("only_bag_command")


@pytest.fixture
def bag(tmp_path: Path) -> Path:
    return write_joint_bag(tmp_path / "joints")


def test_options_become_ros_parameters(tmp_path: Path) -> None:
    args = argparse.Namespace(bag=tmp_path, rate=2.0, loop=True, start_offset=0.5, duration=0.0,
                              clock=100.0, delay=0.0, topics=["/a"], remap=["/a:=/b"])
    command = player_arguments(args)
    assert command[1] == "--ros-args"
    params = dict(p.split(":=", 1) for p in command[3::2])
    assert (params["rate"], params["loop"], params["topics"], params["remap"]) == (
        "2.0", "true", '["/a"]', '["/a:=/b"]')


@pytest.mark.ros
def test_play_exits_zero_when_done(bag: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ROS_DOMAIN_ID", str(random.SystemRandom().randint(1, 101)))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    status = cli_main.main(["bag", "play", str(bag), "--rate", "20", "--clock", "50",
                            "--remap", "/pressures:=/replayed"])
    assert status == 0


@pytest.mark.parametrize(("extra", "message"), [
    (["--remap", "/pressures=/x"], "must be 'old:=new'"),
    (["--topics", "/nope"], "are not in bag"),
])
def test_play_user_error_is_one_line(bag: Path, extra: list[str], message: str,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    assert cli_main.main(["bag", "play", str(bag), *extra]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("ERROR: ") and message in err and len(err.splitlines()) == 1
