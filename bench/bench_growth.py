"""Benchmark of growth: a large memory on the embedded store beside the 90-episode one, in one run.

For each memory (``--dir``, default the 900-episode memory of ``bench/synth.py --episodes 900
--samples 65000000``, and ``--base-dir``, the 90-episode benchmark memory) it runs, each in a
fresh Python process:

1. **first open** (unless ``--skip-first-open``): the fact cache deleted, then the work the
   engine does on opening such a memory: write every episode's fact file
   (:meth:`queries.mirror.Mirror.files`) and compile them (:func:`queries.mirror.compile_facts`);
   wall time, and the CPU time of the process and its children.
2. **reopen**: Memory + Engine on the compiled facts (what a restart costs), then at once the
   verbatim object-likely-location query through ``Engine.query()`` under the default limits
   (the first query after opening), then the same query in-engine (``bench_kb:bench_goal``,
   median of ``--repeat``), ``--calls`` random ``actor_pose/4`` calls from Prolog, the same
   lookups as a plain numpy ``searchsorted`` over the same columns in Python, and the process's
   peak resident memory.

For the base memory, step 1 is also run the way the previous version did it (rdflib graphs,
plain ``qcompile/1``): the cold reopen's own baseline. Every figure is printed beside its
baseline from the same run, with the load average.

Usage: python bench/bench_growth.py [--dir /tmp/growth900] [--base-dir /tmp/growth90]
       [--skip-first-open] [--repeat 20] [--calls 20000] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.synth import build_memory, ok  # noqa: E402

TARGET_JOIN_RATIO = 10.0
TARGET_POSE_MEDIAN_US = 20.0
TARGET_POSE_P90_US = 50.0
TARGET_FIRST_OPEN_S = 120.0
TARGET_REOPEN_S = 5.0
TARGET_COLD_BASE_S = 10.0
TARGET_RSS_GB = 3.0

FIRST_OPEN = r"""
import json, os, shutil, sys, time
sys.path.insert(0, {root!r})
from kb.settings import Settings
from kb.memory import Memory
from queries.mirror import Mirror, compile_facts
mem = Memory(Settings(data_dir={dir!r}, _env_file=None))
shutil.rmtree(mem.root / "facts", ignore_errors=True)
c0, t0 = os.times(), time.perf_counter()
mirror = Mirror(mem)
if {old!r}:
    for info in mem.episodes():
        mirror._generate_from_graph(info)
files = mirror.files()
t1 = time.perf_counter()
if {old!r}:
    from bench.bench_growth import qcompile_plainly
    qcompile_plainly(files)
else:
    compile_facts(files)
t2, c2 = time.perf_counter(), os.times()
cpu = (c2.user - c0.user) + (c2.system - c0.system) + (c2.children_user - c0.children_user) + (c2.children_system - c0.children_system)
print("RESULT " + json.dumps(dict(files=len(files), write_s=t1 - t0, compile_s=t2 - t1, first_open_s=t2 - t0, cpu_s=cpu)))
"""

REOPEN = r"""
import json, resource, statistics, sys, time
t_start = time.perf_counter()
sys.path.insert(0, {root!r})
import numpy as np
from kb.errors import QueryLimitExceeded
from kb.settings import Settings
from kb.memory import Memory
from queries.engine import Engine
from queries import _plterm as pt
from bench.bench_query import VERBATIM
t_import, c_import = time.perf_counter(), time.process_time()
mem = Memory(Settings(data_dir={dir!r}, _env_file=None))
eng = Engine(mem)
t_open, c_open = time.perf_counter(), time.process_time()
try:
    first = dict(solutions=len(eng.query(VERBATIM)), error=None)
except QueryLimitExceeded as e:
    first = dict(solutions=0, error=str(e).split(" (in goal")[0])
t_first, c_first = time.perf_counter(), time.process_time()
eng.raw(f"use_module({{pt.atom({root!r} + '/bench/bench_kb.pl')}})")
rj = eng.raw(f"term_string(G, {{pt.string(VERBATIM)}}), kb_plan:kb_plan(G, P), "
             f"bench_kb:bench_goal(user:P, {repeat}, Count, Times, Inf)")[0]
