"""The player node: timing at a rate, loop, offset/duration, topic filter, remap (real DDS)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
from bag_node_testkit import (
    HDR_PERIOD_NS,
    SAMPLE_QOS,
    SAMPLE_SPAN_S,
    SAMPLE_START_NS,
    Peer,
    peer_fixture,  # noqa: F401 - the peer fixture
    write_sample_bag,
)
from rclpy.context import Context
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from ros_testing import PYTHON, ProcessGroup, wait_for
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Header
from std_srvs.srv import Trigger

from softinduct_msgs.msg import InductanceArray
from softinduct_ros.errors import ConfigurationError
from softinduct_ros.nodes.player import PlaybackClock, PlayerNode, parse_remaps, playback_qos


def _player(processes: ProcessGroup, peer: Peer, bag: Path, *params: str,
            matched: list[str] | None = None, resume: bool = True, wait: bool = True):
    """Start the player paused; once ``peer``'s subscriptions to ``matched`` (default: all)
    matched it, resume it (with ``resume``) and wait until it exited (with ``wait``)."""
    args = [PYTHON, "-m", "softinduct_ros.nodes.player", "--ros-args", "-p", f"bag:={bag}",
            "-p", "start_paused:=true"]
    for param in params:
        args += ["-p", param]
    proc = processes.start(args, "player")
    peer.wait_matched(list(peer.received) if matched is None else matched)
    if resume:
        assert peer.call("/player/resume", timeout_s=20).success
    if wait:
        assert wait_for(lambda: proc.poll() is not None, timeout_s=30), processes.log(proc)
    return proc


def _frames(peer: Peer, topic: str) -> list[int]:
    return [int(m.frame_id) for _, m in peer.received[topic]]


@pytest.fixture
def sample(tmp_path: Path) -> tuple[Path, dict[str, int]]:
    bag = tmp_path / "sample"
    return bag, write_sample_bag(bag)


# ---------------------------------------------------------------------- pure parts
def test_clock_runs_at_rate() -> None:
    clock = PlaybackClock(2.0, bag_ns=1_000)
    start = time.monotonic()
    assert clock.due_s(1_000 + 1_000_000_000) == pytest.approx(start + 0.5, abs=0.01)


def test_paused_clock_freezes_bag_time() -> None:
    clock = PlaybackClock(1.0, bag_ns=5_000)
    clock.pause()
    frozen = clock.bag_now_ns()
    time.sleep(0.02)
    assert clock.bag_now_ns() == frozen
    assert clock.due_s(frozen + 1) == float("inf")


def test_resumed_clock_continues_where_it_stopped() -> None:
    clock = PlaybackClock(1.0, bag_ns=0, paused=True)
    clock.resume()
    assert 0 <= clock.bag_now_ns() < 50_000_000


@pytest.mark.parametrize("entry", ["/a=/b", "a:=/b", "/a:=b", "/a"])
def test_bad_remap_is_rejected(entry: str) -> None:
    with pytest.raises(ConfigurationError, match="must be 'old:=new'"):
        parse_remaps([entry])


def test_remap_maps_old_to_new() -> None:
    assert parse_remaps(["/a:=/b/c"]) == {"/a": "/b/c"}


def test_playback_qos_follows_recorded_profile() -> None:
    qos = playback_qos(SAMPLE_QOS.replace("volatile", "transient_local"))
    assert (qos.reliability, qos.durability, qos.depth) == (
        ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL, 100)


# ---------------------------------------------------------------------- real processes


def _replay_span_s(processes: ProcessGroup, peer: Peer, sample: tuple[Path, dict[str, int]]) -> float:
    """Arrival span of a ``rate: 2.0`` replay of the sample bag's /hdr, every frame checked in order."""
    bag, counts = sample
    peer.listen({"/hdr": Header})
    proc = _player(processes, peer, bag, "rate:=2.0", "topics:=['/hdr']")
    assert proc.returncode == 0, processes.log(proc)
    times = np.array([t for t, _ in peer.received["/hdr"]])
    assert _frames(peer, "/hdr") == list(range(counts["/hdr"]))
    return float(times[-1] - times[0])


@pytest.mark.ros
def test_rate_two_plays_in_about_half_the_bag_duration(processes: ProcessGroup, peer: Peer,
                                                       sample: tuple[Path, dict[str, int]]) -> None:
    # 25 %: arrival times at a listener on a loaded machine; the 5 % bound is the timing test below.
    assert _replay_span_s(processes, peer, sample) == pytest.approx(SAMPLE_SPAN_S / 2.0, rel=0.25)


