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
   peak resident memory. The join runs after the heap's collapse into huge pages has ended
   (``queries/_hugepages.py``); ``--small-pages-too`` reopens both memories once more without it.
3. **more reopens** (``--reopens``, default 3 in all): Memory + Engine alone, each memory in
   turn, so that the reopen's figure is a median, not one draw of the machine's speed. With
   ``--compact`` the large memory's snapshot (``kb compact``, queries/snapshot.py) is built
   first, and each round also reopens it from its episode files alone (the snapshot moved aside).
4. **the join, alternating**: both processes stay open, and ``--repeat`` rounds run the join once
   in each, one after the other, so that the machine's speed, which drifts within seconds, hits
   both memories alike; the target is on the median of the rounds' ratios. (Each process's own
   runs of step 2, one process after the other, are printed beside it.)

For the base memory, step 1 is also run the way the previous version did it (rdflib graphs,
plain ``qcompile/1``): the cold reopen's own baseline. Every figure is printed beside its
baseline from the same run, with the load average.

With ``--profile`` it only prints where a reopen of ``--dir`` spends its time (per stage) and what
the first in-engine run of the verbatim query costs beyond the second (the just-in-time indexes),
with the indexes built at open and without.

Usage: python bench/bench_growth.py [--dir /tmp/growth900] [--base-dir /tmp/growth90]
       [--skip-first-open] [--small-pages-too] [--repeat 20] [--calls 20000] [--reopens 3] [--compact]
       [--json out.json] [--profile]
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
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
import queries._prolog_thread as P
from queries.engine import Engine
from queries import _plterm as pt
from bench.bench_query import VERBATIM
P.HUGE_PAGES_AFTER_LOAD = {huge!r}
t_import, c_import = time.perf_counter(), time.process_time()
mem = Memory(Settings(data_dir={dir!r}, _env_file=None))
eng = Engine(mem)
t_open, c_open = time.perf_counter(), time.process_time()
try:
    first = dict(solutions=len(eng.query(VERBATIM)), error=None)
except QueryLimitExceeded as e:
    first = dict(solutions=0, error=str(e).split(" (in goal")[0])
t_first, c_first = time.perf_counter(), time.process_time()
from queries._hugepages import join_collapse
join_collapse()  # the heap's collapse into huge pages, if still running
huge_wait = time.perf_counter() - t_first
eng.raw(f"use_module({{pt.atom({root!r} + '/bench/bench_kb.pl')}})")
rj = eng.raw(f"term_string(G, {{pt.string(VERBATIM)}}), kb_plan:kb_plan(G, P), statistics(cputime, C0), "
             f"bench_kb:bench_goal(user:P, {repeat}, Count, Times, Inf), statistics(cputime, C1), Cpu is C1 - C0")[0]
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
huge = int(open("/proc/self/smaps_rollup").read().split("AnonHugePages:")[1].split()[0]) * 1024
print("RESULT " + json.dumps(dict(
    imports_s=t_import - t_start, reopen_s=t_open - t_import, snapshot=eng._pt.snapshot is not None,
    first_query_s=t_first - t_open, first_query=first,
    reopen_cpu_s=c_open - c_import, huge_pages_wait_s=huge_wait, huge_page_bytes=huge, first_query_cpu_s=c_first - c_open, service_peak_rss_bytes=rss_service,
    time_limit_s=float(mem.settings.query_time_limit),
    join_median_ms=statistics.median(join), join_cpu_ms=float(rj["Cpu"]) * 1000 / ({repeat} + 2), join_solutions=int(rj["Count"]),
    pose_median_us=statistics.median(pose), pose_p90_us=float(np.percentile(pose, 90)), pose_failures=int(r["Fails"]),
    py_median_us=statistics.median(py), py_p90_us=float(np.percentile(py, 90)),
    peak_rss_bytes=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024, rss_bytes=rss_now)), flush=True)
# Then one run of the join for each line "join" (the other memory's process runs its own in turn).
eng.raw(f"term_string(G, {{pt.string(VERBATIM)}}), kb_plan:kb_plan(G, P), nb_setval(bench_join, P)")
for line in sys.stdin:
    if line.strip() != "join":
        break
    r = eng.raw("nb_getval(bench_join, P), statistics(cputime, C0), get_time(T0), aggregate_all(count, user:P, _), "
                "get_time(T1), statistics(cputime, C1), Ms is (T1 - T0) * 1000, Cpu is (C1 - C0) * 1000")[0]
    print(f"JOIN {{float(r['Ms'])}} {{float(r['Cpu'])}}", flush=True)
