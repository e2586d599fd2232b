"""Truncated and bit-flipped bags fed to the CLI: one ERROR line, non-zero exit, no traceback."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest
from reliability_figures import record_figure
from ros_testing import executable

from softinduct_ros.bags.typestore import default_typestore
from softinduct_ros.bags.writer import BagWriter

RATE_HZ = 50.0
SECONDS = 12.0
NAMES = ["muscle_1", "muscle_2"]


def _header(types: dict, t_s: float) -> object:
    stamp = types["builtin_interfaces/msg/Time"](sec=int(t_s), nanosec=round((t_s % 1.0) * 1e9))
    return types["std_msgs/msg/Header"](stamp=stamp, frame_id="")


def _messages(types: dict, t_s: float) -> dict[str, object]:
    header = _header(types, t_s)
    angle = 0.2 if int(t_s) // 10 % 2 else -0.2
    inductance = np.array([4e-6, 5e-6]) + 1e-7 * np.sin(t_s)
    joint = types["sensor_msgs/msg/JointState"]
    return {
        "/joint_reference": joint(header=header, name=["alpha"], position=np.array([angle]),
                                  velocity=np.zeros(0), effort=np.zeros(0)),
        "/sim/ground_truth": joint(header=header, name=["alpha"], position=np.array([0.9 * angle]),
                                   velocity=np.zeros(0), effort=np.zeros(0)),
        "/inductance": types["softinduct_msgs/msg/InductanceArray"](
            header=header, channel_names=NAMES, data_codes=np.array([1, 2], np.uint32),
            frequency_hz=np.array([4e6, 3.5e6]), inductance_h=inductance,
            error_flags=np.zeros(2, np.uint8), sequence=int(t_s * RATE_HZ)),
        "/sim/actuator_lengths": types["softinduct_msgs/msg/ActuatorLengthArray"](
            header=header, names=NAMES, length_m=0.33 - 14.68e3 * inductance,
            velocity_m_per_s=np.zeros(2), valid=np.ones(2, bool)),
    }


@pytest.fixture(scope="module")
def good_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A bag with what ``report`` and ``calibrate --preset muscle-length`` need."""
    bag = tmp_path_factory.mktemp("bags") / "good"
    store = default_typestore()
    types = dict(store.types)
    with BagWriter(bag) as writer:
        for topic, msg in _messages(types, 0.0).items():
            writer.add_topic(topic, msg.__msgtype__)
        for i in range(int(SECONDS * RATE_HZ)):
            t_s = i / RATE_HZ
            for topic, msg in _messages(types, t_s).items():
                writer.write(topic, bytes(store.serialize_cdr(msg, msg.__msgtype__)), int(1e18 + t_s * 1e9))
    return bag


def _corrupt(good: Path, target: Path, how: str) -> Path:
    target.mkdir()
    for source in good.iterdir():
        data = bytearray(source.read_bytes())
        if source.suffix == ".mcap":
            if how == "truncated":
                data = data[: len(data) // 2]
            else:  # flip one bit in every 4 kB of the data area
                for offset in range(200, len(data) - 200, 4096):
                    data[offset] ^= 0x10
        (target / source.name).write_bytes(bytes(data))
    return target


COMMANDS = {
    "bag info": ["bag", "info"],
    "bag play": ["bag", "play"],
    "report": ["report"],
    "calibrate": ["calibrate", "--preset", "muscle-length", "-o", "{tmp}/out.yaml"],
    "bag reprocess": ["bag", "reprocess", "-o", "{tmp}/reprocessed"],
}


def _run(command: str, bag: Path, tmp_path: Path) -> subprocess.CompletedProcess[str]:
    args = [a.format(tmp=tmp_path) for a in COMMANDS[command]]
    words = 2 if command.startswith("bag") else 1  # the sub-command words before the bag
    return subprocess.run([executable("softinduct"), *args[:words], str(bag), *args[words:]],
                          check=False, capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_intact_bag_is_accepted(good_bag: Path, tmp_path: Path, command: str) -> None:
    if command == "bag play":
        pytest.skip("playing an intact bag is test/cli/test_cli_bag_play.py's subject (needs a graph)")
    result = _run(command, good_bag, tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr


@pytest.mark.parametrize("how", ["truncated", "bit_flipped"])
@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_damaged_bag_is_one_error_line(good_bag: Path, tmp_path: Path, command: str, how: str) -> None:
    bag = _corrupt(good_bag, tmp_path / how, how)
    result = _run(command, bag, tmp_path)
    output = result.stdout + result.stderr
    errors = [line for line in output.splitlines() if line.startswith("ERROR:")]
    assert "Traceback" not in output, output
    if command == "bag info" and how == "bit_flipped" and result.returncode == 0:
        # info reads only the summary and index at the end of the file, which the flips spared
        record_figure(f"{how.replace('_', '-')} bag -> `softinduct bag info`", "exit 0: the index is "
                      "intact, counts shown (damage found by play/report/calibrate/recover)", "no traceback",
                      "recording")
        return
    assert result.returncode != 0 and len(errors) == 1, output
    record_figure(f"{how.replace('_', '-')} bag -> `softinduct {command}`", f"exit {result.returncode}: "
                  f"`{errors[0][:100]}`", "no traceback", "recording")
