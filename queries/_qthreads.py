"""The replies of query threads: the foreign predicate ``user:kb_query_reply/2``.

A sandboxed query runs in a Prolog thread of its own (run.pl, ``kb_spawn/6``). Each page it
answers is passed to ``kb_query_reply(+Id, +Json)``, called on that thread; this module
hands the JSON text to the future the engine waits on (:meth:`Replies.expect`), so the
process's pyswip thread never waits for a user query. A thread that ends replies ``ended``
to the negated id of the query it ran last (:meth:`Replies.expect` of ``-id``): a cancel
waits for that.

A page is awaited (HTTP, :func:`await_page`) or waited for (in-process callers,
:func:`wait_page`) under the same rules (:class:`_Page`): the owner's CPU share decides
whether the page starts throttled (queries/_fairshare.py), a page past its time slice is
throttled, one past 1.1 × the time limit is stopped, and the CPU the page took is charged to
its owner.
"""
from __future__ import annotations

import concurrent.futures
import ctypes
import itertools
import os
import threading
import time
from typing import Any, Optional

from queries._fairshare import thread_cpu
from queries._results import MARSHAL_LIST

__all__ = ["Replies", "await_page", "next_threaded", "next_waiting", "open_threaded", "open_waiting", "spawn",
           "wait_page"]

_term_t = ctypes.c_size_t
_CVT_ATOM, _CVT_STRING, _BUF_MALLOC, _REP_UTF8 = 0x1, 0x2, 0x20000, 0x100000
_CBOR_ROWS = b"\n\xd9\x01\x00"  # after the header line: tag 256, the rows of a CBOR page (answer_json.pl)
_MARSHAL_ROWS = b"\n" + bytes([MARSHAL_LIST])  # after the header line: the rows of a `marshal` page


def binary_page(data: bytes) -> bool:
    """Whether a page's bytes hold binary rows (CBOR or marshal data) after the header line, not JSON text."""
    nl = data.find(b"\n")
    return nl >= 0 and (data[nl:nl + 4] == _CBOR_ROWS or data[nl:nl + 2] == _MARSHAL_ROWS)


def reply_value(latin1: Optional[bytes], utf8: Optional[bytes]) -> "str | bytes":
    """A reply as Python has it: the bytes of a CBOR or marshal page, else the text.

    A text whose characters all fit ISO Latin-1 comes as one byte a character (``latin1``);
    a binary page is such a text, one character a byte. Other texts come as UTF-8 (``utf8``).
    """
    if latin1 is None:
        return (utf8 or b"").decode("utf-8")
    if binary_page(latin1):
        return latin1
    return latin1.decode("latin-1")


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
        self._waiting: dict[int, concurrent.futures.Future[Any]] = {}
        # Ids carry the process's pid (id >> 30), so that a process of the service that is asked about an id it
        # does not hold knows which one does (server/shared.py); they stay apart from run.pl's kb_open/5 ids.
        self._ids = itertools.count((os.getpid() << 30) + 1)
        self._fn = ctypes.CFUNCTYPE(ctypes.c_size_t, _term_t, _term_t)(self._call)
        ok = lib.PL_register_foreign_in_module(b"user", b"kb_query_reply", ctypes.c_int(2),
                                               ctypes.cast(self._fn, ctypes.c_void_p), ctypes.c_int(0))
        if not ok:
            raise RuntimeError("expected to register foreign predicate kb_query_reply/2, SWI-Prolog refused")

    def new_id(self) -> int:
        """A fresh query-thread id."""
        return next(self._ids)

    def expect(self, qid: int) -> "concurrent.futures.Future[Any]":
        """The future that query ``qid``'s next reply completes (its text, or a CBOR page's bytes)."""
        fut: concurrent.futures.Future[Any] = concurrent.futures.Future()
        with self._lock:
            self._waiting[qid] = fut
        return fut

    def forget(self, qid: int) -> None:
        """Drop the future of ``qid`` (a reply that still comes is ignored)."""
        with self._lock:
            self._waiting.pop(qid, None)

    def fail(self, qid: int, error: BaseException) -> None:
        """Complete the future of ``qid`` (if one waits) with ``error``."""
        with self._lock:
            fut = self._waiting.pop(qid, None)
        if fut is not None and not fut.done():
            fut.set_exception(error)

    def _chars(self, t: int, rep: int) -> Optional[bytes]:
        """The text of term ``t`` as bytes, one a character (ISO Latin-1, ``rep`` 0) or UTF-8; None if it does not fit."""
        size, buf = ctypes.c_size_t(), ctypes.c_void_p()
        if not self.lib.PL_get_nchars(t, ctypes.byref(size), ctypes.byref(buf), _CVT_ATOM | _CVT_STRING | _BUF_MALLOC | rep):
            return None
        try:
            return b"" if buf.value is None else ctypes.string_at(buf.value, size.value)
        finally:
            self.lib.PL_free(buf)

    def _call(self, id_t: int, json_t: int) -> int:
        try:
            qid = ctypes.c_int64()
            if not self.lib.PL_get_int64(id_t, ctypes.byref(qid)):
                return 0
            latin1 = self._chars(json_t, 0)
            text = reply_value(latin1, None if latin1 is not None else self._chars(json_t, _REP_UTF8))
            with self._lock:
                fut = self._waiting.pop(int(qid.value), None)
            if fut is not None and not fut.done():
                fut.set_result(text)
            elif text == "kept":  # nobody waits for this page any more: free it in C
                from queries._pages import drop_page  # here: queries._pages imports this module
                drop_page(int(qid.value))
            return 1
        except Exception:  # nothing may cross into C
            return 0


