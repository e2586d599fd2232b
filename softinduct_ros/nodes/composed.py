"""Composed executable: several softinduct nodes in one process, spun by one chosen executor.

Every node is its own process by default (one console script each); at 1 kHz the per-process
Python and executor cost saturates a 2-core machine (DESIGN.md §4, docs/performance.md), so
this executable runs a chosen set of nodes together::

    python -m softinduct_ros.nodes.composed --nodes plant_sim,ldc1614_reader,calibration \\
        --executor events --ros-args --params-file config/revolute_sim.yaml

Parameters: with several nodes in one process, give parameter files keyed by node name (each
node reads its own section); a ``-p name:=value`` override would apply to every node.
Messages between the composed nodes are delivered in-process (``--intra-process``, default
``auto``: on with the single-threaded executors; :mod:`softinduct_ros.nodes.intra_process`):
no serialisation and no executor dispatch per hop, and a topic is written to DDS only while a
subscriber in another process (recorder, plant, ``ros2 topic echo``) is matched, so other
processes still see every topic. A composed node hears a topic that another composed node
publishes from that node only (a set-point injected from outside does not reach it); use
``--intra-process off`` for the plain DDS behaviour.

The nodes' periodic work (the reader's polls, the plant's integration ticks) runs on the
spinning thread between executor events (``--periodic executor``, the default:
:mod:`softinduct_ros.nodes.periodic`), so that with in-process delivery a scan reaches the valve
command in one call; measured against ``--periodic thread`` (each on a thread of its own) in
docs/performance.md, run M. Work that raises ends the process either way, with the error and its
traceback logged and exit code 1 (its nodes are closed first: valves vented, chip asleep;
:meth:`~softinduct_ros.nodes.base.SoftinductNode.start_periodic_work`). Threads share the GIL with the
spinning thread; ``--switch-interval-s`` (default Python's 5 ms) bounds how long one waits for it.
``--param NODE:NAME:=VALUE`` sets one node's parameter over its parameter files (what a launch
file's per-node inline values do for a node in its own process).

Executors (``--executor``): ``events`` (``rclpy.experimental.EventsExecutor``, the measured
choice: one C++ event queue instead of rebuilding a wait set per callback), ``single``
(``SingleThreadedExecutor``) or ``multi`` (``MultiThreadedExecutor``). The process stops
cleanly on SIGINT/SIGTERM through :func:`~softinduct_ros.nodes.runtime.run_nodes`: every
node's ``close()`` runs (valves vented, chip asleep, bag closed) before rclpy shuts down.
"""

from __future__ import annotations

import argparse
import enum
import importlib
import sys
from collections.abc import Callable, Sequence
from typing import NamedTuple

from rclpy.executors import Executor, MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor

from softinduct_ros.nodes.runtime import NodeFactory, run_nodes

__all__ = ["DEFAULT_SWITCH_INTERVAL_S", "NODE_CLASSES", "ComposedArguments", "ExecutorKind", "executor_factory",
           "main", "node_factories", "parse_arguments"]

#: GIL switch interval of the composed process, s: Python's default. The reader's acquisition
#: thread and the plant's integration thread wait for the GIL while the executor thread runs
#: callbacks; 0.5 ms instead (same runs, every node in one process, quiet machine) sensed 20-27 %
#: more scans at a saturating 1 kHz but with a 4x higher p99, and at 500 Hz cost 0.10 core more
#: for the same p99 (docs/performance.md), so the default stays.
DEFAULT_SWITCH_INTERVAL_S = 0.005

#: An empty ``--param`` value, as the YAML empty string rcl parses values with.
_EMPTY = "''"

#: Composable nodes: name -> (module, class). The name is the node's default name.
NODE_CLASSES: dict[str, tuple[str, str]] = {
    "plant_sim": ("plant_sim", "PlantSimNode"),
    "ldc1614_reader": ("ldc1614_reader", "Ldc1614ReaderNode"),
    "calibration": ("calibration", "CalibrationNode"),
    "joint_estimator": ("joint_estimator", "JointEstimatorNode"),
    "controller": ("controller", "ControllerNode"),
    "pneumatics": ("pneumatics", "PneumaticsNode"),
    "reference": ("reference", "ReferenceNode"),
    "recorder": ("recorder", "RecorderNode"),
    "player": ("player", "PlayerNode"),
}


class ExecutorKind(enum.Enum):
    """The executor that spins the composed nodes."""

    EVENTS = "events"
    SINGLE = "single"
    MULTI = "multi"


def executor_factory(kind: ExecutorKind) -> Callable[[], Executor]:
    """A zero-argument callable building the executor of ``kind`` (after ``rclpy.init``)."""
    if kind is ExecutorKind.EVENTS:
        return EventsExecutor
    if kind is ExecutorKind.MULTI:
        return MultiThreadedExecutor
    return SingleThreadedExecutor


def node_factories(names: Sequence[str]) -> list[NodeFactory]:
    """The node classes of ``names`` (keys of :data:`NODE_CLASSES`), in the given order.

    Raises:
        ValueError: an unknown or repeated node name (the message lists the known ones).
    """
    if len(set(names)) != len(names):
        raise ValueError(f"--nodes {','.join(names)}: a node may appear only once (node names must be unique)")
    factories: list[NodeFactory] = []
    for name in names:
        if name not in NODE_CLASSES:
            raise ValueError(f"--nodes: unknown node {name!r}; choose from {', '.join(NODE_CLASSES)}")
        module, cls = NODE_CLASSES[name]
        factories.append(getattr(importlib.import_module(f"softinduct_ros.nodes.{module}"), cls))
    return factories


