"""Load check of the HTTP service: concurrent clients over loopback against `kb serve`.

Starts the real service (``kb serve`` in a subprocess, on a free 127.0.0.1 port) over the
synthetic 90-episode memory of bench/synth.py (or, with ``--small``, the real RobCoG logs
in tests/data), measures the verbatim object-likely-location query alone, then runs
``--clients`` threads (httpx, one connection each) for ``--seconds`` sending a mix of
simple queries and the verbatim join query, closing every query that has more solutions.
Prints requests, errors, throughput and p50/p99 latency per kind against the targets.

Usage: python bench/bench_http.py [--dir /tmp/episodic-kb-bench] [--small] [--seconds 30]
                                  [--clients 8] [--join-every 10] [--json out.json]
"""
from __future__ import annotations

import argparse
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

import httpx
import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

QUESTIONS = ROOT / "server" / "questions.yaml"
SIMPLE = {
    "episode": ("episode(E)", 10),
    "occurs": ("occurs(E, Ev, S, T)", 10),
    "type_bowl": ("type(X, 'Bowl')", 10),
}
TARGET_SIMPLE_QPS = 500.0
TARGET_VERBATIM_P50_MS = 50.0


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


def start_service(data_dir: Path, port: int, log: Path) -> subprocess.Popen:
    env = {**os.environ, "KB_DATA_DIR": str(data_dir), "PYTHONPATH": str(ROOT)}
    cmd = [sys.executable, "-c", "import sys; from server.cli import main; sys.argv[0] = 'kb'; main()",
           "serve", "--host", "127.0.0.1", "--port", str(port)]
    return subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=log.open("w"), stderr=subprocess.STDOUT)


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


def one_query(c: httpx.Client, text: str, limit: int) -> tuple[bool, float, int, float | None]:
    """POST the query (and DELETE it if it stays open): ok, query seconds, solutions, close seconds."""
    t0 = time.perf_counter()
    r = c.post("/api/query", json={"query": text, "limit": limit})
    dt = time.perf_counter() - t0
    if r.status_code != 200:
        return False, dt, 0, None
    body = r.json()
    close = None
    if body["more"]:
        t1 = time.perf_counter()
        ok = c.delete(f"/api/query/{body['id']}").status_code == 204
        close = time.perf_counter() - t1
        if not ok:
            return False, dt, len(body["solutions"]), close
    return True, dt, len(body["solutions"]), close


def pct_ms(xs: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(xs), q) * 1000.0) if xs else float("nan")


def run_load(base: str, verbatim: str, seconds: float, clients: int, join_every: int) -> dict:
    lat: dict[str, list[float]] = defaultdict(list)
    errors: dict[str, int] = defaultdict(int)
    lock = threading.Lock()
    start = threading.Barrier(clients + 1)
    stop_at = [0.0]
    kinds = list(SIMPLE)

    def worker(k: int) -> None:
        local: dict[str, list[float]] = defaultdict(list)
        errs: dict[str, int] = defaultdict(int)
        with httpx.Client(base_url=base, timeout=60.0) as c:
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
    ap.add_argument("--verbatim-runs", type=int, default=20, help="sequential verbatim runs before the load")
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


def _alone(c: httpx.Client, verbatim: str, runs: int) -> tuple[int, list[float], dict[str, list[float]]]:
    """Sequential runs before the load: verbatim solutions, verbatim seconds, simple seconds per kind."""
    ok, _dt, n_sol, _ = one_query(c, verbatim, 1000)  # warm-up
    if not ok:
        raise SystemExit(f"the verbatim query failed: {c.post('/api/query', json={'query': verbatim}).text}")
    alone = []
    for _ in range(runs):
        ok, dt, _n, _ = one_query(c, verbatim, 1000)
        alone.append(dt)
    simple_alone = {k: [one_query(c, t, lim)[1] for _ in range(50)] for k, (t, lim) in SIMPLE.items()}
    return n_sol, alone, simple_alone


