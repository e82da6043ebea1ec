"""Load check of the HTTP service: concurrent clients over loopback against `kb serve`.

Starts the real service (``kb serve`` in a subprocess, on a free 127.0.0.1 port) over the
synthetic 90-episode memory of bench/synth.py (or, with ``--small``, the real RobCoG logs
in tests/data), measures the verbatim object-likely-location query alone, then runs
``--clients`` threads (httpx, one connection each) for ``--seconds`` sending a mix of
simple queries and the verbatim join query, closing every query that has more solutions.
Prints requests, errors, throughput and p50/p99 latency per kind against the targets.

The verbatim query alone is timed in rounds, side by side in the same run: in the engine
(a Prolog loop over the planned goal, in an Engine this script opens over the same data
dir), through ``Engine.query()`` there, and through HTTP as JSON and as CBOR
(``Accept: application/cbor``), each with two clients (httpx, and the standard library's
http.client, whose own share of a request is smaller); HTTP / in-engine and Engine.query() /
in-engine are the way-out ratios (targets <= 1.5 and <= 1.3). With ``--workers 2`` the mixed load runs against
one process and against ``kb serve --workers 2`` in alternating rounds (target: >= 1.5 x the
throughput, 0 errors). The load comes from wrk when it is installed (bench/http_load.py), else
from Python client threads; each client sends its own X-KB-Client unless ``--one-client``.

Usage: python bench/bench_http.py [--dir /tmp/episodic-kb-bench] [--small] [--seconds 30]
                                  [--clients 8] [--join-every 10] [--rounds 15] [--workers 2]
                                  [--load-rounds 3] [--generator auto|wrk|python] [--one-client]
                                  [--json out.json]
"""
from __future__ import annotations

import argparse
import http.client
import json
import os
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

import httpx
import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench import http_load  # noqa: E402
from bench.http_clients import one_query, one_query_stdlib  # noqa: E402
from bench.bench_query import cpu_s  # noqa: E402

QUESTIONS = ROOT / "server" / "questions.yaml"
SIMPLE = {
    "episode": ("episode(E)", 10),
    "occurs": ("occurs(E, Ev, S, T)", 10),
    "type_bowl": ("type(X, 'Bowl')", 10),
}
TARGET_SIMPLE_QPS = 500.0
TARGET_HTTP_RATIO = 1.5
TARGET_ENGINE_RATIO = 1.3
TARGET_WORKERS_GAIN = 1.5


def verbatim_query() -> str:
    for q in yaml.safe_load(QUESTIONS.read_text())["questions"]:
        if q["id"] == "object-likely-location-poses":
            return q["query"]
    raise SystemExit("object-likely-location-poses is missing from server/questions.yaml")


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def small_memory() -> Path:
    from kb.memory import Memory
    from kb.readers import discover, read_episode
    from kb.settings import Settings

    data = Path(tempfile.mkdtemp(prefix="kb-bench-http-")) / "kb-data"
    mem = Memory(Settings(data_dir=data, _env_file=None))
    for src in discover([ROOT / "tests" / "data" / "robcog-2016", ROOT / "tests" / "data" / "robcog-rvys"]):
        mem.ingest(read_episode(src))
    return data


def start_service(data_dir: Path, port: int, log: Path, workers: int = 1) -> subprocess.Popen:
    env = {**os.environ, "KB_DATA_DIR": str(data_dir), "PYTHONPATH": str(ROOT)}
    cmd = [sys.executable, "-c", "import sys; from server.cli import main; sys.argv[0] = 'kb'; main()",
           "serve", "--host", "127.0.0.1", "--port", str(port), "--workers", str(workers)]
    with log.open("w") as out:
        return subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT)


def wait_ready(base: str, proc: subprocess.Popen, timeout: float = 180.0) -> float:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if proc.poll() is not None:
            raise SystemExit(f"the service exited with {proc.returncode} before answering")
        try:
            if httpx.get(f"{base}/api/health", timeout=2.0).status_code == 200:
                return time.monotonic() - t0
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    raise SystemExit(f"the service did not answer within {timeout:.0f} s")


