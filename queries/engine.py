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
import threading
import time
from typing import Any, Callable, Optional, TypeVar


from kb.errors import QueryError, QueryLimitExceeded, QueryRejected
from kb.memory import Memory
from kb.settings import Settings
from queries import _plterm as pt
from queries._prolog_thread import PROLOG_DIR, SWIPL_VERSION, _PrologThread, check_swipl, compile_qlf, qlf_is_fresh
from queries._qthreads import next_threaded, open_threaded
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
        self._lowered: dict[int, int] = {}  # query id -> OS thread id, lowered in priority (_qthreads.py)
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
        if "\x00" in text:  # pyswip passes the goal as a C string: a NUL would end it early
            raise QueryError(text, f"expected a goal without NUL characters, got one at offset {text.index(chr(0))}",
                             "syntax")
        self._refresh()
        mode = "sandboxed" if sandboxed else "trusted"
        r = self._once(f"kb_run:kb_open({pt.string(text)}, {int(self.settings.query_inference_limit)}, {mode}, Id, Json)")
        data = json.loads(_text(r["Json"]))
        if "error" in data:
            raise _error(text, data["error"])
        self._vars[data["id"]] = data["vars"]
        self._count[data["id"]] = 0
        return int(data["id"]), list(data["vars"])

    def _next(self, qid: int, n: int, goal: str = "", time_limit: Optional[float] = None) -> QueryPage:
        tl = float(self.settings.query_time_limit if time_limit is None else time_limit)
        cap = int(self.settings.query_max_answer_bytes)
        r = self._once(f"kb_run:kb_next({int(qid)}, {int(n)}, {pt.number(tl)}, {cap}, Json)")
        return self._page_of(qid, _text(r["Json"]), goal)

    def _page_of(self, qid: int, text: str, goal: str) -> QueryPage:
        """The page of query ``qid`` from its JSON; a last page or an error forgets the query."""
        data = json.loads(text)
        names = self._vars.get(qid, [])
        count = self._count.get(qid, 0)
        if "error" in data:
            self._forget(qid)
            raise _error(goal, data["error"])
        count += len(data["solutions"])
        if data["more"]:
            self._count[qid] = count
        else:
            self._forget(qid)
        return QueryPage(qid, names, data["solutions"], bool(data["more"]), count, int(data.get("cut", 0)))

    def _forget(self, qid: int) -> None:
        self._vars.pop(qid, None)
        self._count.pop(qid, None)
        self._threads.discard(qid)
        self._lowered.pop(qid, None)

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

    def _w_spawn(self, qid: int, text: str, limit: int) -> list[str]:
        """Start query ``qid``'s thread and post its first page; the variable names."""
        if "\x00" in text:
            raise QueryError(text, f"expected a goal without NUL characters, got one at offset {text.index(chr(0))}",
                             "syntax")
        self._refresh()
        s = self.settings
        r = self._once(f"kb_run:kb_spawn({int(qid)}, {pt.string(text)}, {int(s.query_inference_limit)}, "
                       f"{int(s.query_stack_limit)}, {self._page_term(limit)}, Json)")
        data = json.loads(_text(r["Json"]))
        if "error" in data:
            raise _error(text, data["error"])
        return list(data["vars"])

    def _page_term(self, limit: int) -> str:
        s = self.settings
        return f"page({int(limit)}, {pt.number(float(s.query_time_limit))}, {int(s.query_max_answer_bytes)})"

    def _w_post(self, qid: int, limit: int) -> bool:
        if qid not in self._threads:
            return False
        return bool(list(self._prolog.query(f"kb_run:kb_post({int(qid)}, {self._page_term(limit)})", maxresult=1)))

    def _w_tid(self, qid: int) -> Optional[int]:
        """The operating system's id of thread query ``qid``'s thread, or None once it has ended."""
        r = list(self._prolog.query(f"kb_run:kb_query_tid({int(qid)}, TID)", maxresult=1))
        return int(r[0]["TID"]) if r else None

    def _kill(self, qid: int) -> None:
        self._pt.replies.forget(qid)
        self._forget(qid)
        self._once(f"kb_run:kb_kill({int(qid)})")

    def kill_query_nowait(self, qid: int) -> None:
        """Stop thread query ``qid`` at once, without waiting (its thread ends at its next call port)."""
        self._pt.replies.forget(qid)
        self.submit(self._kill, qid)

    def query_threads(self) -> int:
        """How many query threads are running (or being stopped)."""
        return int(self.call(lambda: self._once("kb_run:kb_thread_count(N)")["N"]))

    def _w_open(self, text: str, limit: int, sandboxed: bool) -> QueryPage:
        qid, _ = self._open(text, sandboxed)
        return self._next(qid, limit, text)

    def _w_next(self, qid: int, limit: int) -> QueryPage:
        return self._next(qid, limit)

    def _w_all(self, text: str, limit: Optional[int], sandboxed: bool) -> QueryResult:
        """Every solution up to ``limit``: pages until the query ends or ``limit`` is reached.

        A page stops early at its byte budget (run.pl); the next page goes on from there.
        All pages share one time limit.
        """
        cap = int(limit or self.settings.query_max_solutions)
        deadline = time.monotonic() + float(self.settings.query_time_limit)
        qid, _ = self._open(text, sandboxed)
        sols: list[dict[str, Any]] = []
        cut = 0
        try:
            page = self._next(qid, cap, text)
            while True:
                sols.extend(page.solutions)
                cut += page.cut_values
                if not page.more or len(sols) >= cap:
                    break
                page = self._next(qid, cap - len(sols), text, max(deadline - time.monotonic(), 0.0))
        finally:
            self._close(qid)
        return QueryResult(sols, text, page.more, cap, bool(limit), cut)

    def open_query(self, text: str, limit: int, sandboxed: bool = False) -> QueryPage:
        """Open a query and fetch its first ``limit`` solutions.

        With ``sandboxed`` the goal must pass the sandbox (``kb_safe_goal/1``) or
        :class:`QueryRejected` is raised. A page with ``more=False`` has closed the query.
        """
        return self.call(self._w_open, text, limit, sandboxed)

    async def aopen_query(self, text: str, limit: int, sandboxed: bool = False) -> QueryPage:
        """Awaitable :meth:`open_query`; a sandboxed query runs in a Prolog thread of its own.

        Its pages are awaited, not waited for on the Prolog thread; one that runs past
        1.1 × ``KB_QUERY_TIME_LIMIT`` (inside a builtin the alarm cannot interrupt) is stopped.
        Cancelling the await stops the query.
        """
        if sandboxed:
            return await open_threaded(self, text, limit)
        return await self.acall(self._w_open, text, limit, sandboxed)

    def next_solutions(self, qid: int, limit: int) -> QueryPage:
        """Fetch the next ``limit`` solutions of an open query."""
        return self.call(self._w_next, qid, limit)

    async def anext_solutions(self, qid: int, limit: int) -> QueryPage:
        """Awaitable :meth:`next_solutions`."""
        if qid in self._threads:
            return await next_threaded(self, qid, limit)
        return await self.acall(self._w_next, qid, limit)

    def close_query(self, qid: int) -> None:
        """Close an open query (no-op if it is already closed)."""
        self.call(self._close, qid)

    def close_query_nowait(self, qid: int) -> None:
        """Schedule closing an open query without waiting (for callbacks)."""
        self.submit(self._close, qid)

    async def aclose_query(self, qid: int) -> None:
        """Awaitable :meth:`close_query`."""
        await self.acall(self._close, qid)

    def query(self, text: str, limit: Optional[int] = None, sandboxed: bool = False) -> QueryResult:
        """All solutions of a goal (at most ``limit``, default ``KB_QUERY_MAX_SOLUTIONS``), as JSON values.

        The result is a list; its ``truncated`` and ``limit`` say whether a limit cut it (more
        solutions remain, or bindings were replaced by a truncation marker), and
        :meth:`QueryResult.raise_if_truncated` turns a cut at a setting's limit into an error.
        """
        return self.call(self._w_all, text, limit, sandboxed)

    async def aquery(self, text: str, limit: Optional[int] = None, sandboxed: bool = False) -> QueryResult:
        """Awaitable :meth:`query`."""
        return await self.acall(self._w_all, text, limit, sandboxed)

    def raw(self, goal: str, maxresult: int = -1) -> list[dict[str, Any]]:
        """Solutions of a trusted goal through pyswip directly (internal use, tests, benchmarks)."""
        return self.call(lambda: list(self._prolog.query(goal, maxresult=maxresult)))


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
