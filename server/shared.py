"""What the service processes over one data directory share: per-client limits, tickets, cursors.

``kb serve --workers N`` runs N processes behind one port; a request lands on any of them.
The per-client limits must hold across them, so their state lives in one small file,
``<data dir>/run/limits.bin``, mapped into every process (:class:`SharedTable`): a fixed table
of rows ``(key, pid, value, when)``. Each process writes only its own rows (under an
``fcntl`` lock on the file, microseconds, taken by one thread of the process at a time); a total is the sum over the rows of the key of live
processes, so a process that dies takes its share with it (rows of dead pids are cleared).

* open queries of a client: each process's count (``QueryRegistry``);
* pages of a client being computed: each process's count, taken under the lock only when the
  total is below the cap (a cross-process semaphore, polled while full);
* CPU a client's queries took (``queries._fairshare.FairShare``): each process's decayed use (with
  every row taken, the least recently charged one is taken again);
* tickets: which query id a client's ticket names (and so which process holds it).

A paged query belongs to the process that opened it; the page carries a *cursor* (query text,
the client, the id, the number of solutions delivered, signed with HMAC-SHA256 under the
service's API token, which every process reads from the same file), so any other process can
resume it: answers come in a reproducible order (the same compiled facts, the same planner),
so it reruns the query skipping that many solutions (:func:`make_cursor`, :func:`read_cursor`).
"""
from __future__ import annotations

import base64
import fcntl
import hashlib
import hmac
import json
import math
import mmap
import os
import struct
import threading
import time
from pathlib import Path
from typing import Any, Optional

import numpy as np

__all__ = ["SharedTable", "SharedUse", "key_of", "make_cursor", "read_cursor", "owner_pid", "shared_table"]

_ROW = np.dtype([("key", "<u8"), ("pid", "<i8"), ("value", "<f8"), ("when", "<f8")])
_ROWS = 8192
_HEADER = 64
_MAGIC = b"kb-limits-2\0"
#: Query ids carry the pid of the process that holds the query (queries/_qthreads.py).
PID_SHIFT = 30


def owner_pid(qid: int) -> int:
    """The pid of the process that opened query ``qid``."""
    return int(qid) >> PID_SHIFT


