"""Fault-tolerant polling of an LDC1614: retries with backoff, re-initialisation, reset detection.

The ``ldc1614_reader`` node calls :meth:`ResilientReader.poll` faster than the scan rate (one
STATUS read when no new scan is complete, :meth:`Ldc1614.read_scan_if_ready`). A bus fault never
escapes: it is counted, the reader backs off exponentially (``retry_initial_s`` doubling up to
``retry_max_s``) and re-configures the chip before reading again. A chip that stops delivering
fresh conversions for ``stale_polls_limit`` polls, or whose CONFIG/MUX_CONFIG no longer hold our
settings (checked every ``state_check_period_s``), is re-initialised: this is how a reset or
brown-out mid-run is noticed.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

from softinduct_ros.ldc1614.driver import ChipState, Ldc1614, Scan
from softinduct_ros.ldc1614.errors import BusError, LDCIdentityError

__all__ = ["POLLS_PER_SCAN", "PollResult", "ReaderCounters", "ReaderHealth", "ResilientReader"]

POLLS_PER_SCAN = 2.0
"""Polls per scan period of the ``ldc1614_reader`` node: it reads a scan only when a complete new
one is there (one STATUS transfer otherwise). Polling at exactly the scan rate lost 10-20 % of
the scans to phase drift and scheduling jitter on a loaded 2-core machine (measured); two polls
per period leave a whole period of slack."""


class ReaderHealth(enum.Enum):
    """Overall state of the reader."""

    STARTING = "starting"
    RUNNING = "running"
    FAULT = "fault"  # bus errors or wrong identity; retrying


@dataclass
class ReaderCounters:
    """Running totals reported on ``/diagnostics``."""

    scans: int = 0
    stale_polls: int = 0
    bus_errors: int = 0
    identity_errors: int = 0
    reinitialisations: int = 0
    resets_detected: int = 0


@dataclass(frozen=True)
class PollResult:
    """What one poll produced: a fresh scan, or None with the reason in ``event``."""

    scan: Scan | None
    event: str = ""


_BACKING_OFF = PollResult(None, "backing off")
_NO_NEW_CONVERSION = PollResult(None, "no new conversion")  # frozen: one instance serves every such poll


@dataclass
class ResilientReader:
    """Wraps an :class:`Ldc1614` so that polling it never raises.

    Attributes:
        chip: the driver.
        retry_initial_s: first backoff after a fault, s.
        retry_max_s: longest backoff, s.
        stale_polls_limit: polls in a row without a new scan before the chip state is checked.
        state_check_period_s: period of the CONFIG/MUX_CONFIG check while running, s.
    """

    chip: Ldc1614
    retry_initial_s: float = 0.01
    retry_max_s: float = 1.0
    stale_polls_limit: int = 20
    state_check_period_s: float = 1.0
    counters: ReaderCounters = field(default_factory=ReaderCounters)
    health: ReaderHealth = ReaderHealth.STARTING
    last_error: str = ""
    _needs_configure: bool = True
    _retry_at_s: float = 0.0
    _backoff_s: float = 0.0
    _stale_in_row: int = 0
    _next_state_check_s: float = 0.0

    def poll(self, now_s: float) -> PollResult:
        """Configure if needed, read one scan, and handle every fault; never raises."""
        if now_s < self._retry_at_s:
            return _BACKING_OFF
        try:
            if self._needs_configure:
                self._configure(now_s)
            elif now_s >= self._next_state_check_s:
                self._check_state(now_s)
            return self._read(now_s)
        except LDCIdentityError as err:
            self.counters.identity_errors += 1
            return self._fault(now_s, str(err))
        except BusError as err:
            self.counters.bus_errors += 1
            return self._fault(now_s, f"I2C error on {self.chip.bus.name} at {self.chip.address:#04x}: {err}")

    def close(self) -> None:
        """Put the chip to sleep (best effort: a dead bus is not an error at shutdown)."""
        try:
            self.chip.sleep()
        except BusError:
            pass

    def _configure(self, now_s: float) -> None:
        self.chip.configure()
        if self.health is not ReaderHealth.STARTING:
            self.counters.reinitialisations += 1
        self._needs_configure = False
        self._backoff_s = 0.0
        self._stale_in_row = 0
        self._next_state_check_s = now_s + self.state_check_period_s
        self.health = ReaderHealth.RUNNING
        self.last_error = ""

    def _check_state(self, now_s: float) -> None:
        self._next_state_check_s = now_s + self.state_check_period_s
        state = self.chip.chip_state()
        if state is not ChipState.CONFIGURED:
            self.counters.resets_detected += 1
            self.last_error = f"chip found {state.value}; re-initialising"
            self._configure(now_s)

    def _read(self, now_s: float) -> PollResult:
        scan = self.chip.read_scan_if_ready()
        if scan is None:
            self.counters.stale_polls += 1
            self._stale_in_row += 1
            if self._stale_in_row >= self.stale_polls_limit:
                self._stale_in_row = 0
                self._next_state_check_s = now_s  # look at the chip on the next poll
            return _NO_NEW_CONVERSION
        self._stale_in_row = 0
        self.counters.scans += 1
        return PollResult(scan)

    def _fault(self, now_s: float, message: str) -> PollResult:
        self.health = ReaderHealth.FAULT
        self.last_error = message
        self._needs_configure = True
        self._backoff_s = min(self.retry_max_s, max(self.retry_initial_s, 2.0 * self._backoff_s))
        self._retry_at_s = now_s + self._backoff_s
        return PollResult(None, message)
