"""Does killing one ROS 2 process stall the others? A probe of the DDS transport (real processes).

Usage: ``python tools/dds_kill_probe.py [--transport shm|udp] [--kills N] [--json]``

Three kinds of process share a random DDS domain: a *listener* subscribing two topics, a
*bystander* publishing ``/bystander`` at 1 kHz (with a Python thread that ticks every 5 ms
beside it), and a *flooder* publishing ``/flood`` as fast as it can. The flooder is started,
SIGKILLed after ``--flood-s``, and started again, ``--kills`` times. The probe reports every
bystander publish that took longer than 50 ms, every gap of the ticker thread longer than 100 ms
(a publish that blocks with the GIL held freezes the whole process), the listener's lowest
``/bystander`` rate, and whether the bystander mapped any Fast DDS shared-memory segment.

Transports: ``shm`` is what ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` gives with rmw_fastrtps
(shared memory plus UDP on loopback; Fast DDS's environment and XML transport settings do not
take it away); ``udp`` is ``config/fastdds_udp_loopback.xml`` (UDPv4 on loopback only). Measured
here with Fast DDS 3.2.3 (docs/performance.md, run Z), 60 kills each: on shared memory 16
bystander publishes took over 50 ms (the longest 1,004 ms, with the GIL held: 9 stalls of the
ticker, the longest 1,006 ms); on UDP none did (longest 42 ms).
"""

from __future__ import annotations

import argparse
import json
import os
import random
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
UDP_PROFILE = REPO / "config" / "fastdds_udp_loopback.xml"
SLOW_PUBLISH_S = 0.05
TICKER_PERIOD_S = 0.005
TICKER_GAP_S = 0.1


