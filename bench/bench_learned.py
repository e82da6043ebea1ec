"""Benchmark of the learned parameter source (target: a learned base-location query ≤ 10 ms median).

Builds (once, cached in ``--data``) a memory with the robot_similar kitchen and ``--runs``
heuristic table-setting runs of the PR2 logged as robot episodes, trains the models with the
code path of ``kb learn``, then asks ``grasp``, ``base_location_for_grasping`` and
``base_location_for_placing`` with ``source(learned)`` for a cup on the SinkArea
(``queries.params.motion_parameter``: goal text, the Prolog thread, the foreign call into
``learners.answer``, JSON both ways, the collision filter), median of ``--repeat`` calls with
different seeds; and the feature extraction and training times.

Usage: python bench/bench_learned.py [--runs 20] [--repeat 21] [--data /tmp/episodic-kb-bench-learned]
"""
from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.synth import ok  # noqa: E402

TARGET_MS = 10.0
TOKEN = "bench-learned"
CUP = [0.575, 1.5, 0.91, 0.0, 0.0, 1.0, 0.0]
HERE = [1.425, 1.5, 0.0, 0.0, 0.0, 1.0, 0.0]
TABLE_SPOT = [3.0, 1.0, 0.79, 0.0, 0.0, 0.0, 1.0]


def build(data: Path, runs: int) -> float:
    """Log ``runs`` heuristic table settings into a fresh memory under ``data``; seconds taken."""
    from fastapi.testclient import TestClient

    from kb.memory import Memory
    from kb.readers import discover, read_episode
    from kb.settings import Settings
    from queries.engine import Engine
    from server.app import create_app
    from sim.robot.executive import close_worlds, table_setting
    from sim.vr.kitchens import KITCHENS, write_kitchen_map

    shutil.rmtree(data, ignore_errors=True)
    kmap = write_kitchen_map(KITCHENS["robot_similar"], data / "kitchens")
    settings = Settings(data_dir=data / "kb-data", _env_file=None, progress=False, api_token=TOKEN)
    memory = Memory(settings)
    for src in discover([kmap.parent]):
        memory.ingest(read_episode(src))
    engine = Engine(memory)
    t0 = time.perf_counter()
    with TestClient(create_app(settings, engine=engine, announce=lambda _m: None)) as client:
        for seed in range(runs):
            table_setting(client, "robot_similar", "pr2", "heuristics", seed, log_episode=f"BenchLearn_{seed:03d}",
                          token=TOKEN)
    engine.close()
    close_worlds()
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--repeat", type=int, default=21)
    ap.add_argument("--data", type=Path, default=Path("/tmp/episodic-kb-bench-learned"))
    args = ap.parse_args()

    from kb.memory import Memory
    from kb.settings import Settings
    from learners.answer import LearnedAnswers
    from learners.features import extract_logged_attempts
    from learners.store import ModelStore
    from queries.engine import Engine
    from queries.params import motion_parameter

    marker = args.data / f"built-{args.runs}"
    if not marker.exists():
        took = build(args.data, args.runs)
        marker.touch()
        print(f"logged {args.runs} heuristic table-setting runs in {took:.1f} s")
    settings = Settings(data_dir=args.data / "kb-data", _env_file=None, progress=False)
    engine = Engine(Memory(settings))
    t0 = time.perf_counter()
    logged = extract_logged_attempts(engine)
    t1 = time.perf_counter()
    models = args.data / "models"
    shutil.rmtree(models, ignore_errors=True)
    store = ModelStore(models)
    changed = store.update([a.attempt for a in logged], grasp_records=[a.attempt for a in logged
                                                                        if a.phase == "fetch"])
    t2 = time.perf_counter()
    print(f"features: {len(logged)} attempts from {args.runs} episodes in {(t1 - t0) * 1000:.0f} ms; "
          f"training: {len(changed)} models in {(t2 - t1) * 1000:.0f} ms")
    engine.learned = LearnedAnswers(models)
    cases = [
        ("grasp", dict(object_pose=CUP, base_pose=HERE, arm="right")),
        ("base_location_for_grasping", dict(object_pose=CUP, base_pose=HERE, arm="right", grasp="top")),
        ("base_location_for_placing", dict(target_pose=TABLE_SPOT, base_pose=HERE, arm="right", grasp="top")),
    ]
    worst = 0.0
    print(f"{'parameter':32s} {'median ms':>9s} {'p90 ms':>7s} candidates")
    for parameter, opts in cases:
        times, n = [], 0
        for i in range(args.repeat):
            t = time.perf_counter()
            n = len(motion_parameter(engine, parameter, "cup", "robot_similar", source="learned", seed=i, **opts))
            times.append((time.perf_counter() - t) * 1000)
        times.sort()
        med = statistics.median(times)
        if parameter.startswith("base"):
            worst = max(worst, med)
        print(f"{parameter:32s} {med:9.2f} {times[int(0.9 * (len(times) - 1))]:7.2f} {n}")
    print(f"learned base-location query, worst median {worst:.2f} ms (target ≤ {TARGET_MS:.0f} ms): "
          f"{ok(worst <= TARGET_MS)}")
    engine.close()


if __name__ == "__main__":
    main()
