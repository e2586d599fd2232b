"""nodes.serialization_bench on a tiny configuration (no timing assertion)."""

from __future__ import annotations

import math

from rclpy.serialization import deserialize_message

from softinduct_ros.nodes import serialization_bench as serialization
from softinduct_ros.nodes.msg_builder import builder_for
from softinduct_ros.nodes.msg_encoder import serializer_for


def test_every_chain_type_gets_both_timings_and_a_ratio() -> None:
    figures = serialization.run(calls=20, repeats=1)
    assert set(figures["types"]) == set(serialization.graph_messages())
    for row in figures["types"].values():
        assert row["ours_us"] > 0 and row["rclpy_us"] > 0
        assert math.isclose(row["ratio"], row["ours_us"] / row["rclpy_us"])
        assert row["build_us"] > 0 and row["constructor_us"] > 0
        assert math.isclose(row["build_ratio"], row["build_us"] / row["constructor_us"])


def test_the_built_and_the_constructed_messages_are_equal() -> None:
    for msg_type, fields in serialization.graph_fields().values():
        built, constructed = serialization._built(builder_for(msg_type), fields), serialization._constructed(msg_type, fields)
        assert serializer_for(msg_type)(built) == serializer_for(msg_type)(constructed)  # == is False for NaN fields


def test_the_timed_messages_serialise_to_themselves() -> None:
    for msg in serialization.graph_messages().values():
        decoded = deserialize_message(serializer_for(type(msg))(msg), type(msg))
        assert repr(decoded) == repr(msg)