"""

REOPEN_ONLY = r"""
import json, sys, time
sys.path.insert(0, {root!r})
from kb.settings import Settings
from kb.memory import Memory
from queries.engine import Engine
t0, c0 = time.perf_counter(), time.process_time()
eng = Engine(Memory(Settings(data_dir={dir!r}, _env_file=None)))
print("RESULT " + json.dumps(dict(reopen_s=time.perf_counter() - t0, reopen_cpu_s=time.process_time() - c0,
                                  snapshot=eng._pt.snapshot is not None)), flush=True)
"""

COMPACT = r"""
import json, sys, time
sys.path.insert(0, {root!r})
from kb.memory import Memory
from kb.settings import Settings
from queries.mirror import Mirror
from queries.snapshot import build
files = Mirror(Memory(Settings(data_dir={dir!r}, _env_file=None))).files()[1:]
t0 = time.perf_counter()
snap = build(files[0].parent, files)
print("RESULT " + json.dumps(dict(compact_s=time.perf_counter() - t0, files=len(snap.covers))), flush=True)
"""

PROFILE = r"""
import json, sys, time
sys.path.insert(0, {root!r})
import queries._prolog_thread as P
from kb.memory import Memory
from kb.settings import Settings
from queries import _native, _plterm as pt, engine as E, mirror as M
from bench.bench_query import VERBATIM
P.INDEX_AT_OPEN = {index!r}
stages = {{}}
def timed(owner, name, label):
    f = getattr(owner, name)
    def g(*a, **k):
        w, c = time.perf_counter(), time.thread_time()
        try:
            return f(*a, **k)
        finally:
            x = stages.setdefault(label, [0.0, 0.0])
            x[0] += time.perf_counter() - w; x[1] += time.thread_time() - c
    setattr(owner, name, g)
timed(M.Mirror, "files", "fact files checked (Mirror.files)")
timed(P, "qlf_is_fresh", ".qlf checksums checked")
timed(Memory, "_read_poses", "pose columns opened (background thread)")
timed(_native.NativePoses, "register", "pose tracks registered in C")
once = P._PrologThread.once
def traced(self, goal):
    w, c = time.perf_counter(), time.thread_time()
    try:
        return once(self, goal)
    finally:
        x = stages.setdefault("facts loaded (kb_load_fact_parts/3)" if "kb_load_fact_parts" in goal else "other Prolog goals", [0.0, 0.0])
        x[0] += time.perf_counter() - w; x[1] += time.thread_time() - c
P._PrologThread.once = traced
w0, c0 = time.perf_counter(), time.process_time()
mem = Memory(Settings(data_dir={dir!r}, _env_file=None))
w1 = time.perf_counter()
eng = E.Engine(mem)
w2, c2 = time.perf_counter(), time.process_time()
P._PrologThread.once = once
def cpu(goal):
    return float(eng.raw(f"statistics(process_cputime, C0), ({{goal}}), statistics(process_cputime, C1), C is C1 - C0")[0]["C"])
index = [] if {index!r} else [(g, cpu(f"ignore(kb_facts:{{g}})")) for g in
                               [r["G"].decode() if isinstance(r["G"], bytes) else str(r["G"]) for r in eng.raw("kb_fact_load:fact_index(_, G0), numbervars(G0, 0, _), format(string(G), '~W', [G0, [numbervars(true), quoted(true)]])")]]
goal = f"term_string(G, {{pt.string(VERBATIM)}}), kb_plan:kb_plan(G, P), aggregate_all(count, user:P, _)"
print("RESULT " + json.dumps(dict(memory_s=w1 - w0, engine_s=w2 - w1, process_cpu_s=c2 - c0, stages=stages,
                                  index_cpu_s=index, first_run_cpu_s=cpu(goal), second_run_cpu_s=cpu(goal))))
