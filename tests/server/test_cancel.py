"""Stopping a running query: ``Engine.cancel``, ``DELETE /api/query/{id}``, ``DELETE /api/query?ticket=``.

Each test checks the engine's own state, not a stopwatch: the query's operating-system
thread (its id from ``Engine._tids``) no longer exists in ``/proc/self/task`` once the cancel
has returned, the caller waiting for the page gets ``QueryCancelled`` (HTTP 409), and the
next query answers. The time limit is 30 s, so a cancel that did not work would leave the
thread alive well past every check.
"""
from __future__ import annotations

import threading
import time
from pathlib import Path
from typing import Any, Callable, Iterator

import pytest
from fastapi.testclient import TestClient

from kb.errors import QueryCancelled
from kb.settings import Settings
from server.app import create_app

pytestmark = pytest.mark.prolog

LIMIT = 30.0
#: Goals that run until stopped: a search, a builtin in C over a long list, a loop of foreign calls.
ENDLESS = {
    "search": "repeat, fail",
    "msort": "repeat, numlist(1, 2000000, L), msort(L, _), fail",
    "foreign": "repeat, actor_pose('u_0', 'nobody', 1.0, _), fail",
}


@pytest.fixture(scope="module")
def slow(real_memory: Any, real_settings: Settings) -> Iterator[tuple[TestClient, Any]]:
    """A service whose queries may run 30 s (an engine of its own over the shared memory)."""
    from queries.engine import Engine

    settings = real_settings.model_copy(update={"query_time_limit": LIMIT})
    eng = Engine(real_memory, settings)
    with TestClient(create_app(settings, engine=eng), raise_server_exceptions=False) as c:
        yield c, eng
    eng.close()


def _alive(tid: int) -> bool:
    return Path(f"/proc/self/task/{tid}").exists()


def _running(eng: Any, qid: int, wait: float = 10.0) -> int:
    """The OS id of query ``qid``'s thread once it computes (a bounded wait for the spawn)."""
    deadline = time.monotonic() + wait
    while qid not in eng._tids and time.monotonic() < deadline:
        time.sleep(0.01)
    tid = eng._tids[qid]
    assert _alive(tid)
    return int(tid)


def _in_thread(fn: Callable[[], Any]) -> tuple[threading.Thread, list[Any]]:
    out: list[Any] = []

    def run() -> None:
        try:
            out.append(fn())
        except BaseException as e:  # handed to the test
            out.append(e)

    t = threading.Thread(target=run, daemon=True)
    t.start()
    return t, out


@pytest.mark.parametrize("goal", list(ENDLESS.values()), ids=list(ENDLESS))
def test_engine_cancel_stops_the_goal_and_joins_its_thread(slow: tuple[TestClient, Any], goal: str) -> None:
    _, eng = slow
    qid = eng.new_query_id()
    t, out = _in_thread(lambda: eng.query(goal, sandboxed=True, qid=qid))
    tid = _running(eng, qid)
    assert eng.cancel(qid) is True
    assert not _alive(tid), "the query's thread still exists after cancel() returned"
    t.join(5)
    assert len(out) == 1 and isinstance(out[0], QueryCancelled) and out[0].qid == qid
    assert eng.query("X = 2", sandboxed=True) == [{"X": 2}]
    assert eng.cancel(qid) is False  # gone: nothing left to stop


def test_engine_cancel_before_the_query_starts(slow: tuple[TestClient, Any]) -> None:
    _, eng = slow
    qid = eng.new_query_id()
    assert eng.cancel(qid) is True
    with pytest.raises(QueryCancelled):
        eng.query("repeat, fail", sandboxed=True, qid=qid)
    assert eng.query_threads() == 0


