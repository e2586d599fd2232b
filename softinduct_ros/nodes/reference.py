"""``reference``: publishes a joint reference sequence on ``/joint_reference`` and then exits.

The sequence (``sequence``) is one of the seed's frozen protocols
(:func:`~softinduct_ros.control.reference.revolute_protocol_sequence`: 21 steps in ±30°;
:func:`~softinduct_ros.control.reference.bellows_protocol_sequence`: ten (u, v) steps per load
case) or a YAML file (``sequence = file``, ``sequence_file``; schema in
:func:`~softinduct_ros.control.reference.load_reference_yaml`). ``steps`` keeps the first N
steps (0: all), ``repeat`` plays it several times (the bellows protocol used 3),
``step_duration_s`` sets the protocols' step length (a file gives its own).

Playback starts ``start_delay_s`` after the node starts, or after ``/joint_reference`` has
``wait_for_subscribers`` subscribers when that is > 0 (steady clock), and publishes a
sensor_msgs/JointState (``name`` = ``joint_names`` or the sequence's component names,
``position`` in rad) at ``rate_hz``. At the end it publishes the final value once more, logs,
and ends the process with status 0 (:meth:`~softinduct_ros.nodes.base.SoftinductNode.request_stop`),
so a launcher can end the run.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

from sensor_msgs.msg import JointState

from softinduct_ros.control.errors import ControlError
from softinduct_ros.control.reference import (
    BellowsLoadCase,
    ReferenceSequence,
    bellows_protocol_sequence,
    load_reference_yaml,
    revolute_protocol_sequence,
)
from softinduct_ros.errors import ConfigurationError, InputFileError
from softinduct_ros.nodes.base import SoftinductNode
from softinduct_ros.nodes.parameters import ParameterSpec
from softinduct_ros.nodes.runtime import main_for

__all__ = ["PARAMETERS", "ReferenceNode", "main", "reference_sequence"]

_SEQUENCES = ("revolute_protocol", "bellows_0kg", "bellows_9kg", "file")

PARAMETERS: tuple[ParameterSpec, ...] = tuple(ParameterSpec(*args, read_only=True, **kw) for *args, kw in (
    ("sequence", str, "revolute_protocol", "reference sequence", "", {"choices": _SEQUENCES}),
    ("sequence_file", str, "", "YAML steps file for sequence = file", "", {}),
    ("steps", int, 0, "play only the first N steps (0: all)", "", {"min_value": 0, "max_value": 100000}),
    ("repeat", int, 1, "number of times the sequence is played", "", {"min_value": 1, "max_value": 1000}),
    ("step_duration_s", float, 10.0, "step length of the protocol sequences", "s",
     {"min_value": 0.001, "max_value": 3600.0}),
    ("joint_names", str, [], "JointState names (empty: the sequence's component names)", "", {"array": True}),
    ("rate_hz", float, 50.0, "publication rate", "Hz", {"min_value": 0.1, "max_value": 1000.0}),
    ("start_delay_s", float, 0.0, "wait before the first step", "s", {"min_value": 0.0, "max_value": 3600.0}),
    ("wait_for_subscribers", int, 0, "start the delay once /joint_reference has this many subscribers", "",
     {"min_value": 0, "max_value": 100}),
))


def reference_sequence(values: Mapping[str, Any]) -> ReferenceSequence:
    """The sequence the parameters describe (raises a ConfigurationError/InputFileError)."""
    name, duration = values["sequence"], values["step_duration_s"]
    if name == "file":
        if not values["sequence_file"]:
            raise ConfigurationError("sequence = file needs sequence_file (a YAML steps file)")
        sequence = load_reference_yaml(values["sequence_file"])
    elif name == "revolute_protocol":
        sequence = revolute_protocol_sequence(duration)
    else:
        load = BellowsLoadCase.NO_LOAD_0KG if name == "bellows_0kg" else BellowsLoadCase.LOAD_9KG
        sequence = bellows_protocol_sequence(load, duration)
    if values["steps"]:
        n = values["steps"]
        sequence = ReferenceSequence(sequence.values[:n], sequence.durations_s[:n], sequence.names)
    return sequence.repeated(values["repeat"])


def _check(values: Mapping[str, Any]) -> str | None:
    try:
        sequence = reference_sequence(values)
    except (ControlError, InputFileError, ConfigurationError) as err:
        return str(err)
    names = values["joint_names"]
    if names and len(names) != len(sequence.names):
        return f"joint_names {names} must have {len(sequence.names)} entries {list(sequence.names)}"
    return None


class ReferenceNode(SoftinductNode):
    """The reference node (see the module docstring)."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("reference", PARAMETERS, [_check], **node_kwargs)
        values = self.params.values()
        self._sequence = reference_sequence(values)
        self._names = values["joint_names"] or list(self._sequence.names)
        self._start_s: float | None = None
        self._publisher = self.create_publisher(JointState, "/joint_reference", 10)
        self._timer = self.create_timer(1.0 / values["rate_hz"], self._tick)
        self.get_logger().info(
            f"reference: {values['sequence']}, {len(self._sequence.durations_s)} steps, "
            f"{self._sequence.total_duration_s:g} s, starting {values['start_delay_s']:g} s after "
            f"{values['wait_for_subscribers']} subscriber(s)")

    def _publish(self, t_s: float) -> None:
        msg = JointState(name=self._names, position=[float(v) for v in self._sequence.sample(t_s)])
        msg.header.stamp = self.get_clock().now().to_msg()
        self._publisher.publish(msg)

    def _started_s(self) -> float | None:
        if self._start_s is None and (
                self._publisher.get_subscription_count() >= self.params["wait_for_subscribers"]):
            self._start_s = time.monotonic() + self.params["start_delay_s"]
        return self._start_s

    def _tick(self) -> None:
        start_s = self._started_s()
        if start_s is None or time.monotonic() < start_s:
            return
        t_s = time.monotonic() - start_s
        if self._sequence.finished(t_s):
            self._publish(self._sequence.total_duration_s)
            self._timer.cancel()
            self.get_logger().info(f"reference: sequence finished after {t_s:.3f} s")
            self.request_stop(0)
            return
        self._publish(t_s)


main = main_for(ReferenceNode)

if __name__ == "__main__":
    main()