"""


def profile(data_dir: str) -> None:
    """Print where a reopen of ``data_dir`` and the first in-engine run of the verbatim query spend their time."""
    for index in (False, True):
        r = child(PROFILE.format(root=str(ROOT), dir=data_dir, index=index))
        print(f"indexes built at open: {index}  ({load()})")
        print(f"  Memory() {r['memory_s']:.2f} s, Engine() {r['engine_s']:.2f} s, process CPU {r['process_cpu_s']:.2f} s")
        for label, (w, c) in sorted(r["stages"].items(), key=lambda x: -x[1][0]):
            print(f"  {label:44s} {w:6.2f} s wall {c:6.2f} CPU-s of the calling thread")
        for g, c in r["index_cpu_s"]:
            print(f"  just-in-time index for {g:44s} {c:6.2f} CPU-s")
        print(f"  verbatim query in-engine: first run {r['first_run_cpu_s']:.2f} CPU-s, second {r['second_run_cpu_s']:.2f} CPU-s")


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


class Resident:
    """A fresh Python process running ``code`` that, once it has printed its ``RESULT`` line, runs one
    join for each ``join()`` (the REOPEN code's loop), so that two memories' joins can alternate."""

    def __init__(self, code: str) -> None:
        t0 = time.perf_counter()
        self.err = tempfile.TemporaryFile(mode="w+")  # not a pipe: a child's warnings must not fill it and block it
        self.p = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                  stderr=self.err, text=True, env=dict(os.environ, PYTHONPATH=str(ROOT)))
        assert self.p.stdout is not None
        for line in self.p.stdout:
            if line.startswith("RESULT "):
                self.result: dict[str, Any] = json.loads(line[7:])
                self.result["process_wall_s"] = time.perf_counter() - t0
                return
        self.p.wait()
        self.err.seek(0)
        raise RuntimeError(f"child failed (rc {self.p.returncode}): {self.err.read()[-3000:]}")

    def join(self) -> tuple[float, float]:
        """One run of the verbatim join in the child: wall and CPU ms."""
        assert self.p.stdin is not None and self.p.stdout is not None
        self.p.stdin.write("join\n")
        self.p.stdin.flush()
        _, ms, cpu = self.p.stdout.readline().split()
        return float(ms), float(cpu)

    def close(self) -> None:
        if self.p.stdin is not None:
            self.p.stdin.close()
        try:
            self.p.wait(timeout=60)
        except subprocess.TimeoutExpired:
            self.p.kill()
            self.p.wait()
        self.err.close()


def alternating_joins(base: Resident, big: Resident, rounds: int) -> dict[str, Any]:
    """``rounds`` rounds of one join in each memory's process, one after the other, so that the machine's
    speed, which drifts, hits both alike: the medians and the median of the rounds' ratios."""
    b, g = zip(*[(base.join(), big.join()) for _ in range(rounds)])
    return dict(base_ms=statistics.median(x for x, _ in b), big_ms=statistics.median(x for x, _ in g),
                base_cpu_ms=statistics.median(c for _, c in b), big_cpu_ms=statistics.median(c for _, c in g),
                ratio=statistics.median(y[0] / x[0] for x, y in zip(b, g)), rounds=rounds)


def first_open(data_dir: str, old: bool = False) -> dict[str, Any]:
    return child(FIRST_OPEN.format(root=str(ROOT), dir=data_dir, old=old))


def reopen(data_dir: str, repeat: int, calls: int, huge: bool = True) -> dict[str, Any]:
    return child(REOPEN.format(root=str(ROOT), dir=data_dir, repeat=repeat, calls=calls, huge=huge))


def more_reopens(base_dir: str, big_dir: str, n: int, files_too: bool) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """``n`` more reopens of each memory (Memory + Engine only), alternating between the two; with
    ``files_too`` also ``n`` of the large memory from its episodes' files alone (its snapshot moved aside)."""
    base, big = [], []
    for _ in range(n):
        base.append(child(REOPEN_ONLY.format(root=str(ROOT), dir=base_dir)))
        big.append(child(REOPEN_ONLY.format(root=str(ROOT), dir=big_dir)))
        if files_too:
            big.append(without_snapshot(big_dir, lambda: child(REOPEN_ONLY.format(root=str(ROOT), dir=big_dir))))
    return base, big


def without_snapshot(data_dir: str, fn: Any) -> Any:
    """``fn()`` with the memory's snapshot files moved aside (and back after)."""
    from queries.mirror import SNAPSHOT_PREFIX

    facts = next((Path(data_dir) / "facts").glob("v*"))
    aside = Path(tempfile.mkdtemp(prefix="kb-bench-aside-", dir=data_dir))
    moved = [f.rename(aside / f.name) for f in facts.glob(f"{SNAPSHOT_PREFIX}*")]
    try:
        return fn()
    finally:
        for f in moved:
            f.rename(facts / f.name)
        aside.rmdir()


def reopen_both(base_dir: str, big_dir: str, repeat: int, calls: int) -> tuple[dict[str, Any], dict[str, Any]]:
    """:func:`reopen` of each memory, one after the other, then their joins in alternating rounds."""
    base = Resident(REOPEN.format(root=str(ROOT), dir=base_dir, repeat=repeat, calls=calls, huge=True))
    try:
        big = Resident(REOPEN.format(root=str(ROOT), dir=big_dir, repeat=repeat, calls=calls, huge=True))
        try:
            big.result["alternating"] = alternating_joins(base, big, repeat)
        finally:
            big.close()
    finally:
        base.close()
    return base.result, big.result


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
    if "compact" in big:
        print(f"compaction (kb compact): {big['compact']['compact_s']:.1f} s for {big['compact']['files']} episode files")
    base_walls = [x["reopen_s"] for x in [q, *base.get("reopens", [])]]
    every = [r, *big.get("reopens", [])]
    for used in sorted({bool(x.get("snapshot")) for x in every}, reverse=True):
        rs = [x for x in every if bool(x.get("snapshot")) == used]
        walls, cpus = [x["reopen_s"] for x in rs], [x["reopen_cpu_s"] for x in rs]
        med = statistics.median(walls)
        print(f"reopen (Memory + Engine), {'with the snapshot' if used else 'from the episode files'}, median of "
              f"{len(rs)}, alternating with the base memory's: {med:.2f} s ({', '.join(f'{x:.2f}' for x in walls)} s; "
              f"{', '.join(f'{x:.1f}' for x in cpus)} CPU-s) beside {statistics.median(base_walls):.2f} s "
              f"({', '.join(f'{x:.2f}' for x in base_walls)} s)  [target <= {TARGET_REOPEN_S:g} s: {ok(med <= TARGET_REOPEN_S)}]")
    f = r["first_query"]
    print(f"first verbatim query after opening: {r['first_query_s']:.2f} s ({r['first_query_cpu_s']:.1f} CPU-s), "
          f"{f['solutions']} solutions"
          f"{'' if f['error'] is None else ' FAILED: ' + f['error']} beside {q['first_query_s']:.2f} s "
          f"({q['first_query_cpu_s']:.1f} CPU-s) "
          f"[target: within the {r['time_limit_s']:g} s time limit: {ok(f['error'] is None)}]")
    alt = r["alternating"]
    ratio = alt["ratio"]
    print(f"verbatim join in-engine, {alt['rounds']} alternating rounds (one run in each process a round), medians: "
          f"{alt['big_ms']:.1f} ms ({r['join_solutions']} solutions) beside {alt['base_ms']:.1f} ms ({q['join_solutions']}); "
          f"the rounds' ratio {ratio:.1f}x  [target <= {TARGET_JOIN_RATIO:g}x: {ok(ratio <= TARGET_JOIN_RATIO)}]; "
          f"CPU {alt['big_cpu_ms']:.1f} / {alt['base_cpu_ms']:.1f} ms = {alt['big_cpu_ms'] / alt['base_cpu_ms']:.1f}x")
    print(f"  each process's {alt['rounds']} runs in a window of its own, one after the other: "
          f"{r['join_median_ms']:.1f} / {q['join_median_ms']:.1f} ms = {r['join_median_ms'] / q['join_median_ms']:.1f}x"
          f"; CPU a run (the mean over all runs) {r['join_cpu_ms']:.1f} / {q['join_cpu_ms']:.1f} ms = {r['join_cpu_ms'] / q['join_cpu_ms']:.1f}x"
          f"; heap in huge pages {r['huge_page_bytes'] / 2**30:.2f} / {q['huge_page_bytes'] / 2**30:.2f} GiB "
          f"(the collapse ended {r['huge_pages_wait_s']:.2f} s after the first query)")
    if "small" in big:
        rs, qs = big["small"], base["small"]
        print(f"  the same with the heap left in small pages (the previous way): {rs['join_median_ms']:.1f} ms beside "
              f"{qs['join_median_ms']:.1f} ms = {rs['join_median_ms'] / qs['join_median_ms']:.1f}x (CPU {rs['join_cpu_ms']:.1f} / "
              f"{qs['join_cpu_ms']:.1f} ms = {rs['join_cpu_ms'] / qs['join_cpu_ms']:.1f}x); reopen "
              f"{rs['reopen_s']:.2f} / {qs['reopen_s']:.2f} s, first query {rs['first_query_s']:.2f} / {qs['first_query_s']:.2f} s")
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
    ap.add_argument("--reopens", type=int, default=3, help="reopens of each memory (the first one's process runs the rest)")
    ap.add_argument("--compact", action="store_true",
                    help="build the large memory's snapshot first (kb compact); its reopens then run with it and, "
                         "as many again, from the episode files alone")
    ap.add_argument("--json", help="also write the results to this file")
    ap.add_argument("--small-pages-too", action="store_true",
                    help="also reopen both memories with the heap left in small pages (the join's baseline)")
    ap.add_argument("--profile", action="store_true",
                    help="only profile the reopen of --dir and its first query (indexes built at open or not)")
    a = ap.parse_args()
    if a.profile:
        profile(a.dir)
        return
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
    if a.compact:
        res["big"]["compact"] = child(COMPACT.format(root=str(ROOT), dir=a.dir))
    res["base"]["reopen"], res["big"]["reopen"] = reopen_both(a.base_dir, a.dir, a.repeat, a.calls)
    res["base"]["reopens"], res["big"]["reopens"] = more_reopens(a.base_dir, a.dir, a.reopens - 1, a.compact)
    if a.small_pages_too:
        res["base"]["small"] = reopen(a.base_dir, a.repeat, a.calls, huge=False)
        res["big"]["small"] = reopen(a.dir, a.repeat, a.calls, huge=False)
    print(f"end: {load()}")
    report(res["big"], res["base"])
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
