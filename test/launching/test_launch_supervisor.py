"""Tests of the process supervisor with small real child processes (sh and python -S)."""

import io
import os
import signal
import sys
import threading
from pathlib import Path

import pytest
from ros_testing import wait_for

from softinduct_ros.launching.errors import SupervisorError
from softinduct_ros.launching.supervisor import (
    ExitKind,
    LaunchResult,
    ProcessSpec,
    ShutdownTimeouts,
    Supervisor,
)

FAST = ShutdownTimeouts(sigterm_timeout_s=0.3, sigkill_timeout_s=0.3)
# Stops on SIGINT at once (sleep dies of it, the loop exits with status 0).
RUNNER = ("sh", "-c", "trap 'exit 0' INT; while :; do sleep 0.05; done")
# How long a test lets a child start (and install its trap) before it is stopped, with margin
# for a loaded machine. (Two fresh-clone failures first blamed on this were the ignored SIGINT
# that test_children_stop_on_sigint_even_when_the_launcher_ignores_it now covers.)
START_S = 1.5


def _run(specs: list[ProcessSpec], timeouts: ShutdownTimeouts = FAST) -> tuple[LaunchResult, str, str]:
    out, err = io.StringIO(), io.StringIO()
    result = Supervisor(specs, timeouts, stdout=out, stderr=err, handle_signals=False).run()
    return result, out.getvalue(), err.getvalue()


