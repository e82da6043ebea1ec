"""Several service processes over one data directory: paging, stopping and limits across them.

Two ``kb serve`` processes on two ports over the session's memory (the RobCoG logs) stand for
two workers behind one port: which process a request reaches is then the test's choice. One
``kb serve --workers 2`` is started too, to see that its two processes answer on one port.
"""
from __future__ import annotations

import os
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any, Iterator

import httpx
import pytest

from server.shared import owner_pid

ROOT = Path(__file__).resolve().parents[2]
HEADERS = {"X-KB-Client": "workers-test"}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _serve(data: Path, port: int, log: Path, *extra: str, env: dict[str, str] | None = None) -> subprocess.Popen:
    cmd = [sys.executable, "-c", "import sys; from server.cli import main; sys.argv[0] = 'kb'; main()",
           "--data-dir", str(data), "serve", "--port", str(port), *extra]
    e = {**os.environ, "PYTHONPATH": str(ROOT), **(env or {})}
    with log.open("w") as out:  # the child keeps its own descriptor
        return subprocess.Popen(cmd, cwd=ROOT, env=e, stdout=out, stderr=subprocess.STDOUT)


def _wait(url: str, proc: subprocess.Popen, log: Path) -> None:
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"expected kb serve to answer on {url}, it exited: {log.read_text()[-2000:]}")
        try:
            if httpx.get(f"{url}/api/health", timeout=2).status_code == 200:
                return
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    raise RuntimeError(f"expected kb serve to answer on {url} within 120 s: {log.read_text()[-2000:]}")


@pytest.fixture(scope="module")
def two(real_memory: Any, tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[str, str]]:
    """Two service processes over the session's memory: their base URLs."""
    data = Path(real_memory.settings.data_dir)
    logs = tmp_path_factory.mktemp("workers")
    env = {"KB_MAX_OPEN_QUERIES_PER_CLIENT": "3"}
    ports = [_free_port(), _free_port()]
    procs = [_serve(data, p, logs / f"serve{i}.log", env=env) for i, p in enumerate(ports)]
    try:
        urls = [f"http://127.0.0.1:{p}" for p in ports]
        for url, proc, i in zip(urls, procs, range(2)):
            _wait(url, proc, logs / f"serve{i}.log")
        yield urls[0], urls[1]
    finally:
        for proc in procs:
            proc.terminate()
        for proc in procs:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()


def _pages(urls: list[str], query: str, limit: int) -> tuple[list[list[Any]], list[int]]:
    """The pages of ``query``, each asked of the next URL in turn (cycling); the pid that answered each."""
    pages, pids = [], []
    r = httpx.post(f"{urls[0]}/api/query", json={"query": query, "limit": limit}, headers=HEADERS).json()
    k = 0
    while True:
        pages.append([s["X"] for s in r["solutions"]])
        pids.append(owner_pid(r["id"]))
        if not r["more"]:
            assert r["cursor"] is None
            return pages, pids
        k += 1
        url = urls[k % len(urls)]
        resp = httpx.post(f"{url}/api/query/{r['id']}/next", json={"limit": limit, "cursor": r["cursor"]},
                          headers=HEADERS)
        assert resp.status_code == 200, resp.text
        r = resp.json()


def test_pages_continued_on_the_other_process_are_the_same(two: tuple[str, str]) -> None:
    a, b = two
    query = "member(X, [a, b, c, d, e])"
    alone, pids_alone = _pages([a], query, 2)
    assert alone == [["a", "b"], ["c", "d"], ["e"]]
    assert len(set(pids_alone)) == 1
    across, pids = _pages([a, b], query, 2)
    assert across == alone
    assert pids[0] == pids[2] != pids[1]  # a, then b (resumed there), then a (resumed again)
    # the memory's answers too: the episode tags of the RobCoG logs, one a page
    tags, tag_pids = _pages([a, b], "episode_tag(_, X)", 1)
    assert sorted(t for (t,) in tags) == ["RvYS", "u_0", "u_1"]
    assert tags == _pages([a], "episode_tag(_, X)", 1)[0]
    assert len(set(tag_pids)) == 2


def test_a_cursor_must_be_the_services_own(two: tuple[str, str]) -> None:
    a, b = two
    r = httpx.post(f"{a}/api/query", json={"query": "member(X, [1, 2, 3])", "limit": 1}, headers=HEADERS).json()
    body, _, sig = r["cursor"].partition(".")
    forged = f"{body}.{'A' * len(sig)}"
    resp = httpx.post(f"{b}/api/query/{r['id']}/next", json={"cursor": forged}, headers=HEADERS)
    assert resp.status_code == 404
    other = httpx.post(f"{b}/api/query/{r['id']}/next", json={"cursor": r["cursor"]},
                       headers={"X-KB-Client": "someone-else"})
    assert other.status_code == 404  # a cursor names its client
    assert httpx.delete(f"{a}/api/query/{r['id']}", headers=HEADERS).status_code == 204


