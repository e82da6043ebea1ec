"""Fair scheduling of query threads: per-client CPU accounting.

Each page a query thread computes is charged to the query's owner (the client the server
names, see ``Engine.aopen_query``) with the CPU time the thread took, read from the kernel's
per-thread CPU clock (:func:`thread_cpu`), plus the wall
time it ran throttled (what it asked for, not what the throttle let it have). The charges
decay with a half-life of :data:`HALF_LIFE` seconds, so ``rate(owner)`` is the owner's recent
CPU use in cores. An owner above its fair share (``KB_QUERY_FAIR_SHARE`` cores) is *heavy*:
its next pages start throttled (queries/query_throttle.pl: while other clients' pages are
being served, a throttled page pauses 95 ms after every 5 ms it runs). Everyone else's
page runs unthrottled for its time slice (``KB_QUERY_TIME_SLICE``) and is throttled after
that. This is the classic decay-usage rule: a heavy client slows itself, not the others.

Why not operating-system priorities: a thread under ``SCHED_IDLE`` or nice 19 that holds a
lock (the allocator's, SWI-Prolog's, the GIL in a reply) when it is preempted stalls every
other thread on a loaded machine; the soak fell to 14 % of its fault-free throughput so. A
throttled page pauses only at a call port, where it holds no lock.
"""
from __future__ import annotations

import math
import threading
import time
from typing import Callable, Optional, Protocol

__all__ = ["FairShare", "HALF_LIFE", "thread_cpu"]

#: Seconds after which a client's recorded CPU use counts half.
HALF_LIFE = 2.0


def thread_cpu(tid: Optional[int]) -> Optional[float]:
    """CPU seconds thread ``tid`` of this process has run so far; None if it has ended (or is unknown).

    Read from the thread's CPU clock: Linux names the clock of thread ``tid`` by the id
    ``(~tid << 3) | 6`` (per thread, scheduler time: what ``pthread_getcpuclockid`` returns for
    it; the same nanoseconds ``/proc/self/task/<tid>/schedstat`` shows, in 1.4 µs against 29 µs
    for reading that file). A thread that has ended has no clock (``EINVAL``).
    """
    if tid is None:
        return None
    try:
        return time.clock_gettime_ns(_THREAD_CLOCK | (~int(tid) << 3)) / 1e9
    except (OSError, OverflowError):
        return None


#: The bits of a per-thread scheduler-time CPU clock id (Linux: CPUCLOCK_PERTHREAD_MASK | CPUCLOCK_SCHED).
_THREAD_CLOCK = 6


class UseStore(Protocol):
    """Where recorded use lives when processes share it (server/shared.py): decayed seconds per owner."""

    def charge(self, owner: str, seconds: float, now: float, k: float) -> None:
        """Add ``seconds`` to ``owner``'s use, decayed at rate ``k`` (1/s) up to ``now``."""

    def used(self, owner: str, now: float, k: float) -> float:
        """``owner``'s decayed use at ``now`` (CPU seconds), over every process."""


class FairShare:
    """Recent CPU use per owner, decaying with :data:`HALF_LIFE`; owners above ``share`` cores are heavy.

    Parameters
    ----------
    share : float
        Cores (CPU seconds per second) an owner may use at normal priority, averaged over a
        few half-lives.
    clock : callable
        Monotonic seconds (tests pass their own).
    store : UseStore or None
        Where the use is kept when several processes share the limits (``kb serve --workers``);
        None: in this process only.
    """

    def __init__(self, share: float, clock: Callable[[], float] = time.monotonic,
                 store: Optional[UseStore] = None) -> None:
        self.share = float(share)
        self._clock = clock
        self.store = store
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
        if self.store is not None:
            self.store.charge(owner, seconds, now, self._k)
            return
        with self._lock:
            used, when = self._used.get(owner, (0.0, now))
            self._used[owner] = (used * math.exp(-self._k * (now - when)) + seconds, now)
            if len(self._used) > 10_000:  # forget owners whose use has decayed away
                self._used = {o: (u, w) for o, (u, w) in self._used.items() if u * math.exp(-self._k * (now - w)) > 1e-3}

    def rate(self, owner: Optional[str]) -> float:
        """``owner``'s recent CPU use in cores: decayed seconds × ln 2 / half-life."""
        if owner is None:
            return 0.0
        if self.store is not None:
            return self.store.used(owner, self._now(), self._k) * self._k
        with self._lock:
            used, when = self._used.get(owner, (0.0, 0.0))
        return used * math.exp(-self._k * (self._now() - when)) * self._k

    def heavy(self, owner: Optional[str]) -> bool:
        """True if ``owner`` used more than its share recently (its pages start demoted)."""
        return self.rate(owner) > self.share
