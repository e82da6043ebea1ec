"""How soon another service process answers an ingest or a delete, over one MongoDB memory.

Starts nx-27017 and two `kb serve` processes (A and B, data dirs of their own, the default
``KB_WATCH_INTERVAL`` of 1 s), then ``--rounds`` times: uploads the RvYS excerpt to A and
measures, from A's 201, how long until B answers ``actor_pose/4`` on it; then deletes it through
B and measures how long until A no longer knows it. The baseline is the writing process itself:
the same query on A right after its 201 (and on B right after its delete). Times are polled
every 50 ms, so they are upper bounds within 50 ms.

Usage: python bench/bench_mongo_sync.py [--rounds 5]
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
import uuid
from pathlib import Path
from typing import Callable

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

TARGET_S = 5.0


def _until(check: Callable[[], bool], limit: float = 60.0) -> float:
    t0 = time.monotonic()
    while not check():
        if time.monotonic() - t0 > limit:
            raise RuntimeError(f"expected an answer within {limit} s, got none")
        time.sleep(0.05)
    return time.monotonic() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()

    import httpx

    from kb.memory import Memory
    from kb.settings import Settings
    from tests.conftest import ROBCOG_RVYS
    from tests.mongo_server import NxServer
    from tests.server.test_mongo_service import AUTH, POSE_QUERY, _Service

    print(f"load average: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    with tempfile.TemporaryDirectory(prefix="kb-sync-") as tmp:
        server = NxServer(Path(tmp) / "nx").wait()
        s = Settings(data_dir=Path(tmp) / "x", mongo_uri=server.uri, mongo_db=f"s{uuid.uuid4().hex[:8]}",
                     _env_file=None)
        m = Memory(s)
        for name in ("catalog", "triples", "poses", "files", "locks", "meta"):
            m.db[name].delete_many({})  # type: ignore[attr-defined]  # nx-27017 shares collections
        m.close()
        a, b = _Service(s, Path(tmp) / "a"), _Service(s, Path(tmp) / "b")
        try:
            a.wait(), b.wait()
            files = [("files", (p.name, p.read_bytes())) for p in sorted(ROBCOG_RVYS.iterdir()) if p.suffix != ".md"]
            known = f"episode_tag(E, 'RvYS'), {POSE_QUERY}"
            rows: dict[str, list[float]] = {k: [] for k in ("ingest: A itself", "ingest: B", "delete: B itself",
                                                             "delete: A")}
            for _ in range(args.rounds):
                r = httpx.post(f"{a.url}/api/episodes", headers=AUTH, files=files, timeout=120)
                assert r.status_code == 201, r.text
                t0 = time.monotonic()
                assert a.query(known)
                rows["ingest: A itself"].append(time.monotonic() - t0)
                rows["ingest: B"].append(_until(lambda: bool(b.query(known))) + rows["ingest: A itself"][-1])
                r = httpx.delete(f"{b.url}/api/episodes/RvYS", headers=AUTH, timeout=60)
                assert r.status_code == 200, r.text
                t0 = time.monotonic()
                assert b.query("episode_tag(E, 'RvYS')") == []
                rows["delete: B itself"].append(time.monotonic() - t0)
                rows["delete: A"].append(_until(lambda: a.query("episode_tag(E, 'RvYS')") == [])
                                         + rows["delete: B itself"][-1])
        finally:
            a.stop()
            b.stop()
            server.stop()
    print(f"{'':>18} {'median s':>9} {'max s':>7}")
    for k, v in rows.items():
        print(f"{k:>18} {statistics.median(v):>9.2f} {max(v):>7.2f}")
    worst = max(max(rows["ingest: B"]), max(rows["delete: A"]))
    print(f"target: the other process answers within {TARGET_S:.0f} s: {'met' if worst <= TARGET_S else 'NOT met'} "
          f"(worst {worst:.2f} s over {args.rounds} rounds)")


if __name__ == "__main__":
    main()
