"""Cancellation latency: from the cancel to the query's thread being gone, in-process and over HTTP.

For each endless goal (a search, a builtin in C over a long list, a loop of foreign pose
lookups) the query is started, left running for 0.2 s, and stopped by ``Engine.cancel`` or
by ``DELETE /api/query?ticket=`` against a live service (uvicorn, loopback). The time is taken
from the call to its return; both return only once the thread has left ``/proc/self/task``
(checked again here). The baseline, measured in the same run, is one round trip of
``X = 1`` through the same path (``Engine.query`` resp. ``POST /api/query``).

Usage: python bench/bench_cancel.py [--runs 20]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import threading
import time
from pathlib import Path
from typing import Any, Callable

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

GOALS = {
    "search": "repeat, fail",
    "msort": "repeat, numlist(1, 2000000, L), msort(L, _), fail",
    "foreign": "repeat, actor_pose('u_0', 'nobody', 1.0, _), fail",
}


def _stats(ms: list[float]) -> str:
    ms = sorted(ms)
    return f"median {statistics.median(ms):6.1f} ms, p90 {ms[int(0.9 * (len(ms) - 1))]:6.1f}, max {ms[-1]:6.1f}"


def _wait_tid(eng: Any, pick: Callable[[], Any], wait: float = 10.0) -> int:
    deadline = time.monotonic() + wait
    while (tid := pick()) is None and time.monotonic() < deadline:
        time.sleep(0.005)
    if tid is None:
        raise SystemExit("the query did not start within 10 s")
    return int(tid)


def engine_cancel(eng: Any, goal: str) -> float:
    """Milliseconds of one ``Engine.cancel`` of ``goal`` running for 0.2 s."""
    qid = eng.new_query_id()
    t = threading.Thread(target=lambda: _swallow(lambda: eng.query(goal, sandboxed=True, qid=qid)), daemon=True)
    t.start()
    tid = _wait_tid(eng, lambda: eng._tids.get(qid))
    time.sleep(0.2)
    t0 = time.perf_counter()
    eng.cancel(qid)
    dt = (time.perf_counter() - t0) * 1000
    assert not Path(f"/proc/self/task/{tid}").exists(), "thread still alive after cancel()"
    t.join(5)
    return dt


def http_cancel(eng: Any, c: Any, goal: str, k: int) -> float:
    """Milliseconds of one ``DELETE /api/query?ticket=`` of ``goal`` running for 0.2 s."""
    ticket = f"bench-{k}"
    t = threading.Thread(target=lambda: _swallow(lambda: c.post("/api/query", json={"query": goal, "ticket": ticket})),
                         daemon=True)
    t.start()
    tid = _wait_tid(eng, lambda: next(iter(eng._tids.values()), None))
    time.sleep(0.2)
    t0 = time.perf_counter()
    r = c.delete("/api/query", params={"ticket": ticket})
    dt = (time.perf_counter() - t0) * 1000
    assert r.status_code == 204, r.text
    assert not Path(f"/proc/self/task/{tid}").exists(), "thread still alive after DELETE"
    t.join(5)
    return dt


def _swallow(fn: Callable[[], Any]) -> None:
    try:
        fn()
    except Exception:  # the cancelled query's error is expected
        pass


def main() -> None:
    import httpx

    from bench.bench_http import small_memory
    from kb.memory import Memory
    from kb.settings import Settings
    from queries.engine import Engine
    from server.app import create_app
    from server.live import serving

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=20)
    args = ap.parse_args()
    settings = Settings(data_dir=small_memory(), query_time_limit=60.0, _env_file=None)
    eng = Engine(Memory(settings), settings)
    rt = []
    for _ in range(args.runs):
        t0 = time.perf_counter()
        eng.query("X = 1", sandboxed=True)
        rt.append((time.perf_counter() - t0) * 1000)
    print(f"baseline Engine.query('X = 1'):       {_stats(rt)}")
    for name, goal in GOALS.items():
        print(f"Engine.cancel, {name:8s}            {_stats([engine_cancel(eng, goal) for _ in range(args.runs)])}")
    app = create_app(settings.model_copy(update={"api_token": "bench"}), engine=eng, announce=lambda m: None)
    with serving(app) as url, httpx.Client(base_url=url, timeout=30) as c:
        rt = []
        for _ in range(args.runs):
            t0 = time.perf_counter()
            c.post("/api/query", json={"query": "X = 1"})
            rt.append((time.perf_counter() - t0) * 1000)
        print(f"baseline POST /api/query 'X = 1':     {_stats(rt)}")
        for name, goal in GOALS.items():
            ms = [http_cancel(eng, c, goal, k) for k in range(args.runs)]
            print(f"DELETE /api/query?ticket=, {name:8s} {_stats(ms)}")
    eng.close()


if __name__ == "__main__":
    main()
