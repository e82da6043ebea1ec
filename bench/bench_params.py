"""Benchmark of the seven motion-parameter queries over the 3Var batch (90 VR episodes).

Generates the batch with the simulated demonstrator (cached under --dir), ingests it with
the robot's two kitchens into a bench memory (cached too), then times every parameter for
bowl, cup and spoon in the robot_similar kitchen, per source:

* in-engine: ``motion_parameter/4`` in a Prolog loop (ms per call, median over --repeat);
* end to end: ``queries.params.motion_parameter()`` from Python (goal text, engine thread,
  JSON of the candidates).

Usage: python bench/bench_params.py [--dir /tmp/episodic-kb-bench] [--repeat 21] [--batch 3Var]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.synth import ok  # noqa: E402

TARGET_MS = 20.0
OBJECTS = ("bowl", "cup", "spoon")


def build(dir_: Path, batch: str) -> "object":
    from kb.memory import Memory
    from kb.readers import discover, read_episode
    from kb.settings import Settings
    from sim.vr.batches import generate_batch
    from sim.vr.kitchens import KITCHENS, write_kitchen_map

    logs = dir_ / "demo-logs"
    stamp = logs / f".{batch}.done"
    if not stamp.exists():
        t0 = time.perf_counter()
        generate_batch(batch, logs, seed=0, jobs=2)
        stamp.touch()
        print(f"generated {batch} in {time.perf_counter() - t0:.1f} s")
    data = dir_ / f"params-{batch}"
    memory = Memory(Settings(data_dir=data, _env_file=None, progress=False))
    if not (data / f".{batch}.ingested").exists():
        t0 = time.perf_counter()
        maps = [write_kitchen_map(KITCHENS[k], logs / "kitchens") for k in ("robot_similar", "robot_modified")]
        for src in discover([logs / batch, *maps]):
            memory.ingest(read_episode(src))
        (data / f".{batch}.ingested").touch()
        print(f"ingested {len(memory.episodes())} episodes/environments in {time.perf_counter() - t0:.1f} s")
    return memory


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dir", type=Path, default=Path("/tmp/episodic-kb-bench"))
    ap.add_argument("--batch", default="3Var")
    ap.add_argument("--repeat", type=int, default=21)
    ap.add_argument("--env", default="robot_similar")
    args = ap.parse_args()

    from queries.engine import Engine
    from queries.params import PARAMETERS, motion_parameter, parameter_goal

    memory = build(args.dir, args.batch)
    t0 = time.perf_counter()
    engine = Engine(memory)
    print(f"engine ready in {time.perf_counter() - t0:.2f} s over {len(memory.episodes())} entries")
    worst = 0.0
    print(f"{'parameter':32s} {'source':10s} " + " ".join(f"{o:>16s}" for o in OBJECTS) + "   (median ms in-engine / end-to-end, #cands)")
    for source in ("vr", "heuristics"):
        for p in PARAMETERS:
            cells = []
            for o in OBJECTS:
                goal = parameter_goal(p, o, args.env, source=source)
                loop = (f"numlist(1, {args.repeat}, Ns), findall(T, (member(_, Ns), statistics(cputime, _), "
                        f"get_time(T0), once(({goal})), get_time(T1), T is (T1 - T0) * 1000), Ts)")
                ts = engine.raw(loop)[0]["Ts"]
                wall = []
                for _ in range(args.repeat):
                    t = time.perf_counter()
                    cands = motion_parameter(engine, p, o, args.env, source=source)
                    wall.append((time.perf_counter() - t) * 1000)
                m_in, m_e2e = statistics.median(ts), statistics.median(wall)
                worst = max(worst, m_e2e)
                cells.append(f"{m_in:6.2f}/{m_e2e:6.2f} {len(cands):3d}")
            print(f"{p:32s} {source:10s} " + " ".join(f"{c:>16s}" for c in cells))
    print(f"worst median end to end: {worst:.2f} ms  (target <= {TARGET_MS:.0f} ms) {ok(worst <= TARGET_MS)}")
    engine.close()


if __name__ == "__main__":
    main()