def _measure(a: argparse.Namespace, data_dir: Path) -> dict:
    """Start the service on a free port, time the queries alone, then under load; stop it."""
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    log = Path(tempfile.mkdtemp(prefix="kb-bench-http-log-")) / "serve.log"
    proc = start_service(data_dir, port, log)
    try:
        ready = wait_ready(base, proc)
        verbatim = verbatim_query()
        with httpx.Client(base_url=base, timeout=60.0) as c:
            n_sol, alone, simple_alone = _alone(c, verbatim, a.verbatim_runs)
        res = run_load(base, verbatim, a.seconds, a.clients, a.join_every)
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return {"port": port, "ready": ready, "n_sol": n_sol, "alone": alone, "simple_alone": simple_alone, **res}


def _report(a: argparse.Namespace, what: str, m: dict) -> int:
    """Print the numbers against the targets (and write ``--json``); the number of errors."""
    lat, errors, wall, alone, n_sol = m["latency"], m["errors"], m["wall_s"], m["alone"], m["n_sol"]
    n_queries = sum(len(v) for k, v in lat.items() if k != "close")
    n_simple = sum(len(lat.get(k, [])) for k in SIMPLE)
    n_total = n_queries + len(lat.get("close", []))
    n_err = sum(errors.values())
    simple_qps = n_simple / wall
    v_load = lat.get("verbatim", [])
    v_p50 = pct_ms(alone, 50)

    print(f"memory: {what}; service ready in {m['ready']:.1f} s; port {m['port']} (loopback)")
    print(f"load: {a.clients} clients, {wall:.1f} s, one verbatim join per {a.join_every} requests per client")
    print(f"requests {n_total:,} (queries {n_queries:,} + closes {len(lat.get('close', [])):,}); errors {n_err}"
          f"  [must be 0: {'ok' if n_err == 0 else 'FAILED ' + json.dumps(errors)}]")
    print(f"throughput: {n_total / wall:,.1f} req/s overall, {n_queries / wall:,.1f} queries/s, "
          f"simple queries {simple_qps:,.1f}/s  [target >= {TARGET_SIMPLE_QPS:.0f}/s: "
          f"{'ok' if simple_qps >= TARGET_SIMPLE_QPS else 'MISSED'}]")
    print(f"{'kind':<12}{'n':>8}{'p50 ms':>10}{'p99 ms':>10}{'alone p50':>11}")
    for kind in [*SIMPLE, "verbatim", "close"]:
        xs = lat.get(kind, [])
        solo = m["simple_alone"].get(kind) if kind in SIMPLE else (alone if kind == "verbatim" else None)
        solo_s = f"{pct_ms(solo, 50):>11.2f}" if solo else f"{'':>11}"
        print(f"{kind:<12}{len(xs):>8}{pct_ms(xs, 50):>10.2f}{pct_ms(xs, 99):>10.2f}{solo_s}")
    print(f"verbatim query through HTTP ({n_sol} solutions): p50 {v_p50:.1f} ms alone ({a.verbatim_runs} runs), "
          f"p50 {pct_ms(v_load, 50):.1f} ms under load  [target <= {TARGET_VERBATIM_P50_MS:.0f} ms: "
          f"{'ok' if v_p50 <= TARGET_VERBATIM_P50_MS else 'MISSED'}]")
    if a.json:
        a.json.write_text(json.dumps({
            "memory": what, "clients": a.clients, "seconds": wall, "requests": n_total, "queries": n_queries,
            "errors": errors, "req_per_s": n_total / wall, "simple_per_s": simple_qps,
            "verbatim_alone_p50_ms": v_p50, "verbatim_solutions": n_sol,
            "kinds": {k: {"n": len(v), "p50_ms": pct_ms(v, 50), "p99_ms": pct_ms(v, 99)} for k, v in lat.items()},
        }, indent=1))
    return n_err


def main() -> None:
    a = _arguments()
    data_dir, what = _memory(a)
    if _report(a, what, _measure(a, data_dir)):
        sys.exit(1)


if __name__ == "__main__":
    main()
