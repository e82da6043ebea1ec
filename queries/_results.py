"""What ``Engine`` answers: pages of an open query, and every solution of a goal with its limits.

A limit that stops an answer says so: :class:`QueryResult` names it (``KB_QUERY_MAX_SOLUTIONS``,
``KB_QUERY_MAX_ANSWER_BYTES`` or the caller's ``limit``), and a page counts its cut bindings.
"""
from __future__ import annotations

import contextlib
import gc
import json
import marshal
import threading
from collections.abc import Iterator
from itertools import repeat
from typing import Any, Optional, TypeGuard

from kb.errors import QueryLimitExceeded

__all__ = ["LIMIT_SETTINGS", "MARSHAL_LIST", "QueryPage", "QueryResult", "decode_cbor_rows", "decode_marshal_rows",
           "marshal_rows"]


def _embedded_json(*args: Any) -> Any:
    """cbor2's tag hook (its arguments are ``(decoder, tag)`` in cbor2 5, ``(tag, immutable)`` in 6)."""
    import cbor2

    tag = next(a for a in args if isinstance(a, cbor2.CBORTag))
    if tag.tag == 262:  # an answer answer_json.pl wrote: its JSON text
        return json.loads(tag.value)
    return tag


_GC_LOCK = threading.Lock()
_GC_PAUSES = [0, False]  # decodes running now, and whether the collector was on when the first began


@contextlib.contextmanager
def _gc_paused() -> Iterator[None]:
    """Python's cyclic collector off while rows are decoded (they are acyclic: a collection while
    they are made would only walk the heap), on again when the last of the concurrent decodes
    ends, if it was on before the first."""
    with _GC_LOCK:
        if _GC_PAUSES[0] == 0:
            _GC_PAUSES[1] = gc.isenabled()
            gc.disable()
        _GC_PAUSES[0] += 1
    try:
        yield
    finally:
        with _GC_LOCK:
            _GC_PAUSES[0] -= 1
            if _GC_PAUSES[0] == 0 and _GC_PAUSES[1]:
                gc.enable()


def decode_cbor_rows(data: bytes, names: list[str]) -> list[dict[str, Any]]:
    """The solutions of a CBOR page's rows (queries/answer_json.pl), as JSON would decode them.

    A row is an array of the values in the order of ``names`` (the query's variables), or, when
    Prolog wrote it, the JSON object under tag 262.
    """
    import cbor2

    rows = cbor2.loads(data, tag_hook=_embedded_json)
    if dict in set(map(type, rows)):  # a row Prolog wrote (tag 262) is its object already
        return [r if isinstance(r, dict) else dict(zip(names, r)) for r in rows]
    return list(map(dict, map(zip, repeat(names), rows)))  # no Python-level loop: ~15 % less than the above


#: The first byte of a `marshal` page's rows (queries/answer_native/kb_answer_marshal.c): marshal's list, flagged.
MARSHAL_LIST = 0xDB


def marshal_rows(rows: "str | bytes | None") -> TypeGuard[bytes]:
    """Whether a page's rows are marshal data (not JSON text, not CBOR)."""
    return isinstance(rows, bytes) and rows[:1] == bytes([MARSHAL_LIST])


def decode_marshal_rows(data: bytes) -> list[dict[str, Any]]:
    """The solutions of a `marshal` page's rows, as JSON would decode them.

    The C page writer made them (kb_answer_marshal.c) from the rows it wrote, so ``marshal.loads``
    builds the binding dicts itself; a row Prolog wrote comes as a 1-tuple of its JSON text. Only
    the writer's own bytes come here: marshal data is never read from a client.
    """
    rows = marshal.loads(data)
    if tuple in set(map(type, rows)):
        return [json.loads(r[0]) if isinstance(r, tuple) else r for r in rows]
    return rows


