"""Benchmark of whole table-setting runs: the robot asking the real service over HTTP.

Builds (cached under --dir) a memory with the robot_similar kitchen and the first
``--limit`` LikeReal demonstrations, serves it with uvicorn on a free 127.0.0.1 port in
a thread, and prints for pr2/boxy x heuristics/vr (vr: the LikeReal batch):

* the first run of each configuration (world build, Prolog warm-up), not counted;
* wall time of one table-setting run (``sim.robot.executive.table_setting``: respawn, reset,
  bowl + cup + spoon with every parameter asked over HTTP), median / p90 / max over
  ``--runs`` seeded runs, against the 5 s target, and the share of objects placed;
* ``sim.experiments.run_experiment`` of Pr2HrSim with ``--jobs`` spawned workers: seconds
  per run including the workers' start-up (what ``kb experiment run`` costs per run).

Usage: python bench/bench_experiment.py [--dir /tmp/episodic-kb-bench] [--runs 10] [--limit 10]
       [--jobs 2] [--log] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.synth import ok  # noqa: E402

TARGET_RUN_S = 5.0
TOKEN = "bench-experiment-token"
KITCHEN = "robot_similar"
BATCH = "LikeReal"
#: (robot, source, batch) measured.
CONFIGS = [("pr2", "heuristics", None), ("pr2", "vr", BATCH), ("boxy", "heuristics", None), ("boxy", "vr", BATCH)]


def build(dir_: Path, limit: int) -> Path:
    """The data dir of the bench memory: robot_similar and the first ``limit`` LikeReal episodes."""
    from kb.memory import Memory
    from kb.readers import discover, read_episode
    from kb.settings import Settings
    from sim.vr.batches import generate_batch
    from sim.vr.kitchens import KITCHENS, write_kitchen_map

    logs = dir_ / f"experiment-logs-{limit}"
    stamp = logs / f".{BATCH}.done"
    if not stamp.exists():
        t0 = time.perf_counter()
        generate_batch(BATCH, logs, seed=0, jobs=2, limit=limit)
        stamp.touch()
        print(f"generated {BATCH} --limit {limit} in {time.perf_counter() - t0:.1f} s")
    data = dir_ / f"experiment-{BATCH}-{limit}"
    if not (data / ".ingested").exists():
        t0 = time.perf_counter()
        memory = Memory(Settings(data_dir=data, _env_file=None, progress=False))
        kmap = write_kitchen_map(KITCHENS[KITCHEN], logs / "kitchens")
        for src in discover([logs / BATCH, kmap.parent]):
            memory.ingest(read_episode(src))
        (data / ".ingested").touch()
        print(f"ingested {len(memory.episodes())} episodes/environments in {time.perf_counter() - t0:.1f} s")
    return data


def service(data: Path) -> Any:
    """The service over ``data`` in a thread (a context manager yielding its URL)."""
    from kb.settings import Settings
    from server.app import create_app
    from server.live import serving

    settings = Settings(data_dir=data, api_token=TOKEN, _env_file=None, progress=False)
    return serving(create_app(settings, announce=lambda _m: None))


def one_run(client: object, robot: str, source: str, batch: str | None, seed: int,
            tag: str | None) -> tuple[float, int]:
    """One table-setting run (recorded as ``bench_<robot>_<source>_<tag>`` if ``tag``): (wall s, objects placed)."""
    from sim.robot.executive import table_setting

    kw = {"log_episode": f"bench_{robot}_{source}_{tag}", "token": TOKEN} if tag is not None else {}
    t0 = time.perf_counter()
    results = table_setting(client, KITCHEN, robot, source, seed, batch, **kw)
    return time.perf_counter() - t0, sum(r.success for r in results)


def stats(ts: list[float]) -> dict:
    return {"median_s": statistics.median(ts), "p90_s": float(np.percentile(ts, 90)), "max_s": max(ts)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dir", type=Path, default=Path("/tmp/episodic-kb-bench"))
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--limit", type=int, default=10, help="LikeReal demonstrations in the memory")
    ap.add_argument("--jobs", type=int, default=2, help="workers of the run_experiment measurement")
    ap.add_argument("--log", action="store_true", help="record and upload every run as a robot episode")
    ap.add_argument("--json", help="also write the results to this file")
    a = ap.parse_args()

    import httpx

    from sim.robot.executive import close_worlds
    from sim.experiments.table_setting import run_experiment, summarise

    data = build(a.dir, a.limit)
    res: dict = {"runs": a.runs, "limit": a.limit, "log": a.log, "configs": {}}
    print(f"{KITCHEN}, {a.runs} runs per configuration, vr = {BATCH} ({a.limit} demonstrations), "
          f"episode logging {'on' if a.log else 'off'} (s: median / p90 / max)")
    with service(data) as url:
        with httpx.Client(base_url=url, timeout=120, headers={"Authorization": f"Bearer {TOKEN}"}) as client:
            for robot, source, batch in CONFIGS:
                label = f"{robot}/{source}"

                first, _ = one_run(client, robot, source, batch, 10_000, "warmup" if a.log else None)
                walls, placed = [], 0
                for i in range(a.runs):
                    wall, n = one_run(client, robot, source, batch, i, f"{i:03d}" if a.log else None)
                    walls.append(wall)
                    placed += n
                r = {**stats(walls), "first_s": first, "placed": placed / (3 * a.runs)}
                res["configs"][label] = r
                print(f"  {label:15s} {r['median_s']:6.3f} / {r['p90_s']:6.3f} / {r['max_s']:6.3f}"
                      f"  [{ok(r['p90_s'] <= TARGET_RUN_S)} p90 <= {TARGET_RUN_S:g} s]"
                      f"  first run {first:5.2f} s, placed {100 * r['placed']:5.1f} %")
        close_worlds()
        t0 = time.perf_counter()
        rows = run_experiment("Pr2HrSim", url, runs=a.runs, jobs=a.jobs, token=TOKEN, log=a.log)
        wall = time.perf_counter() - t0
        s = summarise(rows)
        res["run_experiment"] = {"jobs": a.jobs, "wall_s": wall, "per_run_s": wall / a.runs,
                                 "success_rate": s.success_rate}
        print(f"run_experiment Pr2HrSim, {a.runs} runs, {a.jobs} workers: {wall:.2f} s "
              f"({wall / a.runs:.3f} s per run incl. worker start-up; 100 runs ~ {100 * wall / a.runs / 60:.1f} min)"
              f"  [{ok(wall / a.runs <= TARGET_RUN_S)} <= {TARGET_RUN_S:g} s per run]")
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
