"""``softinduct bag info|recover``: JSON and text output, one-line errors."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

import softinduct_ros.cli.bag as bag_command
import softinduct_ros.cli.main as cli_main
from softinduct_ros.bags.typestore import default_typestore
from softinduct_ros.bags.writer import BagWriter


@pytest.fixture(autouse=True)
def only_bag_command(monkeypatch: pytest.MonkeyPatch) -> None:
    """Register just this command, so other commands' import state cannot break these tests."""
    monkeypatch.setattr(cli_main, "_subcommand_modules", lambda: iter([bag_command]))


def _bool_bytes(value: bool) -> bytes:
    store = default_typestore()
    return bytes(
        store.serialize_cdr(store.types["std_msgs/msg/Bool"](data=value), "std_msgs/msg/Bool")
    )


def _write_bag(bag_dir: Path, count: int = 11) -> Path:
    with BagWriter(bag_dir, flush_interval_s=3600.0) as writer:
        writer.add_topic("/estop", "std_msgs/msg/Bool")
        for index in range(count):
            writer.write("/estop", _bool_bytes(index % 2 == 0), 5_000_000_000 + index * 100_000_000)
    return bag_dir


def _killed_bag(tmp_path: Path) -> Path:
    """Copy of a bag's file taken after a flush and before close: no index, no metadata."""
    snapshot = tmp_path / "killed"
    snapshot.mkdir()
    with BagWriter(tmp_path / "live", flush_interval_s=3600.0) as writer:
        writer.add_topic("/estop", "std_msgs/msg/Bool")
        for index in range(7):
            writer.write("/estop", _bool_bytes(True), 1 + index)
        writer.flush()
        shutil.copy(tmp_path / "live" / "live_0.mcap", snapshot / "killed_0.mcap")
    return snapshot


def test_info_json_reports_counts_and_duration(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag_dir = _write_bag(tmp_path / "b")
    assert cli_main.main(["bag", "info", str(bag_dir), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["message_count"] == 11
    assert info["duration_s"] == pytest.approx(1.0)
    assert info["topics"][0]["rate_hz"] == pytest.approx(10.0)


def test_info_text_looks_like_ros2_bag_info(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert cli_main.main(["bag", "info", str(_write_bag(tmp_path / "b"))]) == 0
    out = capsys.readouterr().out
    assert "Topic: /estop | Type: std_msgs/msg/Bool | Count: 11" in out


def test_recover_json_then_info_succeeds(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag_dir = _killed_bag(tmp_path)
    assert cli_main.main(["bag", "recover", str(bag_dir), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["topic_counts"] == {"/estop": 7}
    assert report["files"][0]["rebuilt"] is True
    assert cli_main.main(["bag", "info", str(bag_dir), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["message_count"] == 7


def test_recover_text_names_the_kept_original(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert cli_main.main(["bag", "recover", str(_killed_bag(tmp_path))]) == 0
    assert "original kept as killed_0.mcap.orig" in capsys.readouterr().out


@pytest.mark.parametrize("command", ["info", "recover"])
@pytest.mark.parametrize("damage", ["not_mcap", "missing"])
def test_bad_input_prints_one_error_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str, damage: str
) -> None:
    target = tmp_path / "input.mcap"
    if damage == "not_mcap":
        target.write_bytes(b"\x00garbage" * 20)
    assert cli_main.main(["bag", command, str(target)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("ERROR: ") and err.count("\n") == 1
    assert "Traceback" not in err


def test_info_on_killed_bag_points_to_recover(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag_dir = _killed_bag(tmp_path)
    assert cli_main.main(["bag", "info", str(bag_dir)]) == 1
    assert f"softinduct bag recover {bag_dir}" in capsys.readouterr().err


def test_truncated_bag_info_is_a_clean_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag_dir = _write_bag(tmp_path / "b")
    data = (bag_dir / "b_0.mcap").read_bytes()
    (bag_dir / "b_0.mcap").write_bytes(data[: len(data) - 40])
    assert cli_main.main(["bag", "info", str(bag_dir), "--json"]) == 1
    assert capsys.readouterr().err.startswith("ERROR: ")
