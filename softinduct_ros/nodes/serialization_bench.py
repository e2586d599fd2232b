"""Building and serialising the graph's messages: generated code vs rclpy's, in one process.

The nodes build their messages with :mod:`softinduct_ros.nodes.msg_builder`; the baseline is the
rosidl-generated constructor with the same fields. The in-process bus hands a recorder each
message's CDR bytes (:mod:`softinduct_ros.nodes.intra_process`), written by the per-type code of
:mod:`softinduct_ros.nodes.msg_encoder`; the baseline, on the same messages, is
``rclpy.serialization.serialize_message``. Messages as the graph's nodes fill them (two
actuators, the revolute joint; a Header with its stamp). Best of ``repeats`` runs, microseconds
per message.

It imports rclpy, so it lives with the node shells; ``softinduct bench`` (pure) runs it in a
child process: ``.venv/bin/python -m softinduct_ros.nodes.serialization_bench [calls] [--json]``.
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable
from typing import Any

from builtin_interfaces.msg import Time
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

from softinduct_msgs.msg import ActuatorLengthArray, InductanceArray, JointEstimate, PressureArray
from softinduct_ros.nodes.msg_builder import builder_for
from softinduct_ros.nodes.msg_encoder import serializer_for

__all__ = ["graph_fields", "graph_messages", "main", "run"]


def graph_fields() -> dict[str, tuple[type, dict[str, Any]]]:
    """Type and fields of one message of each chain type, filled as the nodes fill them (the header
    is built with the message, as the reader and the plant do)."""
    names = ["muscle_1", "muscle_2"]
    return {
        "InductanceArray": (InductanceArray, {
            "channel_names": names, "data_codes": [1_234_567, 2_345_678], "frequency_hz": [2.9e6, 3.1e6],
            "inductance_h": [4.1e-6, 5.2e-6], "error_flags": [0, 0], "sequence": 42}),
        "ActuatorLengthArray": (ActuatorLengthArray, {
            "names": names, "length_m": [0.27, 0.26], "velocity_m_per_s": [float("nan")] * 2, "valid": [True, True]}),
        "JointEstimate": (JointEstimate, {
            "mode": "revolute", "joint_names": ["alpha"], "position": [0.1], "velocity": [0.0], "valid": [True],
            "actuator_names": names, "actuator_position": [0.27, 0.26], "actuator_force_n": [30.0, 25.0],
            "connection_stretch_m": [1e-3, 2e-3], "actuator_healthy": [True, True], "status_message": "ok"}),
        "JointState": (JointState, {"name": ["alpha"], "position": [0.1], "velocity": [0.0]}),
        "PressureArray": (PressureArray, {"names": names, "pressure_pa": [150e3, 120e3]}),
    }


def graph_messages() -> dict[str, Any]:
    """One message of each chain type (:func:`graph_fields`)."""
    return {name: _constructed(msg_type, fields) for name, (msg_type, fields) in graph_fields().items()}


def _constructed(msg_type: type, fields: dict[str, Any]) -> Any:
    return msg_type(header=Header(stamp=Time(sec=1_765_000_000, nanosec=123_456_789), frame_id="ldc1614"), **fields)


def _built(build: Callable[..., Any], fields: dict[str, Any]) -> Any:
    return build(header=_header(stamp=_time(sec=1_765_000_000, nanosec=123_456_789), frame_id="ldc1614"), **fields)


_header, _time = builder_for(Header), builder_for(Time)


def _best_us(call: Callable[[], object], calls: int, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            call()
        best = min(best, (time.perf_counter() - start) / calls)
    return best * 1e6


def run(calls: int = 20_000, repeats: int = 5) -> dict[str, Any]:
    """Per message type: serialising ``{"ours_us", "rclpy_us", "ratio"}`` (ratio = ours / rclpy) and
    building ``{"build_us", "constructor_us", "build_ratio"}``, plus the settings."""
    figures: dict[str, Any] = {"calls": calls, "repeats": repeats, "types": {}}
    for name, (msg_type, fields) in graph_fields().items():
        msg, ours, build = _constructed(msg_type, fields), serializer_for(msg_type), builder_for(msg_type)
        ours_us = _best_us(lambda m=msg, f=ours: f(m), calls, repeats)
        rclpy_us = _best_us(lambda m=msg: serialize_message(m), calls, repeats)
        build_us = _best_us(lambda f=fields, b=build: _built(b, f), calls, repeats)
        constructor_us = _best_us(lambda t=msg_type, f=fields: _constructed(t, f), calls, repeats)
        figures["types"][name] = {"ours_us": ours_us, "rclpy_us": rclpy_us, "ratio": ours_us / rclpy_us,
                                  "build_us": build_us, "constructor_us": constructor_us,
                                  "build_ratio": build_us / constructor_us}
    return figures


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Print the table (or, with ``--json``, one JSON object) and return the figures."""
    args = list(sys.argv[1:] if argv is None else argv)
    as_json = "--json" in args
    numbers = [a for a in args if a != "--json"]
    figures = run(int(numbers[0]) if numbers else 20_000)
    if as_json:
        print(json.dumps(figures))
        return figures
    print(f"{'message':<22}{'serialise: ours, us':>21}{'rclpy, us':>12}{'ratio':>8}"
          f"{'build: ours, us':>18}{'constructor, us':>17}{'ratio':>8}")
    for name, row in figures["types"].items():
        print(f"{name:<22}{row['ours_us']:>21.2f}{row['rclpy_us']:>12.2f}{row['ratio']:>8.2f}"
              f"{row['build_us']:>18.2f}{row['constructor_us']:>17.2f}{row['build_ratio']:>8.2f}")
    return figures


if __name__ == "__main__":
    main()
