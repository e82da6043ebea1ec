"""What the routers share: the service's handles, the caller's identity and access checks, open queries.

:func:`start_service` builds the handles once at start-up (the memory, the engine with its
one Prolog thread, the token guard, the registry of open queries, the SPARQL workers) and the application keeps
them in ``app.state.kb``; a route takes the ``Request`` and asks :func:`service_of` for the
:class:`Service` as that request sees it (the handles, the client, the token checks).

Why not ``Depends``: a route checks access in its body (``service.check_read()``), after
FastAPI has validated the request, so a malformed request gets its 422 before a missing
token gets its 401, as it always has; and each dependency FastAPI solves costs about 20 µs a
request (FastAPI 0.168, measured in-process), on a service whose simple queries take ~450 µs.
"""
from __future__ import annotations

import asyncio
import hashlib
import ipaddress
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional, TypedDict

from fastapi import Request

from kb.memory import Memory
from kb.settings import Settings
from kb.sparql import SparqlWorkers
from server.auth import TokenGuard, load_or_create_token
from server.shared import SharedTable, SharedUse, key_of, shared_table

__all__ = ["OpenQuery", "QueryRegistry", "ServiceState", "Service", "service_of", "start_service", "stop_service",
           "close_idle", "client_key", "negotiate", "SPARQL_MEDIA_TYPES"]

#: Media types of the SPARQL endpoint's answers -> format names (of :mod:`kb.sparql`).
SPARQL_MEDIA_TYPES = {"application/json": "json", "application/sparql-results+json": "json", "text/csv": "csv",
                      "text/tab-separated-values": "tsv", "text/turtle": "turtle", "application/x-turtle": "turtle",
                      "application/n-triples": "ntriples", "text/plain": "ntriples"}


@dataclass
class OpenQuery:
    """An open query's owner (the client), when it was last used (monotonic seconds), its ticket if it has one,
    and its text (for its pages' cursors)."""

    client: str
    last_used: float
    ticket: Optional[str] = None
    query: str = ""


class _OpenQueries(dict[int, OpenQuery]):
    """This process's open queries; each change is written to the shared table (server/shared.py)."""

    def __init__(self, table: Optional[SharedTable]) -> None:
        super().__init__()
        self.table = table

    def _publish(self, q: OpenQuery, qid: int, added: bool) -> None:
        if self.table is None:
            return
        self.table.set(key_of("open", q.client), float(sum(1 for o in self.values() if o.client == q.client)))
        if q.ticket is not None:
            self.table.set(key_of("ticket", q.client, q.ticket), float(qid) if added else 0.0)

    def __setitem__(self, qid: int, q: OpenQuery) -> None:
        super().__setitem__(qid, q)
        self._publish(q, qid, True)

    def pop(self, qid: int, default: Any = None) -> Any:
        q = super().pop(qid, default)
        if isinstance(q, OpenQuery):
            self._publish(q, qid, False)
        return q


class _Turn:
    """One of ``client``'s turns: the process's FIFO semaphore, then a place below the cap over every process."""

    def __init__(self, sem: asyncio.Semaphore, table: Optional[SharedTable], key: int, cap: int) -> None:
        self.sem, self.table, self.key, self.cap = sem, table, key, cap

    async def __aenter__(self) -> None:
        await self.sem.acquire()
        try:
            delay = 0.001
            while self.table is not None and not self.table.take(self.key, self.cap):
                await asyncio.sleep(delay)  # another process computes the client's pages: wait for one to end
                delay = min(delay * 2, 0.02)
        except BaseException:
            self.sem.release()
            raise

    async def __aexit__(self, *exc: Any) -> None:
        if self.table is not None:
            self.table.give(self.key)
        self.sem.release()

    def locked(self) -> bool:
        return self.sem.locked()


class QueryRegistry:
    """Open queries by id, with their client and last use (for the per-client cap and idle closing).

    With a shared ``table`` (server/shared.py) the caps count the client's queries and pages in
    every process of the service, and tickets are found whichever process holds their query.
    """

    def __init__(self, cap: int, idle: float, running: int = 2, table: Optional[SharedTable] = None) -> None:
        self.cap, self.idle, self.running, self.table = cap, idle, running, table
        self.open: dict[int, OpenQuery] = _OpenQueries(table)
        self._turns: dict[str, asyncio.Semaphore] = {}

    def turn(self, client: str) -> _Turn:
        """A turn of ``client``: at most ``running`` of its pages are computed at once (FIFO in a process)."""
        sem = self._turns.get(client)
        if sem is None:
            if len(self._turns) > 10_000:  # forget clients that hold no turn
                self._turns = {c: t for c, t in self._turns.items() if t.locked()}
            sem = self._turns[client] = asyncio.Semaphore(self.running)
        return _Turn(sem, self.table, key_of("run", client), self.running)

    def count(self, client: str) -> int:
        """How many queries ``client`` holds open (in every process of the service)."""
        if self.table is not None:
            return int(self.table.total(key_of("open", client)))
        return sum(1 for q in self.open.values() if q.client == client)

    def by_ticket(self, client: str, ticket: str) -> Optional[int]:
        """The id of ``client``'s open (or opening) query with ``ticket``, None if there is none.

        The query may be held by another process of the service (its id says which).
        """
        local = next((qid for qid, q in self.open.items() if q.client == client and q.ticket == ticket), None)
        if local is not None or self.table is None:
            return local
        rows = self.table.entries(key_of("ticket", client, ticket))
        return int(rows[0][1]) if rows else None

    def expired(self, now: float) -> list[int]:
        """Ids of the queries unused for longer than ``idle`` seconds at monotonic time ``now``."""
        return [qid for qid, q in self.open.items() if now - q.last_used > self.idle]