def spawn(engine: Any, qid: int, text: str, limit: int, time_limit: Optional[float] = None,
          throttled: bool = False, skip: int = 0) -> None:
    """On the Prolog thread: start query ``qid``'s thread with its first page of ``limit`` requested.

    A query cancelled before it started (:meth:`Engine.cancel` of a reserved id) raises
    :class:`~kb.errors.QueryCancelled` instead.
    """
    from kb.errors import QueryCancelled

    engine._reserved.discard(qid)
    if qid in engine._doomed:
        engine._doomed.discard(qid)
        raise QueryCancelled(text, qid)
    names, tid = engine._w_spawn(qid, text, limit, time_limit, throttled, skip)
    engine._vars[qid], engine._count[qid] = names, int(skip)
    engine._threads.add(qid)
    if tid is not None:
        engine._tids[qid] = tid


async def open_threaded(engine: Any, text: str, limit: int, owner: Optional[str], qid: int, skip: int = 0) -> Any:
    """Open sandboxed query ``text`` as ``qid`` in a thread of its own and await its first page of ``limit``.

    ``skip``: the thread leaves out the first solutions (run.pl ``kb_spawn/7``).
    """
    fut = engine._pt.replies.expect(qid)
    heavy = engine.fair.heavy(owner)
    try:
        await engine.acall(spawn, engine, qid, text, limit, None, heavy, skip)
    except BaseException:
        engine._pt.replies.forget(qid)
        engine.kill_query_nowait(qid)  # queued after the spawn: stops a thread started meanwhile
        raise
    return await await_page(engine, qid, fut, text, owner, heavy)


async def next_threaded(engine: Any, qid: int, limit: int, owner: Optional[str]) -> Any:
    """Post the next page request of thread query ``qid`` and await the page."""
    fut = engine._pt.replies.expect(qid)
    heavy = engine.fair.heavy(owner)
    if not await engine.acall(engine._w_post, qid, limit, None, heavy):
        raise _gone(engine, qid)
    return await await_page(engine, qid, fut, "", owner, heavy)


def _gone(engine: Any, qid: int) -> BaseException:
    from kb.errors import QueryError

    engine._pt.replies.forget(qid)
    engine._forget(qid)
    return QueryError("", f"expected an open query id, got {qid!r}", "existence_error")


