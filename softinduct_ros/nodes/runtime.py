"""Process runtime of the node executables: init, spin, clean shutdown on SIGINT/SIGTERM.

rclpy's own signal handlers shut the context down at once, after which a node can no longer
publish its last words (a vented valve command, the chip put to sleep, a closed bag). So the
runtime installs its own SIGINT/SIGTERM handlers that only request a stop; the spin loop notices
within one wait period, calls each node's ``close()`` while the context is still valid, then
destroys the nodes and shuts rclpy down.

``kill -USR1 <pid>`` prints the Python stack of every thread of a running node process to its
stderr (:mod:`faulthandler`: it works while a thread holds the GIL in C code, e.g. blocked in a
publish), without stopping it: what a node that stopped publishing is doing.
"""

from __future__ import annotations

import faulthandler
import math
import re
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from types import FrameType

import rclpy
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

try:  # the pybind module's name is not public API; fall back to any RuntimeError
    from rclpy._rclpy_pybind11 import RCLError
except ImportError:  # pragma: no cover - other rclpy builds
    RCLError = RuntimeError

from softinduct_ros.errors import ConfigurationError, SoftinductError
from softinduct_ros.nodes.intra_process import enable_local_bus
from softinduct_ros.nodes.parameters import UnknownParameterError
from softinduct_ros.nodes.periodic import run_periodic_on_executor
from softinduct_ros.nodes.realtime import apply_realtime_priority, realtime_priority
from softinduct_ros.paramfile import read_node_parameters

__all__ = ["NodeFactory", "StopRequest", "main_for", "params_files", "run_nodes"]

NodeFactory = Callable[[], Node]

# Upper bound on how long a stop request waits for the executor to return from a wait.
_WAIT_PERIOD_S = 0.05


class StopRequest:
    """A stop flag set from signal handlers (or by a node, e.g. when a sequence ends)."""

    def __init__(self) -> None:
        self._event = threading.Event()
        self.exit_code = 0

    def request(self, exit_code: int = 0) -> None:
        """Ask the runtime to stop; the first non-zero exit code wins."""
        if exit_code and not self.exit_code:
            self.exit_code = exit_code
        self._event.set()

    @property
    def requested(self) -> bool:
        """True once a stop was requested."""
        return self._event.is_set()


def _install_signal_handlers(stop: StopRequest) -> None:
    def handler(signum: int, _frame: FrameType | None) -> None:
        stop.request()

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
    try:  # stack dump on demand (module docstring), to the process's own stderr
        faulthandler.register(signal.SIGUSR1, file=sys.__stderr__, all_threads=True)
    except (AttributeError, ValueError, OSError):  # no stderr file descriptor (embedded interpreter)
        pass
    else:  # a launcher starts us with it blocked (ProcessSpec.stack_dump_signal) until this handler exists
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGUSR1})
    # A launcher may start us with SIGINT blocked until this handler exists (ProcessSpec.defer_sigint):
    # a Ctrl-C that arrived while we were importing is delivered now, to the handler.
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _close_node(node: Node) -> None:
    close = getattr(node, "close", None)
    if callable(close):
        try:
            close()
        except Exception as err:  # noqa: BLE001 - shutdown must reach every node
            node.get_logger().error(f"error while closing: {err}")
    node.destroy_node()


def params_files(args: Sequence[str]) -> list[str]:
    """The ``--params-file`` paths of a command line, in order."""
    return [args[i + 1] for i, arg in enumerate(args[:-1]) if arg == "--params-file"]


def _init_error(err: Exception) -> str:
    """rcl's init failure (e.g. a malformed params file) as one line without source locations."""
    return re.sub(r",? at /[^\s,]+", "", str(err).splitlines()[0] if str(err) else repr(err))


def _node_keys(path: str, node_name: str) -> set[str]:
    """The parameter names a params file gives ``node_name`` (its own and wildcard sections)."""
    try:
        return set(read_node_parameters(path, node_name))
    except SoftinductError:
        return set()


def _unknown_key_source(err: UnknownParameterError, files: Sequence[str]) -> str:
    """Where the unknown names came from: the params files that give them, else the command line."""
    sources = [path for path in files if set(err.names) & _node_keys(path, err.node_name)]
    return f"in {', '.join(sources)}" if sources else "from a -p override or the node's constructor"


