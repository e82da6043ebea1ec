"""The C writer's pages handed over in C (queries/_pages.py): the same solutions as written in Prolog."""
from __future__ import annotations

import asyncio
import json
from typing import Any

import pytest

from kb.errors import QueryError

pytestmark = pytest.mark.prolog

GOAL = "member(X, [1, 2.5, abc, 'http://knowrob.org/kb/knowrob.owl#Bowl', [1.0, b], f(x)]), Y = \"s\""
EXPECTED = [{"X": 1, "Y": "s"}, {"X": 2.5, "Y": "s"}, {"X": "abc", "Y": "s"},
            {"X": "http://knowrob.org/kb/knowrob.owl#Bowl", "Y": "s"}, {"X": [1.0, "b"], "Y": "s"},
            {"X": {"functor": "f", "args": ["x"]}, "Y": "s"}]


def test_engine_query_and_query_threads_give_the_written_values(engine: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    import queries.engine as engine_module
    from queries._pages import answer_writer, take_page

    if answer_writer() is None:
        pytest.skip("the C page writer is not built (make native)")
    taken: list[int] = []
    monkeypatch.setattr(engine_module, "_take_page", lambda lib, qid, goal: taken.append(qid) or take_page(lib, qid, goal))
    assert list(engine.query(GOAL)) == EXPECTED  # one call, the page kept in C (run.pl kb_all/10)
    assert list(engine.query(GOAL, sandboxed=True)) == EXPECTED  # a query thread's pages, replied `kept`
    page = engine.open_query(GOAL, 4, sandboxed=True)
    rest = engine.next_solutions(page.id, 4)
    assert (page.solutions, page.more, rest.solutions, rest.more) == (EXPECTED[:4], True, EXPECTED[4:], False)
    assert len(taken) == 4 and len(set(taken)) == 3  # every page came through C: two queries, then two pages of one


def test_a_json_page_comes_as_its_text(engine: Any) -> None:
    page = asyncio.run(engine.aopen_query(GOAL, 10, sandboxed=True, fmt="json"))
    assert isinstance(page.rows, str) and json.loads(page.rows) == EXPECTED and page.more is False
    page = asyncio.run(engine.aopen_query(GOAL, 10, sandboxed=True))
    assert isinstance(page.rows, bytes) and page.solutions == EXPECTED


def test_taking_a_page_that_is_not_kept_names_the_query() -> None:
    from queries._pages import answer_writer, take_page

    lib = answer_writer()
    if lib is None:
        pytest.skip("the C page writer is not built (make native)")
    with pytest.raises(QueryError, match="expected the page of query 424242 kept by the C page writer, found none"):
        take_page(lib, 424242, "member(X, [1])")