class ComposedArguments(NamedTuple):
    """What the composed executable was asked to run."""

    names: list[str]
    executor: ExecutorKind
    intra_process: bool
    switch_interval_s: float
    #: periodic work (the reader's polls, the plant's ticks) on the spinning thread (``--periodic executor``)
    periodic_on_executor: bool = True
    #: ``(node, parameter, value)`` overrides for single nodes (``--param``), applied last
    overrides: tuple[tuple[str, str, str], ...] = ()

    def ros_arguments(self) -> list[str]:
        """The ``--param`` overrides as node-scoped rcl rules (``-p node:name:=value``) that come after
        the parameter files of the command line, so they take precedence over them."""
        rules = [arg for node, name, value in self.overrides for arg in ("-p", f"{node}:{name}:={value or _EMPTY}")]
        return ["--ros-args", *rules] if rules else []


def parse_arguments(argv: Sequence[str]) -> ComposedArguments:
    """The node names, executor and in-process delivery choice from the arguments before ``--ros-args``."""
    own = list(argv)
    if "--ros-args" in own:
        own = own[: own.index("--ros-args")]
    parser = argparse.ArgumentParser(prog="composed", description=__doc__.splitlines()[0])
    parser.add_argument("--nodes", required=True, help=f"comma-separated, from: {', '.join(NODE_CLASSES)}")
    parser.add_argument("--executor", default=ExecutorKind.EVENTS.value, choices=[k.value for k in ExecutorKind])
    parser.add_argument("--intra-process", default="auto", choices=["auto", "on", "off"],
                        help="deliver between the composed nodes in-process (auto: unless --executor multi)")
    parser.add_argument("--switch-interval-s", type=float, default=DEFAULT_SWITCH_INTERVAL_S,
                        help="how long a thread may hold the GIL while another waits (sys.setswitchinterval; "
                             f"default {DEFAULT_SWITCH_INTERVAL_S:g} s, Python's own)")
    parser.add_argument("--periodic", default="executor", choices=["executor", "thread"],
                        help="run the nodes' periodic work (reader polls, plant ticks) on the spinning thread "
                             "between executor events (default, measured) or each on a thread of its own")
    parser.add_argument("--realtime-priority", type=int, default=0, metavar="N",
                        help="run the process under SCHED_FIFO at priority N, 1-99 (softinduct_ros.nodes.realtime)")
    parser.add_argument("--param", action="append", default=[], metavar="NODE:NAME:=VALUE",
                        help="set one parameter of one composed node, over its parameter files (repeatable; "
                             "a launch file's per-node settings; -p name:=value would apply to every node)")
    parsed = parser.parse_args(own)
    if not 1e-5 <= parsed.switch_interval_s <= 1.0:
        parser.error(f"--switch-interval-s {parsed.switch_interval_s:g}: give a value in [1e-05, 1] s")
    names = [name.strip() for name in parsed.nodes.split(",") if name.strip()]
    if not names:
        parser.error("--nodes: give at least one node")
    kind = ExecutorKind(parsed.executor)
    if parsed.intra_process == "on" and kind is ExecutorKind.MULTI:
        parser.error("--intra-process on needs a single-threaded executor (--executor events or single): "
                     "in-process callbacks run on the thread that spins")
    intra = parsed.intra_process == "on" or (parsed.intra_process == "auto" and kind is not ExecutorKind.MULTI)
    overrides = tuple(_override(rule, names, parser) for rule in parsed.param)
    return ComposedArguments(names, kind, intra, parsed.switch_interval_s, parsed.periodic == "executor", overrides)


def _override(rule: str, names: Sequence[str], parser: argparse.ArgumentParser) -> tuple[str, str, str]:
    """``NODE:NAME:=VALUE`` -> (node, name, value); the node must be one of ``names``."""
    target, separator, value = rule.partition(":=")
    node, colon, name = target.partition(":")
    if not separator or not colon or not node or not name:
        parser.error(f"--param {rule}: write NODE:NAME:=VALUE (e.g. plant_sim:seed:=3)")
    if node not in names:
        parser.error(f"--param {rule}: node {node!r} is not composed here (--nodes {','.join(names)})")
    return node, name, value


def main(argv: Sequence[str] | None = None) -> None:
    """Console-script entry point: ``composed --nodes a,b [--executor events] [--intra-process auto]
    [--periodic executor|thread] [--switch-interval-s S] [--realtime-priority N]
    [--param NODE:NAME:=VALUE ...] [--ros-args ...]``."""
    args = list(sys.argv[1:] if argv is None else argv)
    parsed = parse_arguments(args)
    sys.setswitchinterval(parsed.switch_interval_s)
    try:
        factories = node_factories(parsed.names)
    except ValueError as err:
        print(f"ERROR: {err}", file=sys.stderr)
        sys.exit(2)
    sys.exit(run_nodes(factories, [sys.argv[0], *args, *parsed.ros_arguments()], executor_factory(parsed.executor),
                       local_bus=parsed.intra_process, periodic_on_executor=parsed.periodic_on_executor))


if __name__ == "__main__":
    main()
