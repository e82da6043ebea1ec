"""Columnar reading of a BSON file whose documents share one layout (mongodump of a logger's collection).

A logger writes every document with the same keys in the same order and the same value
types; only string lengths differ. :func:`scan_columns` takes the layout of the first
document as a template and walks all documents at once with numpy, checking at every
element the type byte, the key and (for strings and sub-documents) the lengths, and at
the end that the walk lands on the document's terminator. Documents that match yield
their values by gathers; the others are flagged for the caller to decode one by one with
the ``bson`` module (so they are still read, only slower, and errors there name the
document).
"""
from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import Optional

import numpy as np

__all__ = ["Column", "document_bounds", "scan_columns"]

_I32 = struct.Struct("<i")
#: BSON element types the template walk understands: type byte -> fixed value size (None: string).
_FIXED = {0x01: 8, 0x07: 12, 0x08: 1, 0x09: 8, 0x0A: 0, 0x10: 4, 0x11: 8, 0x12: 8}
_STRING, _DOCUMENT = 0x02, 0x03
_NUMERIC = {0x01: "<f8", 0x09: "<i8", 0x10: "<i4", 0x12: "<i8"}


@dataclass
class Column:
    """One field of the matching documents.

    Attributes
    ----------
    kind : int
        The BSON type byte (0x01 double, 0x02 string, 0x09 UTC date ms, 0x10 int32, 0x12 int64).
    values : ndarray or None
        Numbers, shape (n,), for numeric kinds (the date as int64 milliseconds).
    offsets, lengths : ndarray or None
        For strings: start of the bytes and their length without the terminating NUL.
    """

    kind: int
    values: Optional[np.ndarray] = None
    offsets: Optional[np.ndarray] = None
    lengths: Optional[np.ndarray] = None


def document_bounds(data: bytes) -> tuple[np.ndarray, np.ndarray, Optional[tuple[int, int, str]]]:
    """Starts and lengths of the top-level documents of a BSON byte string.

    Returns the documents found before the first bad length and, if there is one, its
    ``(document index, byte offset, what was wrong)``.
    """
    starts: list[int] = []
    append, n, i, unpack = starts.append, len(data), 0, _I32.unpack_from
    bad: Optional[tuple[int, int, str]] = None
    while i < n:
        if n - i < 5:
            bad = (len(starts), i, f"expected a document of at least 5 bytes, got {n - i} trailing bytes")
            break
        size = unpack(data, i)[0]
        if size < 5 or i + size > n:
            bad = (len(starts), i, f"expected a document length within the file, got {size}")
            break
        append(i)
        i += size
    s = np.asarray(starts, dtype=np.int64)
    return s, np.diff(np.r_[s, i]).astype(np.int64), bad


def _template(data: bytes, start: int) -> Optional[list[tuple[str, int, bytes]]]:
    """The element sequence of one document: ``(path, type, key)`` with ``("", 0, b"")`` closing a sub-document."""
    out: list[tuple[str, int, bytes]] = []

    def walk(pos: int, prefix: str) -> Optional[int]:
        end = pos + _I32.unpack_from(data, pos)[0] - 1
        pos += 4
        while pos < end:
            kind = data[pos]
            key_end = data.index(b"\x00", pos + 1)
            key = data[pos + 1:key_end]
            path = prefix + key.decode("utf-8", "replace")
            out.append((path, kind, key))
            pos = key_end + 1
            if kind in _FIXED:
                pos += _FIXED[kind]
            elif kind == _STRING:
                pos += 4 + _I32.unpack_from(data, pos)[0]
            elif kind == _DOCUMENT:
                sub = walk(pos, path + ".")
                if sub is None:
                    return None
                out.append(("", 0, b""))
                pos = sub
            else:
                return None
        return end + 1

    try:
        return out if walk(start, "") is not None else None
    except (ValueError, struct.error, IndexError):
        return None


#: Bytes appended to the buffer so that gathers near its end need no bounds checks.
_PAD = 256


class _Walk:
    """State of the vectorised walk: the padded buffer, one position per document and the match mask.

    Positions never pass their document's last byte (a bad length is clamped there and then
    fails the checks), so a gather of up to ``_PAD`` bytes stays inside the buffer.
    """

    def __init__(self, data: bytes, starts: np.ndarray, lengths: np.ndarray) -> None:
        self.buf = np.frombuffer(data + bytes(_PAD), dtype=np.uint8)
        self.ends = starts + lengths - 1
        self.pos = starts + 4
        self.ok = np.ones(len(starts), dtype=bool)

    def advance(self, to: np.ndarray) -> None:
        self.pos = np.minimum(to, self.ends)

    def byte(self, at: np.ndarray) -> np.ndarray:
        return self.buf[at]

    def gather(self, at: np.ndarray, width: int, dtype: str) -> np.ndarray:
        return np.ascontiguousarray(self.buf[at[:, None] + np.arange(width)]).view(dtype).reshape(-1)

    def expect_key(self, kind: int, key: bytes) -> np.ndarray:
        """Check the type byte and the key at each position; return the value offsets."""
        expected = np.frombuffer(bytes([kind]) + key + b"\x00", dtype=np.uint8)
        self.ok &= (self.buf[self.pos[:, None] + np.arange(len(expected))] == expected).all(axis=1)
        return self.pos + 2 + len(key)


def scan_columns(data: bytes, starts: np.ndarray, lengths: np.ndarray,
                 wanted: tuple[str, ...]) -> tuple[dict[str, Column], np.ndarray]:
    """Columns ``wanted`` (dotted paths) of the documents that share the first one's layout.

    Returns the columns (values of non-matching documents are garbage) and the mask of the
    matching documents; with no documents, or a first document that lacks a wanted field,
    no document matches.
    """
    n = len(starts)
    template = _template(data, int(starts[0])) if n else None
    if (template is None or not set(wanted) <= {p for p, _, _ in template}
            or max(len(k) for _, _, k in template) > _PAD - 16):
        return {}, np.zeros(n, dtype=bool)
    w = _Walk(data, starts, lengths)
    opened: list[np.ndarray] = []
    cols: dict[str, Column] = {}
    for path, kind, key in template:
        if kind == 0:  # the end of a sub-document: its terminator and its declared length
            begin = opened.pop()
            w.ok &= w.byte(w.pos) == 0
            w.ok &= w.gather(begin, 4, "<i4").astype(np.int64) == w.pos - begin + 1
            w.advance(w.pos + 1)
            continue
        v = w.expect_key(kind, key)
        if kind == _DOCUMENT:
            opened.append(v)
            w.advance(v + 4)
        elif kind == _STRING:
            size = w.gather(v, 4, "<i4").astype(np.int64)
            w.ok &= size >= 1
            w.ok &= w.byte(np.clip(v + 4 + size - 1, 0, w.ends)) == 0
            if path in wanted:
                cols[path] = Column(kind, offsets=v + 4, lengths=size - 1)
            w.advance(v + 4 + np.maximum(size, 1))
        else:
            if path in wanted:
                cols[path] = Column(kind, values=w.gather(v, _FIXED[kind], _NUMERIC[kind]) if kind in _NUMERIC else None)
            w.advance(v + _FIXED[kind])
    w.ok &= w.pos == w.ends
    w.ok &= w.byte(w.pos) == 0
    return cols, w.ok
