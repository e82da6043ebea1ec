"""Writing Python values as Prolog source text (for the generated fact files)."""
from __future__ import annotations

import math

__all__ = ["atom", "string", "number", "value"]


def _escape(text: str, quote: str) -> str:
    out = text.replace("\\", "\\\\").replace(quote, "\\" + quote)
    return out.replace("\n", "\\n").replace("\r", "\\r").replace("\t", "\\t")


def atom(text: str) -> str:
    """A quoted Prolog atom."""
    return "'" + _escape(text, "'") + "'"


def string(text: str) -> str:
    """A Prolog string (double-quoted)."""
    return '"' + _escape(text, '"') + '"'


def number(x: float | int) -> str:
    """A Prolog number; floats always carry a dot, infinities are ``1.0Inf``."""
    if isinstance(x, bool):
        raise TypeError(f"expected a number, got {x!r}")
    if isinstance(x, int):
        return str(x)
    if math.isnan(x):
        return "1.5NaN"
    if math.isinf(x):
        return "1.0Inf" if x > 0 else "-1.0Inf"
    r = repr(float(x))
    if "e" in r and "." not in r.split("e")[0]:
        mant, exp = r.split("e")
        r = f"{mant}.0e{exp}"
    return r


def value(x: object) -> str:
    """Prolog text of a Python value: str → string, bool → atom, number → number."""
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, (int, float)):
        return number(x)
    return string(str(x))