def test_delete_reaches_the_process_holding_the_query(two: tuple[str, str]) -> None:
    a, b = two
    r = httpx.post(f"{a}/api/query", json={"query": "member(X, [1, 2, 3])", "limit": 1}, headers=HEADERS).json()
    assert httpx.delete(f"{b}/api/query/{r['id']}", headers=HEADERS).status_code == 204
    gone = httpx.post(f"{a}/api/query/{r['id']}/next", json={"limit": 1}, headers=HEADERS)
    assert gone.status_code == 404
    assert httpx.delete(f"{b}/api/query/{r['id']}", headers=HEADERS).status_code == 404


def test_a_running_page_is_stopped_from_the_other_process_by_ticket(two: tuple[str, str]) -> None:
    a, b = two
    result: dict[str, Any] = {}

    def slow() -> None:
        result["r"] = httpx.post(f"{a}/api/query", json={"query": "repeat, fail", "ticket": "t1"}, headers=HEADERS,
                                 timeout=30)

    t = threading.Thread(target=slow)
    t.start()
    deadline = time.monotonic() + 20
    status = 404
    while status == 404 and time.monotonic() < deadline:  # until the query is registered on a
        status = httpx.delete(f"{b}/api/query", params={"ticket": "t1"}, headers=HEADERS).status_code
        time.sleep(0.05)
    t.join(30)
    assert status == 204
    assert result["r"].status_code == 409
    assert result["r"].json()["error"]["kind"] == "cancelled"


def test_the_open_query_cap_counts_both_processes(two: tuple[str, str]) -> None:
    a, b = two
    hdr = {"X-KB-Client": "cap-test"}
    ids = [httpx.post(f"{url}/api/query", json={"query": "member(X, [1, 2])", "limit": 1}, headers=hdr).json()["id"]
           for url in (a, b, a)]  # KB_MAX_OPEN_QUERIES_PER_CLIENT=3
    third = httpx.post(f"{b}/api/query", json={"query": "member(X, [1, 2])", "limit": 1}, headers=hdr)
    assert third.status_code == 429
    assert httpx.delete(f"{a}/api/query/{ids[0]}", headers=hdr).status_code == 204
    again = httpx.post(f"{b}/api/query", json={"query": "member(X, [1, 2])", "limit": 1}, headers=hdr)
    assert again.status_code == 200
    for qid in [*ids[1:], again.json()["id"]]:
        assert httpx.delete(f"{b}/api/query/{qid}", headers=hdr).status_code == 204


def test_cbor_pages_decode_to_the_json_pages(two: tuple[str, str]) -> None:
    import cbor2

    a, _ = two
    query = ("episode_tag(E, 'RvYS'), occurs(E, Ev, S, T), X = Ev, actor_pose(E, 'RightHand_uNGy', S, P), "
             "Q = f(S, [T, \"text\"]), I is inf")
    js = httpx.post(f"{a}/api/query", json={"query": query, "limit": 1000}, headers=HEADERS)
    cb = httpx.post(f"{a}/api/query", json={"query": query, "limit": 1000},
                    headers={**HEADERS, "Accept": "application/cbor"})
    assert cb.headers["content-type"] == "application/cbor"
    j, c = js.json(), cbor2.loads(cb.content)
    assert len(j["solutions"]) > 10
    assert all(isinstance(r, list) for r in c["solutions"])  # a row: its values in the order of vars
    c["solutions"] = [dict(zip(c["vars"], r)) for r in c["solutions"]]
    j.pop("id"), c.pop("id")
    assert c == j
    row = j["solutions"][0]
    assert row["I"] == "inf" and row["Q"]["functor"] == "f" and row["Q"]["args"][1][1] == "text"
    assert len(row["P"]) == 7 and all(isinstance(v, float) for v in row["P"])


def test_workers_answer_on_one_port(real_memory: Any, tmp_path: Path) -> None:
    port = _free_port()
    log = tmp_path / "serve.log"
    proc = _serve(Path(real_memory.settings.data_dir), port, log, "--workers", "2")
    try:
        url = f"http://127.0.0.1:{port}"
        _wait(url, proc, log)
        pids = set()
        for _ in range(40):  # a new connection each time: the kernel hands them to either process
            r = httpx.post(f"{url}/api/query", json={"query": "episode_tag(_, X)", "limit": 10}, headers=HEADERS)
            assert sorted(s["X"] for s in r.json()["solutions"]) == ["RvYS", "u_0", "u_1"]
            r = httpx.post(f"{url}/api/query", json={"query": "member(X, [1, 2])", "limit": 1}, headers=HEADERS)
            qid = r.json()["id"]
            assert r.headers["x-kb-worker"] == str(owner_pid(qid))  # the process that answered names itself
            pids.add(owner_pid(qid))
            assert httpx.delete(f"{url}/api/query/{qid}", headers=HEADERS).status_code == 204
            if len(pids) == 2:
                break
        assert len(pids) == 2
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
