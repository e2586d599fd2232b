"""A node whose periodic work raises on its third call, next to a pneumatics node.

Usage: failing_periodic.py executor|thread [--ros-args ...]: the work on the spinning thread or on
a thread of its own (``run_nodes(periodic_on_executor=...)``).
"""

import sys

from softinduct_ros.nodes.base import SoftinductNode
from softinduct_ros.nodes.pneumatics import PneumaticsNode
from softinduct_ros.nodes.runtime import run_nodes


class FailingNode(SoftinductNode):
    def __init__(self) -> None:
        super().__init__("failing_node", [])
        self.calls = 0
        self._work = self.start_periodic_work("failing-work", 0.05, self._step)

    def _step(self) -> None:
        self.calls += 1
        print(f"call {self.calls}", flush=True)
        if self.calls == 3:
            raise RuntimeError("simulated fault in periodic work")

    def close(self) -> None:
        self._work.stop()
        print(f"failing_node closed after {self.calls} calls", flush=True)


if __name__ == "__main__":
    sys.exit(run_nodes([PneumaticsNode, FailingNode], periodic_on_executor=sys.argv[1] == "executor"))