def pct_ms(xs: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(xs), q) * 1000.0) if xs else float("nan")


def run_load(base: str, verbatim: str, seconds: float, clients: int, join_every: int,
             client_ids: bool = False) -> dict:
    """The mix from ``clients`` Python threads (one httpx.Client each; ``client_ids``: each its own X-KB-Client)."""
    lat: dict[str, list[float]] = defaultdict(list)
    errors: dict[str, int] = defaultdict(int)
    lock = threading.Lock()
    start = threading.Barrier(clients + 1)
    stop_at = [0.0]
    kinds = list(SIMPLE)

    def worker(k: int) -> None:
        local: dict[str, list[float]] = defaultdict(list)
        errs: dict[str, int] = defaultdict(int)
        headers = {"X-KB-Client": f"bench-{k}"} if client_ids else None
        with httpx.Client(base_url=base, timeout=60.0, headers=headers) as c:
            start.wait()
            i = k
            while time.perf_counter() < stop_at[0]:
                if join_every and i % join_every == join_every - 1:
                    kind, text, limit = "verbatim", verbatim, 1000
                else:
                    kind = kinds[i % len(kinds)]
                    text, limit = SIMPLE[kind]
                i += 1
                try:
                    ok, dt, _n, close = one_query(c, text, limit)
                except httpx.HTTPError:
                    errs[kind] += 1
                    continue
                local[kind].append(dt)
                if close is not None:
                    local["close"].append(close)
                if not ok:
                    errs[kind] += 1
        with lock:
            for key, v in local.items():
                lat[key].extend(v)
            for key, v in errs.items():
                errors[key] += v

    threads = [threading.Thread(target=worker, args=(k,), daemon=True) for k in range(clients)]
    for t in threads:
        t.start()
    t0 = time.perf_counter()
    stop_at[0] = t0 + seconds
    start.wait()
    for t in threads:
        t.join(timeout=seconds + 120)
    wall = time.perf_counter() - t0
    return {"wall_s": wall, "latency": dict(lat), "errors": dict(errors)}


def _arguments() -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dir", default="/tmp/episodic-kb-bench", help="synthetic memory (built or reused)")
    ap.add_argument("--small", action="store_true", help="the real logs in tests/data instead (quick run)")
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--clients", type=int, default=8)
    ap.add_argument("--join-every", type=int, default=10, help="one verbatim join per N requests of a client (0: none)")
    ap.add_argument("--rounds", type=int, default=15, help="rounds of the verbatim query alone, each way once a round")
    ap.add_argument("--workers", type=int, default=1, help="also run the load against kb serve --workers N")
    ap.add_argument("--generator", choices=["auto", "wrk", "python"], default="auto",
                    help="the load's clients: wrk (bench/wrk_mix.lua; auto: if installed) or Python threads")
    ap.add_argument("--one-client", action="store_true",
                    help="the load's clients are one client to the service (its caps hold for all): the Python "
                         "clients send no X-KB-Client, wrk's all the same one")
    ap.add_argument("--load-rounds", type=int, default=3,
                    help="with --workers: alternating load runs against each side, --seconds each")
    ap.add_argument("--json", type=Path)
    return ap.parse_args()


def _memory(a: argparse.Namespace) -> tuple[Path, str]:
    """The data dir to serve and how to describe it."""
    if a.small:
        return small_memory(), "real RobCoG logs (tests/data)"
    from bench.synth import build_memory

    st: dict = {}
    mem = build_memory(a.dir, stats=st)
    return Path(a.dir), f"synthetic, {len(mem.episodes())} episodes ({'reused' if st.get('reused') else 'built'})"


