"""Soak of the query scheduler: well-behaved clients beside a hostile one and clients that hang up.

Starts ``kb serve`` (a subprocess on a free 127.0.0.1 port) over the RobCoG logs in
tests/data, then runs twice for ``--seconds`` each: fault-free (``--clients`` well-behaved
clients sending simple queries in a loop, each with its own ``X-KB-Client`` id) and with
faults (the same clients, plus one client sending endless queries ``repeat, fail`` and clients
that send a query running to the time limit and disconnect mid-request). Prints the
well-behaved clients' throughput of both runs (goal: with faults ≥ 80 % of fault-free), the
5xx count (goal 0), and the service's RSS and thread count before and after.

Usage: python bench/soak.py [--seconds 30] [--clients 8]
"""
from __future__ import annotations

import argparse
import os
import socket
import sys
import tempfile
import threading
import time
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from bench.bench_http import free_port, small_memory, start_service, wait_ready  # noqa: E402

SIMPLE = ["episode(E)", "occurs(E, Ev, S, T)", "type(X, 'Bowl')"]


def proc_stats(pid: int) -> tuple[float, int]:
    """RSS in MB and thread count of process ``pid``."""
    fields = dict(line.split(":", 1) for line in Path(f"/proc/{pid}/status").read_text().splitlines() if ":" in line)
    return int(fields["VmRSS"].split()[0]) / 1024, int(fields["Threads"])


def good(base: str, k: int, stop: threading.Event, out: list[int], errors: list[int]) -> None:
    with httpx.Client(base_url=base, timeout=30, headers={"X-KB-Client": f"good-{k}"}) as c:
        i = 0
        while not stop.is_set():
            r = c.post("/api/query", json={"query": SIMPLE[i % len(SIMPLE)], "limit": 10})
            if r.status_code >= 500:
                errors.append(r.status_code)
            elif r.status_code == 200:
                out[k] += 1
                if r.json().get("more"):
                    c.delete(f"/api/query/{r.json()['id']}")
            i += 1


def hostile(base: str, stop: threading.Event, errors: list[int]) -> None:
    with httpx.Client(base_url=base, timeout=30, headers={"X-KB-Client": "hostile"}) as c:
        while not stop.is_set():
            r = c.post("/api/query", json={"query": "repeat, fail"})
            if r.status_code >= 500:
                errors.append(r.status_code)


def hang_up(port: int, stop: threading.Event) -> None:
    body = b'{"query": "between(1, inf, X), X < 0"}'
    while not stop.is_set():
        with socket.create_connection(("127.0.0.1", port)) as s:
            s.sendall(b"POST /api/query HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                      b"X-KB-Client: leaver\r\nContent-Length: %d\r\n\r\n%s" % (len(body), body))
            time.sleep(0.2)


def cpu_seconds(pid: int) -> dict[str, float]:
    """CPU seconds so far of process ``pid``: ``total``, ``main`` (the event loop) and ``lasting`` (its other threads).

    ``lasting`` counts the threads alive now (the Prolog thread, SWI's gc thread, pooled query
    threads); total − main − lasting is what threads that have ended took (stopped queries).
    """
    tick = os.sysconf("SC_CLK_TCK")

    def times(stat: Path) -> float:
        f = stat.read_text().rsplit(")", 1)[1].split()
        return (int(f[11]) + int(f[12])) / tick

    out = {"total": times(Path(f"/proc/{pid}/stat")), "main": 0.0, "lasting": 0.0}
    for task in Path(f"/proc/{pid}/task").iterdir():
        try:
            out["main" if int(task.name) == pid else "lasting"] += times(task / "stat")
        except OSError:  # the thread ended meanwhile
            pass
    return out


def run(base: str, port: int, seconds: float, clients: int, faults: str, pid: int) -> tuple[float, int, dict[str, float]]:
    """Well-behaved answers/s, 5xx count and the service's and this process's CPU seconds per second."""
    stop = threading.Event()
    counts, errors = [0] * clients, []
    threads = [threading.Thread(target=good, args=(base, k, stop, counts, errors)) for k in range(clients)]
    if faults in ("all", "hostile"):
        threads.append(threading.Thread(target=hostile, args=(base, stop, errors)))
    if faults in ("all", "leavers"):
        threads += [threading.Thread(target=hang_up, args=(port, stop)) for _ in range(2)]
    cpu0, own0 = cpu_seconds(pid), os.times()
    for t in threads:
        t.start()
    time.sleep(seconds)
    stop.set()
    cpu1, own1 = cpu_seconds(pid), os.times()
    for t in threads:
        t.join(timeout=60)
    cpu = {k: (cpu1[k] - cpu0[k]) / seconds for k in cpu0}
    cpu["clients"] = (own1.user + own1.system - own0.user - own0.system) / seconds
    return sum(counts) / seconds, len(errors), cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--clients", type=int, default=8)
    ap.add_argument("--faults", choices=("all", "hostile", "leavers"), default="all",
                    help="which faulty clients run beside the well-behaved ones (for profiling)")
    args = ap.parse_args()
    data = small_memory()
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    proc = start_service(data, port, Path(tempfile.mkdtemp(prefix="kb-soak-")) / "serve.log")
    try:
        wait_ready(base, proc)
        httpx.post(f"{base}/api/query", json={"query": "episode(E)"}, timeout=30)
        rss0, thr0 = proc_stats(proc.pid)
        base_qps, e0, cpu0 = run(base, port, args.seconds, args.clients, "none", proc.pid)
        qps, e1, cpu1 = run(base, port, args.seconds, args.clients, args.faults, proc.pid)
        time.sleep(2)
        rss1, thr1 = proc_stats(proc.pid)
    finally:
        proc.terminate()
        proc.wait(timeout=30)
    share = qps / base_qps if base_qps else 0.0
    print(f"well-behaved clients: {args.clients}, {args.seconds:g} s per run")
    print(f"fault-free: {base_qps:.1f} answers/s; with faults: {qps:.1f} answers/s = {share:.0%} "
          f"[goal >= 80 %: {'ok' if share >= 0.8 else 'MISSED'}]")
    print(f"5xx: {e0 + e1} [goal 0: {'ok' if e0 + e1 == 0 else 'MISSED'}]")
    print(f"service RSS {rss0:.0f} -> {rss1:.0f} MB, threads {thr0} -> {thr1}")
    for name, cpu in (("fault-free", cpu0), (f"faults={args.faults}", cpu1)):
        ended = cpu["total"] - cpu["main"] - cpu["lasting"]
        print(f"CPU s/s {name}: service {cpu['total']:.2f} (event loop {cpu['main']:.2f}, other threads "
              f"{cpu['lasting']:.2f}, ended threads {ended:.2f}); clients {cpu['clients']:.2f}")


if __name__ == "__main__":
    main()