join = [float(x) for x in rj["Times"]]
dur = min(i.end for i in mem.episodes())
r = eng.raw(f"bench_kb:bench_actor_pose({calls}, {{pt.number(dur)}}, 1, Times, Fails)")[0]
pose = [float(x) for x in r["Times"]]
rss_service = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # before the Python baseline's own page touches
# The same kind of lookups in plain Python: numpy searchsorted over the same memory-mapped columns.
rng = np.random.default_rng(1)
tracks = [(i.id, k) for i in mem.episodes() for k in range(len(mem.poses(i.id).tracks))]
py = []
for j in rng.integers(0, len(tracks), {calls}):
    tag, k = tracks[j]
    table = mem.poses(tag)
    t = float(rng.random() * dur)
    a = time.perf_counter()
    lo, hi = int(table.offsets[k]), int(table.offsets[k + 1])
    i = int(np.searchsorted(table.times[lo:hi], t, side="right")) - 1
    pose_row = table.poses[lo + i].tolist() if i >= 0 else None
    py.append((time.perf_counter() - a) * 1e6)
status = open("/proc/self/status").read()
rss_now = int(status.split("VmRSS:")[1].split()[0]) * 1024
print("RESULT " + json.dumps(dict(
    imports_s=t_import - t_start, reopen_s=t_open - t_import, first_query_s=t_first - t_open, first_query=first,
    reopen_cpu_s=c_open - c_import, first_query_cpu_s=c_first - c_open, service_peak_rss_bytes=rss_service,
    time_limit_s=float(mem.settings.query_time_limit),
    join_median_ms=statistics.median(join), join_solutions=int(rj["Count"]),
    pose_median_us=statistics.median(pose), pose_p90_us=float(np.percentile(pose, 90)), pose_failures=int(r["Fails"]),
    py_median_us=statistics.median(py), py_p90_us=float(np.percentile(py, 90)),
    peak_rss_bytes=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024, rss_bytes=rss_now)))
"""


def qcompile_plainly(files: list[Path]) -> None:
    """The previous version's compilation (the baseline): ``qcompile/1`` of each file in one ``swipl``."""
    from queries import _plterm as pt
    from queries.mirror import record_qlf
    kb = pt.atom(str(ROOT / "queries" / "kb.pl"))
    goal = f"use_module({kb}), forall(member(F, [{', '.join(pt.atom(str(f)) for f in files)}]), (qcompile(F), unload_file(F)))"
    subprocess.run(["swipl", "-q", "--nosignals", "-g", goal, "-t", "halt"], check=True, capture_output=True)
    for f in files:
        record_qlf(f, f.with_suffix(".qlf"))


def child(code: str, timeout: float = 3600) -> dict[str, Any]:
    """Run ``code`` in a fresh Python process; its ``RESULT`` line, and the process's wall time."""
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout,
                       env=dict(os.environ, PYTHONPATH=str(ROOT)))
    wall = time.perf_counter() - t0
    line = [x for x in p.stdout.splitlines() if x.startswith("RESULT ")]
    if not line:
        raise RuntimeError(f"child failed (rc {p.returncode}): {p.stdout[-2000:]}{p.stderr[-3000:]}")
    d: dict[str, Any] = json.loads(line[0][7:])
    d["process_wall_s"] = wall
    return d


def first_open(data_dir: str, old: bool = False) -> dict[str, Any]:
    return child(FIRST_OPEN.format(root=str(ROOT), dir=data_dir, old=old))


def reopen(data_dir: str, repeat: int, calls: int) -> dict[str, Any]:
    return child(REOPEN.format(root=str(ROOT), dir=data_dir, repeat=repeat, calls=calls))


def load() -> str:
    return "load average " + " ".join(f"{x:.1f}" for x in os.getloadavg())


def _describe(data_dir: str) -> str:
    stamp = json.loads((Path(data_dir) / "bench-synth.json").read_text())
    st = stamp.get("stats", {})
    return (f"{data_dir}: {st.get('episodes', '?')} episodes, {st.get('triples', 0):,} triples, "
            f"{st.get('samples', 0):,} pose samples")


