"""Helpers of the hostile-query tests: one POST through the service, and the checks that it was stopped and that the service still answers."""
from __future__ import annotations

import time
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

