"""nodes.msg_builder: messages built from their slots equal the generated constructors' (value and field types)."""

from __future__ import annotations

import array
import sys
from typing import Any

import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Empty, Header

from softinduct_msgs.msg import ActuatorLengthArray, InductanceArray, JointEstimate, PressureArray
from softinduct_ros.nodes import msg_builder
from softinduct_ros.nodes.msg_builder import builder_for
from softinduct_ros.nodes.msg_encoder import serializer_for

NAMES = ["muscle_1", "muscle_2"]
# What the graph's nodes publish, with every kind of field they fill.
CASES: list[tuple[type, dict[str, Any]]] = [
    (Time, {"sec": -3, "nanosec": 999_999_999}),
    (Header, {"stamp": Time(sec=1, nanosec=2), "frame_id": "sim"}),
    (Clock, {"clock": Time(sec=5)}),
    (InductanceArray, {"header": Header(frame_id="ldc"), "channel_names": NAMES, "data_codes": (1_234_567, 7),
                       "frequency_hz": array.array("d", [2.9e6, 3.1e6]), "inductance_h": [4.5e-6, 4.6e-6],
                       "error_flags": [0, 8], "sequence": 2**32 - 1}),
    (ActuatorLengthArray, {"header": Header(), "names": NAMES, "length_m": [0.27, 0.26],
                           "velocity_m_per_s": [0.0, -0.1], "valid": [True, False]}),
    (PressureArray, {"names": NAMES, "pressure_pa": [150e3, 120e3]}),
    (JointState, {"header": Header(frame_id="j"), "name": ["alpha"], "position": [0.1], "velocity": [0.0]}),
    (JointEstimate, {"mode": "revolute", "joint_names": ["alpha"], "position": [0.1], "valid": [True],
                     "actuator_healthy": [True, True], "u_a": 0.5, "lateral_offset_y_m": -1e-3,
                     "status_message": "ok"}),
    (DiagnosticStatus, {"level": b"\x01", "name": "pneumatics: cycle", "values": [KeyValue(key="k", value="v")]}),
    (Empty, {}),
]


def _field_types(msg: Any) -> dict[str, type]:
    return {name: type(getattr(msg, name)) for name in msg.get_fields_and_field_types()}


@pytest.mark.parametrize(("msg_type", "fields"), CASES, ids=lambda case: getattr(case, "__name__", ""))
@pytest.mark.parametrize("given", ["all fields", "no fields"])
def test_built_message_equals_the_constructed_one(msg_type: type, fields: dict[str, Any], given: str) -> None:
    kwargs = fields if given == "all fields" else {}
    built, constructed = builder_for(msg_type)(**kwargs), msg_type(**kwargs)
    assert type(built) is msg_type
    assert built == constructed, (built, constructed)
    assert _field_types(built) == _field_types(constructed)
    data = serializer_for(msg_type)(built)
    assert data == serializer_for(msg_type)(constructed)
    assert deserialize_message(data, msg_type) == constructed  # and rclpy reads it back


def test_defaults_are_fresh_objects_per_message() -> None:
    build = builder_for(InductanceArray)
    first, second = build(), build()
    first.header.frame_id = "changed"
    first.inductance_h.append(1.0)
    first.channel_names.append("extra")
    assert second == InductanceArray()


def test_numeric_sequences_are_copied_as_the_setters_copy_them() -> None:
    values = array.array("d", [1.0, 2.0])
    msg = builder_for(PressureArray)(pressure_pa=values)
    values[0] = 9.0
    assert list(msg.pressure_pa) == [1.0, 2.0]


def test_a_type_with_fixed_size_arrays_keeps_its_generated_constructor() -> None:
    assert builder_for(Imu) is Imu  # orientation_covariance is a numpy float64[9]


def test_with_ros_python_check_fields_the_generated_constructor_checks(monkeypatch: pytest.MonkeyPatch) -> None:
    module = sys.modules[PressureArray.__module__]
    monkeypatch.setattr(module, "ros_python_check_fields", "1")  # what ROS_PYTHON_CHECK_FIELDS=1 sets at import
    msg_builder._builder.cache_clear()
    try:
        assert builder_for(PressureArray) is PressureArray
    finally:
        monkeypatch.undo()
        msg_builder._builder.cache_clear()
    assert builder_for(PressureArray) is not PressureArray


def test_a_bad_value_is_refused_when_the_message_is_serialised() -> None:
    msg = builder_for(InductanceArray)(sequence=-1)  # uint32
    with pytest.raises(SystemError) as raised:  # rclpy's, from an OverflowError: as for a constructed message
        serialize_message(msg)
    assert isinstance(raised.value.__cause__, OverflowError)


def test_an_unknown_field_is_a_type_error() -> None:
    with pytest.raises(TypeError, match="unexpected keyword argument 'pressure'"):
        builder_for(PressureArray)(pressure=[1.0])
