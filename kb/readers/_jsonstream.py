"""The stream of JSON documents in a log file, with error positions as "line L, column C".

A file holds JSON documents one after another (pretty-printed, one per line, or with no
whitespace between them: ``...}{...``), or one JSON array of documents. NaN and Infinity
tokens are rejected; each error is an :class:`kb.errors.InvalidLog` naming the file and
the position.
"""
from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any, Iterator, Optional

from kb.errors import InvalidLog

__all__ = ["JsonStream", "decode_text", "position"]

_WS = re.compile(r"[ \t\n\r]*")
# Strings are matched first so that "NaN" inside a name is not mistaken for a token.
_CONSTANT = re.compile(r'"(?:[^"\\]|\\.)*"|(-?Infinity|NaN)')
# An integer too long for Python's int conversion (``sys.get_int_max_str_digits``, 4300).
_LONG_INT = re.compile(r'"(?:[^"\\]|\\.)*"|(?<![0-9.eE+\-])(-?[0-9]{4301,})(?![.eE0-9])')


class _BadConstant(ValueError):
    """Raised from inside the JSON scanner on NaN/Infinity tokens."""


def _ws_end(text: str, pos: int) -> int:
    """Offset of the first non-whitespace character at or after ``pos``."""
    m = _WS.match(text, pos)
    return m.end() if m else pos


def _reject_constant(token: str) -> Any:
    raise _BadConstant(token)


def position(text: str, offset: int) -> str:
    """The position ``line L, column C`` (both from 1) of a character offset."""
    line = text.count("\n", 0, offset) + 1
    column = offset - text.rfind("\n", 0, offset)
    return f"line {line}, column {column}"


def decode_text(path: Path, data: bytes) -> str:
    """The UTF-8 text (an optional byte-order mark dropped) of a file's bytes."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise InvalidLog(str(path), f"byte {e.start}", f"expected UTF-8 text, got byte {data[e.start:e.start + 1]!r}") from None


class JsonStream:
    """Iterates the JSON documents of a text with their start offsets."""

    def __init__(self, path: Path, text: str) -> None:
        self.path = str(path)
        self.text = text
        self.decoder = json.JSONDecoder(parse_constant=_reject_constant)

    def fail(self, offset: int, message: str) -> InvalidLog:
        """The error for ``message`` at character ``offset`` of this file."""
        return InvalidLog(self.path, position(self.text, offset), message)

    def _decode(self, idx: int, number: int) -> tuple[Any, int]:
        text = self.text
        try:
            return self.decoder.raw_decode(text, idx)
        except _BadConstant as e:
            for m in _CONSTANT.finditer(text, idx):
                if m.group(1):
                    idx = m.start(1)
                    break
            raise self.fail(idx, f"expected a finite number in document {number}, got {str(e)!r}") from None
        except json.JSONDecodeError as e:
            if e.pos >= len(text.rstrip()):
                msg = f"expected the rest of document {number} (started at {position(text, idx)}), got the end of the file"
            else:
                msg = f"expected well-formed JSON in document {number}, got {e.msg.lower()} at {text[e.pos:e.pos + 12]!r}"
            raise self.fail(e.pos, msg) from None
        except RecursionError:
            raise self.fail(idx, f"expected a tick document, got JSON nested too deeply in document {number}") from None
        except ValueError:  # the int conversion's digit limit
            at, digits = idx, 0
            for m in _LONG_INT.finditer(text, idx):
                if m.group(1):
                    at, digits = m.start(1), len(m.group(1).lstrip("-"))
                    break
            raise self.fail(at, f"expected a number of at most 4300 digits in document {number}, "
                                f"got one of {digits or 'more'} digits") from None

    def documents(self, limit: Optional[int] = None) -> Iterator[tuple[int, int, Any]]:
        """Yield ``(start offset, end offset, document)``; at most ``limit`` documents."""
        text = self.text
        n = len(text)
        idx = _ws_end(text, 0)
        if idx >= n:
            raise self.fail(0, "expected at least one JSON document, got an empty file")
        in_array = text[idx] == "["
        if in_array:
            idx = _ws_end(text, idx + 1)
        number = 0
        while idx < n:
            if in_array and text[idx] == "]":
                idx = _ws_end(text, idx + 1)
                if idx < n:
                    raise self.fail(idx, f"expected the end of the file after the array of documents, got {text[idx:idx + 12]!r}")
                return
            number += 1
            doc, end = self._decode(idx, number)
            yield idx, end, doc
            if limit is not None and number >= limit:
                return
            idx = _ws_end(text, end)
            if in_array:
                if idx < n and text[idx] == ",":
                    idx = _ws_end(text, idx + 1)
                elif idx >= n or text[idx] != "]":
                    got = text[idx:idx + 12] if idx < n else "the end of the file"
                    raise self.fail(min(idx, n), f"expected ',' or ']' after document {number}, got {got!r}")
        if in_array:
            raise self.fail(n, "expected ']' closing the array of documents, got the end of the file")