def report(big: dict[str, Any], base: dict[str, Any]) -> None:
    """Print every figure of the large memory beside the base memory's from the same run."""
    if "open" in big:
        o, b = big["open"], base["open"]
        ob = base.get("open_old")
        print(f"first open (write + compile facts): {o['first_open_s']:.1f} s (write {o['write_s']:.1f} s, compile "
              f"{o['compile_s']:.1f} s, {o['cpu_s']:.0f} CPU-s, {o['files']} files)  beside {b['first_open_s']:.1f} s "
              f"for the base memory  [target <= {TARGET_FIRST_OPEN_S:g} s: {ok(o['first_open_s'] <= TARGET_FIRST_OPEN_S)}]")
        if ob:
            print(f"cold reopen of the base memory (fact cache deleted): {b['first_open_s'] + base['reopen']['reopen_s']:.1f} s"
                  f" ({b['cpu_s']:.0f} CPU-s for the facts) beside {ob['first_open_s'] + base['reopen']['reopen_s']:.1f} s"
                  f" ({ob['cpu_s']:.0f} CPU-s) the previous way (rdflib, plain qcompile)"
                  f"  [target <= {TARGET_COLD_BASE_S:g} s: {ok(b['first_open_s'] + base['reopen']['reopen_s'] <= TARGET_COLD_BASE_S)}]")
    r, q = big["reopen"], base["reopen"]
    print(f"reopen (Memory + Engine): {r['reopen_s']:.2f} s ({r['reopen_cpu_s']:.1f} CPU-s) beside {q['reopen_s']:.2f} s "
          f"({q['reopen_cpu_s']:.1f} CPU-s)  "
          f"[target <= {TARGET_REOPEN_S:g} s: {ok(r['reopen_s'] <= TARGET_REOPEN_S)}]")
    f = r["first_query"]
    print(f"first verbatim query after opening: {r['first_query_s']:.2f} s ({r['first_query_cpu_s']:.1f} CPU-s), "
          f"{f['solutions']} solutions"
          f"{'' if f['error'] is None else ' FAILED: ' + f['error']} beside {q['first_query_s']:.2f} s "
          f"({q['first_query_cpu_s']:.1f} CPU-s) "
          f"[target: within the {r['time_limit_s']:g} s time limit: {ok(f['error'] is None)}]")
    ratio = r["join_median_ms"] / q["join_median_ms"]
    print(f"verbatim join in-engine, median: {r['join_median_ms']:.1f} ms ({r['join_solutions']} solutions) beside "
          f"{q['join_median_ms']:.1f} ms ({q['join_solutions']}) = {ratio:.1f}x  [target <= {TARGET_JOIN_RATIO:g}x: {ok(ratio <= TARGET_JOIN_RATIO)}]")
    print(f"actor_pose/4 from Prolog: median {r['pose_median_us']:.1f} us, p90 {r['pose_p90_us']:.1f} us "
          f"({r['pose_failures']} failures) beside {q['pose_median_us']:.1f} / {q['pose_p90_us']:.1f} us; "
          f"numpy searchsorted in Python, same memory: {r['py_median_us']:.1f} / {r['py_p90_us']:.1f} us  "
          f"[targets <= {TARGET_POSE_MEDIAN_US:g} / {TARGET_POSE_P90_US:g} us: "
          f"{ok(r['pose_median_us'] <= TARGET_POSE_MEDIAN_US and r['pose_p90_us'] <= TARGET_POSE_P90_US)}]")
    gb, gq = r["service_peak_rss_bytes"] / 1e9, q["service_peak_rss_bytes"] / 1e9
    print(f"peak resident memory (open, queries, actor_pose): {gb:.2f} GB beside {gq:.2f} GB (with the Python baseline's "
          f"page touches: {r['peak_rss_bytes'] / 1e9:.2f} GB)  [target <= {TARGET_RSS_GB:g} GB: {ok(gb <= TARGET_RSS_GB)}]")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dir", default="/tmp/growth900", help="the large memory (built if missing)")
    ap.add_argument("--episodes", type=int, default=900)
    ap.add_argument("--samples", type=int, default=65_000_000)
    ap.add_argument("--base-dir", default="/tmp/growth90",
                    help="the 90-episode memory (built if missing; its fact cache is deleted: not a shared one)")
    ap.add_argument("--skip-first-open", action="store_true", help="reuse the compiled facts of both memories")
    ap.add_argument("--repeat", type=int, default=20, help="runs of the in-engine join")
    ap.add_argument("--calls", type=int, default=20_000, help="actor_pose/4 calls")
    ap.add_argument("--json", help="also write the results to this file")
    a = ap.parse_args()
    build_memory(a.base_dir, 90, 6_500_000, 0)
    build_memory(a.dir, a.episodes, a.samples, 0)
    print(_describe(a.dir))
    print(_describe(a.base_dir) + "  (the baseline)")
    res: dict[str, dict[str, Any]] = {"big": {}, "base": {}}
    print(f"start: {load()}")
    if not a.skip_first_open:
        res["base"]["open_old"] = first_open(a.base_dir, old=True)
        res["base"]["open"] = first_open(a.base_dir)
        res["big"]["open"] = first_open(a.dir)
    res["base"]["reopen"] = reopen(a.base_dir, a.repeat, a.calls)
    res["big"]["reopen"] = reopen(a.dir, a.repeat, a.calls)
    print(f"end: {load()}")
    report(res["big"], res["base"])
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
