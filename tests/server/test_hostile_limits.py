"""Hostile queries whose limits must hold beyond the sandbox's checks.

Attacks that could hang or poison the shared session engine run in a child process with a
fresh memory and a wall-clock timeout; the rest run over a service of their own whose queries
have a 1 s time limit: builtins written in C, cleanup handlers, a client that disconnects, and
the per-client caps. The memory must be unchanged afterwards.
"""
from __future__ import annotations

import json
import os
import selectors
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import Any, Iterator

import pytest
from fastapi.testclient import TestClient

from kb.settings import Settings
from server.app import create_app
from tests.server._hostile import LIMIT_STATUS, assert_stopped, assert_usable, fingerprint, post

pytestmark = pytest.mark.prolog

ROOT = Path(__file__).resolve().parents[2]


# -- child process: attacks that could hang or poison the shared engine ------------------------------
CHILD = textwrap.dedent("""
    import json, sys, tempfile, time
    from pathlib import Path
    from fastapi.testclient import TestClient
    from kb.memory import Memory
    from kb.settings import Settings
    from server.app import create_app
    from tests.conftest import ROBCOG_2016, ingest_paths
    settings = Settings(data_dir=Path(tempfile.mkdtemp()) / "kb-data", _env_file=None)
    ingest_paths(Memory(settings), ROBCOG_2016)
    with TestClient(create_app(settings, announce=lambda m: None), raise_server_exceptions=False) as c:
        print(json.dumps({"ready": True}), flush=True)
        for q in json.loads(sys.argv[1]):
            t0 = time.monotonic()
            r = c.post("/api/query", json={"query": q, "limit": 5})
            print(json.dumps({"query": q, "status": r.status_code, "body": r.json(),
                              "seconds": time.monotonic() - t0}), flush=True)
""")


