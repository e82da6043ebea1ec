"""SPARQL 1.1 Protocol: read-only queries over the episodes' named graphs and the TBox."""
from __future__ import annotations

import asyncio
from typing import Optional

from fastapi import APIRouter, Request
from fastapi.responses import Response

from kb.errors import QueryError, StoreError
from kb.sparql import GRAPH_FORMATS, RESULT_FORMATS, SparqlOptions, snapshot
from server.dependencies import SPARQL_MEDIA_TYPES, negotiate, service_of
from server.errors import ApiError

__all__ = ["router"]

router = APIRouter(prefix="/api/sparql", tags=["sparql"])

_FORMAT_PARAM = {**{k: k for k in (*RESULT_FORMATS, *GRAPH_FORMATS)}, "nt": "ntriples", "ttl": "turtle"}


async def _query_text(request: Request) -> tuple[str, dict[str, list[str]]]:
    """The query and the protocol's parameters, from the URL, a form or a direct POST body."""
    params: dict[str, list[str]] = {}
    for k, v in request.query_params.multi_items():
        params.setdefault(k, []).append(v)
    if request.method == "POST":
        ctype = request.headers.get("content-type", "").split(";")[0].strip().lower()
        if ctype == "application/x-www-form-urlencoded":
            form = await request.form()
            for name, value in form.multi_items():
                params.setdefault(name, []).append(str(value))
        elif ctype == "application/sparql-query":
            params["query"] = [(await request.body()).decode("utf-8", errors="replace")]
        elif ctype == "application/sparql-update" or "update" in params:
            pass
        else:
            raise ApiError(415, "unsupported_media_type", "expected a body of type application/x-www-form-urlencoded "
                                                          f"or application/sparql-query, got {ctype or 'none'!r}")
    if "update" in params or request.headers.get("content-type", "").startswith("application/sparql-update"):
        raise ApiError(400, "update_refused", "expected a read-only query, got a SPARQL update")
    queries = params.get("query", [])
    if len(queries) != 1 or not queries[0].strip():
        raise ApiError(400, "validation", f"expected exactly one non-empty query parameter, got {len(queries)}")
    return queries[0], params


def _options(request: Request, params: dict[str, list[str]], max_solutions: int, max_bytes: int) -> SparqlOptions:
    fmt = params.get("format", [None])[0]
    if fmt is not None:
        name = _FORMAT_PARAM.get(fmt.lower()) or SPARQL_MEDIA_TYPES.get(fmt.lower())
        if name is None:
            raise ApiError(406, "not_acceptable", f"expected a format among {sorted(_FORMAT_PARAM)!r}, got {fmt!r}")
        results, graph = (name, None) if name in RESULT_FORMATS else (None, name)
    else:
        accept = request.headers.get("accept")
        results, graph = negotiate(accept, RESULT_FORMATS), negotiate(accept, GRAPH_FORMATS)
        if results is None and graph is None:
            raise ApiError(406, "not_acceptable", f"expected an Accept header among "
                                                  f"{sorted({*RESULT_FORMATS.values(), *GRAPH_FORMATS.values()})!r}, "
                                                  f"got {accept!r}")
    return SparqlOptions(result_format=results, graph_format=graph, max_solutions=max_solutions, max_bytes=max_bytes,
                         default_graphs=tuple(params.get("default-graph-uri", [])),
                         named_graphs=tuple(params.get("named-graph-uri", [])))


@router.get("")
async def sparql_get(request: Request) -> Response:
    """Run a read-only SPARQL 1.1 query given as the `query` URL parameter (see the POST form)."""
    return await _sparql(request)


@router.post("")
async def sparql_post(request: Request) -> Response:
    """Run a read-only SPARQL 1.1 query (the SPARQL 1.1 Protocol).

    Each episode is the named graph `urn:episodic-kb:episode:<id>`; the default graph is the
    TBox. The `query` comes as a URL parameter, form-encoded, or as an
    `application/sparql-query` body. SELECT and ASK answer as SPARQL JSON, CSV or TSV,
    CONSTRUCT and DESCRIBE as Turtle or N-Triples, chosen by `Accept` or `format`. Updates
    and syntax errors are 400, an unacceptable format 406, an overrun of the time limit 408.
    """
    return await _sparql(request)


async def _sparql(request: Request) -> Response:
    service = service_of(request)
    text, params = await _query_text(request)
    service.check_read()
    settings = service.settings
    opts = _options(request, params, settings.query_max_solutions, settings.query_max_answer_bytes)
    snap = await asyncio.to_thread(snapshot, service.memory)
    try:
        answer = await asyncio.to_thread(service.sparql.answer, snap, text, opts, settings.query_time_limit)
    except StoreError as e:
        raise ApiError(503, "store_unavailable", str(e)) from None
    except QueryError as e:
        if e.kind == "not_acceptable":
            raise ApiError(406, e.kind, e.detail) from None
        raise
    headers = {"Vary": "Accept", "KB-Solutions": str(answer.count)}
    if answer.truncated:
        headers["KB-Truncated"] = answer.truncated
    charset = "" if answer.media_type.endswith("json") else "; charset=utf-8"
    return Response(answer.body, media_type=answer.media_type + charset, headers=headers)