def _ways(data_dir: Path, verbatim: str) -> dict:
    """The ways the verbatim query is timed alone: in-engine and Engine.query() in an Engine of this process."""
    from kb.memory import Memory
    from kb.settings import Settings
    from queries import _plterm as pt
    from queries.engine import Engine

    engine = Engine(Memory(Settings(data_dir=data_dir, _env_file=None)))
    engine.raw(f"term_string(G, {pt.string(verbatim)}), kb_plan:kb_plan(G, P), nb_setval(bench_planned, P)")
    goal = ("nb_getval(bench_planned, P), get_time(T0), aggregate_all(count, user:P, Count), get_time(T1), "
            "Wall is T1 - T0")
    me = os.getpid()

    def in_engine() -> tuple[float, int, float]:
        c0 = cpu_s(me)
        r = engine.raw(goal)[0]
        return float(r["Wall"]), int(r["Count"]), cpu_s(me) - c0

    def engine_query() -> tuple[float, int, float]:
        c0 = cpu_s(me)
        t0 = time.perf_counter()
        n = len(engine.query(verbatim, limit=1000))
        return time.perf_counter() - t0, n, cpu_s(me) - c0

    return {"engine": engine, "in-engine": in_engine, "Engine.query()": engine_query}


def _alone(c: httpx.Client, verbatim: str, rounds: int, ways: dict, service_pid: int) -> dict:
    """Rounds of the verbatim query alone, each way once a round (so that the machine's load hits all alike).

    Each way's CPU seconds too: the bench process's for in-engine and ``Engine.query()``, the
    service process's for HTTP (less disturbed by the machine's load than wall times). HTTP is
    timed with two clients: httpx (the one the load's Python clients use) and the standard
    library's ``http.client``, whose own work a request is smaller: the difference is the client's.
    """
    url = httpx.URL(str(c.base_url))
    conn = http.client.HTTPConnection(url.host, url.port, timeout=60)
    times: dict[str, list[float]] = defaultdict(list)
    cpu: dict[str, list[float]] = defaultdict(list)
    sols: dict[str, int] = {}

    def over_http(request: Any, cbor: bool):
        """One way through HTTP: ``request(cbor)`` gives ok, seconds and solutions; the service's CPU is read around it."""
        def run() -> tuple[float, int, float]:
            c0 = cpu_s(service_pid)
            ok, dt, n = request(cbor)
            used = cpu_s(service_pid) - c0
            if not ok:
                raise SystemExit(f"the verbatim query failed: {c.post('/api/query', json={'query': verbatim}).text}")
            return dt, n, used
        return run

    via_httpx = lambda cbor: one_query(c, verbatim, 1000, cbor)[:3]  # noqa: E731
    stdlib = lambda cbor: one_query_stdlib(conn, verbatim, 1000, cbor)  # noqa: E731
    order = {"in-engine": ways["in-engine"], "Engine.query()": ways["Engine.query()"],
             "HTTP, JSON": over_http(via_httpx, False), "HTTP, CBOR": over_http(via_httpx, True),
             "HTTP, JSON, stdlib": over_http(stdlib, False), "HTTP, CBOR, stdlib": over_http(stdlib, True)}
    for fn in order.values():  # warm-up
        fn()
    for _ in range(rounds):
        for name, fn in order.items():
            dt, n, used = fn()
            times[name].append(dt)
            cpu[name].append(used)
            sols[name] = n
    conn.close()
    simple_alone = {k: [one_query(c, t, lim)[1] for _ in range(50)] for k, (t, lim) in SIMPLE.items()}
    return {"times": dict(times), "cpu": dict(cpu), "solutions": sols, "simple_alone": simple_alone}


def _service(data_dir: Path, workers: int) -> tuple[subprocess.Popen, str, float]:
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    log = Path(tempfile.mkdtemp(prefix="kb-bench-http-log-")) / "serve.log"
    proc = start_service(data_dir, port, log, workers)
    ready = wait_ready(base, proc)
    return proc, base, ready


