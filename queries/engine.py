"""The one module that owns pyswip: a dedicated Prolog thread fed by a queue.

pyswip is not thread-safe (DESIGN.md: concurrent callers failed half their
requests; engine-per-thread leaked engines). Every Prolog call therefore runs
on one thread owned by :class:`Engine`; callers submit work and wait on a
future (``call``) or await it (``acall``). Scale out with processes.

The engine loads ``kb.pl``, ``plan.pl``, the knowrob_robcog and Allen modules and ``run.pl``
(kb.pl makes ``queries/`` a ``library`` directory: ``use_module(library(robcog))``), registers the pose
lookups as foreign predicates, and keeps the memory's fact files loaded
(:meth:`Engine.sync`), following every ingest without a restart.
"""
from __future__ import annotations

import asyncio
import concurrent.futures
import json
import os
import threading
import time
from typing import Any, Callable, Optional, TypeVar


from kb.errors import QueryCancelled, QueryError, QueryLimitExceeded, QueryRejected
from kb.memory import Memory
from kb.settings import Settings
from queries import _plterm as pt
from queries._prolog_thread import PROLOG_DIR, SWIPL_VERSION, _PrologThread, check_swipl, compile_qlf, qlf_is_fresh
from queries._fairshare import FairShare
from queries._pages import answer_writer as _answer_writer, take_page as _take_page
from queries._qthreads import next_threaded, next_waiting, open_threaded, open_waiting
from queries._results import LIMIT_SETTINGS, QueryPage, QueryResult
from queries.mirror import Mirror

__all__ = ["Engine", "LIMIT_SETTINGS", "PROLOG_DIR", "QueryPage", "QueryResult", "SWIPL_VERSION", "check_swipl",
           "compile_qlf", "qlf_is_fresh"]

T = TypeVar("T")


