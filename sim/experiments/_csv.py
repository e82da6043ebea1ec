"""CSV files of dataclass rows, the same way for every experiment (``sim.experiments.table_setting``,
``sim.experiments.specialisation``): a header line of the field names, booleans as ``true``/``false``,
floats with full precision (``repr``); reading converts each column back by the field's
annotation (``bool``, ``int``, ``float``, else text)."""
from __future__ import annotations

import csv
from collections.abc import Iterable
from dataclasses import fields
from pathlib import Path
from typing import Any, TypeVar

__all__ = ["read_rows", "write_rows"]

T = TypeVar("T")


def _columns(cls: type) -> list[str]:
    return [f.name for f in fields(cls)]


def write_rows(rows: Iterable[Any], cls: type, path: Path) -> Path:
    """Write ``rows`` (instances of the dataclass ``cls``) to ``path``; returns the path."""
    columns = _columns(cls)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for r in rows:
            w.writerow([("true" if v else "false") if isinstance(v, bool) else repr(v) if isinstance(v, float) else v
                        for v in (getattr(r, c) for c in columns)])
    return path


def _value(kind: Any, name: str, text: str) -> Any:
    if kind in ("bool", bool):
        if text not in ("true", "false"):
            raise ValueError(f"{name} {text!r}")
        return text == "true"
    if kind in ("int", int):
        return int(text)
    if kind in ("float", float):
        return float(text)
    return text


def read_rows(path: Path, cls: type[T]) -> list[T]:
    """The rows of a file :func:`write_rows` wrote for ``cls``; ValueError naming the file and
    line otherwise."""
    path = Path(path)
    columns = _columns(cls)
    kinds = {f.name: f.type for f in fields(cls)}  # type: ignore[arg-type]
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames != columns:
            raise ValueError(f"{path}: line 1: expected the columns {columns!r}, got {reader.fieldnames!r}")
        rows = []
        for line, rec in enumerate(reader, start=2):
            try:
                rows.append(cls(**{c: _value(kinds.get(c), c, v) for c, v in rec.items()}))
            except (TypeError, ValueError) as e:
                raise ValueError(f"{path}: line {line}: expected a row of {', '.join(columns)}, got {e}") from None
    return rows
