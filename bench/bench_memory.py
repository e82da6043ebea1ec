"""Benchmark of ingest speed, reopen-after-restart time and peak resident memory.

1. Ingest: generates ``--ingest-episodes`` synthetic episodes (bench/synth.py,
   full per-episode size) into a temporary memory and times Memory.ingest
   (graph to N-Triples, pose columns, fsync, catalog) → pose samples/s.
2. Restart: in a fresh Python subprocess on the cached full memory: new Memory
   + Engine + the verbatim object-likely-location query once; prints the time
   of each step, the whole process wall time, and the peak RSS of that process
   (resource.getrusage ru_maxrss). Run twice: "cold" (the memory's generated
   Prolog fact files removed first, as after an upgrade) and "warm" (the usual
   restart: fact files present).

Usage: python bench/bench_memory.py [--dir /tmp/episodic-kb-bench] [--ingest-episodes 20]
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.synth import add_memory_arguments, build_memory, make_episode, ok  # noqa: E402

TARGET_INGEST = 200_000
TARGET_REOPEN_S = 10.0
TARGET_RSS_GB = 3.0

CHILD = r"""
import json, resource, sys, time
t_start = time.perf_counter()
sys.path.insert(0, {root!r})
from kb.settings import Settings
from kb.memory import Memory
from queries.engine import Engine
from bench.bench_query import VERBATIM
t_import = time.perf_counter()
mem = Memory(Settings(data_dir={dir!r}, _env_file=None))
t_mem = time.perf_counter()
eng = Engine(mem)
t_eng = time.perf_counter()
n = len(eng.query(VERBATIM))
t_q = time.perf_counter()
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
print("RESULT " + json.dumps(dict(imports_s=t_import - t_start, memory_s=t_mem - t_import,
      engine_s=t_eng - t_mem, first_query_s=t_q - t_eng, reopen_s=t_q - t_import,
      solutions=n, peak_rss_bytes=rss)))
"""


def bench_ingest(n: int, samples_per_episode: int, seed: int) -> dict:
    with tempfile.TemporaryDirectory(prefix="kb-ingest-") as d:
        from kb.memory import Memory
        from kb.settings import Settings
        mem = Memory(Settings(data_dir=d, _env_file=None))
        eps = [make_episode(i, samples_per_episode, seed) for i in range(n)]
        samples = sum(len(e.poses) for e in eps)
        t0 = time.perf_counter()
        for e in eps:
            mem.ingest(e)
        dt = time.perf_counter() - t0
    return {"episodes": n, "samples": samples, "seconds": dt, "samples_per_s": samples / dt}


def restart(data_dir: str, cold: bool) -> dict:
    if cold:
        for derived in ("prolog", "facts"):  # fact files: flat (older layout) or per format
            shutil.rmtree(Path(data_dir) / derived, ignore_errors=True)
    code = CHILD.format(root=str(ROOT), dir=str(data_dir))
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=900)
    wall = time.perf_counter() - t0
    line = [x for x in p.stdout.splitlines() if x.startswith("RESULT ")]
    if not line:
        raise RuntimeError(f"restart child failed (rc {p.returncode}): {p.stdout[-2000:]}{p.stderr[-3000:]}")
    d = json.loads(line[0][7:])
    d["process_wall_s"] = wall
    return d


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_memory_arguments(ap)
    ap.add_argument("--ingest-episodes", type=int, default=20)
    ap.add_argument("--json", help="also write the results to this file")
    a = ap.parse_args()
    res: dict = {}
    res["ingest"] = i = bench_ingest(a.ingest_episodes, a.samples // a.episodes, a.seed + 1)
    print(f"ingest: {i['episodes']} episodes, {i['samples']:,} samples in {i['seconds']:.2f} s = "
          f"{i['samples_per_s']:,.0f} samples/s  [target >= {TARGET_INGEST:,}: {ok(i['samples_per_s'] >= TARGET_INGEST)}]")
    build_memory(a.dir, a.episodes, a.samples, a.seed)
    for kind in ("cold", "warm"):
        res[kind] = r = restart(a.dir, cold=(kind == "cold"))
        gb = r["peak_rss_bytes"] / 1e9
        print(f"restart ({kind}): Memory {r['memory_s']:.2f} s + Engine {r['engine_s']:.2f} s + first query "
              f"{r['first_query_s']:.2f} s = {r['reopen_s']:.2f} s ({r['solutions']} solutions; python imports "
              f"{r['imports_s']:.2f} s; process {r['process_wall_s']:.2f} s)  "
              f"[target <= {TARGET_REOPEN_S:g} s: {ok(r['reopen_s'] <= TARGET_REOPEN_S)}]")
        print(f"  peak RSS {gb:.2f} GB  [target <= {TARGET_RSS_GB:g} GB: {ok(gb <= TARGET_RSS_GB)}]")
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
