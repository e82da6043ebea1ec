"""Benchmark of the object-likely-location query and actor_pose/4 over the synthetic memory.

Builds (or reuses) the synthetic memory of bench/synth.py, opens the Engine and
prints:

* the verbatim literature query: in-engine time (Prolog loop over the planned
  goal, wall ms per full enumeration, bench/bench_kb.pl) and end-to-end
  ``Engine.query()`` time (parse, plan, run, every solution as Python dicts), in
  alternating rounds so that the machine's load falls on both alike; their ratio is
  the answer's way out (target <= 1.3);
* the same join without the two actor_pose/4 goals (what rdf_db is compared with);
* the join over SWI's semweb/rdf_db (KnowRob 1.x) in a separate ``swipl``
  process (bench/rdfdb_join.pl) over the N-Triples of every episode + the TBox;
* actor_pose/4 called from Prolog on random actors at random times (µs per call).

Usage: python bench/bench_query.py [--dir /tmp/episodic-kb-bench] [--repeat 50] [--calls 20000]
"""
from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.synth import add_memory_arguments, build_memory, ok  # noqa: E402
from queries import _plterm as pt  # noqa: E402

VERBATIM = (
    "subclass_of(Object, 'bowl'), episode(Episode), occurs(Episode, Event, GraspStart, GraspTime), "
    "type(Event, 'GraspingSomething'), property(Event, 'objectActedOn', Object), "
    "occurs(Episode, TouchEvent, TouchStart, TouchEnd), type(TouchEvent, 'TouchingSituation'), "
    "property(TouchEvent, 'inContact', Object), property(TouchEvent, 'inContact', Surface), "
    "not(Object==Surface), time_between(GraspStart, TouchStart, TouchEnd), "
    "actor_pose(Episode, Object, GraspStart, ObjectPose), actor_pose(Episode, Surface, GraspStart, SurfPose)"
)
#: The verbatim query without the two pose lookups (the symbolic join alone).
JOIN_ONLY = VERBATIM.rsplit(", actor_pose(Episode, Object", 1)[0]

TARGET_QUERY_MS = 25.0
TARGET_POSE_US = 50.0
TARGET_WAY_OUT = 1.3


def cpu_s(pid: int) -> float:
    """CPU seconds process ``pid`` has run so far, all its threads (``/proc/<pid>/task/*/schedstat``, ns)."""
    total = 0
    for task in Path(f"/proc/{pid}/task").iterdir():
        try:
            total += int((task / "schedstat").read_text().split()[0])
        except (OSError, ValueError, IndexError):  # a thread that ended meanwhile
            pass
    return total / 1e9


def pct(xs, q: float) -> float:
    return float(np.percentile(np.asarray(xs, dtype=float), q))


def _num(v) -> float:
    return float(v)


def in_engine(engine, text: str, repeat: int, plan: bool = True) -> dict:
    """Time ``text`` (planned, as Engine.query plans it) in a Prolog loop."""
    goal = (f"term_string(G, {pt.string(text)}), "
            + ("kb_plan:kb_plan(G, P), " if plan else "P = G, ")
            + f"bench_kb:bench_goal(user:P, {int(repeat)}, Count, Times, Inf)")
    r = engine.raw(goal)[0]
    ts = [_num(x) for x in r["Times"]]
    return {"count": int(r["Count"]), "median_ms": statistics.median(ts), "p90_ms": pct(ts, 90),
            "min_ms": min(ts), "inferences": int(r["Inf"])}


def side_by_side(engine, text: str, rounds: int) -> tuple[dict, dict]:
    """In-engine and Engine.query() of ``text``, one run of each a round: (in-engine, end-to-end) stats.

    Each also with the CPU the process used (``cpu_median_ms``: all its threads, less disturbed by
    the machine's load than the wall time).
    """
    engine.raw(f"term_string(G, {pt.string(text)}), kb_plan:kb_plan(G, P), nb_setval(bench_planned, P)")
    goal = ("nb_getval(bench_planned, P), get_time(T0), aggregate_all(count, user:P, Count), get_time(T1), "
            "Ms is (T1 - T0) * 1000")
    me = os.getpid()
    inside, outside, cpu_in, cpu_out, n_in, n_out = [], [], [], [], 0, 0
    engine.query(text)  # warm-up
    engine.raw(goal)
    for _ in range(rounds):
        c0 = cpu_s(me)
        r = engine.raw(goal)[0]
        c1 = cpu_s(me)
        inside.append(_num(r["Ms"]))
        n_in = int(r["Count"])
        t0 = time.perf_counter()
        n_out = len(engine.query(text))
        outside.append((time.perf_counter() - t0) * 1000)
        cpu_in.append((c1 - c0) * 1000)
        cpu_out.append((cpu_s(me) - c1) * 1000)

    def stats(ts, cpu, n):
        return {"count": n, "median_ms": statistics.median(ts), "p90_ms": pct(ts, 90), "min_ms": min(ts),
                "cpu_median_ms": statistics.median(cpu)}
    return stats(inside, cpu_in, n_in), stats(outside, cpu_out, n_out)


def end_to_end(engine, text: str, repeat: int) -> dict:
    ts, n = [], 0
    for _ in range(repeat):
        t0 = time.perf_counter()
        n = len(engine.query(text))
        ts.append((time.perf_counter() - t0) * 1000)
    return {"count": n, "median_ms": statistics.median(ts), "p90_ms": pct(ts, 90), "min_ms": min(ts)}