def test_sandboxed_in_process_query_runs_in_its_own_thread(slow: tuple[TestClient, Any]) -> None:
    """While a sandboxed ``Engine.query`` runs, the shared Prolog thread still answers others."""
    _, eng = slow
    qid = eng.new_query_id()
    t, out = _in_thread(lambda: eng.query("repeat, fail", sandboxed=True, qid=qid))
    _running(eng, qid)
    assert eng.raw("X = 1") == [{"X": 1}]
    assert eng.query_threads() == 1
    eng.cancel(qid)
    t.join(5)
    assert isinstance(out[0], QueryCancelled)


def test_delete_interrupts_a_running_next_page(slow: tuple[TestClient, Any]) -> None:
    c, eng = slow
    r = c.post("/api/query", json={"query": "member(X, [1, 2, 3]), (X =:= 3 -> repeat, fail ; true)", "limit": 1})
    assert r.status_code == 200 and r.json()["solutions"] == [{"X": 1}] and r.json()["more"] is True
    qid = r.json()["id"]
    t, out = _in_thread(lambda: c.post(f"/api/query/{qid}/next", json={"limit": 5}))
    tid = _running(eng, qid)
    time.sleep(0.2)  # the page has taken X = 2 and runs the endless branch
    assert t.is_alive()
    assert c.delete(f"/api/query/{qid}").status_code == 204
    assert not _alive(tid), "the query's thread still exists after DELETE returned"
    t.join(5)
    assert out[0].status_code == 409 and out[0].json()["error"]["kind"] == "cancelled", out[0].text
    assert c.post(f"/api/query/{qid}/next", json={"limit": 1}).status_code == 404
    r = c.post("/api/query", json={"query": "X = 1"})
    assert r.status_code == 200 and r.json()["solutions"] == [{"X": 1}]


def test_delete_by_ticket_stops_the_first_page(slow: tuple[TestClient, Any]) -> None:
    c, eng = slow
    t, out = _in_thread(lambda: c.post("/api/query", json={"query": "repeat, fail", "ticket": "run-7"}))
    deadline = time.monotonic() + 10
    while not eng._tids and time.monotonic() < deadline:
        time.sleep(0.01)
    (qid, tid), = eng._tids.items()
    assert c.delete("/api/query", params={"ticket": "run-8"}).status_code == 404
    assert c.delete("/api/query", params={"ticket": "run-7"}, headers={"X-KB-Client": "other"}).status_code == 404
    assert c.delete("/api/query", params={"ticket": "run-7"}).status_code == 204
    assert not _alive(tid)
    t.join(5)
    assert out[0].status_code == 409 and out[0].json()["error"]["kind"] == "cancelled", out[0].text
    assert eng.query_threads() == 0 and qid not in eng._tids


def test_bad_tickets_are_422(slow: tuple[TestClient, Any]) -> None:
    c, _ = slow
    assert c.post("/api/query", json={"query": "true", "ticket": "a b"}).status_code == 422
    assert c.delete("/api/query", params={"ticket": "x" * 65}).status_code == 422


def test_fair_share_marks_a_client_heavy_from_the_cpu_its_pages_took(slow: tuple[TestClient, Any]) -> None:
    """One client's 0.3 s of query CPU makes it heavy (share 0.25 cores, 2 s half-life); another stays light."""
    from queries._fairshare import FairShare

    now = [100.0]
    fair = FairShare(0.25, clock=lambda: now[0])
    fair.charge("a", 0.3)
    assert fair.rate("a") == pytest.approx(0.3 * 0.34657359, rel=1e-6)  # ln 2 / 2 s
    assert not fair.heavy("a")
    fair.charge("a", 0.5)  # 0.8 s → 0.277 cores
    assert fair.heavy("a") and not fair.heavy("b")
    now[0] += 2.0  # one half-life later: 0.139 cores
    assert fair.rate("a") == pytest.approx(0.8 * 0.5 * 0.34657359, rel=1e-6)
    assert not fair.heavy("a")
    _, eng = slow
    eng.fair.charge("heavy-one", 10.0)
    assert eng.query("between(1, 3, X)", sandboxed=True, owner="heavy-one") == [{"X": 1}, {"X": 2}, {"X": 3}]
