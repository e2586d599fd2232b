"""Process supervisor of ``softinduct launch``: start, prefix output, stop with escalation, report.

Every process runs in its own session (so its own process group), with stdin closed and
``PYTHONUNBUFFERED=1`` unless set. Each stdout/stderr line is re-printed on the launcher's
stdout/stderr as ``[label] line``; the launcher's own messages are ``[launch] ...`` on stderr.

Shutdown, as ``ros2 launch`` does it: SIGINT to every process group still running, SIGTERM to
those still running ``sigterm_timeout_s`` later, SIGKILL ``sigkill_timeout_s`` after that. It
starts on SIGINT/SIGTERM to the launcher (a second signal escalates at once), when a process
marked ``shutdown_on_exit`` ends, or when a process cannot be started. The launch also ends when
every process has ended. When a process ends, whatever is left of its process group is killed,
and on Linux each child gets SIGTERM if the launcher itself dies (``PR_SET_PDEATHSIG``), so no
process outlives the launch. A ``respawn`` process is restarted after its delay unless the
launch is shutting down; only its last run counts in the result.

Result: exit code 0 only when every process ended with status 0 by itself, or ended within
``sigterm_timeout_s`` of our SIGINT (status 0, 130 or killed by that SIGINT). Needing SIGTERM or
SIGKILL, any other status, or not starting is a failure, printed with the label and status.
"""

from __future__ import annotations

import ctypes
import math
import os
import selectors
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager, suppress
from dataclasses import dataclass
from enum import Enum
from types import FrameType
from typing import IO, TextIO

from softinduct_ros.launching.errors import SupervisorError

__all__ = ["ExitKind", "LaunchResult", "ProcessOutcome", "ProcessSpec", "ShutdownTimeouts", "Supervisor"]

_POLL_PERIOD_S = 0.05
# How long pipes may stay open after their process ended (held by an escaped grandchild).
_PIPE_GRACE_S = 1.0
_PR_SET_PDEATHSIG = 1
_PRCTL = ctypes.CDLL(None, use_errno=True).prctl if sys.platform.startswith("linux") else None


@dataclass(frozen=True)
class ProcessSpec:
    """One process to supervise.

    Attributes:
        label: unique name used in output prefixes and reports.
        argv: the command line; ``argv[0]`` is a path or a name found on ``PATH``.
        environment: variables added to the launcher's environment.
        shutdown_on_exit: when it ends by itself, the whole launch shuts down.
        respawn: restart it when it ends (not while shutting down).
        respawn_delay_s: wait before restarting [s].
        defer_sigint: start it with SIGINT blocked, for programs that unblock it once their
            handler is in place (softinduct's node runtime does): a launch stopped while such a
            node is still importing then stops it cleanly instead of with a KeyboardInterrupt
            traceback. Other programs must not get it (they would never see SIGINT; SIGTERM
            still reaches them).
        stack_dump_signal: a signal on which the program prints each thread's stack and goes on
            (softinduct's node runtime: SIGUSR1). It is sent to the process just before its
            SIGTERM, so a process that ignored SIGINT shows where it is stuck. The child starts
            with it blocked; the program unblocks it once its handler is in place, so a process
            that is still starting up (or has no handler) is not killed by it.
    """

    label: str
    argv: tuple[str, ...]
    environment: tuple[tuple[str, str], ...] = ()
    shutdown_on_exit: bool = False
    respawn: bool = False
    respawn_delay_s: float = 0.0
    defer_sigint: bool = False
    stack_dump_signal: int | None = None


@dataclass(frozen=True)
class ShutdownTimeouts:
    """Escalation delays: SIGINT, then SIGTERM after ``sigterm_timeout_s``, SIGKILL ``sigkill_timeout_s`` later [s]."""

    sigterm_timeout_s: float = 5.0
    sigkill_timeout_s: float = 5.0

    def __post_init__(self) -> None:
        for name in ("sigterm_timeout_s", "sigkill_timeout_s"):
            value = getattr(self, name)
            if not math.isfinite(value) or value < 0:
                raise SupervisorError(f"{name} = {value} must be a finite number of seconds >= 0")


class ExitKind(Enum):
    """How a process ended."""

    EXITED = "exited"
    STOPPED = "stopped by SIGINT"
    FAILED = "failed"
    TERMINATED = "needed SIGTERM"
    KILLED = "needed SIGKILL"
    NOT_STARTED = "not started"


