"""The pages the C page writer keeps for Python (queries/answer_native/kb_answer_keep.c).

A finished page of the C writer can stay in C under its query's id (run.pl ``kb_all/10`` with
``keep``, a query thread's ``send_page/2``); Python takes its bytes here through ctypes, from the
library Prolog loaded, so that the page never becomes a Prolog string.
"""
from __future__ import annotations

import ctypes
from typing import Any

from kb.errors import QueryError
from queries._prolog_thread import PROLOG_DIR
from queries._qthreads import binary_page

__all__ = ["answer_writer", "drop_page", "take_page"]

_WRITER: list[Any] = []  # the C page writer's library (queries/answer_native), or None, once looked up


def answer_writer() -> Any:
    """The C page writer's library as ctypes sees it (the one Prolog loaded), or None when it is not loaded."""
    if not _WRITER:
        so = PROLOG_DIR / "answer_native" / "_build" / "kb_answer.so"
        lib = None
        try:
            if so.exists():
                lib = ctypes.CDLL(str(so))  # the handle Prolog's load_foreign_library/2 opened: the same pages
                lib.kb_answer_take.argtypes = [ctypes.c_int64, ctypes.POINTER(ctypes.c_void_p),
                                               ctypes.POINTER(ctypes.c_size_t)]
                lib.kb_answer_take.restype = ctypes.c_int
                lib.kb_answer_free.argtypes = [ctypes.c_void_p]
        except (OSError, AttributeError):  # not loadable, or built before kb_answer_take(): pages come as text
            lib = None
        _WRITER.append(lib)
    return _WRITER[0]


def _taken(lib: Any, qid: int) -> "bytes | None":
    """The bytes of the page kept under ``qid``, taken out of C and freed there; None if none is kept."""
    ptr, size = ctypes.c_void_p(), ctypes.c_size_t()
    if lib is None or not lib.kb_answer_take(qid, ctypes.byref(ptr), ctypes.byref(size)):
        return None
    try:
        return ctypes.string_at(ptr.value, size.value) if ptr.value else b""
    finally:
        lib.kb_answer_free(ptr)


def take_page(lib: Any, qid: int, goal: str) -> "str | bytes":
    """The page the C writer kept under ``qid`` (run.pl ``kb_all/10`` with ``keep``, ``send_page/2``).

    As a reply brings it (:func:`queries._qthreads.reply_value`): the bytes of a CBOR or marshal
    page, the text of a JSON page. Raises :class:`QueryError` (on ``goal``) when no page is kept under it.
    """
    data = _taken(lib, qid)
    if data is None:
        raise QueryError(goal, f"expected the page of query {qid} kept by the C page writer, found none")
    return data if binary_page(data) else data.decode("utf-8")


def drop_page(qid: int) -> None:
    """Free the page kept under ``qid`` whose caller went away (cancelled or timed out), if one is kept."""
    _taken(answer_writer(), qid)
