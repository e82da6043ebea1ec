"""Transparent huge pages for the loaded facts: the Prolog heap collapsed into 2 MB pages after a load.

A join over a large memory spends its time in random reads of clauses and hash buckets spread over
the whole Prolog heap (1.1 GB of anonymous memory at 900 episodes). With 4 KB pages nearly every
such read also misses the TLB and walks the page tables, a cost that grows with the heap rather
than with the work; in 2 MB pages the same heap needs 512 times fewer translations. glibc's
``malloc`` does not ask for huge pages (the kernel gives them only to regions advised so), so after
the facts are loaded a low-priority thread advises the process's anonymous writable regions
(``MADV_HUGEPAGE``, which also covers what ``malloc`` later takes from them) and collapses them
(``MADV_COLLAPSE``, Linux 6.1 and later; the contents stay as they are). On an older kernel, or
with huge pages switched off, ``madvise`` refuses and nothing changes.
"""
from __future__ import annotations

import ctypes
import os
import threading
from typing import Optional

__all__ = ["MIN_BYTES", "anonymous_regions", "collapse", "collapse_in_background"]

#: Collapse only when the process holds at least this much anonymous memory (90 episodes: ~0.2 GB,
#: where huge pages showed no gain; 900: ~1.1 GB).
MIN_BYTES = 512 << 20
_HUGE = 2 << 20
_MADV_HUGEPAGE = 14
_MADV_COLLAPSE = 25
_running = threading.Lock()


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


def collapse(min_bytes: int = MIN_BYTES) -> int:
    """Advise and collapse this process's anonymous regions into huge pages; the bytes collapsed.

    Nothing is done (0) when the regions hold fewer than ``min_bytes``; a region the kernel refuses
    is left in small pages.
    """
    with open("/proc/self/maps", encoding="ascii") as f:
        regions = anonymous_regions(f.read())
    if sum(hi - lo for lo, hi in regions) < min_bytes:
        return 0
    madvise = ctypes.CDLL(None, use_errno=True).madvise
    madvise.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int]
    madvise.restype = ctypes.c_int
    done = 0
    for lo, hi in regions:
        if madvise(lo, hi - lo, _MADV_HUGEPAGE) == 0 and madvise(lo, hi - lo, _MADV_COLLAPSE) == 0:
            done += hi - lo
    return done


def collapse_in_background(min_bytes: int = MIN_BYTES) -> Optional[threading.Thread]:
    """Run :func:`collapse` in a daemon thread at a lower CPU priority; None if one is running already."""
    if not _running.acquire(blocking=False):
        return None

    def run() -> None:
        try:
            try:
                tid = threading.get_native_id()
                os.setpriority(os.PRIO_PROCESS, tid, min(19, os.getpriority(os.PRIO_PROCESS, tid) + 10))  # this thread
            except OSError:
                pass
            collapse(min_bytes)
        except OSError:
            pass  # no /proc or no madvise: the heap stays in small pages
        finally:
            _running.release()
    thread = threading.Thread(target=run, name="huge-pages", daemon=True)
    thread.start()
    return thread