@dataclass(frozen=True)
class ProcessOutcome:
    """The end of one process: its label, pid, exit status (negative: killed by that signal)."""

    label: str
    pid: int | None
    returncode: int | None
    kind: ExitKind

    @property
    def ok(self) -> bool:
        """True for a clean end (status 0, or stopped by our SIGINT)."""
        return self.kind in (ExitKind.EXITED, ExitKind.STOPPED)

    def describe(self) -> str:
        """E.g. ``controller failed (exit status 3)``."""
        if self.returncode is None:
            return f"{self.label} {self.kind.value}"
        if self.returncode < 0:
            status = f"killed by {signal.Signals(-self.returncode).name}"
        else:
            status = f"exit status {self.returncode}"
        return f"{self.label} {self.kind.value} ({status})"


@dataclass(frozen=True)
class LaunchResult:
    """All outcomes, in spec order, and why the launch ended."""

    outcomes: tuple[ProcessOutcome, ...]
    reason: str

    @property
    def failures(self) -> tuple[ProcessOutcome, ...]:
        """The outcomes that were not clean."""
        return tuple(o for o in self.outcomes if not o.ok)

    @property
    def exit_code(self) -> int:
        """0 when every process ended cleanly, else 1."""
        return 1 if self.failures else 0


def _classify(returncode: int, signals_sent: int) -> ExitKind:
    if signals_sent >= 3:
        return ExitKind.KILLED
    if signals_sent == 2:
        return ExitKind.TERMINATED
    if signals_sent == 1 and returncode in (0, -signal.SIGINT, 128 + signal.SIGINT):
        return ExitKind.STOPPED
    return ExitKind.EXITED if returncode == 0 else ExitKind.FAILED


def _child_setup(parent_pid: int, spec: ProcessSpec) -> Callable[[], None]:
    """preexec_fn: SIGTERM this child when the launcher dies (Linux), even by SIGKILL; SIGINT
    blocked when ``spec.defer_sigint`` (see :class:`ProcessSpec`), else unblocked; in both cases
    with its default action; ``spec.stack_dump_signal`` blocked. An ignored SIGINT survives exec and a shell cannot trap a signal ignored
    on entry: a launcher started with SIGINT ignored (a background job of a script, or a test
    process) would otherwise start children that only SIGTERM stops."""

    def setup() -> None:
        signal.signal(signal.SIGINT, signal.SIG_DFL)  # runs after fork: this is the child's main thread
        signal.pthread_sigmask(signal.SIG_BLOCK if spec.defer_sigint else signal.SIG_UNBLOCK, {signal.SIGINT})
        if spec.stack_dump_signal is not None:
            signal.pthread_sigmask(signal.SIG_BLOCK, {spec.stack_dump_signal})
        if _PRCTL is not None:
            _PRCTL(_PR_SET_PDEATHSIG, int(signal.SIGTERM))
            if os.getppid() != parent_pid:
                os._exit(1)

    return setup


def _kill_group(pgid: int, sig: int) -> bool:
    """Signal a process group; False when it no longer exists."""
    try:
        os.killpg(pgid, sig)
    except (ProcessLookupError, PermissionError):
        return False
    return True


class _Child:
    """Mutable state of one supervised process."""

    def __init__(self, spec: ProcessSpec) -> None:
        self.spec = spec
        self.proc: subprocess.Popen[bytes] | None = None
        self.signals_sent = 0
        self.ended_at: float | None = None
        self.respawn_at: float | None = None
        self.outcome: ProcessOutcome | None = None
        self.final = False
        self.pipes: dict[int, tuple[str, bytearray, IO[bytes]]] = {}

    @property
    def running(self) -> bool:
        return self.proc is not None and self.ended_at is None


