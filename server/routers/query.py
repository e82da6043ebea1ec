"""The query protocol: open a Prolog query, page through its solutions, finish it."""
from __future__ import annotations

import asyncio
import json
import time
from typing import Any, Optional

from fastapi import APIRouter, Query, Request
from fastapi.responses import Response
from pydantic import BaseModel, Field

from kb.errors import KBError
from ontology import short_name
from server.control import ask_holder
from server.dependencies import OpenQuery, QueryRegistry, Service, negotiate, service_of
from server.errors import ApiError
from server.shared import make_cursor, owner_pid, read_cursor

__all__ = ["router", "QueryBody", "NextBody"]

router = APIRouter(prefix="/api/query", tags=["query"])


class QueryBody(BaseModel):
    """A query to open."""

    query: str = Field(..., min_length=1, max_length=20_000, description="A Prolog goal, e.g. `episode(E)`.")
    limit: int = Field(default=10, ge=1, le=1000, description="Solutions in the first page.")
    ticket: Optional[str] = Field(default=None, pattern=r"^[A-Za-z0-9_.:-]{1,64}$",
                                  description="A name of the client's choosing, so that `DELETE /api/query?ticket=…` "
                                              "can stop the query before its first page (and its id) came back.")


class NextBody(BaseModel):
    """A request for the next page of an open query."""

    limit: int = Field(default=10, ge=1, le=1000, description="Solutions in this page.")
    cursor: Optional[str] = Field(default=None, max_length=40_000,
                                  description="The `cursor` of the last page: lets any process of the service "
                                              "(`kb serve --workers N`) go on with the query.")


def _iris(values: Any, out: dict[str, None]) -> None:
    """The IRIs in ``values`` (decoded rows) added to ``out``, in the order they first come."""
    if isinstance(values, str):
        if values.startswith(("http://", "https://")):
            out[values] = None
    elif isinstance(values, list):
        for v in values:
            _iris(v, out)
    elif isinstance(values, dict):
        for v in values.values():
            _iris(v, out)


#: The media types of a page, by the format name the engine writes its rows in.
PAGE_MEDIA_TYPES = {"json": "application/json", "cbor": "application/cbor"}
_PAGE_ALIASES = {m: f for f, m in PAGE_MEDIA_TYPES.items()}


def page_format(request: Request) -> str:
    """The page format the request's ``Accept`` asks for: ``json`` (default) or ``cbor``; 406 for neither."""
    fmt = negotiate(request.headers.get("accept"), PAGE_MEDIA_TYPES, _PAGE_ALIASES)
    if fmt is None:
        raise ApiError(406, "not_acceptable", f"expected an Accept of {' or '.join(PAGE_MEDIA_TYPES.values())}, "
                                              f"got {request.headers.get('accept')!r}")
    return fmt


#: Each IRI's member of a page's ``labels`` as the page writes it: its JSON text (``"iri":"label"``) and
#: its CBOR pair's bytes, remembered (the namespaces are fixed; cleared once ``_MEMBERS_MAX`` are held):
#: a page of the verbatim join lists ~1,200 IRIs, whose labels then cost a lookup each, not an encoding.
_JSON_MEMBERS: dict[str, str] = {}
_CBOR_MEMBERS: dict[str, bytes] = {}
_MEMBERS_MAX = 1 << 16
_dumps = json.JSONEncoder(separators=(",", ":"), ensure_ascii=False).encode


def _members(iris: list[str], fmt: str) -> list[Any]:
    """Each IRI's ``labels`` member in ``fmt`` (JSON text or CBOR bytes), in the order of ``iris``."""
    cache: dict[str, Any] = _CBOR_MEMBERS if fmt == "cbor" else _JSON_MEMBERS
    missing = [iri for iri in iris if iri not in cache]
    if missing:
        if len(cache) + len(missing) > _MEMBERS_MAX:
            cache.clear()
            missing = list(iris)
        if fmt == "cbor":
            import cbor2

            cache.update((iri, cbor2.dumps(iri) + cbor2.dumps(short_name(iri))) for iri in missing)
        else:
            cache.update((iri, f"{_dumps(iri)}:{_dumps(short_name(iri))}") for iri in missing)
    return list(map(cache.__getitem__, iris))


def _cbor_map_head(n: int) -> bytes:
    """The head of a CBOR map of ``n`` pairs, as cbor2 writes it."""
    if n < 24:
        return bytes([0xA0 + n])
    for code, size in ((0xB8, 1), (0xB9, 2), (0xBA, 4)):
        if n < 1 << (8 * size):
            return bytes([code]) + n.to_bytes(size, "big")
    return b"\xbb" + n.to_bytes(8, "big")


def _page_iris(page: Any) -> list[str]:
    """The distinct IRIs of the page's rows, in the order they first come."""
    if page.iris is not None:  # the writer listed them: no need to decode the rows
        return list(dict.fromkeys(page.iris))
    found: dict[str, None] = {}
    _iris(page.solutions, found)
    return list(found)


