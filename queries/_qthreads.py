"""The replies of query threads: the foreign predicate ``user:kb_query_reply/2``.

A sandboxed query runs in a Prolog thread of its own (run.pl, ``kb_spawn/6``). Each page it
answers is passed to ``kb_query_reply(+Id, +Json)``, called on that thread; this module
hands the JSON text to the future the engine waits on (:meth:`Replies.expect`), so the
process's pyswip thread never waits for a user query.
"""
from __future__ import annotations

import concurrent.futures
import ctypes
import itertools
import threading
from typing import Any

__all__ = ["Replies"]

_term_t = ctypes.c_size_t
_CVT_ATOM, _CVT_STRING, _BUF_MALLOC, _REP_UTF8 = 0x1, 0x2, 0x20000, 0x100000


class Replies:
    """Registers ``user:kb_query_reply/2`` and routes each reply to its query's future."""

    def __init__(self, lib: Any) -> None:
        lib = ctypes.CDLL(lib._name, mode=ctypes.RTLD_GLOBAL)  # own handle: keep pyswip's argtypes
        self.lib = lib
        lib.PL_get_int64.argtypes = [_term_t, ctypes.POINTER(ctypes.c_int64)]
        lib.PL_get_int64.restype = ctypes.c_int
        lib.PL_get_nchars.argtypes = [_term_t, ctypes.POINTER(ctypes.c_size_t),
                                      ctypes.POINTER(ctypes.c_void_p), ctypes.c_uint]
        lib.PL_get_nchars.restype = ctypes.c_int
        lib.PL_free.argtypes = [ctypes.c_void_p]
        self._lock = threading.Lock()
        self._waiting: dict[int, concurrent.futures.Future[str]] = {}
        self._ids = itertools.count(1 << 40)  # apart from run.pl's kb_open/5 ids
        self._fn = ctypes.CFUNCTYPE(ctypes.c_size_t, _term_t, _term_t)(self._call)
        ok = lib.PL_register_foreign_in_module(b"user", b"kb_query_reply", ctypes.c_int(2),
                                               ctypes.cast(self._fn, ctypes.c_void_p), ctypes.c_int(0))
        if not ok:
            raise RuntimeError("expected to register foreign predicate kb_query_reply/2, SWI-Prolog refused")

    def new_id(self) -> int:
        """A fresh query-thread id."""
        return next(self._ids)

    def expect(self, qid: int) -> "concurrent.futures.Future[str]":
        """The future that query ``qid``'s next reply completes."""
        fut: concurrent.futures.Future[str] = concurrent.futures.Future()
        with self._lock:
            self._waiting[qid] = fut
        return fut

    def forget(self, qid: int) -> None:
        """Drop the future of ``qid`` (a reply that still comes is ignored)."""
        with self._lock:
            self._waiting.pop(qid, None)

    def _call(self, id_t: int, json_t: int) -> int:
        try:
            qid = ctypes.c_int64()
            size = ctypes.c_size_t()
            buf = ctypes.c_void_p()
            if not self.lib.PL_get_int64(id_t, ctypes.byref(qid)):
                return 0
            flags = _CVT_ATOM | _CVT_STRING | _BUF_MALLOC | _REP_UTF8
            if not self.lib.PL_get_nchars(json_t, ctypes.byref(size), ctypes.byref(buf), flags):
                return 0
            try:
                text = "" if buf.value is None else ctypes.string_at(buf.value, size.value).decode("utf-8")
            finally:
                self.lib.PL_free(buf)
            with self._lock:
                fut = self._waiting.pop(int(qid.value), None)
            if fut is not None and not fut.done():
                fut.set_result(text)
            return 1
        except Exception:  # nothing may cross into C
            return 0


async def open_threaded(engine: Any, text: str, limit: int) -> Any:
    """Open sandboxed query ``text`` in a thread of its own and await its first page of ``limit``."""
    replies: Replies = engine._pt.replies
    qid = replies.new_id()
    fut = replies.expect(qid)
    try:
        names = await engine.acall(engine._w_spawn, qid, text, limit)
    except BaseException:
        engine.kill_query_nowait(qid)  # queued after the spawn: stops a thread started meanwhile
        raise
    engine._vars[qid], engine._count[qid] = names, 0
    engine._threads.add(qid)
    return await await_page(engine, qid, fut, text)


async def next_threaded(engine: Any, qid: int, limit: int) -> Any:
    """Post the next page request of thread query ``qid`` and await the page."""
    replies: Replies = engine._pt.replies
    fut = replies.expect(qid)
    posted = await engine.acall(engine._w_post, qid, limit)
    if not posted:
        replies.forget(qid)
        engine._forget(qid)
        from kb.errors import QueryError

        raise QueryError("", f"expected an open query id, got {qid!r}", "existence_error")
    return await await_page(engine, qid, fut, "")


#: The nice value of a query thread that ran past its time slice (the lowest priority).
LOW_PRIORITY = 19


async def _lower_priority(engine: Any, qid: int) -> None:
    """Give query ``qid``'s thread the lowest scheduling priority: it has run past its time slice.

    So an endless or heavy query takes only the CPU that nobody else wants, and the short
    queries of other clients (and the service's own threads) go first. The thread keeps the
    priority until the page is answered; then :func:`restore_priority` resets it.
    """
    import os

    tid = await engine.acall(engine._w_tid, qid)
    if tid is None:
        return
    try:
        os.setpriority(os.PRIO_PROCESS, tid, LOW_PRIORITY)
        engine._lowered[qid] = tid
    except OSError:  # the thread ended meanwhile
        pass


def restore_priority(engine: Any, qid: int) -> None:
    """Give query ``qid``'s thread its normal priority back (it goes back to the idle pool).

    Raising a priority needs the privilege to do so (root, or CAP_SYS_NICE); without it the
    thread stays at the low priority, which slows only the later queries it serves.
    """
    import os

    tid = engine._lowered.pop(qid, None)
    if tid is None:
        return
    try:
        os.setpriority(os.PRIO_PROCESS, tid, 0)
    except OSError:
        pass


async def await_page(engine: Any, qid: int, fut: "concurrent.futures.Future[str]", goal: str) -> Any:
    """The page ``fut`` brings, or a time-limit error after 1.1 × the limit (the thread is stopped then).

    A cancelled wait (the client went away) stops the thread too.
    """
    import asyncio

    from kb.errors import QueryLimitExceeded

    limit = float(engine.settings.query_time_limit)
    waiting = asyncio.wrap_future(fut)
    slice_s = float(engine.settings.query_time_slice)
    try:
        try:
            text = await asyncio.wait_for(asyncio.shield(waiting), min(slice_s, limit * 1.1))
        except asyncio.TimeoutError:
            await _lower_priority(engine, qid)
            text = await asyncio.wait_for(waiting, max(0.0, limit * 1.1 - slice_s))
    except asyncio.TimeoutError:
        engine.kill_query_nowait(qid)
        raise QueryLimitExceeded(goal, "time_limit", f"Time limit exceeded: the query ran past {limit:g} s "
                                 "inside a builtin and was stopped") from None
    except asyncio.CancelledError:
        engine.kill_query_nowait(qid)
        raise
    restore_priority(engine, qid)
    return engine._page_of(qid, text, goal)
