"""Point clouds in binary PLY (``PointClouds/<Object>.ply`` of a demonstration episode).

The one layout read here is the one the grasp lab writes and most tools do for a bare cloud::

    ply
    format binary_little_endian 1.0
    comment ...                      (any number of comment / obj_info lines)
    element vertex N
    property float x                 (float or float32; exactly x, y, z in this order)
    property float y
    property float z
    end_header
    <N * 12 bytes: little-endian float32 x y z per vertex>

Values are metres in the map frame. The file is hostile input: the header must be that
layout, N at most :data:`MAX_POINTS`, the body exactly ``12 N`` bytes and every value finite
and at most :data:`MAX_COORDINATE` metres in magnitude; anything else is one
:class:`~kb.errors.InvalidLog` naming the file and the header line or byte offset.
"""
from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Sequence

import numpy as np

from kb.errors import InvalidLog

__all__ = ["MAX_POINTS", "MAX_COORDINATE", "MAX_HEADER_BYTES", "read_ply", "parse_ply", "ply_bytes"]

#: Most vertices one cloud may have (a merged depth capture has tens of thousands).
MAX_POINTS = 1_000_000
#: Largest magnitude of a coordinate, metres: a cloud of a room-sized scene is far below it.
MAX_COORDINATE = 1e4
#: Longest header accepted.
MAX_HEADER_BYTES = 4096

_END = b"end_header\n"
_COUNT = re.compile(r"^element vertex (\d{1,12})$")
_FLOAT = ("float", "float32")


def _header_lines(path: str, data: bytes) -> tuple[list[str], int]:
    end = data.find(_END, 0, MAX_HEADER_BYTES + len(_END))
    if not data.startswith(b"ply\n"):
        raise InvalidLog(path, "byte 0", f"expected a PLY file starting 'ply\\n', got {data[:8]!r}")
    if end < 0:
        raise InvalidLog(path, "header", f"expected 'end_header' within the first {MAX_HEADER_BYTES} bytes, got none")
    if data[end - 1:end] != b"\n":
        raise InvalidLog(path, f"byte {end}", "expected 'end_header' on a line of its own, got it after other text")
    try:
        text = data[:end - 1].decode("ascii")
    except UnicodeDecodeError as e:
        raise InvalidLog(path, f"byte {e.start}", "expected an ASCII header, got a non-ASCII byte") from None
    return text.split("\n"), end + len(_END)


def _vertex_count(path: str, lines: list[str]) -> int:
    """N of ``element vertex N`` after checking every header line against the one layout."""
    body = [(k + 1, ln.rstrip("\r")) for k, ln in enumerate(lines) if k > 0]
    body = [(k, ln) for k, ln in body if not (ln.startswith("comment") or ln.startswith("obj_info"))]
    expected = ["format binary_little_endian 1.0", "element vertex N", "property float x", "property float y",
                "property float z"]
    if len(body) != len(expected):
        got = [ln for _, ln in body]
        raise InvalidLog(path, "header", f"expected the header lines {expected!r}, got {got!r}")
    (k0, fmt), (k1, element), *props = body
    if fmt.split() != ["format", "binary_little_endian", "1.0"]:
        raise InvalidLog(path, f"header line {k0}", f"expected 'format binary_little_endian 1.0', got {fmt!r}")
    m = _COUNT.match(element)
    if m is None:
        raise InvalidLog(path, f"header line {k1}", f"expected 'element vertex N', got {element!r}")
    for (k, ln), axis in zip(props, "xyz"):
        words = ln.split()
        if len(words) != 3 or words[0] != "property" or words[1] not in _FLOAT or words[2] != axis:
            raise InvalidLog(path, f"header line {k}", f"expected 'property float {axis}', got {ln!r}")
    n = int(m.group(1))
    if n > MAX_POINTS:
        raise InvalidLog(path, f"header line {k1}", f"expected at most {MAX_POINTS} vertices, got {n}")
    return n


def parse_ply(path: str, data: bytes) -> np.ndarray:
    """The points of the PLY file ``data`` (read from ``path``): shape (N, 3), float32, metres.

    Raises
    ------
    InvalidLog
        The header is not the one layout, the body is not 12 N bytes, or a value is not
        finite or beyond :data:`MAX_COORDINATE`.
    """
    lines, start = _header_lines(path, data)
    n = _vertex_count(path, lines)
    size = len(data) - start
    if size != 12 * n:
        raise InvalidLog(path, f"byte {start}", f"expected {12 * n} bytes of {n} vertices after the header, got {size}")
    points = np.frombuffer(data, dtype="<f4", count=3 * n, offset=start).reshape(n, 3)
    bad = ~np.isfinite(points) | (np.abs(points) > MAX_COORDINATE)
    if bad.any():
        i, j = (int(v) for v in np.argwhere(bad)[0])
        raise InvalidLog(path, f"vertex {i} (byte {start + 12 * i + 4 * j})",
                         f"expected a finite {'xyz'[j]} of at most {MAX_COORDINATE:g} m, got {float(points[i, j])!r}")
    return points.astype(np.float32)


def read_ply(path: str | Path) -> np.ndarray:
    """The points of the PLY file at ``path`` (see :func:`parse_ply`); refuses files beyond the size limit."""
    p = Path(path)
    try:
        size = p.stat().st_size
        if size > MAX_HEADER_BYTES + 12 * MAX_POINTS:
            raise InvalidLog(str(p), "", f"expected at most {MAX_HEADER_BYTES + 12 * MAX_POINTS} bytes, got {size}")
        data = p.read_bytes()
    except OSError as e:
        raise InvalidLog(str(p), "", f"expected a readable file, got: {e.strerror}") from None
    return parse_ply(str(p), data)


def ply_bytes(points: np.ndarray | Sequence[Sequence[float]], comment: str = "") -> bytes:
    """A PLY file of ``points`` (shape (N, 3), metres) in the layout :func:`parse_ply` reads."""
    pts = np.asarray(points, dtype="<f4").reshape(-1, 3)
    if not all(math.isfinite(v) for v in pts.ravel().tolist()):
        raise ValueError("expected finite coordinates, got a NaN or an infinity")
    head = "ply\nformat binary_little_endian 1.0\n" + (f"comment {comment}\n" if comment else "")
    head += f"element vertex {len(pts)}\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
    return head.encode("ascii") + pts.tobytes()
