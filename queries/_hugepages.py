"""Transparent huge pages for the loaded facts: the Prolog heap collapsed into 2 MB pages after a load.

A join over a large memory spends its time in random reads of clauses and hash buckets spread over
the whole Prolog heap (1.1 GB of anonymous memory at 900 episodes). With 4 KB pages nearly every
such read also misses the TLB and walks the page tables, a cost that grows with the heap rather
than with the work; in 2 MB pages the same heap needs 512 times fewer translations. glibc's
``malloc`` does not ask for huge pages (the kernel gives them only to regions advised so), so after
the facts are loaded, once the process is first idle, a low-priority thread advises the process's anonymous writable regions
(``MADV_HUGEPAGE``, which also covers what ``malloc`` later takes from them) and collapses them
(``MADV_COLLAPSE``, Linux 6.1 and later; the contents stay as they are). On an older kernel, or
with huge pages switched off, ``madvise`` refuses and nothing changes.
"""
from __future__ import annotations

import ctypes
import os
import threading
import time
from typing import Optional

__all__ = ["MIN_BYTES", "anonymous_regions", "collapse", "collapse_in_background", "join_collapse", "wait_until_idle"]

#: Collapse only when the process holds at least this much anonymous memory (90 episodes: ~0.2 GB,
#: where huge pages showed no gain; 900: ~1.1 GB).
MIN_BYTES = 512 << 20
_HUGE = 2 << 20
_CHUNK = 32 << 20
_MADV_HUGEPAGE = 14
_MADV_COLLAPSE = 25
_running = threading.Lock()
_THREAD_NAME = "huge-pages"


def anonymous_regions(maps: str) -> list[tuple[int, int]]:
    """The whole 2 MB pages ``(start, end)`` inside each anonymous writable region of a ``/proc/<pid>/maps`` text."""
    out = []
    for line in maps.splitlines():
        fields = line.split()
        if len(fields) < 5 or not fields[1].startswith("rw"):
            continue
        if len(fields) > 5 and fields[5] != "[heap]":
            continue  # a file or a named region (a stack, the vdso)
        lo, hi = (int(x, 16) for x in fields[0].split("-"))
        lo = (lo + _HUGE - 1) & ~(_HUGE - 1)
        hi &= ~(_HUGE - 1)
        if hi > lo:
            out.append((lo, hi))
    return out


def _regions() -> list[tuple[int, int]]:
    with open("/proc/self/maps", encoding="ascii") as f:
        return anonymous_regions(f.read())


def collapse(min_bytes: int = MIN_BYTES) -> int:
    """Advise and collapse this process's anonymous regions into huge pages; the bytes collapsed.

    Nothing is done (0) when the regions hold fewer than ``min_bytes``; a region the kernel refuses
    is left in small pages.
    """
    regions = _regions()
    if sum(hi - lo for lo, hi in regions) < min_bytes:
        return 0
    madvise = ctypes.CDLL(None, use_errno=True).madvise
    madvise.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int]
    madvise.restype = ctypes.c_int
    done = 0
    for lo, hi in regions:
        if madvise(lo, hi - lo, _MADV_HUGEPAGE) != 0:
            continue
        for a in range(lo, hi, _CHUNK):  # a chunk at a time: the page tables are locked per call
            n = min(_CHUNK, hi - a)
            if madvise(a, n, _MADV_COLLAPSE) == 0:
                done += n
    return done


def wait_until_idle(poll_s: float = 0.25, busy: float = 0.2, longest_s: float = 120.0) -> None:
    """Return once the process has used less than ``busy`` of a core over ``poll_s`` (or after ``longest_s``).

    A collapse copies the heap (~1 CPU-s a GB) and locks page tables as it goes: run beside the
    first query after an open, it made that query ~1 s slower on a loaded machine.
    """
    end = time.monotonic() + longest_s
    c0 = time.process_time()
    while time.monotonic() < end:
        time.sleep(poll_s)
        c1 = time.process_time()
        if c1 - c0 < busy * poll_s:
            return
        c0 = c1


def collapse_in_background(min_bytes: int = MIN_BYTES, idle: bool = True) -> Optional[threading.Thread]:
    """Run :func:`collapse` in a daemon thread at the lowest CPU priority, when the process is first idle
    (:func:`wait_until_idle`) unless ``idle`` is false; None if the process holds less than ``min_bytes``
    of anonymous memory or a collapse is running or waiting already."""
    try:
        if sum(hi - lo for lo, hi in _regions()) < min_bytes:
            return None
    except OSError:
        return None
    if not _running.acquire(blocking=False):
        return None

    def run() -> None:
        try:
            if idle:
                wait_until_idle()
            try:
                os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), 19)  # this thread only: the lowest
            except OSError:
                pass
            collapse(min_bytes)
        except OSError:
            pass  # no /proc or no madvise: the heap stays in small pages
        finally:
            _running.release()
    thread = threading.Thread(target=run, name=_THREAD_NAME, daemon=True)
    thread.start()
    return thread


def join_collapse(timeout: Optional[float] = None) -> None:
    """Wait for a collapse :func:`collapse_in_background` started (waiting for idle or running), if any."""
    for t in threading.enumerate():
        if t.name == _THREAD_NAME:
            t.join(timeout)