def key_of(*parts: str) -> int:
    """The 64-bit key of a name made of ``parts`` (never 0: 0 marks a free row)."""
    h = hashlib.blake2b("\x1f".join(parts).encode(), digest_size=8).digest()
    return struct.unpack("<Q", h)[0] or 1


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class SharedTable:
    """Rows ``(key, pid, value, when)`` in a file mapped by every process of the service.

    Parameters
    ----------
    path : Path
        The table's file (created with its directory when missing).
    """

    def __init__(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        size = _HEADER + _ROWS * _ROW.itemsize
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o600)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
            if os.fstat(fd).st_size != size or os.pread(fd, len(_MAGIC), 0) != _MAGIC:
                os.ftruncate(fd, 0)
                os.ftruncate(fd, size)
                os.pwrite(fd, _MAGIC, 0)
            fcntl.flock(fd, fcntl.LOCK_UN)
            self._map = mmap.mmap(fd, size)
        except BaseException:
            os.close(fd)
            raise
        self._fd, self.path, self.pid = fd, path, os.getpid()
        self.rows = np.ndarray((_ROWS,), dtype=_ROW, buffer=self._map, offset=_HEADER)
        # rows in use all lie below the high-water mark (header bytes 16-24), so scans stop there
        self._hw = np.ndarray((1,), dtype="<u8", buffer=self._map, offset=16)
        self._keys, self._pids = self.rows["key"], self.rows["pid"]
        self._values, self._whens = self.rows["value"], self.rows["when"]
        self._mine: dict[int, int] = {}  # key -> index of this process's row (only this process writes it)
        self._swept = 0.0
        self._lock = _Lock(self)

    def close(self) -> None:
        """Clear this process's rows and unmap the file."""
        if self._fd < 0:
            return
        with self._locked():
            self.rows[self.rows["pid"] == self.pid] = (0, 0, 0.0, 0.0)
        self._mine.clear()
        del self.rows, self._hw, self._keys, self._pids, self._values, self._whens
        self._map.close()
        os.close(self._fd)
        self._fd = -1

    # -- rows ----------------------------------------------------------------------------------
    def _locked(self) -> _Lock:
        return self._lock

    def _n(self) -> int:
        """The high-water mark: no row at or above it is in use."""
        return min(int(self._hw[0]), _ROWS)

    def _sweep(self) -> None:
        """Clear the rows of processes that are gone (under the lock)."""
        self._swept = time.monotonic()
        n = self._n()
        pids = self._pids[:n]
        for pid in set(int(p) for p in np.unique(pids)) - {0, self.pid}:
            if not _alive(pid):
                self.rows[:n][pids == pid] = (0, 0, 0.0, 0.0)

    def _clear(self, i: int) -> None:
        self._mine.pop(int(self._keys[i]), None)
        self.rows[i] = (0, 0, 0.0, 0.0)

    def _own(self, key: int, create: bool = True) -> Optional[int]:
        """The index of this process's row of ``key`` (a free row taken if ``create``); under the lock."""
        i = self._mine.get(key)
        if i is not None and self._keys[i] == key and self._pids[i] == self.pid:
            return i
        if not create:
            return None
        n = self._n()
        free = np.flatnonzero(self._keys[:n] == 0)
        if len(free):
            i = int(free[0])
        elif n < _ROWS:
            i = n
            self._hw[0] = n + 1
        else:
            i = self._stalest()
        self.rows[i] = (key, self.pid, 0.0, 0.0)
        self._mine[key] = i
        return i

    def _stalest(self) -> int:
        """The row of a decaying value (one with a time: a client's CPU use) least recently changed,
        cleared to be taken again; under the lock, with every row in use.

        Clients can be told apart by a header of their choosing, so a table full of their CPU rows
        must not refuse every other client: the stalest use has decayed the most. Counts (no time)
        are never taken: they stand for open queries and running pages, which the caps bound.
        """
        decaying = np.flatnonzero(self._whens > 0.0)
        if not len(decaying):
            raise MemoryError(f"expected a free row in {self.path} ({_ROWS} rows), all are counts in use")
        i = int(decaying[np.argmin(self._whens[decaying])])
        if self._pids[i] == self.pid:
            self._clear(i)
        else:
            self.rows[i] = (0, 0, 0.0, 0.0)         # its process finds it gone (``_own`` checks the key)
        return i

    def set(self, key: int, value: float, when: float = 0.0) -> None:
        """Set this process's row of ``key`` (a zero value frees it)."""
        with self._locked():
            i = self._own(key, create=value != 0.0)
            if i is None:
                return
            if value == 0.0 and when == 0.0:
                self._clear(i)
            else:
                self._values[i], self._whens[i] = value, when

    def _fresh(self) -> None:
        """Clear the rows of processes that are gone if that was not done within the last second.

        Readers call it too: a process that was killed left its rows, and a new process whose
        requests only read (a client refused at a cap) would count them for ever otherwise.
        """
        if time.monotonic() - self._swept > 1.0:
            with self._locked():
                pass

    def total(self, key: int) -> float:
        """The sum of every process's value of ``key`` (live processes only)."""
        self._fresh()
        n = self._n()
        return float(self._values[:n][self._keys[:n] == key].sum())

    def entries(self, key: int) -> list[tuple[int, float, float]]:
        """``(pid, value, when)`` of every process's row of ``key`` (live processes only)."""
        self._fresh()
        n = self._n()
        idx = np.flatnonzero(self._keys[:n] == key)
        return [(int(self._pids[i]), float(self._values[i]), float(self._whens[i])) for i in idx]

    def take(self, key: int, cap: float) -> bool:
        """Add 1 to this process's value of ``key`` if the total is below ``cap``; whether it did."""
        with self._locked():
            if self.total(key) >= cap:
                return False
            i = self._own(key)
            assert i is not None
            self._values[i] += 1.0
            return True

    def give(self, key: int) -> None:
        """Take 1 back from this process's value of ``key``."""
        with self._locked():
            i = self._own(key, create=False)
            if i is not None:
                v = float(self._values[i]) - 1.0
                if v > 0:
                    self._values[i], self._whens[i] = v, 0.0
                else:
                    self._clear(i)

    def update(self, key: int, fn: Any) -> None:
        """Replace this process's ``(value, when)`` of ``key`` by ``fn(value, when)``, under the lock."""
        with self._locked():
            i = self._own(key)
            assert i is not None
            self._values[i], self._whens[i] = fn(float(self._values[i]), float(self._whens[i]))


