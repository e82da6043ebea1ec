"""The C writer's pages handed over in C (queries/_pages.py): the same solutions as written in Prolog."""
from __future__ import annotations

import asyncio
import json
import re
import threading
import time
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


def _printf_text(x: float) -> str:
    """A float's JSON text as the C writer defines it: %.15g if that reads back as ``x``, else %.16g if that does,
    else %.17g; ".0" added to an integral text (Python's % formatting rounds as C's printf does: correctly,
    halfway cases to even)."""
    text = next(t for t in ("%.15g" % x, "%.16g" % x, "%.17g" % x) if float(t) == x)
    return text if ("." in text or "e" in text) else text + ".0"


def test_a_json_page_writes_each_float_as_printf_would(engine: Any) -> None:
    import math
    import random
    import struct

    rng = random.Random(7)
    floats = [0.1, 1.0, -0.0, 100.0, 1e22, 1e15, 1e16, 1e17, 1e-05, 0.0001234, 123456789012345.0,
              0.085445806384086609, 2.0 ** -25, 1125899906842624.25, 1.7976931348623157e308, 2.2250738585072014e-308]
    floats += [struct.unpack("<d", struct.pack("<Q", rng.getrandbits(52) | rng.randrange(1, 2046) << 52))[0]
               for _ in range(150)]  # any normal double, either sign
    floats += [struct.unpack("<f", struct.pack("<f", rng.uniform(-5, 5)))[0] for _ in range(100)]  # float32 poses
    # powers of two whose shortest 16 digits are not %.16g's (the doubles below them lie closer than those above)
    floats += [2.0 ** e for e in (-1017, -1007, -957, -921, -808, -383, -140)]
    # halfway between two 17-digit decimals (printf rounds them to even)
    floats += [math.ldexp(2 * rng.randrange(10 ** 17 // 5 ** k // 2, min(2 ** 52, 10 ** 18 // 5 ** k) // 2) + 1, -k)
               for k in range(2, 26) for _ in range(3)]
    goal = f"member(X, [{', '.join(repr(x) for x in floats)}])"
    page = asyncio.run(engine.aopen_query(goal, 1000, sandboxed=True, fmt="json"))
    assert isinstance(page.rows, str) and page.more is False
    assert re.findall(r'"X":([^,}]+)', page.rows) == [_printf_text(x) for x in floats]


def test_cbor_rows_decode_to_dicts_with_or_without_rows_written_in_prolog() -> None:
    import cbor2

    from queries._results import decode_cbor_rows

    names = ["X", "Y"]
    arrays = cbor2.dumps([[1, "a"], [2.5, [1.0, None]]])
    assert decode_cbor_rows(arrays, names) == [{"X": 1, "Y": "a"}, {"X": 2.5, "Y": [1.0, None]}]
    mixed = cbor2.dumps([[1, "a"], cbor2.CBORTag(262, b'{"X":"\\u00e9","Y":3}'), [2, "b"]])
    assert decode_cbor_rows(mixed, names) == [{"X": 1, "Y": "a"}, {"X": "é", "Y": 3}, {"X": 2, "Y": "b"}]
    assert decode_cbor_rows(cbor2.dumps([]), names) == []


#: One binding of each kind the C writer writes as marshal data, and two it leaves to answer_json.pl (an
#: integer past 64 bits, a partial list): each with its JSON value, worked out by hand from answer_json.pl's rules.
KINDS = [
    ("0", 0), ("-1", -1), ("2147483647", 2147483647), ("2147483648", 2147483648), ("-2147483648", -2147483648),
    ("-2147483649", -2147483649), ("9223372036854775807", 9223372036854775807),
    ("-9223372036854775808", -9223372036854775808), ("1180591620717411303424", 2 ** 70),
    ("1.5", 1.5), ("-0.0", -0.0), ("1.0Inf", "inf"), ("-1.0Inf", "-inf"), ("1.5NaN", "nan"),
    ("abc", "abc"), ("'\u00e9t\u00e9'", "\u00e9t\u00e9"), ("'" + "a" * 300 + "'", "a" * 300),
    ("\"s\"", "s"), ("\"\u00fc\"", "\u00fc"), ("\"" + "b" * 300 + "\"", "b" * 300), ("[]", []),
    ("[1, [2.0, x], []]", [1, [2.0, "x"], []]), ("g(1, [abc])", {"functor": "g", "args": [1, ["abc"]]}),
    ("_", None), ("[a|_]", {"functor": "[|]", "args": ["a", None]}),
]


def test_engine_query_takes_every_kind_of_value_as_marshal_data(engine: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    import math

    import queries.engine as engine_module
    from queries._pages import answer_writer, take_page
    from queries._results import MARSHAL_LIST

    if answer_writer() is None:
        pytest.skip("the C page writer is not built (make native)")
    pages: list[Any] = []
    monkeypatch.setattr(engine_module, "_take_page", lambda lib, qid, goal: pages.append(take_page(lib, qid, goal))
                        or pages[-1])
    terms = ", ".join(t for t, _ in KINDS)
    goal = f"member(X, [{terms}]), Y = abc, Z = X"  # Y: an atom repeated on every row (a reference after the first)
    got = list(engine.query(goal))
    assert len(pages) == 1 and pages[0].split(b"\n", 1)[1][0] == MARSHAL_LIST
    assert len(got) == len(KINDS)
    for row, (term, want) in zip(got, KINDS):
        assert list(row) == ["X", "Y", "Z"] and row["Y"] == "abc", term
        for v in (row["X"], row["Z"]):
            assert v == want and type(v) is type(want), term
    assert math.copysign(1.0, got[10]["X"]) == -1.0  # -0.0 keeps its sign


def test_a_row_left_to_prolog_takes_back_the_references_it_gave(engine: Any) -> None:
    """The first row gives the names and a new atom their references, then fails on an integer past 64 bits:
    answer_json.pl writes it, and the next rows write those texts again (a reference to the failed row's
    bytes would not decode)."""
    from queries._pages import answer_writer

    if answer_writer() is None:
        pytest.skip("the C page writer is not built (make native)")
    big = 2 ** 70
    got = list(engine.query(f"member(X-Y, [q1-{big}, q1-2, q2-{big}, q2-3])"))
    assert got == [{"X": "q1", "Y": big}, {"X": "q1", "Y": 2}, {"X": "q2", "Y": big}, {"X": "q2", "Y": 3}]


def _references(engine: Any, prefix: str, suffix: str) -> int:
    """How often the atom ``prefix + suffix`` is registered (made here, so no goal text names it)."""
    (r,) = engine.raw(f"atom_concat({prefix}, {suffix}, A), '$atom_references'(A, N)")
    return int(r["N"])


def test_a_page_a_query_stopped_in_gives_back_its_atoms(engine: Any) -> None:
    """A row's new atom is registered by the page it is written into; the page of a query that raised,
    or that was killed, before sending it unregisters it as a sent page does."""
    from queries._pages import answer_writer

    if answer_writer() is None:
        pytest.skip("the C page writer is not built (make native)")
    with pytest.raises(QueryError, match="oops"):
        engine.open_query("member(X, [a, b]), atom_concat(kb_probe_raised_, X, A), (X == b -> throw(oops) ; true)",
                          5, sandboxed=True)
    assert _references(engine, "kb_probe_raised_", "a") == 0
    qid = engine.new_query_id()
    out: list[Any] = []

    def run() -> None:
        try:
            engine.query("member(X, [a, b]), atom_concat(kb_probe_killed_, X, A), (X == b -> repeat, fail ; true)",
                         sandboxed=True, qid=qid)
        except QueryError as e:  # the cancel's
            out.append(e)

    t = threading.Thread(target=run, daemon=True)
    t.start()
    end = time.monotonic() + 10
    while qid not in engine._tids and time.monotonic() < end:  # its page holds row a, then loops
        time.sleep(0.01)
    time.sleep(0.1)
    assert engine.cancel(qid) is True
    t.join(5)
    assert [type(e).__name__ for e in out] == ["QueryCancelled"]
    assert _references(engine, "kb_probe_killed_", "a") == 0