def _stop(proc: subprocess.Popen) -> None:
    proc.terminate()
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def _measure(a: argparse.Namespace, data_dir: Path) -> dict:
    """Start the service on a free port, time the queries alone, then under load; stop it. Then --workers."""
    verbatim = verbatim_query()
    ways = _ways(data_dir, verbatim)
    proc, base, ready = _service(data_dir, 1)
    try:
        with httpx.Client(base_url=base, timeout=60.0) as c:
            alone = _alone(c, verbatim, a.rounds, ways, proc.pid)
        ways["engine"].close()
        load, generator = _load_fn(a, verbatim)
        res = http_load.measured_round(load, base, proc.pid)
    finally:
        _stop(proc)
    out = {"ready": ready, **alone, **res, "generator": generator}
    if a.workers > 1:
        warm = _load_fn(a, verbatim, seconds=2.0)[0]
        out["workers_load"] = http_load.compare_workers(load, warm, lambda n: _service(data_dir, n), _stop,
                                                        a.workers, a.load_rounds)
    return out


def _load_fn(a: argparse.Namespace, verbatim: str, seconds: float | None = None) -> tuple[Any, str]:
    """The load (a function of the base URL) from wrk if it is there (or asked for), else the Python clients."""
    secs, ids = a.seconds if seconds is None else seconds, not a.one_client
    who = f"{a.clients} clients{'' if ids else ', one client to the service'}"
    if a.generator != "python" and http_load.wrk_path() is not None:
        bodies = http_load.bodies_file(SIMPLE, verbatim)
        return (lambda base: http_load.run_wrk(base, bodies, secs, a.clients, a.join_every, ids),
                f"wrk ({who}, one thread each)")
    if a.generator == "wrk":
        raise SystemExit(f"expected wrk on PATH for --generator wrk, got none; install it: {http_load.WRK_INSTALL}")
    if seconds is None:
        print(f"wrk is not installed ({http_load.WRK_INSTALL}): the load comes from Python client threads, "
              "which take a large part of the machine's CPU themselves", file=sys.stderr)
    return (lambda base: run_load(base, verbatim, secs, a.clients, a.join_every, ids),
            f"Python threads ({who}, httpx)")


def _throughput(res: dict) -> tuple[int, int, float]:
    """Requests (queries and closes), errors, requests per second of one load run (wrk's or the Python clients')."""
    if "latency" not in res:  # wrk: its counts; a socket error or a non-2xx answer is an error
        return res["requests"], res["errors"] + res["socket_errors"], res["requests"] / res["wall_s"]
    lat, wall = res["latency"], res["wall_s"]
    n_total = sum(len(v) for v in lat.values())
    return n_total, sum(res["errors"].values()), n_total / wall


def _report_alone(m: dict) -> dict:
    """Print the verbatim query's ways side by side; the medians (ms) and ratios."""
    med = {k: pct_ms(v, 50) for k, v in m["times"].items()}
    cpu = {k: pct_ms(v, 50) for k, v in m["cpu"].items()}
    base = med["in-engine"]
    print(f"verbatim query alone ({m['solutions']['in-engine']} solutions; medians of {len(m['times']['in-engine'])}"
          f" rounds, each way once a round; load average {os.getloadavg()[0]:.1f}):")
    targets = {"Engine.query()": TARGET_ENGINE_RATIO, **{k: TARGET_HTTP_RATIO for k in med if k.startswith("HTTP")}}
    for name, ms in med.items():
        ratio = ms / base
        t = targets.get(name)
        verdict = f"  [target <= {t:g}x: {'ok' if ratio <= t else 'MISSED'}]" if t else ""
        n = m["solutions"][name]
        print(f"  {name:<20}{ms:>9.1f} ms  {ratio:>5.2f}x in-engine  ({n} solutions){verdict}"
              f"   CPU {cpu[name]:.1f} ms = {cpu[name] / cpu['in-engine']:.2f}x")
    return {"medians_ms": med, "ratios": {k: v / base for k, v in med.items()}, "cpu_medians_ms": cpu,
            "cpu_ratios": {k: v / cpu["in-engine"] for k, v in cpu.items()}}