def export_ntriples(memory, out: Path) -> Path:
    """One .nt file per episode plus the TBox; reused when the catalog did not change."""
    from ontology import load_tbox
    stamp = json.dumps(sorted((i.id, i.version) for i in memory.episodes()))
    sf = out / "stamp.json"
    if sf.exists() and sf.read_text() == stamp:
        return out
    out.mkdir(parents=True, exist_ok=True)
    for f in out.glob("*.nt"):
        f.unlink()
    load_tbox().serialize(destination=str(out / "000-tbox.nt"), format="nt", encoding="utf-8")
    for info in memory.episodes():
        memory.graph(info.id).serialize(destination=str(out / f"{info.id}.nt"), format="nt", encoding="utf-8")
    sf.write_text(stamp)
    return out


def rdfdb(nt_dir: Path, repeat: int) -> dict:
    t0 = time.perf_counter()
    p = subprocess.run(["swipl", str(ROOT / "bench" / "rdfdb_join.pl"), str(nt_dir), str(repeat)],
                       capture_output=True, text=True, timeout=600)
    wall = time.perf_counter() - t0
    m = re.search(r"RESULT (.*)", p.stdout)
    if not m:
        raise RuntimeError(f"rdfdb_join.pl failed (rc {p.returncode}): {p.stdout[-2000:]} {p.stderr[-2000:]}")
    d = {k: float(v) for k, v in (kv.split("=") for kv in m.group(1).split())}
    d["process_s"] = wall
    return d


def actor_pose_loop(engine, calls: int, duration: float, seed: int = 1) -> dict:
    r = engine.raw(f"bench_kb:bench_actor_pose({int(calls)}, {pt.number(duration)}, {seed}, Times, Fails)")[0]
    us = [_num(x) for x in r["Times"]]
    return {"calls": calls, "failures": int(r["Fails"]), "median_us": statistics.median(us),
            "p90_us": pct(us, 90), "mean_us": float(np.mean(us))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_memory_arguments(ap)
    ap.add_argument("--repeat", type=int, default=50, help="runs of each query")
    ap.add_argument("--calls", type=int, default=20_000, help="actor_pose/4 calls")
    ap.add_argument("--json", help="also write the results to this file")
    a = ap.parse_args()

    from queries.engine import Engine
    st: dict = {}
    mem = build_memory(a.dir, a.episodes, a.samples, a.seed, stats=st)
    infos = mem.episodes()
    print(f"memory {a.dir}: {len(infos)} episodes, {sum(i.triples for i in infos):,} triples, "
          f"{sum(i.events for i in infos):,} events, {sum(i.samples for i in infos):,} pose samples "
          f"({'reused' if st.get('reused') else 'built'})")
    t0 = time.perf_counter()
    engine = Engine(mem)
    print(f"engine ready in {time.perf_counter() - t0:.2f} s")
    engine.raw(f"use_module({pt.atom(str(ROOT / 'bench' / 'bench_kb.pl'))})")
    res: dict = {}
    try:
        res["verbatim_in_engine"] = v = in_engine(engine, VERBATIM, a.repeat)
        print(f"verbatim query, in-engine (planned):  median {v['median_ms']:.2f} ms  p90 {v['p90_ms']:.2f} ms  "
              f"solutions {v['count']}  inferences/run {v['inferences']:,}  "
              f"[target <= {TARGET_QUERY_MS:g} ms: {ok(v['median_ms'] <= TARGET_QUERY_MS)}]")
        vi, e = side_by_side(engine, VERBATIM, max(5, a.repeat // 2))
        res["verbatim_side_by_side"] = {"in_engine": vi, "engine_query": e}
        ratio = e["median_ms"] / vi["median_ms"]
        print(f"verbatim query, side by side ({max(5, a.repeat // 2)} rounds, load average {os.getloadavg()[0]:.1f}): "
              f"in-engine {vi['median_ms']:.2f} ms, Engine.query() {e['median_ms']:.2f} ms (p90 {e['p90_ms']:.2f}), "
              f"solutions {e['count']}; Engine.query() / in-engine = {ratio:.2f}  "
              f"[target <= {TARGET_WAY_OUT:g}: {ok(ratio <= TARGET_WAY_OUT)}]; CPU {vi['cpu_median_ms']:.2f} / "
              f"{e['cpu_median_ms']:.2f} ms = {e['cpu_median_ms'] / vi['cpu_median_ms']:.2f}")
        res["join_in_engine"] = j = in_engine(engine, JOIN_ONLY, a.repeat)
        print(f"join without actor_pose, in-engine:   median {j['median_ms']:.2f} ms  p90 {j['p90_ms']:.2f} ms  "
              f"solutions {j['count']}  inferences/run {j['inferences']:,}")
        nt = export_ntriples(mem, Path(a.dir + "-nt"))
        res["rdfdb"] = r = rdfdb(nt, a.repeat)
        print(f"join over semweb/rdf_db (KnowRob 1.x): median {r['median_ms']:.2f} ms  p90 {r['p90_ms']:.2f} ms  "
              f"solutions {int(r['solutions'])}  inferences/run {int(r['inferences']):,}  "
              f"(rdf_load {r['load_s']:.2f} s, {int(r['triples']):,} triples)")
        print(f"  side by side (join only): kb facts {j['median_ms']:.2f} ms  vs  rdf_db {r['median_ms']:.2f} ms"
              f"  (rdf_db / kb facts = {r['median_ms'] / j['median_ms']:.2f})")
        dur = min(i.end for i in infos)
        res["actor_pose"] = p = actor_pose_loop(engine, a.calls, dur)
        print(f"actor_pose/4 from Prolog ({p['calls']:,} random calls): median {p['median_us']:.1f} us  "
              f"p90 {p['p90_us']:.1f} us  mean {p['mean_us']:.1f} us  failures {p['failures']}  "
              f"[target <= {TARGET_POSE_US:g} us: {ok(p['median_us'] <= TARGET_POSE_US)}]")
    finally:
        engine.close()
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