class Supervisor:
    """Runs processes until they end or a shutdown, see the module docstring.

    Args:
        processes: what to run, started in this order.
        timeouts: the SIGINT -> SIGTERM -> SIGKILL escalation.
        stdout, stderr: where prefixed output goes (default: ``sys.stdout``/``sys.stderr``).
        handle_signals: install SIGINT/SIGTERM handlers while running (main thread only).
        environ: base environment of the children (default ``os.environ``).
    """

    def __init__(
        self,
        processes: Sequence[ProcessSpec],
        timeouts: ShutdownTimeouts = ShutdownTimeouts(),
        stdout: TextIO | None = None,
        stderr: TextIO | None = None,
        handle_signals: bool = True,
        environ: Mapping[str, str] | None = None,
    ) -> None:
        labels = [spec.label for spec in processes]
        duplicates = sorted({label for label in labels if labels.count(label) > 1})
        if duplicates:
            raise SupervisorError(f"process labels must be unique; repeated: {', '.join(duplicates)}")
        self._children = [_Child(spec) for spec in processes]
        self._timeouts = timeouts
        self._stdout = stdout or sys.stdout
        self._stderr = stderr or sys.stderr
        self._handle_signals = handle_signals
        self._environ = dict(os.environ if environ is None else environ)
        self._requested: str | None = None
        self._shutdown_started: float | None = None
        self._forced_stages = 0
        self._selector = selectors.DefaultSelector()
        self._wake_read, self._wake_write = os.pipe()
        os.set_blocking(self._wake_read, False)
        os.set_blocking(self._wake_write, False)
        self._selector.register(self._wake_read, selectors.EVENT_READ)

    def request_shutdown(self, reason: str) -> None:
        """Start the shutdown (thread- and signal-safe); later requests only escalate if forced."""
        if self._requested is None:
            self._requested = reason
        try:
            os.write(self._wake_write, b"x")
        except OSError:
            pass  # the pipe is full: the loop is awake anyway

    def check(self) -> None:
        """Check every program exists and is executable, before anything starts.

        Raises:
            SupervisorError: listing every program that cannot run.
        """
        problems = []
        for child in self._children:
            program = child.spec.argv[0] if child.spec.argv else ""
            path = program if os.sep in program else shutil.which(program, path=self._environ.get("PATH"))
            if not path or not os.path.isfile(path) or not os.access(path, os.X_OK):
                problems.append(f"{child.spec.label}: {program!r} is not an executable file")
        if problems:
            raise SupervisorError("cannot start: " + "; ".join(problems))

    def run(self) -> LaunchResult:
        """Start everything, supervise until the end, return the outcomes.

        Raises:
            SupervisorError: :meth:`check` failed (nothing was started).
        """
        self.check()
        try:
            with self._signal_handlers():
                for child in self._children:
                    if self._requested is None:
                        self._start(child)
                    else:
                        child.outcome = ProcessOutcome(child.spec.label, None, None, ExitKind.NOT_STARTED)
                        child.final = True
                while not self._finished():
                    self._step()
        finally:
            self._kill_all()
        return self._result()

    # --- main loop -------------------------------------------------------------------------

    def _step(self) -> None:
        for key, _ in self._selector.select(_POLL_PERIOD_S):
            if key.fd == self._wake_read:
                self._drain_wake()
            else:
                self._read(key.data, key.fd)
        now = time.monotonic()
        for child in self._children:
            self._reap(child, now)
            self._close_stale_pipes(child, now)
        if self._requested is not None and self._shutdown_started is None:
            self._begin_shutdown(now)
        self._respawn_due(now)
        self._escalate(now)

    def _finished(self) -> bool:
        return all(child.final and not child.pipes for child in self._children)

    def _drain_wake(self) -> None:
        try:
            while os.read(self._wake_read, 256):
                pass
        except BlockingIOError:
            pass

    # --- starting and output ---------------------------------------------------------------

    def _start(self, child: _Child) -> None:
        env = {**self._environ, **dict(child.spec.environment)}
        env.setdefault("PYTHONUNBUFFERED", "1")
        try:
            proc = subprocess.Popen(
                list(child.spec.argv), stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                env=env, start_new_session=True,
                preexec_fn=_child_setup(os.getpid(), child.spec))  # noqa: PLW1509 - no locks taken
        except OSError as err:
            self._say(f"{child.spec.label}: could not start {child.spec.argv[0]}: {err}")
            child.outcome = ProcessOutcome(child.spec.label, None, None, ExitKind.NOT_STARTED)
            child.final = True
            self.request_shutdown(f"{child.spec.label} could not be started")
            return
        child.proc, child.signals_sent, child.ended_at, child.respawn_at = proc, 0, None, None
        streams = ((proc.stdout, "stdout"), (proc.stderr, "stderr"))
        for stream, target in streams:
            if stream is None:
                continue
            fd = stream.fileno()
            os.set_blocking(fd, False)
            child.pipes[fd] = (target, bytearray(), stream)
            self._selector.register(fd, selectors.EVENT_READ, child)
        self._say(f"{child.spec.label}: started, pid {proc.pid}")

    def _read(self, child: _Child, fd: int) -> None:
        try:
            data = os.read(fd, 65536)
        except BlockingIOError:
            return
        target, buffer, _ = child.pipes[fd]
        buffer.extend(data)
        *lines, rest = buffer.split(b"\n")
        for line in lines:
            self._emit(child, target, line)
        buffer[:] = rest
        if not data:
            self._close_pipe(child, fd)

    def _emit(self, child: _Child, target: str, line: bytes) -> None:
        stream = self._stdout if target == "stdout" else self._stderr
        stream.write(f"[{child.spec.label}] {line.decode(errors='replace').rstrip(chr(13))}\n")
        stream.flush()

    def _close_pipe(self, child: _Child, fd: int) -> None:
        target, buffer, stream = child.pipes.pop(fd)
        if buffer:
            self._emit(child, target, bytes(buffer))
        self._selector.unregister(fd)
        stream.close()  # closes fd; the Popen's file object owns it

    def _close_stale_pipes(self, child: _Child, now: float) -> None:
        if child.ended_at is not None and now - child.ended_at > _PIPE_GRACE_S:
            for fd in list(child.pipes):
                self._close_pipe(child, fd)

    def _say(self, message: str) -> None:
        self._stderr.write(f"[launch] {message}\n")
        self._stderr.flush()

    # --- ends, respawn, shutdown -----------------------------------------------------------

    def _reap(self, child: _Child, now: float) -> None:
        if not child.running or child.proc is None or child.proc.poll() is None:
            return
        child.ended_at = now
        _kill_group(child.proc.pid, signal.SIGKILL)  # whatever it left behind in its group
        returncode = child.proc.returncode
        child.outcome = ProcessOutcome(child.spec.label, child.proc.pid, returncode,
                                       _classify(returncode, child.signals_sent))
        self._say(child.outcome.describe())
        if self._shutdown_started is not None:
            child.final = True
        elif child.spec.shutdown_on_exit:
            child.final = True
            self.request_shutdown(f"{child.spec.label} ended and is marked on_exit: shutdown")
        elif child.spec.respawn:
            child.respawn_at = now + child.spec.respawn_delay_s
            self._say(f"{child.spec.label}: respawning in {child.spec.respawn_delay_s:g} s")
        else:
            child.final = True

    def _respawn_due(self, now: float) -> None:
        for child in self._children:
            if child.respawn_at is not None and now >= child.respawn_at and self._shutdown_started is None:
                for fd in list(child.pipes):
                    self._close_pipe(child, fd)
                self._start(child)

    def _begin_shutdown(self, now: float) -> None:
        self._shutdown_started = now
        self._say(f"shutting down: {self._requested}")
        for child in self._children:
            if child.respawn_at is not None and not child.running:
                child.respawn_at = None
                child.final = True

    def _escalate(self, now: float) -> None:
        if self._shutdown_started is None:
            return
        elapsed = now - self._shutdown_started
        stage = 1
        if elapsed >= self._timeouts.sigterm_timeout_s or self._forced_stages >= 1:
            stage = 2
        if elapsed >= self._timeouts.sigterm_timeout_s + self._timeouts.sigkill_timeout_s or self._forced_stages >= 2:
            stage = 3
        for child in self._children:
            while child.running and child.proc is not None and child.signals_sent < stage:
                child.signals_sent += 1
                self._signal(child.spec, child.proc.pid, child.signals_sent)

    def _signal(self, spec: ProcessSpec, pgid: int, stage: int) -> None:
        sig = (signal.SIGINT, signal.SIGTERM, signal.SIGKILL)[stage - 1]
        label = spec.label
        if stage == 2:
            dump = spec.stack_dump_signal is not None and not self._forced_stages  # not on a user's second Ctrl-C
            self._say(f"{label} did not stop {self._timeouts.sigterm_timeout_s:g} s after SIGINT: sending SIGTERM"
                      + (" (its stacks first)" if dump else ""))
            if dump:
                with suppress(ProcessLookupError, PermissionError):
                    os.kill(pgid, spec.stack_dump_signal)  # the process itself (its pid is its group's id)
        elif stage == 3:
            self._say(f"{label} did not stop {self._timeouts.sigkill_timeout_s:g} s after SIGTERM: sending SIGKILL")
        _kill_group(pgid, sig)

    @contextmanager
    def _signal_handlers(self) -> Iterator[None]:
        if not self._handle_signals or threading.current_thread() is not threading.main_thread():
            yield
            return

        def handler(signum: int, _frame: FrameType | None) -> None:
            if self._requested is not None:
                self._forced_stages += 1
            self.request_shutdown(f"{signal.Signals(signum).name} received")

        previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield
        finally:
            for sig, old in previous.items():
                signal.signal(sig, old)

    def _kill_all(self) -> None:
        """Safety net (also on errors): nothing started here survives :meth:`run`."""
        for child in self._children:
            if child.proc is not None:
                _kill_group(child.proc.pid, signal.SIGKILL)
                child.proc.wait()
                if child.outcome is None or child.running:
                    self._reap(child, time.monotonic())
                    child.final = True
            for fd in list(child.pipes):
                self._close_pipe(child, fd)
        self._selector.close()
        os.close(self._wake_read)
        os.close(self._wake_write)

    def _result(self) -> LaunchResult:
        outcomes = tuple(child.outcome or ProcessOutcome(child.spec.label, None, None, ExitKind.NOT_STARTED)
                         for child in self._children)
        reason = self._requested or "every process ended"
        for outcome in outcomes:
            if not outcome.ok:
                self._say(f"FAILED: {outcome.describe()}")
        return LaunchResult(outcomes, reason)
