"""Helpers of the hostile-query tests: one POST through the service, the checks that it was stopped and
that the service still answers, and the fingerprint of what an attack on the memory would change."""
from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from fastapi.testclient import TestClient

LIMIT_STATUS = (408,)


def post(client: TestClient, query: str, limit: int = 10) -> tuple[int, dict[str, Any], float]:
    t0 = time.monotonic()
    r = client.post("/api/query", json={"query": query, "limit": limit})
    dt = time.monotonic() - t0
    try:
        body = r.json()
    except ValueError:
        body = {"raw": r.text[:500]}
    if r.status_code == 200 and body.get("more"):
        client.delete(f"/api/query/{body['id']}")
    return r.status_code, body, dt


def assert_stopped(status: int, body: dict[str, Any]) -> None:
    """408 for the time, inference or stack limit (older engines: 400 for an exhausted stack)."""
    if status == 400:
        assert body["error"]["kind"] == "query_error" and "Stack limit" in body["error"]["message"], body
    else:
        assert status in LIMIT_STATUS, (status, body)
        assert body["error"]["kind"] in ("time_limit", "inference_limit", "stack_limit"), body


def assert_usable(client: TestClient) -> None:
    r = client.post("/api/query", json={"query": "X = 1"})
    assert r.status_code == 200 and r.json()["solutions"] == [{"X": 1}]


def _count(client: TestClient, goal: str) -> int:
    r = client.post("/api/query", json={"query": f"aggregate_all(count, {goal}, N)"})
    assert r.status_code == 200, r.text
    return r.json()["solutions"][0]["N"]


def fingerprint(client: TestClient, engine: Any, data_dir: Path) -> dict[str, Any]:
    """What a successful attack on the memory would change."""
    files = sorted((str(p.relative_to(data_dir)), p.stat().st_size)
                   for p in data_dir.rglob("*") if p.is_file() and p.suffix != ".qlf")
    return {
        "occurs": _count(client, "occurs(_,_,_,_)"),
        "property": _count(client, "property(_,_,_)"),
        "type": _count(client, "type(_,_)"),
        "episodes": sorted((e["id"], e["events"], e["triples"]) for e in client.get("/api/episodes").json()),
        "catalog": (data_dir / "catalog.json").read_bytes(),
        "files": files,
        "kb_facts_event": engine.raw("aggregate_all(count, kb_facts:event(_,_,_,_), N)")[0]["N"],
        "open_queries": engine.raw("kb_run:kb_open_count(N)")[0]["N"],
        "user_foo": engine.raw("(current_predicate(kb_query:foo/1) -> X = yes ; X = no)")[0]["X"],
    }
