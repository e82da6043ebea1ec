"""Many Python threads querying through the one engine: no errors, same answers, no leaks."""
from __future__ import annotations

import random
import threading
from concurrent.futures import ThreadPoolExecutor

import pytest

pytestmark = pytest.mark.prolog

THREADS = 8
PER_THREAD = 1000

QUERIES = [
    # simple
    "episode_tag(E, T)",
    "kb_resolve('BOWL', I)",
    "type('Bowl_10xN6', C)",
    "episode_tag(E, u_1), occurs(E, Ev, S, En)",
    # joins
    "episode_tag(E, u_0), occurs(E, Ev, S, En), type(Ev, 'GraspingSomething'), property(Ev, objectActedOn, O)",
    "episode_tag(E, u_1), occurs(E, Ev, S, _), type(Ev, 'GraspingSomething'), property(Ev, objectActedOn, O), "
    "occurs(E, T, TS, TE), property(T, inContact, O), property(T, inContact, Sf), Sf \\== O, "
    "time_between(S, TS, TE)",
    "type(B, 'Container'), subclass_of(B, bowl)",
    # poses
    "actor_pose('RvYS', 'RightHand_uNGy', 0.0, P)",
    "actor_pose('RvYS', 'RightHand_uNGy', 0.05, P)",
    "actor_pose('RvYS', 'LeftHand_xyrY', 'timepoint_5.742653', P)",
    "actor_pose('RvYS', 'RightHand_uNGy', 6.0, P)",
    "actor_trajectory('RvYS', 'RightHand_uNGy', 0.0, 0.1, T)",
]


def _counts(engine) -> tuple[int, int, int]:
    (threads,) = engine.raw("statistics(threads, N)")
    (engines,) = engine.raw("aggregate_all(count, current_engine(_), N)")
    (open_queries,) = engine.raw("kb_run:kb_open_count(N)")
    return int(threads["N"]), int(engines["N"]), int(open_queries["N"])


def test_threads_get_single_threaded_answers(engine) -> None:
    expected = {text: engine.query(text) for text in QUERIES}
    assert all(expected[t] for t in QUERIES), [t for t in QUERIES if not expected[t]]
    before = _counts(engine)
    py_threads = threading.active_count()
    errors: list[tuple[str, BaseException]] = []
    mismatches: list[str] = []
    done = [0] * THREADS

    def worker(k: int) -> None:
        rnd = random.Random(1000 + k)
        for _ in range(PER_THREAD):
            text = rnd.choice(QUERIES)
            try:
                got = engine.query(text)
            except BaseException as e:  # noqa: BLE001 - every error is a failure here
                errors.append((text, e))
                continue
            if got != expected[text]:
                mismatches.append(text)
            done[k] += 1

    with ThreadPoolExecutor(max_workers=THREADS) as pool:
        list(pool.map(worker, range(THREADS)))

    assert errors == []
    assert mismatches == []
    assert done == [PER_THREAD] * THREADS
    after = _counts(engine)
    assert after == before, f"threads, engines, open queries before {before}, after {after}"
    assert after[1:] == (0, 0)
    assert threading.active_count() <= py_threads


def test_open_queries_paged_from_threads(engine) -> None:
    """Paged queries interleaved from several threads each see their own solutions."""
    text = "episode_tag(E, u_0), occurs(E, Ev, S, En)"
    full = engine.query(text)

    def pages(_: int) -> list:
        page = engine.open_query(text, 7)
        rows = list(page.solutions)
        while page.more:
            page = engine.next_solutions(page.id, 7)
            rows.extend(page.solutions)
        return rows

    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(pages, range(16)))
    assert all(r == full for r in results)
    assert _counts(engine)[1:] == (0, 0)
