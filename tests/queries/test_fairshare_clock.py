"""A thread's CPU seconds, read from its clock: as the kernel's per-thread counter says; None once it ended."""
from __future__ import annotations

import threading
import time
from pathlib import Path

from queries._fairshare import thread_cpu


def _schedstat(tid: int) -> float:
    return int(Path(f"/proc/self/task/{tid}/schedstat").read_text().split()[0]) / 1e9


def test_a_thread_cpu_is_its_schedstat_and_none_after_it_ended() -> None:
    go, done = threading.Event(), threading.Event()

    def work() -> None:
        x = 0
        for i in range(300_000):  # some CPU to count
            x += i
        done.set()
        go.wait()

    t = threading.Thread(target=work)
    t.start()
    done.wait()
    tid = t.native_id
    before, clock, after = _schedstat(tid), thread_cpu(tid), _schedstat(tid)
    assert clock is not None and before <= clock <= after + 1e-3
    assert clock > 0.001  # the loop ran for milliseconds, not nothing
    go.set()
    t.join()
    end = time.monotonic() + 5
    while Path(f"/proc/self/task/{tid}").exists() and time.monotonic() < end:  # join returns before the exit
        time.sleep(0.005)
    assert thread_cpu(tid) is None
    assert thread_cpu(None) is None
