"""What scrubbing an episode costs the service: the console's one trajectories request beside the
scene-per-step requests it replaces (100 steps by default), on RvYS (the real 2018 episode) over HTTP.

    .venv/bin/python bench/bench_scene.py [--steps 100]

Prints bytes and milliseconds of one ``GET /api/episodes/RvYS/trajectories`` and of ``--steps``
``GET /api/episodes/RvYS/scene?t=…`` (evenly over the episode), through the real app (TestClient).
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main() -> None:
    from fastapi.testclient import TestClient

    from kb.memory import Memory
    from kb.readers import discover, read_episode
    from kb.settings import Settings
    from server.app import create_app

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=100)
    args = ap.parse_args()
    rvys = Path(__file__).resolve().parents[1] / "tests" / "data" / "robcog-rvys"
    with tempfile.TemporaryDirectory() as tmp:
        settings = Settings(data_dir=Path(tmp) / "kb-data", _env_file=None, progress=False)
        memory = Memory(settings)
        for src in discover([rvys]):
            memory.ingest(read_episode(src))
        with TestClient(create_app(settings, announce=lambda _msg: None)) as client:
            client.get("/api/episodes/RvYS/trajectories")  # warm the memory's caches for both
            t0 = time.perf_counter()
            once = client.get("/api/episodes/RvYS/trajectories")
            once_ms = (time.perf_counter() - t0) * 1000
            end = once.json()["span"][1]
            total_bytes, t0 = 0, time.perf_counter()
            for k in range(args.steps):
                total_bytes += len(client.get("/api/episodes/RvYS/scene", params={"t": end * k / (args.steps - 1)}).content)
            steps_ms = (time.perf_counter() - t0) * 1000
    print(f"trajectories once:        {len(once.content) / 1024:8.1f} KiB {once_ms:9.1f} ms  (1 request)")
    print(f"scene per step (baseline): {total_bytes / 1024:8.1f} KiB {steps_ms:9.1f} ms  ({args.steps} requests, "
          f"{steps_ms / args.steps:.1f} ms each)")


if __name__ == "__main__":
    main()