def http_stack() -> str:
    """The event loop and HTTP parser uvicorn's ``auto`` takes in this environment: uvloop and httptools if installed."""
    import importlib.util

    loop = "uvloop" if importlib.util.find_spec("uvloop") else "asyncio"
    return f"{loop} + {'httptools' if importlib.util.find_spec('httptools') else 'h11'}"


def _report(a: argparse.Namespace, what: str, m: dict) -> int:
    """Print the numbers against the targets (and write ``--json``); the number of errors."""
    print(f"memory: {what}; service ready in {m['ready']:.1f} s (loopback, uvicorn on {http_stack()})")
    alone = _report_alone(m)
    out = {"memory": what, "clients": a.clients, "alone": alone, **_report_load(a, m)}
    n_err = out["errors_n"]
    if "workers_load" in m:
        out["workers"] = _report_workers(a, m["workers_load"])
        n_err += out["workers"]["errors"]
    if a.json:
        a.json.write_text(json.dumps(out, indent=1))
    return n_err


def _cpu_line(r: dict) -> str:
    return (f"CPU: service {r['service_cores']:.2f} cores (event loop {r['event_loop_cores']:.2f}, other threads "
            f"{r['other_threads_cores']:.2f}, query threads {r['query_threads_cores']:.2f}), load generator "
            f"{r['client_cores']:.2f} cores; load average {r['load_average'][0]:.1f} -> {r['load_average'][1]:.1f}")


def _report_load(a: argparse.Namespace, m: dict) -> dict:
    """Print the one process's load run: requests, errors, throughput, latencies, CPU; the figures."""
    n_total, n_err, rps = _throughput(m)
    wall = m["wall_s"]
    print(f"load: {m['generator']}, {wall:.1f} s, one verbatim join per {a.join_every} requests per client")
    if "latency" not in m:  # wrk: counts and its latency over all requests
        n_queries, n_close = m["queries"], m["closes"]
        print(f"requests {n_total:,} (queries {n_queries:,} + closes {n_close:,}); errors {n_err}  [must be 0: "
              f"{'ok' if n_err == 0 else 'FAILED'}]; p50 {m['p50_ms']:.2f} ms, p99 {m['p99_ms']:.2f} ms (all kinds)")
        print(f"throughput: {rps:,.1f} req/s overall, {n_queries / wall:,.1f} queries/s; {_cpu_line(m)}")
        return {"seconds": wall, "requests": n_total, "queries": n_queries, "errors_n": n_err, "req_per_s": rps,
                "service_cores": m["service_cores"], "client_cores": m["client_cores"]}
    lat, errors = m["latency"], m["errors"]
    n_queries = n_total - len(lat.get("close", []))
    simple_qps = sum(len(lat.get(k, [])) for k in SIMPLE) / wall
    print(f"requests {n_total:,} (queries {n_queries:,} + closes {len(lat.get('close', [])):,}); errors {n_err}"
          f"  [must be 0: {'ok' if n_err == 0 else 'FAILED ' + json.dumps(errors)}]")
    print(f"throughput: {rps:,.1f} req/s overall, {n_queries / wall:,.1f} queries/s, "
          f"simple queries {simple_qps:,.1f}/s  [target >= {TARGET_SIMPLE_QPS:.0f}/s: "
          f"{'ok' if simple_qps >= TARGET_SIMPLE_QPS else 'MISSED'}]; {_cpu_line(m)}")
    print(f"{'kind':<12}{'n':>8}{'p50 ms':>10}{'p99 ms':>10}{'alone p50':>11}")
    for kind in [*SIMPLE, "verbatim", "close"]:
        xs = lat.get(kind, [])
        solo = m["simple_alone"].get(kind) if kind in SIMPLE else (m["times"]["HTTP, JSON"] if kind == "verbatim" else None)
        solo_s = f"{pct_ms(solo, 50):>11.2f}" if solo else f"{'':>11}"
        print(f"{kind:<12}{len(xs):>8}{pct_ms(xs, 50):>10.2f}{pct_ms(xs, 99):>10.2f}{solo_s}")
    return {"seconds": wall, "requests": n_total, "queries": n_queries, "errors": errors, "errors_n": n_err,
            "req_per_s": rps, "simple_per_s": simple_qps,
            "service_cores": m["service_cores"], "client_cores": m["client_cores"],
            "kinds": {k: {"n": len(v), "p50_ms": pct_ms(v, 50), "p99_ms": pct_ms(v, 99)} for k, v in lat.items()}}


