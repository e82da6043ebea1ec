"""CSV files of dataclass rows, written the same way by every experiment (``sim.experiments``,
``sim.specialisation``): a header line of the column names, booleans as ``true``/``false``,
floats with full precision (``repr``)."""
from __future__ import annotations

import csv
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

__all__ = ["write_rows"]


def write_rows(rows: Iterable[Any], columns: Sequence[str], path: Path) -> Path:
    """Write ``rows`` (objects with the attributes ``columns``) to ``path``; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for r in rows:
            w.writerow([("true" if v else "false") if isinstance(v, bool) else repr(v) if isinstance(v, float) else v
                        for v in (getattr(r, c) for c in columns)])
    return path