@pytest.mark.ros
@pytest.mark.timing
def test_rate_two_plays_in_half_the_bag_duration_within_5_percent(processes: ProcessGroup, peer: Peer,
                                                                  sample: tuple[Path, dict[str, int]]) -> None:
    assert _replay_span_s(processes, peer, sample) == pytest.approx(SAMPLE_SPAN_S / 2.0, rel=0.05)


@pytest.mark.ros
def test_start_offset_and_duration_select_a_window(processes: ProcessGroup, peer: Peer,
                                                   sample: tuple[Path, dict[str, int]]) -> None:
    bag, _ = sample
    peer.listen({"/hdr": Header})
    _player(processes, peer, bag, "rate:=4.0", "start_offset_s:=1.0", "duration_s:=0.5")
    first = round(1.0e9 / HDR_PERIOD_NS)
    assert _frames(peer, "/hdr") == list(range(first, first + round(0.5e9 / HDR_PERIOD_NS)))


@pytest.mark.ros
def test_topic_filter_and_remap(processes: ProcessGroup, peer: Peer,
                                sample: tuple[Path, dict[str, int]]) -> None:
    bag, counts = sample
    peer.listen({"/replayed": InductanceArray, "/hdr": Header})
    _player(processes, peer, bag, "rate:=8.0", "topics:=['/inductance']",
            "remap:=['/inductance:=/replayed']", matched=["/replayed"])
    sequences = [m.sequence for _, m in peer.received["/replayed"]]
    assert (sequences, peer.received["/hdr"]) == (list(range(counts["/inductance"])), [])


@pytest.mark.ros
def test_loop_starts_again_and_keeps_running(processes: ProcessGroup, peer: Peer,
                                             sample: tuple[Path, dict[str, int]]) -> None:
    bag, counts = sample
    peer.listen({"/inductance": InductanceArray})
    proc = _player(processes, peer, bag, "rate:=8.0", "loop:=true", "topics:=['/inductance']",
                   wait=False)
    n = counts["/inductance"]
    assert wait_for(lambda: len(peer.received["/inductance"]) > 2 * n, timeout_s=30)
    assert proc.poll() is None
    sequences = [m.sequence for _, m in peer.received["/inductance"]][: 2 * n]
    assert sequences == list(range(n)) * 2


@pytest.mark.ros
def test_paused_player_steps_with_play_next(processes: ProcessGroup, peer: Peer,
                                            sample: tuple[Path, dict[str, int]]) -> None:
    bag, counts = sample
    peer.listen({"/hdr": Header})
    proc = _player(processes, peer, bag, "topics:=['/hdr']", "rate:=8.0", resume=False,
                   wait=False)
    time.sleep(0.5)
    before = len(peer.received["/hdr"])
    assert before == 0
    assert all(peer.call("/player/play_next").success for _ in range(3))
    assert wait_for(lambda: len(peer.received["/hdr"]) == before + 3, timeout_s=5)
    time.sleep(0.3)
    assert len(peer.received["/hdr"]) == before + 3
    assert peer.call("/player/resume").success
    assert wait_for(lambda: proc.poll() is not None, timeout_s=30)
    assert _frames(peer, "/hdr") == list(range(counts["/hdr"]))


@pytest.mark.ros
def test_clock_carries_bag_time(processes: ProcessGroup, peer: Peer,
                                sample: tuple[Path, dict[str, int]]) -> None:
    bag, _ = sample
    peer.listen({"/clock": Clock}, best_effort=True)
    _player(processes, peer, bag, "rate:=1.0", "clock_rate_hz:=50.0")
    times = np.array([m.clock.sec * 10**9 + m.clock.nanosec for _, m in peer.received["/clock"]])
    playing = times[times > SAMPLE_START_NS]
    assert playing.size >= 10 and np.all(np.diff(playing) >= 0)
    assert playing.max() <= SAMPLE_START_NS + SAMPLE_SPAN_S * 1e9 + 0.1e9


def test_a_resume_before_playback_starts_is_not_undone_by_start_paused(tmp_path: Path, ros_context: Context) -> None:
    # the race seen once in a full run: ~/resume answered while the player thread was still
    # getting ready (here: its delay_s) must not be overwritten by start_paused when it starts
    bag = tmp_path / "sample"
    write_sample_bag(bag)
    player = PlayerNode(context=ros_context, parameter_overrides=[
        Parameter("bag", value=str(bag)), Parameter("start_paused", value=True), Parameter("delay_s", value=0.3)])
    try:
        player._on_resume(Trigger.Request(), Trigger.Response())
        assert wait_for(lambda: player.published > 0, timeout_s=10.0)
        assert not player.clock.paused
    finally:
        player.request_stop(0)
        player.close()
        player.destroy_node()
