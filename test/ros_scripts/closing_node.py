"""A SoftinductNode whose close() publishes one last message, to test the runtime's shutdown."""

import sys

from std_msgs.msg import String

from softinduct_ros.nodes.base import SoftinductNode
from softinduct_ros.nodes.parameters import ParameterSpec
from softinduct_ros.nodes.runtime import run_nodes


class ClosingNode(SoftinductNode):
    def __init__(self) -> None:
        super().__init__("closing_node", [ParameterSpec("label", str, "x", "label")])
        self._pub = self.create_publisher(String, "/last_words", 10)
        self.create_timer(0.05, lambda: print("spinning", flush=True))

    def close(self) -> None:
        self._pub.publish(String(data="bye"))  # raises if the context were already shut down
        print(f"closed cleanly label={self.params['label']}", flush=True)


if __name__ == "__main__":
    sys.exit(run_nodes([ClosingNode]))