def _config_error(err: SoftinductError, args: Sequence[str]) -> str:
    files = params_files(args)
    if isinstance(err, UnknownParameterError):
        return f"{err} ({_unknown_key_source(err, files)})"
    return f"{err} (parameter files: {', '.join(files)})" if files else str(err)


def run_nodes(
    factories: Sequence[NodeFactory],
    args: Sequence[str] | None = None,
    executor_factory: Callable[[], Executor] = SingleThreadedExecutor,
    local_bus: bool = False,
    periodic_on_executor: bool = False,
) -> int:
    """Create the nodes, spin them until SIGINT/SIGTERM or a stop request, close them cleanly.

    Args:
        factories: callables each returning a node. A node with a ``stop_request`` attribute
            (see :class:`~softinduct_ros.nodes.base.SoftinductNode`) gets the runtime's
            :class:`StopRequest`, so it can end the process itself (e.g. a finished sequence).
        args: command line (default ``sys.argv``), honouring ``--ros-args``; before it,
            ``--realtime-priority N`` runs the process under SCHED_FIFO
            (:mod:`softinduct_ros.nodes.realtime`).
        executor_factory: the executor to spin the nodes with (single-threaded with ``local_bus``).
        local_bus: deliver messages between these nodes in-process
            (:mod:`softinduct_ros.nodes.intra_process`) instead of through DDS.
        periodic_on_executor: run the nodes' periodic work (the reader's polls, the plant's ticks)
            on the spinning thread between executor events instead of on threads of their own
            (:mod:`softinduct_ros.nodes.periodic`).

    Returns:
        The process exit status: 0 on a clean stop, 2 when rcl refused the command line (a
        malformed or missing ``--params-file``) or a node refused its configuration (the reason
        and the parameter files are printed as one ``ERROR:`` line), or the code a node asked for.
    """
    stop = StopRequest()
    argv = list(sys.argv if args is None else args)
    try:  # before rclpy starts its threads, so that they inherit the policy
        refused = apply_realtime_priority(realtime_priority(argv))
    except ConfigurationError as err:
        print(f"ERROR: {err}", file=sys.stderr)
        return 2
    if refused:
        print(f"WARNING: {refused}", file=sys.stderr)
    try:
        rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    except RCLError as err:
        print(f"ERROR: {_init_error(err)}", file=sys.stderr)
        return 2
    _install_signal_handlers(stop)
    bus = enable_local_bus(rclpy.get_default_context()) if local_bus else None
    loops = run_periodic_on_executor(rclpy.get_default_context()) if periodic_on_executor else None
    nodes: list[Node] = []
    try:
        for factory in factories:
            node = factory()
            if hasattr(node, "stop_request"):
                node.stop_request = stop
            nodes.append(node)
        executor = executor_factory()
        for node in nodes:
            executor.add_node(node)
        if bus is not None:
            bus.bind(executor)
        context_checked_s = -math.inf
        while not stop.requested:
            now_s = time.monotonic()
            if now_s - context_checked_s >= _WAIT_PERIOD_S:  # rclpy.ok() once per wait period, not per event
                if not rclpy.ok():
                    break
                context_checked_s = now_s
            wait_s = _WAIT_PERIOD_S if loops is None else min(_WAIT_PERIOD_S, max(0.0, loops.run_due()))
            executor.spin_once(timeout_sec=wait_s)
            if bus is not None:
                bus.raise_failure()
    except SoftinductError as err:
        print(f"ERROR: {_config_error(err, argv)}", file=sys.stderr)
        stop.request(2)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for node in reversed(nodes):
            _close_node(node)
        rclpy.try_shutdown()
    return stop.exit_code


def main_for(factory: NodeFactory, executor_factory: Callable[[], Executor] = EventsExecutor) -> Callable[[], None]:
    """Return a console-script ``main`` that runs one node in its own process under ``executor_factory``.

    The default is ``rclpy.experimental.EventsExecutor``, by measurement: every node in its own
    process with the loop at 250 Hz, e2e p50 / p99 4.1 / 56 ms, 157 lost, 1.58 cores against
    21.6 / 94 ms, 369 lost, 1.89 cores under ``SingleThreadedExecutor`` in the same run
    (docs/performance.md, run H)."""

    def main() -> None:
        sys.exit(run_nodes([factory], executor_factory=executor_factory))

    return main
