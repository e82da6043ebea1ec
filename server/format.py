"""Printing query answers for people (the CLI and the REPL), toplevel style."""
from __future__ import annotations

import json
import re
from typing import Any

from ontology import short_name

__all__ = ["format_value", "format_solution"]

_PLAIN_ATOM = re.compile(r"^[a-z][A-Za-z0-9_]*$")
_PREFIXED = re.compile(r"^([a-z][A-Za-z0-9_]*):([A-Za-z_][A-Za-z0-9_]*)$")


def _atom(text: str) -> str:
    if _PLAIN_ATOM.match(text):
        return text
    short = short_name(text)
    m = _PREFIXED.match(short)
    if m and short != text:
        local = m.group(2)
        return f"{m.group(1)}:{local if _PLAIN_ATOM.match(local) else _quote(local)}"
    return _quote(short if short != text else text)


def _quote(text: str) -> str:
    return "'" + text.replace("\\", "\\\\").replace("'", "\\'") + "'"


def format_value(v: Any) -> str:
    """Prolog-like text of a JSON answer value; IRIs in known namespaces shortened."""
    if v is None:
        return "_"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return _atom(v)
    if isinstance(v, list):
        return "[" + ", ".join(format_value(x) for x in v) + "]"
    if isinstance(v, dict) and set(v) == {"functor", "args"}:
        args = v["args"]
        if v["functor"] == "-" and len(args) == 2:
            return f"{format_value(args[0])}-{format_value(args[1])}"
        return f"{_atom(v['functor'])}(" + ", ".join(format_value(a) for a in args) + ")"
    return json.dumps(v)


def format_solution(solution: dict[str, Any]) -> str:
    """``X = a, Y = b`` for one solution; ``true`` when it binds nothing."""
    parts = [f"{k} = {format_value(v)}" for k, v in solution.items() if v is not None]
    return ",\n".join(parts) if parts else "true"