class Engine:
    """The Prolog engine over one memory.

    Parameters
    ----------
    memory : Memory
        The memory to mirror; the engine follows its ingests.
    settings : Settings
        Time and inference limits of queries.

    Attributes
    ----------
    learned : the handler of the ``learned`` and ``auto`` parameter sources (a callable from
        a question dict to candidate dicts, or None when no model answers; see
        :mod:`queries._learned`), or None: then only the heuristics answer ``auto``.
    shape_grasp : the handler of ``shape_grasp/5`` (queries/clouds.pl): a callable from
        ``{"tag", "object"}`` to ``{"class", "grasp_pose", "match_rate", ...}``, or None (then
        ``shape_grasp/5`` fails); the server sets it to the shape-grasp learner's.
    """

    def __init__(self, memory: Memory, settings: Optional[Settings] = None) -> None:
        self.memory = memory
        self.settings = settings or memory.settings
        self.learned: Optional[Callable[[dict[str, Any]], Optional[list[dict[str, Any]]]]] = None
        self.shape_grasp: Optional[Callable[[dict[str, Any]], Optional[dict[str, Any]]]] = None
        self.mirror = Mirror(memory)
        self._vars: dict[int, list[str]] = {}
        self._count: dict[int, int] = {}  # solutions each open query delivered so far
        self._threads: set[int] = set()  # the open queries that run in threads of their own
        self._throttled: set[int] = set()  # thread queries whose page runs throttled (_qthreads.py)
        self._tids: dict[int, int] = {}  # thread query id -> its thread's OS id
        self._reserved: set[int] = set()  # ids handed out by new_query_id(), not started yet
        self._doomed: set[int] = set()  # reserved ids cancelled before they started
        self._fmt: dict[int, str] = {}  # thread query id -> the format its next page is asked in
        #: The CPU each owner's query threads took recently (queries/_fairshare.py).
        self.fair = FairShare(float(self.settings.query_fair_share))
        self._pt = _PrologThread.get(native=self.settings.native_poses)
        self._closed = False
        self._generation = -1
        self.call(lambda: None)
        memory.add_listener(lambda kind, info: None if self._closed else self.call(self._sync))

    @property
    def _prolog(self) -> Any:
        return self._pt.prolog

    def _once(self, goal: str) -> dict[str, Any]:
        return self._pt.once(goal)

    def _sync(self) -> None:
        self.memory.refresh()
        infos = self.memory.episodes()
        self._pt.load(self.mirror.files(), [i.id for i in infos if i.samples])
        self._once("kb_run:kb_forget_plans")  # plans follow the facts' statistics
        # The tabled parameter caches depend on the VR episodes and the maps only: a robot
        # episode (one per executed run) keeps them.
        key = (id(self.memory), tuple(sorted((i.id, i.ingested_at) for i in infos if i.generation != "robot")))
        if key != self._pt.tables_key:
            self._once("abolish_all_tables")
            self._pt.tables_key = key
        self._once(f"retractall(kb_params:default_lookback(_)), "
                   f"assertz(kb_params:default_lookback({pt.number(float(self.settings.contact_lookback))}))")
        self._generation = self.memory.generation

    def _activate(self) -> None:
        if self._pt.owner is not self:
            self._pt.owner = self
            self._sync()

    # -- calling into the thread -------------------------------------------------------------
    def submit(self, fn: Callable[..., T], *args: Any) -> "concurrent.futures.Future[T]":
        """Run ``fn(*args)`` on the Prolog thread with this engine's facts loaded."""
        fut: concurrent.futures.Future[T] = concurrent.futures.Future()

        def work(*a: Any) -> T:
            self._activate()
            return fn(*a)

        self._pt.queue.put((work, args, fut))
        return fut

    def call(self, fn: Callable[..., T], *args: Any) -> T:
        """Run ``fn(*args)`` on the Prolog thread and wait for its result."""
        if threading.current_thread() is self._pt.thread:
            self._activate()
            return fn(*args)
        return self.submit(fn, *args).result()

    async def acall(self, fn: Callable[..., T], *args: Any) -> T:
        """Await ``fn(*args)`` run on the Prolog thread."""
        return await asyncio.wrap_future(self.submit(fn, *args))

    def sync(self) -> None:
        """Load the fact files of episodes another process ingested, unload removed ones."""
        self.call(self._sync)

    def close(self) -> None:
        """Release the Prolog thread (it stays alive for other engines of this process)."""
        if not self._closed:
            self._closed = True
            for qid in list(self._vars):
                self.close_query(qid)

            def release() -> None:
                if self._pt.owner is self:
                    self._pt.owner = None

            self._pt.queue.put((lambda: release(), (), concurrent.futures.Future()))

    # -- queries -----------------------------------------------------------------------------
    def _open(self, text: str, sandboxed: bool = False) -> tuple[int, list[str]]:
        _check_no_nul(text)
        self._refresh()
        mode = "sandboxed" if sandboxed else "trusted"
        r = self._once(f"kb_run:kb_open({pt.string(text)}, {int(self.settings.query_inference_limit)}, {mode}, Id, Json)")
        data = json.loads(_text(r["Json"]))
        if "error" in data:
            raise _error(text, data["error"])
        self._vars[data["id"]] = data["vars"]
        self._count[data["id"]] = 0
        return int(data["id"]), list(data["vars"])

    def _next(self, qid: int, n: int, goal: str = "", time_limit: Optional[float] = None,
              fmt: str = "cbor") -> QueryPage:
        tl = float(self.settings.query_time_limit if time_limit is None else time_limit)
        cap = int(self.settings.query_max_answer_bytes)
        fut = self._pt.replies.expect(qid)  # answered before the goal returns: the page comes as bytes, not via pyswip
        try:
            self._once(f"kb_run:kb_next_reply({int(qid)}, {int(n)}, {pt.number(tl)}, {cap}, {_format(fmt)})")
        finally:
            self._pt.replies.forget(qid)
        return self._page_of(qid, fut.result(0), goal)

    def _page_of(self, qid: int, text: "str | bytes", goal: str) -> QueryPage:
        """The page of query ``qid`` from its text (queries/answer_json.pl); a last page or an error forgets the query.

        The header line is read here; the rows (JSON text, or the bytes of a CBOR page) are
        decoded when a caller asks for them. A text ``kept`` says that the C writer kept the page
        (run.pl ``send_page/2``): its bytes are taken from there.
        """
        if text == "kept":  # a query thread's page, kept by the C writer (run.pl send_page/2)
            try:
                text = _take_page(_answer_writer(), qid, goal)
            except QueryError:
                self._forget(qid)
                raise
        head, _, rows = text.partition("\n" if isinstance(text, str) else b"\n")  # type: ignore[arg-type]
        data = json.loads(head)
        names = self._vars.get(qid, [])
        count = self._count.get(qid, 0)
        if "error" in data:
            self._forget(qid)
            raise _error(goal, data["error"])
        count += int(data["n"])
        if data["more"]:
            self._count[qid] = count
        else:
            self._forget(qid)
        return QueryPage(qid, names, None, bool(data["more"]), count, int(data.get("cut", 0)), rows, data.get("iris"))

    def _forget(self, qid: int) -> None:
        self._vars.pop(qid, None)
        self._count.pop(qid, None)
        self._threads.discard(qid)
        self._tids.pop(qid, None)
        self._throttled.discard(qid)
        self._fmt.pop(qid, None)

    def _close(self, qid: int) -> None:
        threaded = qid in self._threads
        self._forget(qid)
        if threaded:
            self._kill(qid)
        else:
            self._once(f"kb_run:kb_close({int(qid)})")

    # -- sandboxed queries in threads of their own (queries/_qthreads.py) ----------------------
    def _refresh(self) -> None:
        self.memory.refresh()
        if self.memory.generation != self._generation:  # another caller may have seen the change first
            self._sync()

    def _w_spawn(self, qid: int, text: str, limit: int, time_limit: Optional[float] = None,
                 throttled: bool = False, skip: int = 0) -> tuple[list[str], Any]:
        """Start query ``qid``'s thread and post its first page; the variable names and the thread's OS id."""
        _check_no_nul(text)
        self._refresh()
        s = self.settings
        r = self._once(f"kb_run:kb_spawn({int(qid)}, {pt.string(text)}, {int(s.query_inference_limit)}, "
                       f"{int(s.query_stack_limit)}, {int(skip)}, {self._page_term(limit, time_limit, throttled, qid)}, "
                       "Json)")
        data = json.loads(_text(r["Json"]))
        if "error" in data:
            raise _error(text, data["error"])
        return list(data["vars"]), data.get("tid")

    def _page_term(self, limit: int, time_limit: Optional[float] = None, throttled: bool = False,
                   qid: Optional[int] = None) -> str:
        s = self.settings
        tl = float(s.query_time_limit if time_limit is None else time_limit)
        mode = "throttled" if throttled else "normal"
        fmt = _format(self._fmt.get(qid, "cbor") if qid is not None else "cbor")
        return f"page({int(limit)}, {pt.number(tl)}, {int(s.query_max_answer_bytes)}, {mode}, {fmt})"

    def _w_post(self, qid: int, limit: int, time_limit: Optional[float] = None, throttled: bool = False) -> bool:
        if qid not in self._threads:
            return False
        goal = f"kb_run:kb_post({int(qid)}, {self._page_term(limit, time_limit, throttled, qid)})"
        return bool(list(self._prolog.query(goal, maxresult=1)))

    def _w_throttle(self, qid: int) -> None:
        """Throttle the page thread query ``qid`` computes (queries/query_throttle.pl)."""
        self._once(f"kb_run:kb_throttle({int(qid)})")

    def _kill(self, qid: int) -> bool:
        """Stop thread query ``qid``; True if its thread was running it (it then replies ``ended``)."""
        self._pt.replies.forget(qid)
        self._forget(qid)
        return str(self._once(f"kb_run:kb_kill({int(qid)}, S)")["S"]) == "true"

    def new_query_id(self) -> int:
        """A fresh id to open a sandboxed query under (``qid=``), so that it can be cancelled before its first page."""
        qid = self._pt.replies.new_id()
        self._reserved.add(qid)
        return qid

    def _w_cancel(self, qid: int) -> tuple[bool, Optional["concurrent.futures.Future[str]"], Optional[int]]:
        """On the Prolog thread: stop query ``qid``; whether it existed, the future of its thread's end, its OS id."""
        if qid in self._reserved:  # not started yet: spawn() refuses it
            self._reserved.discard(qid)
            self._doomed.add(qid)
            return True, None, None
        if qid in self._threads:
            replies, tid = self._pt.replies, self._tids.get(qid)
            ended = replies.expect(-qid)
            replies.fail(qid, QueryCancelled("", qid))  # the page being awaited, if any, is answered so
            if self._kill(qid):
                return True, ended, tid
            replies.forget(-qid)
            return True, None, None
        if qid in self._vars:
            self._close(qid)
            return True, None, None
        return False, None, None

    def cancel(self, qid: int, wait: float = 1.0) -> bool:
        """Stop query ``qid`` (running a page or open) and wait up to ``wait`` s for its thread to end.

        The caller waiting for its page gets :class:`~kb.errors.QueryCancelled`. Returns False for
        an unknown or finished query. The thread stops at its next call port: at once for a
        search, after the builtin or foreign predicate it is inside returns; this returns once
        the operating system has removed the thread (or ``wait`` has passed).
        """
        found, ended, tid = self.call(self._w_cancel, qid)
        deadline = time.monotonic() + wait
        if ended is not None:
            try:
                ended.result(wait)
            except concurrent.futures.TimeoutError:
                self._pt.replies.forget(-qid)
            while _thread_exists(tid) and time.monotonic() < deadline:
                time.sleep(0.0005)
        return found

    async def acancel(self, qid: int, wait: float = 1.0) -> bool:
        """Awaitable :meth:`cancel`."""
        found, ended, tid = await self.acall(self._w_cancel, qid)
        deadline = time.monotonic() + wait
        if ended is not None:
            try:
                await asyncio.wait_for(asyncio.wrap_future(ended), wait)
            except asyncio.TimeoutError:
                self._pt.replies.forget(-qid)
            while _thread_exists(tid) and time.monotonic() < deadline:
                await asyncio.sleep(0.0005)
        return found

    def kill_query_nowait(self, qid: int) -> None:
        """Stop thread query ``qid`` at once, without waiting (its thread ends at its next call port)."""
        self._pt.replies.forget(qid)
        self.submit(self._kill, qid)

    def query_threads(self) -> int:
        """How many query threads are running (or being stopped)."""
        return int(self.call(lambda: self._once("kb_run:kb_thread_count(N)")["N"]))

    def _w_open(self, text: str, limit: int, sandboxed: bool, fmt: str = "cbor") -> QueryPage:
        qid, _ = self._open(text, sandboxed)
        return self._next(qid, limit, text, fmt=fmt)

    def _w_next(self, qid: int, limit: int, fmt: str = "cbor") -> QueryPage:
        return self._next(qid, limit, fmt=fmt)

    def _w_all(self, text: str, limit: Optional[int], sandboxed: bool) -> QueryResult:
        """Every solution up to ``limit``, as one page written in one call (run.pl ``kb_all/10``).

        The page has no byte budget, only the solution cap; it runs under one time limit and
        the inference limit (counted for the page in all, queries/inference_watch.pl; a page past
        it with rows runs again with the limit armed per solution); its rows come as marshal data
        of the solutions (the C page writer's, kb_answer_marshal.c) and are decoded here.
        """
        _check_no_nul(text)
        self._refresh()
        s = self.settings
        cap = int(limit or s.query_max_solutions)
        qid = self._pt.replies.new_id()
        fut = self._pt.replies.expect(qid)  # answered before the goal returns
        writer = _answer_writer()
        try:
            r = self._once(f"kb_run:kb_all({qid}, {pt.string(text)}, {int(s.query_inference_limit)}, "
                           f"{'sandboxed' if sandboxed else 'trusted'}, {cap}, {pt.number(float(s.query_time_limit))}, "
                           f"{int(s.query_max_answer_bytes)}, {'cbor' if writer is None else 'marshal'}, "
                           f"{'reply' if writer is None else 'keep'}, Vars)")
        finally:
            self._pt.replies.forget(qid)
        page = fut.result(0) if fut.done() else _take_page(writer, qid, text)
        head, _, rows = page.partition("\n" if isinstance(page, str) else b"\n")  # type: ignore[arg-type]
        data = json.loads(head)
        if "error" in data:
            raise _error(text, data["error"])
        sols = QueryPage(qid, list(json.loads(_text(r["Vars"]))["vars"]), None, bool(data["more"]), int(data["n"]),
                         int(data.get("cut", 0)), rows).solutions
        return QueryResult(sols, text, bool(data["more"]), cap, bool(limit), int(data.get("cut", 0)))

    def _threaded(self, sandboxed: bool) -> bool:
        """Whether a sandboxed call runs in a query thread: not from the Prolog thread itself (it would wait on itself)."""
        return sandboxed and threading.current_thread() is not self._pt.thread

    def open_query(self, text: str, limit: int, sandboxed: bool = False, owner: Optional[str] = None,
                   qid: Optional[int] = None) -> QueryPage:
        """Open a query and fetch its first ``limit`` solutions.

        With ``sandboxed`` the goal must pass the sandbox (``kb_safe_goal/1``) or
        :class:`QueryRejected` is raised, and it runs in a Prolog thread of its own, as
        :meth:`aopen_query` describes (``owner``, ``qid``). A page with ``more=False`` has
        closed the query.
        """
        if self._threaded(sandboxed):
            return open_waiting(self, text, limit, owner, self.new_query_id() if qid is None else qid)
        return self.call(self._w_open, text, limit, sandboxed)

    async def aopen_query(self, text: str, limit: int, sandboxed: bool = False, owner: Optional[str] = None,
                          qid: Optional[int] = None, fmt: str = "cbor", skip: int = 0) -> QueryPage:
        """Awaitable :meth:`open_query`; a sandboxed query runs in a Prolog thread of its own.

        Its pages are awaited, not waited for on the Prolog thread; one that runs past
        1.1 × ``KB_QUERY_TIME_LIMIT`` (inside a builtin the alarm cannot interrupt) is stopped.
        The CPU its thread takes is charged to ``owner`` (the server passes the client), and an
        owner above ``KB_QUERY_FAIR_SHARE`` has its pages start throttled (queries/query_throttle.pl).
        ``qid`` (from :meth:`new_query_id`) lets another task :meth:`cancel` it before its
        first page; cancelling the await stops the query too. ``fmt`` is the form Prolog writes
        the page's rows in (``QueryPage.rows``): ``"cbor"`` (the cheaper one to write and to
        decode) or ``"json"`` (for passing on as JSON text). ``skip`` leaves out the first solutions
        (a sandboxed query resumed where another process left it; ``count`` goes on from there).
        """
        if sandboxed:
            qid = self.new_query_id() if qid is None else qid
            self._fmt[qid] = _format(fmt)
            return await open_threaded(self, text, limit, owner, qid, skip)
        return await self.acall(self._w_open, text, limit, sandboxed, _format(fmt))

    def next_solutions(self, qid: int, limit: int, owner: Optional[str] = None) -> QueryPage:
        """Fetch the next ``limit`` solutions of an open query."""
        if qid in self._threads and self._threaded(True):
            return next_waiting(self, qid, limit, owner)
        return self.call(self._w_next, qid, limit)

    async def anext_solutions(self, qid: int, limit: int, owner: Optional[str] = None,
                              fmt: str = "cbor") -> QueryPage:
        """Awaitable :meth:`next_solutions` (``fmt`` as for :meth:`aopen_query`)."""
        if qid in self._threads:
            self._fmt[qid] = _format(fmt)
            return await next_threaded(self, qid, limit, owner)
        return await self.acall(self._w_next, qid, limit, _format(fmt))

    def close_query(self, qid: int) -> None:
        """Close an open query (no-op if it is already closed)."""
        self.call(self._close, qid)

    def close_query_nowait(self, qid: int) -> None:
        """Schedule closing an open query without waiting (for callbacks)."""
        self.submit(self._close, qid)

    async def aclose_query(self, qid: int) -> None:
        """Awaitable :meth:`close_query`."""
        await self.acall(self._close, qid)

    def query(self, text: str, limit: Optional[int] = None, sandboxed: bool = False,
              owner: Optional[str] = None, qid: Optional[int] = None) -> QueryResult:
        """All solutions of a goal (at most ``limit``, default ``KB_QUERY_MAX_SOLUTIONS``), as JSON values.

        The result is a list; its ``truncated`` and ``limit`` say whether a limit cut it (more
        solutions remain, or bindings were replaced by a truncation marker), and
        :meth:`QueryResult.raise_if_truncated` turns a cut at a setting's limit into an error.
        A sandboxed goal runs in a query thread of its own (see :meth:`open_query`).
        """
        if self._threaded(sandboxed):
            return self._all_threaded(text, limit, owner, self.new_query_id() if qid is None else qid)
        return self.call(self._w_all, text, limit, sandboxed)

    def _all_threaded(self, text: str, limit: Optional[int], owner: Optional[str], qid: int) -> QueryResult:
        """:meth:`_w_all` in a query thread: its pages share one time limit."""
        cap = int(limit or self.settings.query_max_solutions)
        deadline = time.monotonic() + float(self.settings.query_time_limit)
        page = open_waiting(self, text, cap, owner, qid)
        sols: list[dict[str, Any]] = []
        cut = 0
        while True:
            sols.extend(page.solutions)
            cut += page.cut_values
            if not page.more or len(sols) >= cap:
                break
            page = next_waiting(self, qid, cap - len(sols), owner, max(deadline - time.monotonic(), 0.001))
        if page.more:
            self.close_query(qid)
        return QueryResult(sols, text, page.more, cap, bool(limit), cut)

    async def aquery(self, text: str, limit: Optional[int] = None, sandboxed: bool = False) -> QueryResult:
        """Awaitable :meth:`query`; a sandboxed goal runs in a query thread, waited for off the event loop."""
        if sandboxed:
            return await asyncio.to_thread(self._all_threaded, text, limit, None, self.new_query_id())
        return await self.acall(self._w_all, text, limit, sandboxed)

    def raw(self, goal: str, maxresult: int = -1) -> list[dict[str, Any]]:
        """Solutions of a trusted goal through pyswip directly (internal use, tests, benchmarks)."""
        return self.call(lambda: list(self._prolog.query(goal, maxresult=maxresult)))


