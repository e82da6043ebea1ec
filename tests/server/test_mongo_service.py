"""Two `kb serve` processes over one MongoDB memory (nx-27017 over the wire protocol).

One ingests, the other answers within 5 s; a delete likewise; a process restarted without its
data dir answers from the database; while the test's own process is mid-way through an ingest
of an episode, a service's ingest of the same episode is a 409 and the test's ingest wins. The poses come from the real RvYS excerpt: IslandArea_nhwy's
first sample (t = 0) is x -1.85, y -2.31, z 0.48, quaternion (-0, 0, -0.99999988, -1.19e-07)
in RawData_RvYS.head.json, in metres (the legacy convention, read as it is).
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any, Callable

import httpx
import pytest

from kb.settings import Settings
from tests.conftest import ROBCOG_RVYS
from tests.mongo_server import hold_pose_writes, stop_process, wait_for

pytestmark = [pytest.mark.mongo, pytest.mark.prolog]

ROOT = Path(__file__).resolve().parents[2]
TOKEN = "test-token-mongo"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
POSE_QUERY = "actor_pose('RvYS', 'IslandArea_nhwy', 0.0, P)"
ISLAND_AT_0 = [-1.85, -2.31, 0.48, 0.0, 0.0, -0.99999988, -1.19e-07]


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class _Service:
    """`kb serve` on a port of its own over the test's MongoDB memory."""

    def __init__(self, s: Settings, data_dir: Path) -> None:
        self.port = _free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        env = {**os.environ, "PYTHONPATH": str(ROOT), "KB_API_TOKEN": TOKEN, "KB_MONGO_URI": str(s.mongo_uri),
               "KB_MONGO_DB": s.mongo_db, "KB_WATCH_INTERVAL": "0.5"}
        self.proc = subprocess.Popen([sys.executable, "-m", "server.cli", "--data-dir", str(data_dir), "serve",
                                      "--port", str(self.port)], env=env,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def wait(self) -> "_Service":
        wait_for(lambda: httpx.get(f"{self.url}/api/episodes", timeout=2).status_code == 200, self.proc,
                 "kb serve", 120)
        return self

    def query(self, goal: str) -> list[dict[str, Any]]:
        r = httpx.post(f"{self.url}/api/query", json={"query": goal, "limit": 10}, timeout=30)
        assert r.status_code == 200, r.text
        return list(r.json()["solutions"])

    def stop(self) -> None:
        stop_process(self.proc)


def _within(seconds: float, check: Callable[[], bool]) -> float:
    """Seconds until ``check()`` holds; fails after ``seconds``."""
    t0 = time.monotonic()
    while not check():
        assert time.monotonic() - t0 < seconds, f"expected the other process to answer within {seconds} s"
        time.sleep(0.1)
    return time.monotonic() - t0


def _pose_of(sols: list[dict[str, Any]]) -> list[float]:
    assert len(sols) == 1
    return [float(v) for v in sols[0]["P"]]


def test_two_services_share_one_memory(tmp_path: Path, mongo_settings: Settings) -> None:
    a = _Service(mongo_settings, tmp_path / "a")
    b = _Service(mongo_settings, tmp_path / "b")
    try:
        a.wait(), b.wait()
        assert b.query("episode_tag(E, 'RvYS')") == []
        files = [("files", (p.name, p.read_bytes())) for p in sorted(ROBCOG_RVYS.iterdir()) if p.suffix != ".md"]
        r = httpx.post(f"{a.url}/api/episodes", headers=AUTH, files=files, timeout=120)
        assert r.status_code == 201, r.text
        assert [e["id"] for e in r.json()["ingested"]] == ["RvYS"]
        _within(5.0, lambda: bool(b.query(f"episode_tag(E, 'RvYS'), {POSE_QUERY}")))
        assert _pose_of(b.query(POSE_QUERY)) == pytest.approx(ISLAND_AT_0, abs=1e-6)

        # A process started without its data dir rebuilds its mirror from the database.
        a.stop()
        shutil.rmtree(tmp_path / "a")
        a = _Service(mongo_settings, tmp_path / "a").wait()
        assert _pose_of(a.query(POSE_QUERY)) == pytest.approx(ISLAND_AT_0, abs=1e-6)

        r = httpx.delete(f"{b.url}/api/episodes/RvYS", headers=AUTH, timeout=60)
        assert r.status_code == 200 and r.json() == {"deleted": "RvYS"}
        _within(5.0, lambda: a.query("episode_tag(E, 'RvYS')") == [])
        assert httpx.get(f"{a.url}/api/episodes", timeout=10).json() == []
        _concurrent_ingests(mongo_settings, b, files)
    finally:
        a.stop()
        b.stop()


def _concurrent_ingests(s: Settings, service: _Service, files: list[Any]) -> None:
    """This process ingests RvYS and holds it mid-write; the service's ingest of it is a 409; ours wins."""
    from kb.memory import Memory
    from kb.readers import discover, read_episode

    mine = Memory(s.model_copy(update={"data_dir": Path(s.data_dir) / "writer"}))
    inside, release = hold_pose_writes(mine)
    done: list[Any] = []
    writer = threading.Thread(target=lambda: done.append(mine.ingest(read_episode(discover([ROBCOG_RVYS])[0]))))
    writer.start()
    try:
        assert inside.wait(60)
        r = httpx.post(f"{service.url}/api/episodes", headers=AUTH, files=files, timeout=120)
        assert r.status_code == 409 and r.json()["error"]["kind"] == "episode_busy", r.text
    finally:
        release.set()
        writer.join(60)
    assert len(done) == 1
    _within(5.0, lambda: bool(service.query(f"episode_tag(E, 'RvYS'), {POSE_QUERY}")))
    listed = httpx.get(f"{service.url}/api/episodes", timeout=10).json()
    assert [(e["id"], e["ingested_at"]) for e in listed] == [("RvYS", done[0].ingested_at)]  # ours, not its
    mine.close()
