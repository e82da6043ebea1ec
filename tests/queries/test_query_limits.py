"""Every limit that stops an answer of ``Engine.query()`` says so.

The goals are cheap (between/3, numlist/3) and big enough to cross each limit: the page byte
budget of run.pl (4 x ``KB_QUERY_MAX_ANSWER_BYTES``, at least 1 MB), ``KB_QUERY_MAX_SOLUTIONS``,
``KB_QUERY_MAX_ANSWER_BYTES`` per binding, and ``KB_QUERY_TIME_LIMIT`` shared by all pages.
"""
from __future__ import annotations

import time
from typing import Any, Iterator

import pytest

from kb.errors import QueryLimitExceeded
from kb.memory import Memory
from kb.settings import Settings

pytestmark = pytest.mark.prolog

#: 9,000 rows of ~600 bytes each: 5.4 MB, beyond one page's 4 MB budget.
OVER_THE_PAGE_BUDGET = "between(1, 9000, X), numlist(1, 150, L)"


def _engine_with(memory: Memory, settings: Settings, **limits: Any) -> Iterator[Any]:
    """An engine over ``memory`` with ``settings`` but for ``limits``, closed afterwards."""
    from queries.engine import Engine

    e = Engine(memory, settings.model_copy(update=limits))
    yield e
    e.close()


@pytest.fixture
def limited(real_memory: Memory, real_settings: Settings) -> Iterator[Any]:
    """An engine over the session's memory with small limits: 50 solutions, 1,000-byte values."""
    yield from _engine_with(real_memory, real_settings, query_max_solutions=50, query_max_answer_bytes=1000)


def _open_queries(engine: Any) -> int:
    return int(engine.raw("kb_run:kb_open_count(N)")[0]["N"])


def test_pages_past_the_byte_budget_bring_every_solution(engine: Any) -> None:
    rows = engine.query(OVER_THE_PAGE_BUDGET)
    assert len(rows) == 9000 and [r["X"] for r in rows] == list(range(1, 9001))
    assert rows.truncated is False and rows.limit is None and rows.delivered == 9000
    rows.raise_if_truncated()
    assert _open_queries(engine) == 0


def test_max_solutions_is_reported(limited: Any) -> None:
    rows = limited.query("between(1, 51, X)")
    assert len(rows) == 50 and rows.truncated is True and rows.limit == "max_solutions" and rows.cap == 50
    with pytest.raises(QueryLimitExceeded) as info:
        rows.raise_if_truncated()
    assert info.value.limit == "max_solutions" and "KB_QUERY_MAX_SOLUTIONS" in str(info.value)
    assert "\n" not in str(info.value)
    assert _open_queries(limited) == 0


def test_exactly_max_solutions_is_complete(limited: Any) -> None:
    rows = limited.query("between(1, 50, X)")
    assert len(rows) == 50 and rows.truncated is False
    rows.raise_if_truncated()


def test_callers_limit_is_reported_and_not_an_error(limited: Any) -> None:
    rows = limited.query("between(1, 10, X)", limit=3)
    assert rows == [{"X": 1}, {"X": 2}, {"X": 3}]
    assert rows.truncated is True and rows.limit == "limit"
    rows.raise_if_truncated()  # the caller asked for at most 3


def test_cut_bindings_are_reported(limited: Any) -> None:
    rows = limited.query("member(N, [10, 1000, 20]), numlist(1, N, L)")
    assert [isinstance(r["L"], dict) for r in rows] == [False, True, False]
    assert rows.truncated is True and rows.limit == "max_answer_bytes" and rows.cut_values == 1
    with pytest.raises(QueryLimitExceeded) as info:
        rows.raise_if_truncated()
    assert info.value.limit == "max_answer_bytes" and "KB_QUERY_MAX_ANSWER_BYTES" in str(info.value)


def test_the_pages_share_one_time_limit(real_memory: Memory, real_settings: Settings) -> None:
    from queries.engine import Engine

    e = Engine(real_memory, real_settings.model_copy(update={"query_time_limit": 1.0}))
    try:
        t0 = time.monotonic()
        with pytest.raises(QueryLimitExceeded) as info:  # ~7 rows of 590 kB a page, 2,000 rows
            e.query("between(1, 2000, _), numlist(1, 100000, L)")
        assert info.value.limit == "time_limit"
        assert time.monotonic() - t0 < 1.0 + 1.5
        assert _open_queries(e) == 0
    finally:
        e.close()


def test_result_is_still_a_list(engine: Any) -> None:
    rows = engine.query("member(X, [1, 2])")
    assert isinstance(rows, list) and rows == [{"X": 1}, {"X": 2}]
    assert engine.query("fail") == [] and engine.query("true") == [{}]


@pytest.fixture
def few_inferences(real_memory: Memory, real_settings: Settings) -> Iterator[Any]:
    """An engine whose solutions may take 200,000 inferences each, under a 30 s time limit."""
    yield from _engine_with(real_memory, real_settings, query_inference_limit=200_000, query_time_limit=30.0)


@pytest.mark.parametrize("sandboxed", [False, True], ids=["one_call", "query_thread"])
def test_a_search_without_solutions_stops_at_the_inference_limit(few_inferences: Any, sandboxed: bool) -> None:
    """Counted, not armed (queries/inference_watch.pl): only the watch's alarm stops this search before its
    30 s time limit, in the Prolog thread (kb_all/10) and in a query thread alike."""
    with pytest.raises(QueryLimitExceeded) as info:
        few_inferences.query("repeat, fail", sandboxed=sandboxed)
    assert info.value.limit == "inference_limit"


@pytest.mark.parametrize("sandboxed", [False, True], ids=["one_call", "query_thread"])
def test_the_inference_limit_holds_for_each_solution_not_for_all(few_inferences: Any, sandboxed: bool) -> None:
    """3,000 solutions of ~100 inferences each: 300,000 in all, past the limit, each far within it (one call:
    the page past the limit runs again with the limit armed per solution)."""
    rows = few_inferences.query("between(1, 3000, X), numlist(1, 100, _)", limit=3000, sandboxed=sandboxed)
    assert [r["X"] for r in rows] == list(range(1, 3001))


@pytest.mark.parametrize("sandboxed", [False, True], ids=["one_call", "query_thread"])
def test_a_later_solution_past_the_inference_limit_stops_the_query(few_inferences: Any, sandboxed: bool) -> None:
    with pytest.raises(QueryLimitExceeded) as info:
        few_inferences.query("member(N, [10, 1000000]), numlist(1, N, _)", sandboxed=sandboxed)
    assert info.value.limit == "inference_limit"