class QueryPage:
    """One page of solutions of an open query.

    ``count`` is the number of solutions the query delivered so far (this page's included);
    ``cut_values`` the number of this page's bindings replaced by a truncation marker
    (``{"truncated": true, ...}``: their JSON was longer than ``KB_QUERY_MAX_ANSWER_BYTES``).
    ``rows`` is the page's solutions as Prolog wrote them (queries/answer_json.pl): a JSON array
    (text), a CBOR array (bytes: tag 256, string references, answers written in Prolog as
    embedded JSON under tag 262) or marshal data (bytes: :func:`decode_marshal_rows`), decoded
    into ``solutions`` on first use, so that the HTTP
    service passes them on as they are; ``iris`` the page's distinct IRIs, or None when they
    are not known without decoding.
    """

    __slots__ = ("id", "vars", "more", "count", "cut_values", "rows", "iris", "_solutions")

    def __init__(self, id: int, vars: list[str], solutions: Optional[list[dict[str, Any]]], more: bool,
                 count: int = 0, cut_values: int = 0, rows: "str | bytes | None" = None,
                 iris: Optional[list[str]] = None) -> None:
        self.id, self.vars, self.more, self.count, self.cut_values = id, vars, more, count, cut_values
        self.rows, self.iris, self._solutions = rows, iris, solutions

    @property
    def solutions(self) -> list[dict[str, Any]]:
        """The page's solutions (binding dicts)."""
        if self._solutions is None:
            with _gc_paused():
                if marshal_rows(self.rows):
                    self._solutions = decode_marshal_rows(self.rows)
                elif isinstance(self.rows, bytes):
                    self._solutions = decode_cbor_rows(self.rows, self.vars)
                else:
                    self._solutions = json.loads(self.rows) if self.rows else []
        return self._solutions

    @property
    def rows_json(self) -> str:
        """The solutions as a JSON array (the text Prolog wrote when it wrote JSON)."""
        if isinstance(self.rows, str):
            return self.rows
        return json.dumps(self.solutions, separators=(",", ":"), ensure_ascii=False)

    @property
    def rows_cbor(self) -> bytes:
        """The solutions as a CBOR array of rows (the bytes Prolog wrote when it wrote CBOR).

        Each row is an array of the values in the order of ``vars`` (or a map, for a row Prolog
        wrote as JSON: tag 262, decoded by :func:`decode_cbor_rows`).
        """
        if isinstance(self.rows, bytes) and not marshal_rows(self.rows):
            return self.rows
        import cbor2

        return bytes(cbor2.dumps([[s.get(v) for v in self.vars] for s in self.solutions], string_referencing=True))

    def __repr__(self) -> str:
        return f"QueryPage(id={self.id}, vars={self.vars!r}, solutions={len(self.solutions)}, more={self.more})"


#: The settings behind the limits that can cut an answer, by the name :class:`QueryResult` gives them.
LIMIT_SETTINGS = {"max_solutions": "KB_QUERY_MAX_SOLUTIONS", "max_answer_bytes": "KB_QUERY_MAX_ANSWER_BYTES"}


class QueryResult(list[dict[str, Any]]):
    """All solutions of a goal (a list of binding dicts), and whether a limit cut them short.

    Attributes
    ----------
    goal : the goal's text.
    limit : None when the answer is complete; ``"max_solutions"`` when more solutions remain
        beyond ``KB_QUERY_MAX_SOLUTIONS``, ``"limit"`` when more remain beyond the caller's
        ``limit``, ``"max_answer_bytes"`` when bindings were replaced by a truncation marker.
    cap : the number of solutions asked for at most.
    cut_values : bindings replaced by a truncation marker (``KB_QUERY_MAX_ANSWER_BYTES``).
    """

    def __init__(self, solutions: list[dict[str, Any]], goal: str = "", more: bool = False,
                 cap: int = 0, capped_by_caller: bool = False, cut_values: int = 0) -> None:
        super().__init__(solutions)
        self.goal, self.cap, self.cut_values = goal, cap, cut_values
        self.limit: Optional[str] = None
        if more:
            self.limit = "limit" if capped_by_caller else "max_solutions"
        elif cut_values:
            self.limit = "max_answer_bytes"

    @property
    def truncated(self) -> bool:
        """True if a limit cut the answer (solutions left out or bindings cut)."""
        return self.limit is not None

    @property
    def delivered(self) -> int:
        """The number of solutions delivered (``len``; ``count`` stays the list method)."""
        return len(self)

    def raise_if_truncated(self) -> None:
        """Raise :class:`QueryLimitExceeded` naming the setting to raise if a setting's limit cut the answer.

        A cut at the caller's own ``limit`` is what was asked for and raises nothing.
        """
        if self.limit == "max_solutions":
            kind, msg = self.limit, (f"the answer was cut at {self.cap} solutions ({LIMIT_SETTINGS[self.limit]}) "
                                     f"and more remain; raise {LIMIT_SETTINGS[self.limit]} or ask for fewer")
        elif self.cut_values:
            kind = "max_answer_bytes"
            msg = (f"{self.cut_values} binding(s) of the {len(self)} solutions had a JSON longer than "
                   f"{LIMIT_SETTINGS[kind]} and were cut; raise {LIMIT_SETTINGS[kind]}")
        else:
            return
        raise QueryLimitExceeded(self.goal, kind, msg)