def _labels_json(page: Any) -> str:
    """The page's ``labels`` (each IRI of its rows and its short name) as JSON text."""
    return "{" + ",".join(_members(_page_iris(page), "json")) + "}"


def _labels_cbor(page: Any) -> bytes:
    """The page's ``labels`` as CBOR."""
    members = _members(_page_iris(page), "cbor")
    return _cbor_map_head(len(members)) + b"".join(members)


def _truncated(page: Any) -> Optional[dict[str, Any]]:
    """The page's ``truncated``: null, or the limit that cut bindings."""
    return ({"limit": "max_answer_bytes", "solutions": page.count, "values": page.cut_values}
            if page.cut_values else None)


def page_response(page: Any, fmt: str, extra: Optional[dict[str, Any]] = None) -> Response:
    """The page as ``fmt`` with the rows passed on as Prolog wrote them (no decoding, no re-encoding).

    The fields, in this order: ``id``, ``vars``, ``solutions``, ``more``, ``count`` (solutions delivered
    so far), ``truncated`` (null or the limit that cut bindings), ``labels``, then ``extra`` (the cursor).
    """
    head = {"more": page.more, "count": page.count, "truncated": _truncated(page)}
    rest = extra or {}
    if fmt == "cbor":
        import cbor2

        parts = [bytes([0xA0 + 3 + len(head) + 1 + len(rest)]),  # a map of fewer than 24 fields
                 cbor2.dumps("id"), cbor2.dumps(page.id), cbor2.dumps("vars"), cbor2.dumps(page.vars),
                 cbor2.dumps("solutions"), page.rows_cbor]
        for k, v in head.items():
            parts += [cbor2.dumps(k), cbor2.dumps(v)]
        parts += [cbor2.dumps("labels"), _labels_cbor(page)]
        for k, v in rest.items():
            parts += [cbor2.dumps(k), cbor2.dumps(v)]
        return Response(b"".join(parts), media_type=PAGE_MEDIA_TYPES["cbor"])
    body = (f'{{"id":{int(page.id)},"vars":{_dumps(page.vars)},"solutions":{page.rows_json},'
            f'{_dumps(head)[1:-1]},"labels":{_labels_json(page)}' + (f",{_dumps(rest)[1:]}" if rest else "}"))
    return Response(body.encode("utf-8"), media_type=PAGE_MEDIA_TYPES["json"])


def _reply(service: Service, page: Any, fmt: str, text: str) -> Response:
    """The page with its ``cursor`` (null on the last page)."""
    cursor = make_cursor(service.secret, page.id, text, service.client, page.count) if page.more else None
    return page_response(page, fmt, {"cursor": cursor})


def _owned(queries: QueryRegistry, qid: int, client: str) -> OpenQuery:
    """The open query ``qid`` of ``client``; a 404 for any other id (closed, unknown or another client's)."""
    entry = queries.open.get(qid)
    if entry is None or entry.client != client:
        raise ApiError(404, "unknown_query", f"expected an open query id, got {qid!r}")
    return entry


async def _disconnected(request: Request) -> None:
    """Return when the client of ``request`` has disconnected (its body has been read already)."""
    while (await request.receive())["type"] != "http.disconnect":
        pass


async def _unless_gone(request: Request, queries: QueryRegistry, client: str, work: Any) -> Any:
    """Await ``work`` (a page) in the client's turn; cancel it the moment the client disconnects.

    The server reports a closed connection as the request's ``http.disconnect`` message,
    awaited beside the page; cancelling the engine's await stops the query's thread
    (queries/_qthreads.py), so an abandoned request costs nothing once the connection is gone.
    """
    async with queries.turn(client):
        task = asyncio.ensure_future(work)
        gone = asyncio.ensure_future(_disconnected(request))
        try:
            await asyncio.wait({task, gone}, return_when=asyncio.FIRST_COMPLETED)
        finally:
            gone.cancel()
        if task.done():
            return task.result()
        task.cancel()
        raise ApiError(499, "client_closed", "expected the client to wait for its page, it disconnected")


@router.post("")
async def open_query(body: QueryBody, request: Request) -> Response:
    """Open a query: returns its id, the first `limit` solutions and whether more remain.

    Goals are checked by the sandbox first (403 when rejected) and run under the
    time and inference limits (408 when exceeded). A query without more solutions
    is closed at once. The text is one goal (400 ``syntax`` for a second clause or
    a NUL character). A page stops early at its byte budget (``more`` stays true);
    ``count`` is the number of solutions delivered so far and ``truncated`` is
    ``{"limit": "max_answer_bytes", "solutions", "values"}`` when bindings of the
    page were cut to a marker (``KB_QUERY_MAX_ANSWER_BYTES``), else null.
    """
    service = service_of(request)
    service.check_read()
    fmt = page_format(request)
    engine, queries, client = service.engine, service.queries, service.client
    if queries.count(client) >= queries.cap:
        raise ApiError(429, "too_many_queries",
                       f"expected at most {queries.cap} open queries per client, got {queries.count(client) + 1}; "
                       "close one with DELETE /api/query/{id}")
    if body.ticket is not None and queries.by_ticket(client, body.ticket) is not None:
        raise ApiError(409, "ticket_in_use", f"expected a ticket no open query of this client has, got {body.ticket!r}")
    qid = engine.new_query_id()
    queries.open[qid] = OpenQuery(client, time.monotonic(), body.ticket, body.query)  # its place while Prolog works
    try:
        page = await _unless_gone(request, queries, client,
                                  engine.aopen_query(body.query, body.limit, sandboxed=True, owner=client, qid=qid,
                                                     fmt=fmt))
    except BaseException:
        queries.open.pop(qid, None)
        raise
    if not page.more:
        queries.open.pop(qid, None)
    return _reply(service, page, fmt, body.query)


