"""The mixed load of bench/bench_http.py from wrk (bench/wrk_mix.lua), and one process against N workers.

wrk is a C load generator (epoll, one thread per connection here): it costs a small part of
a core where the Python client threads cost about a third of one at the same request rate,
so on a 2-core machine it leaves the cores to the service. Without wrk the bench says so and
the Python clients of bench_http.py send the same mix.

:func:`compare_workers` starts one service process and ``kb serve --workers N`` over the same
data dir, both at once, and loads them in alternating rounds with the same generator, so that
the machine's other load hits both alike; it records per round the requests per second, the
CPU seconds of the service (all its processes) and of the generator, and the load average.
"""
from __future__ import annotations

import itertools
import json
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

ROOT = Path(__file__).resolve().parents[1]
LUA = ROOT / "bench" / "wrk_mix.lua"
WRK_INSTALL = "`apt-get install -y wrk` (Debian, Ubuntu) or `make bench-deps`"

_runs = itertools.count()

__all__ = ["bodies_file", "compare_workers", "decompose", "measured_round", "proc_cpu", "thread_cpu", "run_wrk", "wrk_path"]


def wrk_path() -> str | None:
    """The wrk executable on PATH, None if it is not installed."""
    return shutil.which("wrk")


def _stat_cpu(path: Path) -> float:
    """utime + stime (fields 14 and 15) of a ``/proc/.../stat`` file, seconds; 0 if it is gone."""
    try:
        fields = path.read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return 0.0


def _pids(pid: int) -> list[int]:
    """``pid`` and its child processes (the workers of ``kb serve --workers N``)."""
    try:
        return [pid, *(int(k) for k in Path(f"/proc/{pid}/task/{pid}/children").read_text().split())]
    except OSError:
        return [pid]


def proc_cpu(pid: int) -> float:
    """CPU seconds of process ``pid`` and its live children (``/proc/PID/stat``: ended threads too)."""
    return sum(_stat_cpu(Path(f"/proc/{p}/stat")) for p in _pids(pid))


def thread_cpu(pid: int) -> dict[str, float]:
    """CPU seconds of the service's processes by kind of thread: ``main`` (each process's event loop),
    ``threads`` (its other live threads: the Prolog dispatch thread, uvicorn's, the watcher) and
    ``total`` (ended threads too: the difference over a run is the query threads that ended)."""
    out = {"main": 0.0, "threads": 0.0, "total": 0.0}
    for p in _pids(pid):
        out["total"] += _stat_cpu(Path(f"/proc/{p}/stat"))
        try:
            tids = [int(t) for t in os.listdir(f"/proc/{p}/task")]
        except OSError:
            continue
        for t in tids:
            out["main" if t == p else "threads"] += _stat_cpu(Path(f"/proc/{p}/task/{t}/stat"))
    return out


def bodies_file(simple: dict[str, tuple[str, int]], verbatim: str) -> Path:
    """The request bodies of the mix, one ``kind<TAB>JSON`` a line, for wrk_mix.lua."""
    lines = [f"{kind}\t{json.dumps({'query': text, 'limit': limit})}" for kind, (text, limit) in simple.items()]
    lines.append("verbatim\t" + json.dumps({"query": verbatim, "limit": 1000}))
    path = Path(tempfile.mkdtemp(prefix="kb-bench-wrk-")) / "bodies.txt"
    path.write_text("\n".join(lines) + "\n")
    return path