def _report_workers(a: argparse.Namespace, w: dict) -> dict:
    """Print the alternating rounds of one process against ``--workers N``: per round and the median ratio."""
    print(f"one process against kb serve --workers {a.workers} (ready in {w['ready'][0]:.1f} / {w['ready'][1]:.1f} s), "
          f"{len(w['one'])} alternating rounds of the same load:")
    gains, errors = [], 0
    for k, (one, many) in enumerate(zip(w["one"], w["many"])):
        (_, e1, r1), (_, e2, r2) = _throughput(one), _throughput(many)
        errors += e1 + e2
        gains.append(r2 / r1)
        spread = many.get("workers") or {}
        print(f"  round {k + 1}: {r1:,.1f} / {r2:,.1f} req/s = {r2 / r1:.2f}x, errors {e1} / {e2}; service "
              f"{one['service_cores']:.2f} / {many['service_cores']:.2f} cores, load generator "
              f"{one['client_cores']:.2f} / {many['client_cores']:.2f} cores; load average "
              f"{one['load_average'][0]:.1f} / {many['load_average'][0]:.1f}"
              + (f"; requests per worker {sorted(spread.values(), reverse=True)}" if spread else ""))
    gain = float(np.median(gains))
    k = int(np.argsort(gains)[len(gains) // 2])  # the median round
    d = http_load.decompose(w["one"][k], w["many"][k], _throughput(w["one"][k])[2], _throughput(w["many"][k])[2],
                            TARGET_WORKERS_GAIN, os.cpu_count() or 1)
    print(f"  the median round: the service used {d['cores_many']:.2f} / {d['cores_one']:.2f} cores "
          f"(x{d['cores_many'] / d['cores_one']:.2f}) at {d['cpu_ms_many']:.2f} / {d['cpu_ms_one']:.2f} CPU ms a request "
          f"(x{d['cpu_ms_one'] / d['cpu_ms_many']:.2f}) = {d['gain']:.2f}x; {TARGET_WORKERS_GAIN:g}x at that CPU a request "
          f"needs {d['need_cores']:.2f} cores, {d['free_cores']:.2f} of the {d['cores']} were left by the load generator")
    print(f"  median {gain:.2f}x  [target >= {TARGET_WORKERS_GAIN:g}x: {'ok' if gain >= TARGET_WORKERS_GAIN else 'MISSED'}]"
          f"; errors {errors}  [must be 0: {'ok' if errors == 0 else 'FAILED'}]")
    return {"n": a.workers, "gains": gains, "gain": gain, "errors": errors, "decomposition": d,
            "rounds": [{"one": {k: v for k, v in o.items() if k != "latency"},
                        "many": {k: v for k, v in n.items() if k != "latency"}} for o, n in zip(w["one"], w["many"])]}


def main() -> None:
    a = _arguments()
    if a.generator == "wrk" and http_load.wrk_path() is None:
        raise SystemExit(f"expected wrk on PATH for --generator wrk, got none; install it: {http_load.WRK_INSTALL}")
    data_dir, what = _memory(a)
    if _report(a, what, _measure(a, data_dir)):
        sys.exit(1)


if __name__ == "__main__":
    main()
