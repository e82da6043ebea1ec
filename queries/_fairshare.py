"""Fair scheduling of query threads: per-client CPU accounting and the two scheduling classes.

Each page a query thread computes is charged to the query's owner (the client the server
names, see ``Engine.aopen_query``) with the CPU time the thread took, read from the kernel's
per-thread counter (``/proc/self/task/<tid>/schedstat``, nanoseconds on a CPU). The charges
decay with a half-life of :data:`HALF_LIFE` seconds, so ``rate(owner)`` is the owner's recent
CPU use in cores. An owner above its fair share (``KB_QUERY_FAIR_SHARE`` cores) is *heavy*:
its next pages start in the lowest scheduling class at once. Everyone else's page runs at
normal priority for its time slice (``KB_QUERY_TIME_SLICE``) and is demoted after that.

Demoted threads run under ``SCHED_IDLE`` (Linux): they get only CPU that no normal thread
wants, and a normal thread that wakes up preempts them at once (a nice value of 19 still
takes its share and waits for the scheduler's wake-up granularity). So an endless query, or
a client hanging up on query after query, cannot take the cores from other clients'
short queries; it still runs on whatever is idle. This is the classic decay-usage rule.
"""
from __future__ import annotations

import math
import os
import threading
import time
from typing import Callable, Optional

__all__ = ["FairShare", "HALF_LIFE", "demote", "restore", "thread_cpu"]

#: Seconds after which a client's recorded CPU use counts half.
HALF_LIFE = 2.0


def thread_cpu(tid: Optional[int]) -> Optional[float]:
    """CPU seconds thread ``tid`` of this process has run so far; None if it has ended (or is unknown)."""
    if tid is None:
        return None
    try:
        with open(f"/proc/self/task/{int(tid)}/schedstat", "rb") as f:
            return int(f.read().split()[0]) / 1e9
    except (OSError, ValueError, IndexError):
        return None


def demote(tid: int) -> bool:
    """Put thread ``tid`` in the lowest scheduling class (``SCHED_IDLE``); False if it has ended."""
    try:
        os.sched_setscheduler(tid, os.SCHED_IDLE, os.sched_param(0))
        return True
    except OSError:
        return False


def restore(tid: int) -> None:
    """Give thread ``tid`` the normal scheduling class back (a no-op if it has ended).

    Leaving ``SCHED_IDLE`` for ``SCHED_OTHER`` needs no privilege on Linux ≥ 2.6.39.
    """
    try:
        os.sched_setscheduler(tid, os.SCHED_OTHER, os.sched_param(0))
    except OSError:
        pass


class FairShare:
    """Recent CPU use per owner, decaying with :data:`HALF_LIFE`; owners above ``share`` cores are heavy.

    Parameters
    ----------
    share : float
        Cores (CPU seconds per second) an owner may use at normal priority, averaged over a
        few half-lives.
    clock : callable
        Monotonic seconds (tests pass their own).
    """

    def __init__(self, share: float, clock: Callable[[], float] = time.monotonic) -> None:
        self.share = float(share)
        self._clock = clock
        self._lock = threading.Lock()
        self._used: dict[str, tuple[float, float]] = {}  # owner -> (decayed CPU seconds, when)
        self._k = math.log(2) / HALF_LIFE

    def _now(self) -> float:
        return float(self._clock())

    def charge(self, owner: Optional[str], seconds: float) -> None:
        """Add ``seconds`` of CPU to ``owner``'s use (None: nobody is charged)."""
        if owner is None or seconds <= 0:
            return
        now = self._now()
        with self._lock:
            used, when = self._used.get(owner, (0.0, now))
            self._used[owner] = (used * math.exp(-self._k * (now - when)) + seconds, now)
            if len(self._used) > 10_000:  # forget owners whose use has decayed away
                self._used = {o: (u, w) for o, (u, w) in self._used.items() if u * math.exp(-self._k * (now - w)) > 1e-3}

    def rate(self, owner: Optional[str]) -> float:
        """``owner``'s recent CPU use in cores: decayed seconds × ln 2 / half-life."""
        if owner is None:
            return 0.0
        with self._lock:
            used, when = self._used.get(owner, (0.0, 0.0))
        return used * math.exp(-self._k * (self._now() - when)) * self._k

    def heavy(self, owner: Optional[str]) -> bool:
        """True if ``owner`` used more than its share recently (its pages start demoted)."""
        return self.rate(owner) > self.share
