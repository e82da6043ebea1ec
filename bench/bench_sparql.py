"""Benchmark: the seed's object-likely-location join in SPARQL (pyoxigraph) beside Prolog.

Over the 90-episode synthetic memory of bench/synth.py (the one bench_query.py uses), prints:

* the time to build the SPARQL store from the catalog (what a worker does on start);
* the join in SPARQL: the query alone (iterating the solutions) and with the JSON of the
  answer (what /api/sparql returns);
* the same join in Prolog (the verbatim query without its two actor_pose/4 goals): in the
  engine (a Prolog loop, bench/bench_kb.pl) and end to end (``Engine.query()``);
* and checks that both give the same set of bindings.

Usage: python bench/bench_sparql.py [--dir /tmp/episodic-kb-bench] [--repeat 20]
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.bench_query import JOIN_ONLY, end_to_end, in_engine  # noqa: E402
from bench.synth import add_memory_arguments, build_memory, ok  # noqa: E402
from queries import _plterm as pt  # noqa: E402

VARS = ["Object", "Episode", "Event", "GraspStart", "GraspTime", "TouchEvent", "TouchStart", "TouchEnd", "Surface"]
#: JOIN_ONLY in SPARQL: each episode's named graph, the TBox's subclasses in the default graph,
#: times from the `timepoint_<sec>` IRIs, inclusive at both ends as time_between/3.
SPARQL_JOIN = """
SELECT DISTINCT ?Object ?Episode ?Event ?GraspStart ?GraspTime ?TouchEvent ?TouchStart ?TouchEnd ?Surface
WHERE {
  GRAPH ?g {
    ?Episode knowrob:subAction ?Event .
    ?Event a ?gt ; knowrob:objectActedOn ?Object ; knowrob:startTime ?gs ; knowrob:endTime ?ge .
    ?Object a ?ot .
    ?Episode knowrob:subAction ?TouchEvent .
    ?TouchEvent a ?tt ; knowrob:inContact ?Object, ?Surface ; knowrob:startTime ?ts ; knowrob:endTime ?te .
    FILTER(?Object != ?Surface)
  }
  ?gt rdfs:subClassOf* knowrob:GraspingSomething .
  ?tt rdfs:subClassOf* knowrob:TouchingSituation .
  ?ot rdfs:subClassOf* knowrob:Bowl .
  BIND(xsd:double(STRAFTER(STR(?gs), "timepoint_")) AS ?GraspStart)
  BIND(xsd:double(STRAFTER(STR(?ge), "timepoint_")) AS ?GraspTime)
  BIND(xsd:double(STRAFTER(STR(?ts), "timepoint_")) AS ?TouchStart)
  BIND(xsd:double(STRAFTER(STR(?te), "timepoint_")) AS ?TouchEnd)
  FILTER(?TouchStart <= ?GraspStart && ?GraspStart <= ?TouchEnd)
}"""
_NUMERIC = {"GraspStart", "GraspTime", "TouchStart", "TouchEnd"}


def _key(row: dict) -> tuple:
    return tuple(float(row[v]) if v in _NUMERIC else row[v] for v in VARS)


def timed(fn, repeat: int) -> tuple[float, object]:
    """Median wall milliseconds of ``repeat`` calls of ``fn`` and its last result."""
    ts, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        ts.append((time.perf_counter() - t0) * 1000)
    return statistics.median(ts), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_memory_arguments(ap)
    ap.add_argument("--repeat", type=int, default=20, help="runs of each query")
    a = ap.parse_args()

    from kb.sparql import SparqlOptions, SparqlStore, snapshot
    from queries.engine import Engine

    mem = build_memory(a.dir, a.episodes, a.samples, a.seed)
    t0 = time.perf_counter()
    store = SparqlStore()
    store.sync(snapshot(mem))
    print(f"SPARQL store from the catalog: {time.perf_counter() - t0:.2f} s, {len(store):,} quads "
          f"({len(store.loaded)} episode graphs + the TBox)")
    opts = SparqlOptions(max_solutions=10**9, max_bytes=1 << 40)
    raw_ms, n = timed(lambda: sum(1 for _ in store.query(SPARQL_JOIN)), a.repeat)
    json_ms, answer = timed(lambda: store.answer(SPARQL_JOIN, opts), a.repeat)
    rows = [{k: v["value"] for k, v in b.items()} for b in json.loads(answer.body)["results"]["bindings"]]
    print(f"join in SPARQL (pyoxigraph):   query {raw_ms:.1f} ms, with the JSON answer {json_ms:.1f} ms  "
          f"solutions {n}")

    engine = Engine(mem)
    try:
        engine.raw(f"use_module({pt.atom(str(ROOT / 'bench' / 'bench_kb.pl'))})")
        pl = in_engine(engine, JOIN_ONLY, a.repeat)
        e2e = end_to_end(engine, JOIN_ONLY, max(3, a.repeat // 4))
        prolog = engine.query(JOIN_ONLY, limit=10**6)
    finally:
        engine.close()
    print(f"join in Prolog (kb facts):     in-engine {pl['median_ms']:.1f} ms, Engine.query() "
          f"{e2e['median_ms']:.1f} ms  solutions {pl['count']}")
    same = {_key(r) for r in rows} == {_key(r) for r in prolog}
    print(f"  side by side: SPARQL / Prolog in-engine = {raw_ms / pl['median_ms']:.1f}x; "
          f"same bindings ({len({_key(r) for r in rows})} distinct): {ok(same)}")
    if not same:
        raise SystemExit("SPARQL and Prolog answers differ")


if __name__ == "__main__":
    main()