class _Lock:
    """The table's lock: a thread lock, then the file's ``flock`` (which does not exclude the threads of one
    process: they share the open file). Re-entered by the thread that holds it, the file is locked and
    unlocked only by the outermost entry. Entering it also clears the rows of processes that are gone,
    once a second."""

    def __init__(self, table: SharedTable) -> None:
        self.table = table
        self._thread = threading.RLock()
        self._depth = 0

    def __enter__(self) -> None:
        self._thread.acquire()
        t = self.table
        if self._depth == 0:
            try:
                fcntl.flock(t._fd, fcntl.LOCK_EX)
            except BaseException:
                self._thread.release()
                raise
        self._depth += 1
        if time.monotonic() - t._swept > 1.0:
            t._sweep()

    def __exit__(self, *exc: Any) -> None:
        self._depth -= 1
        try:
            if self._depth == 0:
                fcntl.flock(self.table._fd, fcntl.LOCK_UN)
        finally:
            self._thread.release()


class SharedUse:
    """The CPU use of each client's queries over every process (``queries._fairshare.UseStore``)."""

    def __init__(self, table: SharedTable) -> None:
        self.table = table

    def charge(self, owner: str, seconds: float, now: float, k: float) -> None:
        """Add ``seconds`` to this process's decayed use of ``owner``."""
        self.table.update(key_of("cpu", owner),
                          lambda v, w: (v * math.exp(-k * (now - w)) + seconds if w else seconds, now))

    def used(self, owner: str, now: float, k: float) -> float:
        """``owner``'s decayed use over every process."""
        return sum(v * math.exp(-k * max(0.0, now - w)) for _, v, w in self.table.entries(key_of("cpu", owner)))


_tables: dict[Path, SharedTable] = {}


def shared_table(data_dir: Path) -> SharedTable:
    """The process's table for the service over ``data_dir`` (one per directory and process)."""
    path = (Path(data_dir) / "run" / "limits.bin").resolve()
    table = _tables.get(path)
    if table is None or table.pid != os.getpid():
        table = _tables[path] = SharedTable(path)
    return table


# -- cursors -----------------------------------------------------------------------------------
def _b64(data: bytes) -> str:
    return base64.urlsafe_b64encode(data).rstrip(b"=").decode()


def make_cursor(secret: str, qid: int, query: str, client: str, count: int) -> str:
    """A cursor for the page after the first ``count`` solutions of ``query`` (opened as ``qid`` by ``client``)."""
    body = _b64(json.dumps({"id": int(qid), "q": query, "c": client, "n": int(count)},
                           separators=(",", ":")).encode())
    sig = _b64(hmac.new(secret.encode(), body.encode(), hashlib.sha256).digest())
    return f"{body}.{sig}"


def read_cursor(secret: str, cursor: str) -> Optional[dict[str, Any]]:
    """The fields ``id``, ``q``, ``c``, ``n`` of a cursor this service signed, None for any other text."""
    body, _, sig = cursor.partition(".")
    want = _b64(hmac.new(secret.encode(), body.encode(), hashlib.sha256).digest())
    if not sig or not hmac.compare_digest(sig, want):
        return None
    try:
        data = json.loads(base64.urlsafe_b64decode(body + "=" * (-len(body) % 4)))
    except ValueError:
        return None
    ok = isinstance(data, dict) and isinstance(data.get("q"), str) and isinstance(data.get("n"), int) \
        and isinstance(data.get("id"), int) and isinstance(data.get("c"), str) and data["n"] >= 0
    return data if ok else None
