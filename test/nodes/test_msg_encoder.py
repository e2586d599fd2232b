"""nodes.msg_encoder: generated CDR writers against rclpy (decodes to the same message) and rosbags (same bytes)."""

from __future__ import annotations

import math
from typing import Any
from unittest import mock

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseWithCovariance
from hypothesis import given, settings
from hypothesis import strategies as st
from rcl_interfaces.msg import Log, ParameterEvent
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import CameraInfo, JointState
from std_msgs.msg import Bool, Empty, Header, Int32, String

from softinduct_msgs.msg import ActuatorLengthArray, InductanceArray, JointEstimate, PressureArray
from softinduct_ros.bags.typestore import default_typestore
from softinduct_ros.nodes import msg_encoder
from softinduct_ros.nodes.msg_encoder import serializer_for

STORE = default_typestore()
names = st.lists(st.text(max_size=6), max_size=4)
doubles = st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=4)
u32 = st.integers(0, 2**32 - 1)


def _ros_name(msg: Any) -> str:
    module = type(msg).__module__.split(".")[0]
    return f"{module}/msg/{type(msg).__name__}"


def _check(msg: Any) -> None:
    """rclpy decodes our bytes to ``msg``; rosbags decodes them (its size check included) and writes the same
    bytes back. (rclpy's own bytes carry uninitialised padding, so they are not compared directly.) The
    generated code wrote them: falling back to rclpy's serialiser fails the check."""
    with mock.patch.object(msg_encoder, "serialize_message", side_effect=AssertionError("fell back to rclpy")):
        ours = serializer_for(type(msg))(msg)
    assert ours[:4] == b"\x00\x01\x00\x00"
    assert _same(deserialize_message(ours, type(msg)), msg)
    assert bytes(STORE.serialize_cdr(STORE.deserialize_cdr(ours, _ros_name(msg)), _ros_name(msg))) == ours


def _same(a: Any, b: Any) -> bool:
    """Message equality with NaN equal to NaN (rclpy's == is False for NaN fields)."""
    return serialize_message(a) == serialize_message(b) or repr(a) == repr(b) and "nan" in repr(a)


def _header(frame: str, sec: int, nanosec: int) -> Header:
    msg = Header(frame_id=frame)
    msg.stamp.sec, msg.stamp.nanosec = sec, nanosec
    return msg


headers = st.builds(_header, st.text(max_size=5), st.integers(-(2**31), 2**31 - 1), st.integers(0, 999_999_999))


@settings(max_examples=60, deadline=None)
@given(headers, names, st.data())
def test_inductance_arrays(header: Header, channels: list[str], data: st.DataObject) -> None:
    n = len(channels)
    fixed = st.lists(st.floats(allow_nan=True), min_size=n, max_size=n)
    msg = InductanceArray(header=header, channel_names=channels, frequency_hz=data.draw(fixed),
                          inductance_h=data.draw(fixed), data_codes=data.draw(st.lists(u32, min_size=n, max_size=n)),
                          error_flags=data.draw(st.lists(st.integers(0, 255), min_size=n, max_size=n)),
                          sequence=data.draw(u32))
    _check(msg)


@settings(max_examples=60, deadline=None)
@given(headers, names, doubles, st.lists(st.booleans(), max_size=4))
def test_lengths_and_pressures(header: Header, labels: list[str], values: list[float], valid: list[bool]) -> None:
    _check(ActuatorLengthArray(header=header, names=labels, length_m=values, velocity_m_per_s=values, valid=valid))
    _check(PressureArray(header=header, names=labels, pressure_pa=values))


@settings(max_examples=60, deadline=None)
@given(headers, st.text(max_size=9), names, doubles, st.lists(st.booleans(), max_size=3), st.floats(),
       st.text(max_size=20))
def test_joint_estimates(header: Header, mode: str, joints: list[str], values: list[float], flags: list[bool],
                         half: float, status: str) -> None:
    _check(JointEstimate(header=header, mode=mode, joint_names=joints, position=values, velocity=values[::-1],
                         valid=flags, actuator_names=joints[::-1], actuator_position=values, actuator_force_n=values,
                         connection_stretch_m=values[:1], actuator_healthy=flags[::-1], u_a=half, v_a=-half,
                         u_b=0.0, v_b=1.0, lateral_offset_x_m=half, lateral_offset_y_m=2.0, status_message=status))


@pytest.mark.parametrize("msg", [
    Header(), Empty(), String(data="h\u00e9llo \u2713"), Bool(data=True), Int32(data=-5),
    JointState(name=["a", "bc"], position=[1.0, math.inf], velocity=[], effort=[0.5]),
    DiagnosticArray(status=[DiagnosticStatus(level=b"\x02", name="n", message="m", hardware_id="",
                                             values=[KeyValue(key="k", value="v"), KeyValue(key="", value="w")])]),
    Log(name="node", msg="hello", file="f.py", function="g", line=7, level=20),
    PoseWithCovariance(covariance=[float(i) for i in range(36)]),  # a fixed-size array
    CameraInfo(distortion_model="plumb_bob", d=[0.1, -0.2], k=[float(i) for i in range(9)]),  # one after a sequence
], ids=lambda m: type(m).__name__)
def test_other_message_types(msg: Any) -> None:
    _check(msg)


def test_a_type_with_an_unsupported_field_uses_rclpys_serialiser() -> None:
    assert serializer_for(ParameterEvent) is serialize_message  # Parameter values hold sequence<octet>


def test_a_value_the_generated_code_cannot_pack_is_left_to_rclpys_serialiser() -> None:
    msg = Int32()
    msg._data = 2**40  # bypasses the setter's range check, as a buggy publisher could
    assert serializer_for(Int32)(msg) == serialize_message(msg)  # whatever rclpy (and so DDS) makes of it
