"""A process with query threads, running or waiting for their next page, stops them and exits."""
from __future__ import annotations

import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest

from kb.errors import QueryError

pytestmark = pytest.mark.prolog

ROOT = Path(__file__).resolve().parents[2]
#: A sandboxed query that runs until it is stopped (no solution, never an error of its own).
ENDLESS = "between(1, inf, X), X < 0"


def _wait_for(cond, timeout: float = 10.0) -> None:
    end = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < end, "timed out"
        time.sleep(0.02)


def _other_threads(engine) -> int:
    """The Prolog threads that are not query threads (the main one, the engine's, ...)."""
    (r,) = engine.raw("statistics(threads, N), aggregate_all(count, kb_run:worker_thread(_), W), O is N - W")
    return int(r["O"])


def _query_threads(engine) -> int:
    return int(engine.raw("kb_run:kb_thread_count(N)")[0]["N"])


def _pool(engine) -> tuple[int, int]:
    """The query threads that exist, and those of them waiting idle."""
    (r,) = engine.raw("aggregate_all(count, kb_run:worker_thread(_), W), message_queue_property(kb_idle, size(I))")
    return int(r["W"]), int(r["I"])


def _stop_all(engine) -> int:
    return int(engine.raw("kb_run:kb_stop_threads(5, Left)")[0]["Left"])


def test_stop_threads_ends_running_waiting_and_idle_ones(engine) -> None:
    assert _stop_all(engine) == 0 and _pool(engine) == (0, 0)  # none left by earlier tests
    others = _other_threads(engine)
    errors: list[BaseException] = []

    def run() -> None:
        try:
            engine.open_query(ENDLESS, 5, sandboxed=True)
        except BaseException as e:  # noqa: BLE001 - what the stopped query raised
            errors.append(e)

    runners = [threading.Thread(target=run) for _ in range(2)]
    try:
        pages = [engine.open_query("between(1, 100, X)", 2, sandboxed=True) for _ in range(3)]
        assert [p.more for p in pages] == [True] * 3
        for t in runners:
            t.start()
        _wait_for(lambda: _query_threads(engine) == 5)
        assert engine.open_query("between(1, 2, X)", 5, sandboxed=True).more is False
        _wait_for(lambda: _pool(engine) == (6, 1))  # that query's thread waits idle (after its reply)

        assert _stop_all(engine) == 0
        assert _pool(engine) == (0, 0)
        assert _query_threads(engine) == 0
        assert int(engine.raw("statistics(threads, N)")[0]["N"]) == others
        for t in runners:
            t.join(10)
        assert [isinstance(e, QueryError) for e in errors] == [True, True]
        with pytest.raises(QueryError, match="expected an open query id"):
            engine.next_solutions(pages[0].id, 2)
        # Afterwards new query threads come as before: the stopped idle ones are not handed out again.
        assert [s["X"] for s in engine.open_query("between(1, 3, X)", 10, sandboxed=True).solutions] == [1, 2, 3]
    finally:
        _stop_all(engine)  # a failure above leaves no thread running into the next tests
        for t in runners:
            t.join(10)


CHILD = textwrap.dedent("""
    import sys, threading, time
    sys.path.insert(0, {root!r})
    from kb.memory import Memory
    from kb.settings import Settings
    from queries.engine import Engine
    engine = Engine(Memory(Settings(data_dir={data!r}, _env_file=None)))
    pages = [engine.open_query("between(1, 100, X)", 2, sandboxed=True) for _ in range(3)]
    def run():
        try:
            engine.open_query({endless!r}, 5, sandboxed=True)
        except Exception:
            pass
    for _ in range(3):
        threading.Thread(target=run, daemon=True).start()
    while int(engine.raw("kb_run:kb_thread_count(N)")[0]["N"]) < 6:
        time.sleep(0.02)
    print("exiting", flush=True)
""")


def test_a_process_exits_while_its_query_threads_run_and_wait(real_settings) -> None:
    # Without kb_stop_threads/2 at exit, Prolog's cleanup can deadlock in library(time)'s
    # mutex: 8 of 30 such exits of a 90-episode memory hung. This test, four exits at once,
    # failed in 2 of 9 runs so; it is the smoke test of the exit, the one above the exact one.
    code = CHILD.format(root=str(ROOT), data=str(real_settings.data_dir), endless=ENDLESS)
    children = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                 text=True) for _ in range(4)]
    try:
        outcomes = [c.communicate(timeout=30) for c in children]
    finally:
        for c in children:
            c.kill()
    assert [(c.returncode, out.strip()) for c, (out, _) in zip(children, outcomes)] == [(0, "exiting")] * 4, \
        [err[-800:] for _, err in outcomes]
