"""Publishes InductanceArray and std_msgs/Header topics at a fixed rate, then prints its counts.

Usage: bag_load_publisher.py --topics /a,/b --rate-hz 100 --duration-s 2 [--wait-s 20]
[--no-wait /b] [--best-effort]
A topic named ``*inductance*`` carries softinduct_msgs/InductanceArray, any other std_msgs/Header.
It waits until every topic has a subscriber (bounded by --wait-s), prints ``publishing``, publishes
for --duration-s, then prints ``sent <topic> <count>`` per topic and ``done``, and keeps spinning
until SIGINT (so late discovery does not drop the tail).
"""

import argparse
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Header

from softinduct_msgs.msg import InductanceArray


def _message(topic: str, count: int, stamp) -> object:
    if "inductance" in topic:
        msg = InductanceArray(channel_names=["a", "b"], data_codes=[count, count + 1],
                              frequency_hz=[1.0e6, 2.0e6], inductance_h=[6.88e-6, 2.96e-6],
                              error_flags=[0, 0], sequence=count)
        msg.header.stamp = stamp
        return msg
    return Header(stamp=stamp, frame_id=str(count))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--topics", default="/inductance")
    parser.add_argument("--rate-hz", type=float, default=100.0)
    parser.add_argument("--duration-s", type=float, default=2.0)
    parser.add_argument("--wait-s", type=float, default=20.0)
    parser.add_argument("--best-effort", action="store_true")
    parser.add_argument("--no-wait", default="", help="topics not to wait for (comma-separated)")
    args = parser.parse_args()
    rclpy.init()
    node = rclpy.create_node("bag_load_publisher")
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT if args.best_effort
                     else ReliabilityPolicy.RELIABLE)
    topics = args.topics.split(",")
    pubs = {t: node.create_publisher(InductanceArray if "inductance" in t else Header, t, qos)
            for t in topics}
    counts = dict.fromkeys(topics, 0)
    waited = [p for t, p in pubs.items() if t not in args.no_wait.split(",")]
    deadline = time.monotonic() + args.wait_s
    while time.monotonic() < deadline and not all(p.get_subscription_count() for p in waited):
        rclpy.spin_once(node, timeout_sec=0.05)
    time.sleep(0.5)  # let the subscriber's side of the match settle
    print("publishing", flush=True)
    period = 1.0 / args.rate_hz
    start = time.monotonic()
    n = 0
    try:
        while time.monotonic() - start < args.duration_s:
            stamp = node.get_clock().now().to_msg()
            for topic, pub in pubs.items():
                pub.publish(_message(topic, counts[topic], stamp))
                counts[topic] += 1
            n += 1
            time.sleep(max(0.0, start + n * period - time.monotonic()))
        for topic, count in counts.items():
            print(f"sent {topic} {count}", flush=True)
        print("done", flush=True)
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