def environment(transport: str) -> dict[str, str]:
    """A child environment in a random DDS domain on loopback, with the chosen transport."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(random.SystemRandom().randint(1, 101)), PYTHONUNBUFFERED="1")
    env.pop("FASTDDS_DEFAULT_PROFILES_FILE", None)
    env.pop("ROS_AUTOMATIC_DISCOVERY_RANGE", None)
    if transport == "shm":
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    else:
        env["FASTDDS_DEFAULT_PROFILES_FILE"] = str(UDP_PROFILE)
    return env


def _emit(record: dict) -> None:
    print(json.dumps(record), flush=True)


def _node(name: str) -> Any:
    import rclpy

    rclpy.init()
    return rclpy.create_node(name)


def run_listener() -> None:
    """Count what arrives on both topics; one line per second."""
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String

    node = _node("probe_listener")
    counts = {"/bystander": 0, "/flood": 0}
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    for topic in counts:
        node.create_subscription(String, topic, lambda _msg, t=topic: counts.__setitem__(t, counts[t] + 1), qos)

    def report() -> None:
        _emit({"role": "listener", "t": time.monotonic(), **counts})
        counts.update(dict.fromkeys(counts, 0))

    node.create_timer(1.0, report)
    _emit({"role": "listener", "ready": True})
    rclpy.spin(node)  # until the probe's SIGKILL


def run_publisher(topic: str, period_s: float) -> None:
    """Publish ``topic`` every ``period_s`` (0: flat out). Lines: each publish longer than 50 ms,
    each ticker gap longer than 100 ms, and once a second the longest of both in that second."""
    from std_msgs.msg import String

    node = _node(f"probe_{topic.strip('/')}")
    publisher = node.create_publisher(String, topic, 10)
    msg = String(data="x" * 200)
    worst = {"publish_s": 0.0, "tick_gap_s": 0.0}

    def ticker() -> None:
        last = time.monotonic()
        while True:
            time.sleep(TICKER_PERIOD_S)
            now = time.monotonic()
            worst["tick_gap_s"] = max(worst["tick_gap_s"], now - last)
            if now - last > TICKER_GAP_S:
                _emit({"role": "ticker", "t": last, "gap_s": now - last})
            last = now

    threading.Thread(target=ticker, daemon=True).start()
    _emit({"role": topic, "ready": True})
    reported_s = time.monotonic()
    while True:
        start = time.monotonic()
        publisher.publish(msg)
        took = time.monotonic() - start
        worst["publish_s"] = max(worst["publish_s"], took)
        if took > SLOW_PUBLISH_S:
            _emit({"role": "slow_publish", "t": start, "took_s": took})
        if start - reported_s >= 1.0:
            _emit({"role": "stats", "t": start, **worst})
            worst.update(publish_s=0.0, tick_gap_s=0.0)
            reported_s = start
        if period_s:
            time.sleep(period_s)


def _maps_shared_memory(pid: int) -> bool:
    try:
        return "/dev/shm/fastdds" in Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return False


def _records(path: Path) -> list[dict]:
    out = []
    for line in path.read_text(errors="replace").splitlines():
        if line.startswith("{"):
            try:
                out.append(json.loads(line))
            except json.JSONDecodeError:
                continue
    return out


def _wait_ready(path: Path, timeout_s: float = 30.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if any(r.get("ready") for r in _records(path)):
            return True
        time.sleep(0.05)
    return False


def probe(transport: str, kills: int, flood_s: float, workdir: Path) -> dict:
    """Run the probe (see the module docstring) and return its figures."""
    env = environment(transport)
    me = [sys.executable, str(Path(__file__).resolve())]
    procs: list[subprocess.Popen[bytes]] = []

    def start(role: str, log: Path) -> subprocess.Popen[bytes]:
        with log.open("wb") as handle:
            proc = subprocess.Popen([*me, "--role", role], stdout=handle, stderr=subprocess.STDOUT, env=env,
                                    start_new_session=True)
        procs.append(proc)
        return proc

    listener_log, bystander_log = workdir / "listener.log", workdir / "bystander.log"
    try:
        start("listener", listener_log)
        bystander = start("bystander", bystander_log)
        if not (_wait_ready(listener_log) and _wait_ready(bystander_log)):
            raise RuntimeError(f"probe processes did not start; see {workdir}")
        time.sleep(2.0)  # discovery
        shared_memory = _maps_shared_memory(bystander.pid)
        started_s = time.monotonic()
        for kill in range(kills):
            flooder = start("flooder", workdir / f"flooder_{kill}.log")
            time.sleep(flood_s)
            os.killpg(flooder.pid, signal.SIGKILL)
            flooder.wait(timeout=10)
        time.sleep(2.0)
        ended_s = time.monotonic()
    finally:
        for proc in procs:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=10)
    bystander_records = _records(bystander_log)
    slow = [r["took_s"] for r in bystander_records if r.get("role") == "slow_publish"]
    gaps = [r["gap_s"] for r in bystander_records if r.get("role") == "ticker"]
    stats = [r for r in bystander_records if r.get("role") == "stats" and started_s <= r["t"] <= ended_s]
    rates = [r["/bystander"] for r in _records(listener_log)
             if r.get("role") == "listener" and "t" in r and started_s + 1.0 <= r["t"] <= ended_s]
    return {"transport": transport, "kills": kills, "flood_s": flood_s, "bystander_maps_shared_memory": shared_memory,
            "slow_publishes": len(slow), "longest_publish_s": max([*slow, *(r["publish_s"] for r in stats)], default=0.0),
            "ticker_gaps": len(gaps),
            "longest_ticker_gap_s": max([*gaps, *(r["tick_gap_s"] for r in stats)], default=0.0),
            "listener_min_bystander_per_s": min(rates, default=0), "listener_seconds": len(rates)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--transport", choices=("shm", "udp"), default="shm")
    parser.add_argument("--kills", type=int, default=60)
    parser.add_argument("--flood-s", type=float, default=1.5, help="how long each flooder runs before its SIGKILL")
    parser.add_argument("--workdir", type=Path, default=None, help="logs (default: a new directory under /tmp)")
    parser.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    parser.add_argument("--role", choices=("listener", "bystander", "flooder"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.role == "listener":
        run_listener()
        return 0
    if args.role is not None:
        run_publisher("/bystander" if args.role == "bystander" else "/flood", 0.001 if args.role == "bystander" else 0.0)
        return 0
    workdir = args.workdir or Path(f"/tmp/dds_kill_probe_{os.getpid()}")
    workdir.mkdir(parents=True, exist_ok=True)
    try:
        figures = probe(args.transport, args.kills, args.flood_s, workdir)
    except RuntimeError as err:
        print(f"ERROR: {err}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(figures))
    else:
        for key, value in figures.items():
            print(f"{key}: {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
