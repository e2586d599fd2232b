"""Serialising the graph's messages for an in-process recorder: generated writers vs rclpy.

The in-process bus hands a recorder each message's CDR bytes
(:mod:`softinduct_ros.nodes.intra_process`), written by the per-type code of
:mod:`softinduct_ros.nodes.msg_encoder`; the baseline, in the same process on the same
messages, is ``rclpy.serialization.serialize_message``. Messages as the graph's nodes fill them
(two actuators, the revolute joint). Best of ``repeats`` runs, microseconds per message.

It imports rclpy, so it lives with the node shells; ``softinduct bench`` (pure) runs it in a
child process: ``.venv/bin/python -m softinduct_ros.nodes.serialization_bench [calls] [--json]``.
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable
from typing import Any

from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from softinduct_msgs.msg import ActuatorLengthArray, InductanceArray, JointEstimate, PressureArray
from softinduct_ros.nodes.msg_encoder import serializer_for

__all__ = ["graph_messages", "main", "run"]


def graph_messages() -> dict[str, Any]:
    """One message of each chain type, filled as the nodes fill them."""
    names = ["muscle_1", "muscle_2"]
    scan = InductanceArray(channel_names=names, data_codes=[1_234_567, 2_345_678], frequency_hz=[2.9e6, 3.1e6],
                           inductance_h=[4.1e-6, 5.2e-6], error_flags=[0, 0], sequence=42)
    scan.header.frame_id = "ldc1614"
    estimate = JointEstimate(mode="revolute", joint_names=["alpha"], position=[0.1], velocity=[0.0], valid=[True],
                             actuator_names=names, actuator_position=[0.27, 0.26], actuator_force_n=[30.0, 25.0],
                             connection_stretch_m=[1e-3, 2e-3], actuator_healthy=[True, True], status_message="ok")
    return {
        "InductanceArray": scan,
        "ActuatorLengthArray": ActuatorLengthArray(names=names, length_m=[0.27, 0.26],
                                                   velocity_m_per_s=[float("nan")] * 2, valid=[True, True]),
        "JointEstimate": estimate,
        "JointState": JointState(name=["alpha"], position=[0.1], velocity=[0.0]),
        "PressureArray": PressureArray(names=names, pressure_pa=[150e3, 120e3]),
    }


def _best_us(call: Callable[[], object], calls: int, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            call()
        best = min(best, (time.perf_counter() - start) / calls)
    return best * 1e6


def run(calls: int = 20_000, repeats: int = 5) -> dict[str, Any]:
    """Per message type: ``{"ours_us", "rclpy_us", "ratio"}`` (ratio = ours / rclpy), plus the settings."""
    figures: dict[str, Any] = {"calls": calls, "repeats": repeats, "types": {}}
    for name, msg in graph_messages().items():
        ours = serializer_for(type(msg))
        ours_us = _best_us(lambda m=msg, f=ours: f(m), calls, repeats)
        rclpy_us = _best_us(lambda m=msg: serialize_message(m), calls, repeats)
        figures["types"][name] = {"ours_us": ours_us, "rclpy_us": rclpy_us, "ratio": ours_us / rclpy_us}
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
    print(f"{'message':<22}{'generated, us':>15}{'rclpy, us':>12}{'ratio':>8}")
    for name, row in figures["types"].items():
        print(f"{name:<22}{row['ours_us']:>15.2f}{row['rclpy_us']:>12.2f}{row['ratio']:>8.2f}")
    return figures


if __name__ == "__main__":
    main()