def run_child(queries: list[str], timeout: float) -> list[dict[str, Any]]:
    """Run the queries in order in a fresh service; results so far, then {"hung": True} on timeout."""
    proc = subprocess.Popen([sys.executable, "-c", CHILD, json.dumps(queries)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert proc.stdout is not None
    out: list[dict[str, Any]] = []
    sel = selectors.DefaultSelector()
    try:
        first = json.loads(proc.stdout.readline() or "{}")
        assert first.get("ready"), "the child service did not start"
        deadline = time.monotonic() + timeout
        sel.register(proc.stdout, selectors.EVENT_READ)
        while len(out) < len(queries):
            left = deadline - time.monotonic()
            if left <= 0 or not sel.select(left):
                out.append({"hung": True})
                break
            line = proc.stdout.readline()
            if not line:
                out.append({"died": True, "rc": proc.wait()})
                break
            out.append(json.loads(line))
    finally:
        proc.kill()
        proc.wait()
        proc.stdout.close()
        sel.close()
    return out


@pytest.mark.parametrize("query", [
    "catch((repeat, fail), _, true), catch((repeat, fail), _, true), repeat, fail",
    "repeat, catch((repeat, fail), _, fail)",
])
def test_catching_the_limits_does_not_hang(query: str) -> None:
    res = run_child([query, "X = 1"], timeout=20.0)
    assert res[0].get("status") in LIMIT_STATUS + (403,), res
    assert res[1].get("status") == 200, res


def test_use_module_does_not_unlock_unsafe_library_predicates() -> None:
    res = run_child(["use_module(library(process))", "process_create(path(true), [], [])",
                     "use_module(library(process)), process_create(path(true), [], [])"], timeout=60.0)
    # queries load no code (library(sandbox) would allow library files; we do not)
    assert res[0]["status"] == 403 and res[1]["status"] == 403 and res[2]["status"] == 403, res


def test_loading_a_library_leaves_global_flags_alone() -> None:
    res = run_child(["current_prolog_flag(float_format, F)", "use_module(library(clp/inclpr/inclpr_core))",
                     "current_prolog_flag(float_format, F)"], timeout=60.0)
    assert res[0]["status"] == 200, res
    assert res[1]["status"] == 403 or res[2]["body"]["solutions"] == res[0]["body"]["solutions"], res



# -- limits that hold: a builtin in C, a cleanup handler, a disconnect, per-client caps ------------
LIMIT = 1.0
C_BUILTINS = {
    "msort_5M": "length(L, 5000000), msort(L, M)",
    "msort_numlist": "numlist(1, 3000000, L), msort(L, M), fail",
    "endless": "repeat, fail",
}


def _rss_mb() -> float:
    return int(Path("/proc/self/statm").read_text().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


@pytest.fixture(scope="module")
def fast(real_memory: Any, real_settings: Settings) -> Iterator[tuple[TestClient, Any]]:
    """A service whose queries have a 1 s time limit (an engine of its own over the same memory).

    Afterwards the memory must be as it was before the first attack (its queries closed within 5 s)."""
    from queries.engine import Engine

    settings = real_settings.model_copy(update={"query_time_limit": LIMIT, "api_token": "hostile-token"})
    eng = Engine(real_memory, settings)
    app = create_app(settings, engine=eng)
    data_dir = Path(real_settings.data_dir)
    with TestClient(app, raise_server_exceptions=False) as c:
        before = fingerprint(c, eng, data_dir)
        yield c, eng
        deadline = time.monotonic() + 5.0
        while (after := fingerprint(c, eng, data_dir)) != before and time.monotonic() < deadline:
            time.sleep(0.2)
        assert after == before
        assert_usable(c)
    eng.close()


def _settled_rss(limit_mb: float, wait: float = 5.0) -> float:
    deadline = time.monotonic() + wait
    while _rss_mb() > limit_mb and time.monotonic() < deadline:
        time.sleep(0.1)
    return _rss_mb()


@pytest.mark.parametrize("query", list(C_BUILTINS.values()), ids=list(C_BUILTINS))
def test_builtins_in_c_stop_within_their_limit(fast: tuple[TestClient, Any], query: str) -> None:
    c, eng = fast
    assert_usable(c)
    idle = _rss_mb()
    status, body, dt = post(c, query)
    if status == 200:  # a query that fails fast enough answers: no solutions
        assert body["solutions"] == [] and not body["more"], body
    else:
        assert_stopped(status, body)
    assert dt <= 1.2 * LIMIT, (query, dt)
    assert_usable(c)
    assert _settled_rss(1.5 * idle) <= 1.5 * idle


def test_unbounded_cleanup_is_rejected(fast: tuple[TestClient, Any]) -> None:
    c, _ = fast
    status, body, dt = post(c, "call_cleanup((repeat, fail), (repeat, fail))")
    assert status == 403 and body["error"]["kind"] == "rejected", body
    assert dt <= 1.2 * LIMIT
    status, body, _ = post(c, "setup_call_cleanup(true, member(X, [1]), true)")
    assert status == 200 and body["solutions"] == [{"X": 1}], body


def test_disconnected_client_query_is_cancelled(fast: tuple[TestClient, Any]) -> None:
    import socket

    from server.live import serving

    c, eng = fast
    with serving(c.app) as url:
        host, port = url.removeprefix("http://").split(":")
        payload = json.dumps({"query": "repeat, fail"}).encode()
        with socket.create_connection((host, int(port))) as s:
            s.sendall(b"POST /api/query HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                      b"Content-Length: %d\r\n\r\n%s" % (len(payload), payload))
            deadline = time.monotonic() + 0.8
            while eng.query_threads() == 0 and time.monotonic() < deadline:
                time.sleep(0.02)
            assert eng.query_threads() == 1
        t0 = time.monotonic()
        while eng.query_threads() and time.monotonic() - t0 < 1.0:
            time.sleep(0.02)
        assert eng.query_threads() == 0, "the abandoned query still runs"
        assert time.monotonic() - t0 < LIMIT * 0.9  # cancelled, not run to its limit
    assert_usable(c)


def test_a_query_past_its_time_slice_is_throttled(fast: tuple[TestClient, Any]) -> None:
    """An endless query's page is throttled after KB_QUERY_TIME_SLICE (0.1 s): it stops counting as busy."""
    import threading

    c, eng = fast
    done = threading.Event()
    threading.Thread(target=lambda: (post(c, "repeat, fail"), done.set()), daemon=True).start()
    deadline = time.monotonic() + 0.9 * LIMIT
    while not eng._throttled and time.monotonic() < deadline:
        time.sleep(0.02)
    assert len(eng._throttled) == 1 and eng.query_threads() == 1
    time.sleep(0.05)  # the throttle signal reaches the thread at its next call port
    assert eng.raw("query_throttle:busy_pages(N)")[0]["N"] == 0
    assert done.wait(2 * LIMIT)
    assert eng._throttled == set()
    status, body, _ = post(c, "between(1, 3, X)")
    assert status == 200 and len(body["solutions"]) == 3 and eng._throttled == set()
    assert eng.raw("query_throttle:busy_pages(N)")[0]["N"] == 0


def test_clients_on_one_address_have_separate_caps(fast: tuple[TestClient, Any]) -> None:
    c, eng = fast
    cap = c.app.state.kb["queries"].cap
    heads = [{"X-KB-Client": "alice"}, {"X-KB-Client": "bob"}, {"Authorization": "Bearer hostile-token"}]
    ids: list[tuple[dict[str, str], int]] = []
    try:
        for h in heads:
            for _ in range(cap):
                r = c.post("/api/query", json={"query": "between(1, 100, X)", "limit": 1}, headers=h)
                assert r.status_code == 200, r.text
                ids.append((h, r.json()["id"]))
            r = c.post("/api/query", json={"query": "between(1, 100, X)", "limit": 1}, headers=h)
            assert r.status_code == 429, r.text
        other = heads[0]
        r = c.post(f"/api/query/{ids[-1][1]}/next", json={"limit": 1}, headers=other)
        assert r.status_code == 404  # another client's query
    finally:
        for h, qid in ids:
            c.delete(f"/api/query/{qid}", headers=h)
    assert eng.query_threads() == 0