def run_wrk(base: str, bodies: Path, seconds: float, clients: int, join_every: int,
            client_ids: bool) -> dict[str, Any]:
    """One wrk run of the mix (``clients`` connections, one thread each; ``client_ids``: each its own client,
    else all one client); its counts."""
    exe = wrk_path()
    if exe is None:
        raise RuntimeError(f"expected wrk on PATH, got none; install it: {WRK_INSTALL}")
    tag = f"{os.getpid()}.{next(_runs)}"  # the clients of each run are new to the service (wrk_mix.lua)
    cmd = [exe, f"-t{clients}", f"-c{clients}", f"-d{max(1, round(seconds))}s", "--timeout", "60s",
           "-s", str(LUA), base, "--", str(bodies), str(join_every), "each" if client_ids else "one", tag]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    out, err = proc.communicate()
    wall = time.perf_counter() - t0
    line = next((ln for ln in out.splitlines() if ln.startswith("wrk-mix ")), None)
    if proc.returncode != 0 or line is None:
        raise RuntimeError(f"expected wrk to print its wrk-mix line, got exit {proc.returncode}: {out[-500:]} {err[-500:]}")
    res = json.loads(line[len("wrk-mix "):])
    return {**res, "wall_s": res["duration_s"], "run_s": wall}


def measured_round(load: Callable[[str], dict[str, Any]], base: str, service_pid: int) -> dict[str, Any]:
    """One load run against the service at ``base``: its result, the service's and the generator's CPU."""
    la0 = os.getloadavg()[0]
    s0, me0 = thread_cpu(service_pid), os.times()
    res = load(base)
    s1, me1 = thread_cpu(service_pid), os.times()
    gen = (me1.children_user + me1.children_system - me0.children_user - me0.children_system
           + me1.user + me1.system - me0.user - me0.system)
    wall = res["wall_s"]
    main, total = s1["main"] - s0["main"], s1["total"] - s0["total"]
    # threads that started during the run count as ended ones (their earlier CPU is not in s0)
    live = s1["main"] + s1["threads"] - s0["main"] - s0["threads"]
    return {**res, "service_cores": total / wall, "client_cores": gen / wall,
            "event_loop_cores": main / wall, "other_threads_cores": (live - main) / wall,
            "query_threads_cores": (total - live) / wall, "load_average": [la0, os.getloadavg()[0]]}


def decompose(one: dict[str, Any], many: dict[str, Any], r1: float, rn: float, target: float,
              cores: int) -> dict[str, float]:
    """Why ``many`` (N processes, ``rn`` requests a second) answered so many times more than ``one`` (``r1``).

    The gain is, exactly, the cores the service used (``many`` over ``one``) times the CPU a request
    took (``one`` over ``many``). ``need_cores`` is what ``target`` times ``one``'s throughput would
    take at ``many``'s CPU a request, beside the ``free_cores`` the load generator left on the machine.
    """
    c1, cn = one["service_cores"] / r1, many["service_cores"] / rn
    return {"gain": rn / r1, "cores_one": one["service_cores"], "cores_many": many["service_cores"],
            "cpu_ms_one": c1 * 1e3, "cpu_ms_many": cn * 1e3, "need_cores": target * r1 * cn,
            "free_cores": cores - many["client_cores"], "cores": cores}


def compare_workers(load: Callable[[str], dict[str, Any]], warm: Callable[[str], Any],
                    start: Callable[[int], tuple[Any, str, float]], stop: Callable[[Any], None],
                    workers: int, rounds: int) -> dict[str, Any]:
    """``rounds`` alternating load runs against one process and against ``workers`` processes.

    ``load(base)`` runs the load once (a dict with ``requests``, ``errors``, ``wall_s``);
    ``warm(base)`` a short one first; ``start(n)`` starts a service of n processes (handle, base
    URL, seconds to ready); ``stop(handle)`` ends it.
    """
    one, many = start(1), start(workers)
    out: dict[str, Any] = {"ready": [one[2], many[2]], "one": [], "many": []}
    try:
        warm(one[1])  # first pages, caches: in every process of both
        warm(many[1])
        for _ in range(rounds):
            out["one"].append(measured_round(load, one[1], one[0].pid))
            out["many"].append(measured_round(load, many[1], many[0].pid))
    finally:
        stop(one[0])
        stop(many[0])
    return out