def _group_exists(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


def _group_gone(pgid: int | None) -> bool:
    """True once no process of the group is left (killed members may linger as zombies until init reaps them)."""
    return pgid is not None and wait_for(lambda: not _group_exists(pgid), timeout_s=5.0)


def _kinds(result: LaunchResult) -> dict[str, ExitKind]:
    return {o.label: o.kind for o in result.outcomes}


def test_output_lines_are_prefixed_on_the_matching_stream() -> None:
    spec = ProcessSpec("talker", ("sh", "-c", "echo one; echo two >&2; printf 'no newline'"))
    result, out, err = _run([spec])
    assert out.splitlines() == ["[talker] one", "[talker] no newline"]
    assert "[talker] two" in err.splitlines()
    assert result.exit_code == 0
    assert _kinds(result) == {"talker": ExitKind.EXITED}


def test_required_node_ending_stops_the_others() -> None:
    specs = [ProcessSpec("estimator", RUNNER),
             ProcessSpec("reference", ("sh", "-c", f"sleep {START_S}"), shutdown_on_exit=True)]
    result, _, err = _run(specs, ShutdownTimeouts(5.0, 5.0))
    assert _kinds(result) == {"estimator": ExitKind.STOPPED, "reference": ExitKind.EXITED}
    assert result.exit_code == 0
    assert "reference ended and is marked on_exit: shutdown" in result.reason
    assert "shutting down" in err


def test_failed_node_gives_non_zero_exit_and_is_named() -> None:
    specs = [ProcessSpec("controller", ("sh", "-c", "exit 3")),
             ProcessSpec("reference", ("sh", "-c", "sleep 0.3"), shutdown_on_exit=True)]
    result, _, err = _run(specs)
    assert result.exit_code == 1
    assert [o.describe() for o in result.failures] == ["controller failed (exit status 3)"]
    assert "FAILED: controller failed (exit status 3)" in err


def test_child_ignoring_sigint_and_sigterm_is_killed_and_its_group_is_gone() -> None:
    stubborn = ProcessSpec("stubborn", ("sh", "-c", "trap '' INT TERM; while :; do sleep 0.05; done"))
    ender = ProcessSpec("ender", ("sh", "-c", f"sleep {START_S}"), shutdown_on_exit=True)
    result, _, err = _run([stubborn, ender])
    outcome = result.outcomes[0]
    assert outcome.kind is ExitKind.KILLED
    assert outcome.returncode == -9
    assert "sending SIGTERM" in err and "sending SIGKILL" in err
    assert result.exit_code == 1
    assert _group_gone(outcome.pid)


# Ignores SIGINT and SIGTERM; prints its stacks on SIGUSR1 once its handler exists, as the node runtime does.
HUNG_NODE = (sys.executable, "-S", "-c", (
    "import faulthandler, signal, sys, time\n"
    "signal.signal(signal.SIGINT, signal.SIG_IGN); signal.signal(signal.SIGTERM, signal.SIG_IGN)\n"
    "faulthandler.register(signal.SIGUSR1, file=sys.__stderr__, all_threads=True)\n"
    "signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGUSR1})\n"
    "def stuck_in_shutdown():\n    time.sleep(30)\n"
    "stuck_in_shutdown()\n"))


def test_a_child_that_ignores_sigint_shows_its_stacks_before_its_sigterm() -> None:
    specs = [ProcessSpec("controller", HUNG_NODE, stack_dump_signal=signal.SIGUSR1),
             ProcessSpec("ender", ("sh", "-c", f"sleep {START_S}"), shutdown_on_exit=True)]
    result, _, err = _run(specs)
    assert result.outcomes[0].returncode == -9, err  # the dump did not stop it
    lines = err.splitlines()
    dump_at = next(i for i, line in enumerate(lines) if "sending SIGTERM (its stacks first)" in line)
    frames = [line for line in lines[dump_at:] if line.startswith("[controller]") and "stuck_in_shutdown" in line]
    assert frames, err


def test_a_stack_dump_signal_before_its_handler_exists_does_not_kill_the_child() -> None:
    # The child never handles SIGUSR1: it stays blocked, so the child ends by the SIGTERM, not by SIGUSR1.
    code = "import signal, time\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\ntime.sleep(30)"
    deaf = ProcessSpec("deaf", (sys.executable, "-S", "-c", code), stack_dump_signal=signal.SIGUSR1)
    ender = ProcessSpec("ender", ("sh", "-c", f"sleep {START_S}"), shutdown_on_exit=True)
    result, _, err = _run([deaf, ender])
    assert result.outcomes[0].returncode == -signal.SIGTERM, err
    assert _kinds(result)["deaf"] is ExitKind.TERMINATED


def test_child_ignoring_only_sigint_needs_sigterm() -> None:
    code = "import signal, time\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\nprint('ready', flush=True)\ntime.sleep(30)"
    specs = [ProcessSpec("deaf", (sys.executable, "-S", "-c", code)),
             ProcessSpec("ender", ("sh", "-c", f"sleep {START_S}"), shutdown_on_exit=True)]
    result, _, _ = _run(specs)
    assert _kinds(result)["deaf"] is ExitKind.TERMINATED
    assert result.outcomes[0].returncode == -15


def test_leftover_processes_of_an_ended_node_are_killed(tmp_path: Path) -> None:
    pid_file = tmp_path / "grandchild.pid"
    spec = ProcessSpec("parent", ("sh", "-c", f"sleep 30 & echo $! > {pid_file}; exit 0"))
    result, _, _ = _run([spec])
    grandchild = int(pid_file.read_text())
    pgid = result.outcomes[0].pid
    assert _group_gone(pgid)
    with pytest.raises(ProcessLookupError):
        os.kill(grandchild, 0)


def test_shutdown_requested_from_another_thread_stops_cleanly() -> None:
    out, err = io.StringIO(), io.StringIO()
    supervisor = Supervisor([ProcessSpec("runner", RUNNER)], FAST, stdout=out, stderr=err, handle_signals=False)
    timer = threading.Timer(START_S, supervisor.request_shutdown, ["test is over"])
    timer.start()
    result = supervisor.run()
    timer.join()
    assert result.reason == "test is over"
    assert result.exit_code == 0
    assert _kinds(result) == {"runner": ExitKind.STOPPED}


def test_respawned_node_runs_again_until_shutdown(tmp_path: Path) -> None:
    log = tmp_path / "starts.log"
    specs = [ProcessSpec("flaky", ("sh", "-c", f"echo start >> {log}; exit 0"), respawn=True, respawn_delay_s=0.05),
             ProcessSpec("ender", ("sh", "-c", "sleep 0.6"), shutdown_on_exit=True)]
    result, _, err = _run(specs)
    assert len(log.read_text().splitlines()) >= 2
    assert "flaky: respawning in 0.05 s" in err
    assert result.exit_code == 0


def test_nothing_starts_when_one_program_is_missing(tmp_path: Path) -> None:
    marker = tmp_path / "started"
    specs = [ProcessSpec("good", ("sh", "-c", f"touch {marker}")),
             ProcessSpec("bad", (str(tmp_path / "no_such_program"),))]
    with pytest.raises(SupervisorError, match="bad: .*no_such_program' is not an executable file"):
        Supervisor(specs, FAST, handle_signals=False).run()
    assert not marker.exists()


def test_duplicate_labels_are_refused() -> None:
    with pytest.raises(SupervisorError, match="repeated: a"):
        Supervisor([ProcessSpec("a", ("true",)), ProcessSpec("a", ("true",))], handle_signals=False)


@pytest.mark.parametrize("value", [-1.0, float("nan")])
def test_invalid_timeouts_are_refused(value: float) -> None:
    with pytest.raises(SupervisorError, match="sigterm_timeout_s"):
        ShutdownTimeouts(sigterm_timeout_s=value)


# Imports slowly (0.5 s), then installs its SIGINT handler and unblocks SIGINT as the node runtime does.
SLOW_STARTER = (sys.executable, "-S", "-c", ("import signal, sys, time; time.sleep(0.5); "
                                            "signal.signal(signal.SIGINT, lambda *_: sys.exit(0)); "
                                            "signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT}); "
                                            "time.sleep(30)"))


def test_defer_sigint_holds_a_stop_until_the_child_has_its_handler() -> None:
    specs = [ProcessSpec("node", SLOW_STARTER, defer_sigint=True),
             ProcessSpec("reference", ("sh", "-c", "sleep 0.1"), shutdown_on_exit=True)]
    result, _, err = _run(specs, ShutdownTimeouts(sigterm_timeout_s=5.0, sigkill_timeout_s=1.0))
    # Without defer_sigint the SIGINT would land in the 0.5 s import sleep: a KeyboardInterrupt traceback.
    assert _kinds(result)["node"] is ExitKind.STOPPED and "Traceback" not in err, err


def test_children_stop_on_sigint_even_when_the_launcher_ignores_it() -> None:
    # A launcher run as a script's background job starts with SIGINT ignored; its children must not be.
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        specs = [ProcessSpec("estimator", RUNNER),
                 ProcessSpec("reference", ("sh", "-c", f"sleep {START_S}"), shutdown_on_exit=True)]
        result, _, _ = _run(specs, ShutdownTimeouts(5.0, 5.0))
    finally:
        signal.signal(signal.SIGINT, previous)
    assert _kinds(result) == {"estimator": ExitKind.STOPPED, "reference": ExitKind.EXITED}
