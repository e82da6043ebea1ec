"""One request of the verbatim query through each of the two HTTP clients the benchmarks time.

httpx is the client the load's Python threads use; the standard library's ``http.client`` does
less work of its own a request, so the difference between the two is the client's share.
"""
from __future__ import annotations

import http.client
import json
import time

import httpx

__all__ = ["one_query", "one_query_stdlib"]


def one_query(c: httpx.Client, text: str, limit: int, cbor: bool = False) -> tuple[bool, float, int, float | None]:
    """POST the query (and DELETE it if it stays open): ok, query seconds, solutions, close seconds."""
    t0 = time.perf_counter()
    r = c.post("/api/query", json={"query": text, "limit": limit},
               headers={"Accept": "application/cbor"} if cbor else None)
    dt = time.perf_counter() - t0
    if r.status_code != 200:
        return False, dt, 0, None
    if cbor:
        import cbor2

        body = cbor2.loads(r.content)
    else:
        body = r.json()
    close = None
    if body["more"]:
        t1 = time.perf_counter()
        ok = c.delete(f"/api/query/{body['id']}").status_code == 204
        close = time.perf_counter() - t1
        if not ok:
            return False, dt, len(body["solutions"]), close
    return True, dt, len(body["solutions"]), close


def one_query_stdlib(conn: http.client.HTTPConnection, text: str, limit: int, cbor: bool = False) -> tuple[bool, float, int]:
    """As :func:`one_query` with the standard library's client (no per-request work of its own beyond
    reading the answer): ok, query seconds, solutions."""
    body = json.dumps({"query": text, "limit": limit})
    headers = {"Content-Type": "application/json", **({"Accept": "application/cbor"} if cbor else {})}
    t0 = time.perf_counter()
    conn.request("POST", "/api/query", body, headers)
    r = conn.getresponse()
    data = r.read()
    dt = time.perf_counter() - t0
    if r.status != 200:
        return False, dt, 0
    if cbor:
        import cbor2

        page = cbor2.loads(data)
    else:
        page = json.loads(data)
    if page["more"]:
        conn.request("DELETE", f"/api/query/{page['id']}")
        r = conn.getresponse()
        r.read()
        if r.status != 204:
            return False, dt, len(page["solutions"])
    return True, dt, len(page["solutions"])
