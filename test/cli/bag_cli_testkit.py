"""A small bag for the ``softinduct bag play|plot`` tests: /joint_states and /pressures at 50 Hz."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import softinduct_ros.cli.bag as bag_command
import softinduct_ros.cli.main as cli_main
from softinduct_ros.bags.typestore import default_typestore
from softinduct_ros.bags.writer import BagWriter

PERIOD_NS = 20_000_000
COUNT = 25
START_NS = 1_700_000_000_000_000_000


def write_joint_bag(bag_dir: Path) -> Path:
    """Write ``COUNT`` JointState (position = [i, -i] rad) and PressureArray messages."""
    store = default_typestore()
    types = store.types
    with BagWriter(bag_dir) as writer:
        writer.add_topic("/joint_states", "sensor_msgs/msg/JointState")
        writer.add_topic("/pressures", "softinduct_msgs/msg/PressureArray")
        for i in range(COUNT):
            header = types["std_msgs/msg/Header"](
                stamp=types["builtin_interfaces/msg/Time"](sec=i, nanosec=0), frame_id="")
            joints = types["sensor_msgs/msg/JointState"](
                header=header, name=["a", "b"], position=np.array([i, -i], float),
                velocity=np.zeros(2), effort=np.zeros(2))
            pressures = types["softinduct_msgs/msg/PressureArray"](
                header=header, names=["m1"], pressure_pa=np.array([1000.0 * i]))
            for topic, msg in (("/joint_states", joints), ("/pressures", pressures)):
                data = bytes(store.serialize_cdr(msg, msg.__msgtype__))
                writer.write(topic, data, START_NS + i * PERIOD_NS)
    return bag_dir


@pytest.fixture(name="only_bag_command")
def only_bag_command_fixture(monkeypatch: pytest.MonkeyPatch) -> None:
    """Register just ``bag``, so other commands' import state cannot break these tests."""
    monkeypatch.setattr(cli_main, "_subcommand_modules", lambda: iter([bag_command]))