class ServiceState(TypedDict):
    """The handles the routes share, kept in ``app.state.kb`` while the application runs."""

    settings: Settings
    memory: Memory
    engine: Any  # queries.engine.Engine: every Prolog call goes through its one thread
    guard: TokenGuard
    queries: QueryRegistry
    sparql: SparqlWorkers  # the SPARQL store's worker processes, started on first use
    secret: str  # signs the cursors of paged queries (the API token: every process of the service reads it)


def _is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def start_service(settings: Settings, engine: Any, announce: Callable[[str], Any]) -> ServiceState:
    """The handles over the memory in ``settings.data_dir``, with ``engine`` if given, else a new one.

    ``announce`` receives the one-time message with a newly generated API token.
    """
    from queries.engine import Engine

    memory = engine.memory if engine is not None else Memory(settings)
    eng = engine if engine is not None else Engine(memory, settings)
    if eng.learned is None:  # the learned and auto sources answer from `kb learn`'s models
        from learners.answer import LearnedAnswers

        eng.learned = LearnedAnswers(settings.models_path)
    if getattr(eng, "shape_grasp", None) is None:  # shape_grasp_plan/3 and POST /api/grasps/plan
        from learners.shape_grasp.service import ShapeGraspAnswers

        eng.shape_grasp = ShapeGraspAnswers(memory, settings.models_path)
        eng.shape_grasp.warm_up()
    token, created = load_or_create_token(Path(settings.data_dir), settings.api_token)
    if created:
        announce(f"Generated API token (stored in {Path(settings.data_dir) / 'api_token'}): {token}")
    table = shared_table(Path(settings.data_dir))  # the limits every process of the service shares
    eng.fair.store = SharedUse(table)
    return ServiceState(settings=settings, memory=memory, engine=eng,
                        guard=TokenGuard(token, not _is_loopback(settings.host)),
                        queries=QueryRegistry(settings.max_open_queries_per_client, settings.query_idle_timeout,
                                              settings.max_running_queries_per_client, table),
                        sparql=SparqlWorkers(settings.sparql_workers), secret=token)


async def close_idle(state: ServiceState) -> None:
    """Close every open query unused for longer than the idle timeout."""
    reg = state["queries"]
    for qid in reg.expired(time.monotonic()):
        reg.open.pop(qid, None)
        await state["engine"].aclose_query(qid)


async def stop_service(state: ServiceState, *, close_engine: bool) -> None:
    """Close the open queries, and the engine too when the service created it."""
    eng = state["engine"]
    state["sparql"].close()
    for qid in list(state["queries"].open):
        await eng.aclose_query(qid)
    if close_engine:
        eng.close()


def _accepted(accept: str) -> list[tuple[str, float]]:
    out = []
    for part in accept.split(","):
        fields = [f.strip() for f in part.split(";")]
        q = 1.0
        for f in fields[1:]:
            if f.startswith("q="):
                try:
                    q = float(f[2:])
                except ValueError:
                    q = 0.0
        if fields[0]:
            out.append((fields[0].lower(), q))
    return out


def negotiate(accept: Optional[str], offered: dict[str, str],
              aliases: Optional[dict[str, str]] = None) -> Optional[str]:
    """The format (a key of ``offered``: name -> media type) that ``accept`` prefers, None if none.

    ``aliases`` maps media types to format names (default: the SPARQL endpoint's). No header,
    or one that allows everything, gives the first offered format.
    """
    aliases = SPARQL_MEDIA_TYPES if aliases is None else aliases
    if not accept:
        return next(iter(offered))
    best, best_q = None, 0.0
    for media, q in _accepted(accept):
        if media in ("*/*", "application/*", "text/*"):
            major = media.split("/")[0]
            name = next((n for n, m in offered.items() if major == "*" or m.startswith(major + "/")), None)
        else:
            name = aliases.get(media)
            name = name if name in offered else None
        if name is not None and q > best_q:
            best, best_q = name, q
    return best


class Service:
    """The service as one request sees it: the shared handles, the client and its access checks.

    ``client`` is who the caller is (:func:`client_key`); the caps of open and running queries are per client.
    """

    __slots__ = ("request", "guard", "settings", "memory", "engine", "queries", "sparql", "client", "secret")

    def __init__(self, request: Request, state: ServiceState) -> None:
        self.request, self.guard = request, state["guard"]
        self.settings, self.memory, self.engine = state["settings"], state["memory"], state["engine"]
        self.queries, self.sparql, self.secret = state["queries"], state["sparql"], state["secret"]
        self.client = client_key(request)

    def check_read(self) -> None:
        """Raise a 401 :class:`~server.errors.ApiError` unless reads are open or the request carries the token."""
        if self.guard.reads_need_token:
            self.guard.check(self.request)

    def check_write(self) -> None:
        """Raise a 401 :class:`~server.errors.ApiError` unless the request carries the token."""
        self.guard.check(self.request)


def client_key(request: Request) -> str:
    """Who the caller is, for the per-client caps: its bearer token (hashed) if it sends one, else its
    ``X-KB-Client`` header, else its ``kb_client`` cookie, else its address.

    Clients behind one proxy (or all on loopback) are told apart by token or client id.
    """
    auth = request.headers.get("authorization", "")
    if auth[:7].lower() == "bearer " and auth[7:].strip():
        return "token:" + hashlib.sha256(auth[7:].strip().encode()).hexdigest()[:16]
    cid = request.headers.get("x-kb-client") or request.cookies.get("kb_client")
    if cid:
        return "client:" + cid[:200]
    return "host:" + (request.client.host if request.client else "unknown")


def service_of(request: Request) -> Service:
    """The service as ``request`` sees it (the application must have started)."""
    return Service(request, request.app.state.kb)