class _Page:
    """The scheduling of one page of thread query ``qid`` owned by ``owner`` (see the module docstring)."""

    def __init__(self, engine: Any, qid: int, owner: Optional[str], heavy: bool,
                 time_limit: Optional[float] = None) -> None:
        self.engine, self.qid, self.owner = engine, qid, owner
        self.tid: Optional[int] = engine._tids.get(qid)
        self.cpu0 = thread_cpu(self.tid)
        s = engine.settings
        self.limit = float(s.query_time_limit if time_limit is None else time_limit)
        self.slice = 0.0 if heavy else min(float(s.query_time_slice), self.limit * 1.1)
        self.throttled_at: Optional[float] = None
        if heavy:  # it started throttled (the page request said so)
            engine._throttled.add(qid)
            self.throttled_at = time.monotonic()

    def late(self) -> None:
        """The page ran past its slice: throttle it (queries/query_throttle.pl)."""
        self.engine._throttled.add(self.qid)
        self.throttled_at = time.monotonic()
        self.engine.submit(self.engine._w_throttle, self.qid)

    def settle(self) -> None:
        """Charge the page to its owner: the CPU it took, and for the time it ran throttled, that time.

        A throttled page is charged what it asked for, not the little CPU the throttle let it
        have: else a client hanging up on query after query would look light again as soon
        as its pages are throttled, and its next pages would start unthrottled.
        """
        cpu1 = thread_cpu(self.tid)
        used = cpu1 - self.cpu0 if self.cpu0 is not None and cpu1 is not None else 0.0
        held = time.monotonic() - self.throttled_at if self.throttled_at is not None else 0.0
        self.engine.fair.charge(self.owner, used + held)
        self.engine._throttled.discard(self.qid)

    def stop(self, goal: str) -> BaseException:
        """The page ran past 1.1 × the time limit: stop its thread; the error to raise."""
        from kb.errors import QueryLimitExceeded

        self.settle()
        self.engine.kill_query_nowait(self.qid)
        return QueryLimitExceeded(goal, "time_limit", f"Time limit exceeded: the query ran past {self.limit:g} s "
                                  "inside a builtin and was stopped")


async def await_page(engine: Any, qid: int, fut: "concurrent.futures.Future[str]", goal: str,
                     owner: Optional[str], heavy: bool = False) -> Any:
    """The page ``fut`` brings, or a time-limit error after 1.1 × the limit (the thread is stopped then).

    A cancelled wait (the client went away) stops the thread too.
    """
    import asyncio

    page = _Page(engine, qid, owner, heavy)
    waiting = asyncio.wrap_future(fut)
    try:
        try:
            text = await asyncio.wait_for(asyncio.shield(waiting), page.slice) if page.slice else await asyncio.wait_for(
                waiting, page.limit * 1.1)
        except asyncio.TimeoutError:
            if not page.slice:
                raise
            page.late()
            text = await asyncio.wait_for(waiting, max(0.0, page.limit * 1.1 - page.slice))
    except asyncio.TimeoutError:
        raise page.stop(goal) from None
    except BaseException:  # cancelled (the client went away), or the query was cancelled
        page.settle()
        engine.kill_query_nowait(qid)
        raise
    page.settle()
    return engine._page_of(qid, text, goal)


def open_waiting(engine: Any, text: str, limit: int, owner: Optional[str], qid: int,
                 time_limit: Optional[float] = None) -> Any:
    """:func:`open_threaded` for a caller that blocks: the first page of ``qid`` in its own thread."""
    fut = engine._pt.replies.expect(qid)
    heavy = engine.fair.heavy(owner)
    try:
        engine.call(spawn, engine, qid, text, limit, time_limit, heavy)
    except BaseException:
        engine._pt.replies.forget(qid)
        engine.kill_query_nowait(qid)
        raise
    return wait_page(engine, qid, fut, text, owner, heavy, time_limit)


def next_waiting(engine: Any, qid: int, limit: int, owner: Optional[str], time_limit: Optional[float] = None) -> Any:
    """:func:`next_threaded` for a caller that blocks."""
    fut = engine._pt.replies.expect(qid)
    heavy = engine.fair.heavy(owner)
    if not engine.call(engine._w_post, qid, limit, time_limit, heavy):
        raise _gone(engine, qid)
    return wait_page(engine, qid, fut, "", owner, heavy, time_limit)


def wait_page(engine: Any, qid: int, fut: "concurrent.futures.Future[str]", goal: str, owner: Optional[str],
              heavy: bool = False, time_limit: Optional[float] = None) -> Any:
    """:func:`await_page` for a caller that blocks (not on the event loop, not on the Prolog thread)."""
    page = _Page(engine, qid, owner, heavy, time_limit)
    try:
        try:
            text = fut.result(page.slice if page.slice else page.limit * 1.1)
        except concurrent.futures.TimeoutError:
            if not page.slice:
                raise
            page.late()
            text = fut.result(max(0.0, page.limit * 1.1 - page.slice))
    except concurrent.futures.TimeoutError:
        engine._pt.replies.forget(qid)
        raise page.stop(goal) from None
    except BaseException:
        page.settle()
        engine.kill_query_nowait(qid)
        raise
    page.settle()
    return engine._page_of(qid, text, goal)