@router.post("/{qid}/next")
async def next_solutions(qid: int, request: Request, body: Optional[NextBody] = None) -> Response:
    """The next page of solutions of an open query.

    With the last page's ``cursor`` any process of the service answers it: one that does not
    hold the query reruns it, leaving out the solutions delivered so far, under a new ``id``.
    """
    service = service_of(request)
    service.check_read()
    fmt = page_format(request)
    engine, queries = service.engine, service.queries
    body = body or NextBody()
    if qid not in queries.open and body.cursor is not None:
        return await _resume(service, request, qid, body, fmt)
    entry = _owned(queries, qid, service.client)
    entry.last_used = time.monotonic()
    try:
        page = await _unless_gone(request, queries, service.client,
                                  engine.anext_solutions(qid, body.limit, owner=service.client, fmt=fmt))
    except KBError:
        queries.open.pop(qid, None)
        raise
    if not page.more:
        queries.open.pop(qid, None)
    return _reply(service, page, fmt, entry.query)


async def _resume(service: Service, request: Request, qid: int, body: NextBody, fmt: str) -> Response:
    """The next page of a query another process holds, from its cursor (see :func:`next_solutions`)."""
    engine, queries, client = service.engine, service.queries, service.client
    data = read_cursor(service.secret, body.cursor or "")
    if data is None or data["id"] != qid or data["c"] != client:
        raise ApiError(404, "unknown_query", f"expected an open query id and its page's cursor, got {qid!r} and a "
                                             "cursor this service did not give for it")
    if queries.count(client) >= queries.cap:
        raise ApiError(429, "too_many_queries",
                       f"expected at most {queries.cap} open queries per client, got {queries.count(client) + 1}; "
                       "close one with DELETE /api/query/{id}")
    new = engine.new_query_id()
    queries.open[new] = OpenQuery(client, time.monotonic(), None, data["q"])
    try:
        page = await _unless_gone(request, queries, client,
                                  engine.aopen_query(data["q"], body.limit, sandboxed=True, owner=client, qid=new,
                                                     fmt=fmt, skip=data["n"]))
    except BaseException:
        queries.open.pop(new, None)
        raise
    if not page.more:
        queries.open.pop(new, None)
    # the process that held it closes it (it would idle until KB_QUERY_IDLE_TIMEOUT otherwise)
    asyncio.ensure_future(ask_holder(service.settings.data_dir, owner_pid(qid), "close", qid, client))
    return _reply(service, page, fmt, data["q"])


async def _stop(request: Request, qid: int) -> Response:
    service = service_of(request)
    if qid not in service.queries.open:  # another process of the service holds it
        if await ask_holder(service.settings.data_dir, owner_pid(qid), "cancel", qid, service.client):
            return Response(status_code=204)
        raise ApiError(404, "unknown_query", f"expected an open query id, got {qid!r}")
    service.queries.open.pop(qid, None)
    await service.engine.acancel(qid)
    return Response(status_code=204)


@router.delete("/{qid}", status_code=204)
async def finish_query(qid: int, request: Request) -> Response:
    """Stop a query: close it between pages, or interrupt the page it is computing.

    Returns 204 once the query's Prolog thread has ended (it stops at its next call port,
    within milliseconds; at most 1 s is waited). A request still waiting for that page is
    answered 409 ``cancelled``. 404 for an id that is not one of this client's open queries.
    """
    service = service_of(request)
    service.check_read()
    if qid in service.queries.open:
        _owned(service.queries, qid, service.client)
    return await _stop(request, qid)


@router.delete("", status_code=204)
async def cancel_by_ticket(request: Request, ticket: str = Query(..., pattern=r"^[A-Za-z0-9_.:-]{1,64}$")) -> Response:
    """Stop the query this client opened with ``ticket`` (as `DELETE /api/query/{id}`), also before its first page."""
    service = service_of(request)
    service.check_read()
    qid = service.queries.by_ticket(service.client, ticket)
    if qid is None:
        raise ApiError(404, "unknown_query", f"expected the ticket of an open query, got {ticket!r}")
    return await _stop(request, qid)