def _thread_exists(tid: Optional[int]) -> bool:
    """True while thread ``tid`` of this process exists (its ``ended`` reply comes just before it exits)."""
    return tid is not None and os.path.exists(f"/proc/self/task/{int(tid)}")


def _check_no_nul(text: str) -> None:
    """Raise a syntax :class:`QueryError` if the goal text holds a NUL: pyswip passes the goal as a C
    string, so a NUL would end it early."""
    if "\x00" in text:
        raise QueryError(text, f"expected a goal without NUL characters, got one at offset {text.index(chr(0))}",
                         "syntax")


def _format(fmt: str) -> str:
    if fmt not in ("json", "cbor"):
        raise ValueError(f"expected a page format 'json' or 'cbor', got {fmt!r}")
    return fmt


def _text(v: Any) -> str:
    return v.decode() if isinstance(v, bytes) else str(v)


def _error(goal: str, err: dict[str, str]) -> QueryError:
    kind, msg = err.get("kind", "runtime"), err.get("message", "")
    if kind in ("time_limit", "inference_limit"):
        return QueryLimitExceeded(goal, kind, msg)
    if kind == "resource":  # the stack limit: the query was stopped, the engine goes on
        return QueryLimitExceeded(goal, "stack_limit", msg)
    if kind == "rejected":
        return QueryRejected(goal, msg, "rejected")
    return QueryError(goal, msg, {"runtime": "query_error"}.get(kind, kind))
