"""Typestore: custom types registered, definitions self-describing, hashes as rosidl's."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from bag_testkit import make_message, serialize
from mcap_ros2._dynamic import generate_dynamic

from softinduct_ros.bags.errors import BagConfigError
from softinduct_ros.bags.typestore import (
    CUSTOM_PACKAGE,
    build_typestore,
    find_msg_dir,
    message_definition,
    msgtype_name,
    type_hash,
)

CUSTOM_TYPES = ["InductanceArray", "ActuatorLengthArray", "PressureArray", "JointEstimate"]


@pytest.mark.parametrize("name", CUSTOM_TYPES)
def test_custom_type_hash_equals_rosidl_generated_hash(name: str) -> None:
    generated = Path(sys.prefix) / "share" / CUSTOM_PACKAGE / "msg" / f"{name}.json"
    if not generated.is_file():
        pytest.skip("softinduct_msgs is not built into this prefix")
    hashes = json.loads(generated.read_text())["type_hashes"]
    expected = next(
        h["hash_string"] for h in hashes if h["type_name"] == f"{CUSTOM_PACKAGE}/msg/{name}"
    )
    assert type_hash(f"{CUSTOM_PACKAGE}/msg/{name}") == expected


def test_definition_has_nested_sections_and_constants() -> None:
    text = message_definition("softinduct_msgs/InductanceArray")
    assert "uint8 ERROR_WATCHDOG=4" in text
    assert "\n" + "=" * 80 + "\nMSG: std_msgs/Header\n" in text
    assert "MSG: builtin_interfaces/Time" in text


def test_definition_alone_decodes_serialized_bytes_with_mcap_ros2() -> None:
    msgtype = "softinduct_msgs/msg/InductanceArray"
    message = make_message(msgtype, 7)
    decoder = generate_dynamic(msgtype, message_definition(msgtype))[msgtype]
    decoded = decoder(serialize(message, msgtype))
    assert decoded.sequence == 7
    np.testing.assert_array_equal(decoded.inductance_h, message.inductance_h)


def test_unknown_type_is_a_config_error() -> None:
    with pytest.raises(BagConfigError, match="unknown message type 'pkg/msg/Nope'"):
        type_hash("pkg/msg/Nope")


def test_msgtype_name_normalizes_short_form() -> None:
    assert msgtype_name("std_msgs/Header") == "std_msgs/msg/Header"


def test_msg_dir_is_found_through_ament_prefix_path(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = tmp_path / "share" / CUSTOM_PACKAGE / "msg"
    folder.mkdir(parents=True)
    (folder / "Extra.msg").write_text("float64 value_h\n")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path))
    assert find_msg_dir() == folder
    assert "float64 value_h" in message_definition(
        "softinduct_msgs/msg/Extra", build_typestore([folder])
    )


def test_invalid_msg_file_is_a_config_error(tmp_path: Path) -> None:
    (tmp_path / "Broken.msg").write_text("float64[ oops\n")
    with pytest.raises(BagConfigError, match="cannot register"):
        build_typestore([tmp_path])
