"""The ``tf`` collection of a KnowRob-2 NEEM: transforms read as columns, composed into map-frame tracks.

A tf document (as KnowRob 2's tf logger writes it) is ``header {seq, stamp (BSON date, ms),
frame_id}``, ``child_frame_id``, ``transform {translation {x, y, z}, rotation {x, y, z, w}}``
(metres, quaternion x-y-z-w, the child frame in its parent ``frame_id``), ``__recorded``,
``__topic``. Every child frame becomes one track; its poses are composed up the frame tree
into the root frame (``map``): at each time at which the frame or one of its ancestors has a
sample, the frame's pose is its latest local transform composed with the parent's latest
map pose (nearest-before, as ``actor_pose/4`` looks poses up; no interpolation, as KnowRob 2's
tf fluents). Samples before the parent's first pose are dropped (the frame is not localised yet).
"""
from __future__ import annotations

import gc
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import bson
import numpy as np
from bson.codec_options import CodecOptions, DatetimeConversion

from kb.errors import InvalidLog
from kb.model import MAX_POSE_VALUE, PoseTable
from kb.pose import poses_compose
from kb.readers._bsoncols import Column, document_bounds, scan_columns

__all__ = ["TfFrames", "read_tf", "compose_frames", "frame_name"]

_STAMP, _PARENT, _CHILD = "header.stamp", "header.frame_id", "child_frame_id"
_POSE_FIELDS = tuple(f"transform.translation.{a}" for a in "xyz") + tuple(f"transform.rotation.{a}" for a in "xyzw")
_WANTED = (_STAMP, _PARENT, _CHILD) + _POSE_FIELDS
_OPTIONS: CodecOptions[dict[str, Any]] = CodecOptions(datetime_conversion=DatetimeConversion.DATETIME_MS)
_MIN_NORM = 1e-6


def frame_name(raw: str) -> str:
    """The track name of a tf frame id: without tf1's leading ``/``, inner ``/`` as ``_``
    (``/`` separates an actor from its bone in track names)."""
    return raw.lstrip("/").replace("/", "_")


@dataclass
class TfFrames:
    """All transforms of a tf collection, one row per document, in file order.

    Attributes
    ----------
    names : list of str
        Frame names (see :func:`frame_name`); ``parent`` and ``child`` index into it.
    stamps : ndarray, shape (n,), float64, Unix seconds
    parent, child : ndarray, shape (n,), int64
    poses : ndarray, shape (n, 7), float64, the child in its parent: metres, quaternion x-y-z-w (unit)
    """

    names: list[str]
    stamps: np.ndarray
    parent: np.ndarray
    child: np.ndarray
    poses: np.ndarray
    warnings: list[str] = field(default_factory=list)


class _Names:
    """Frame names to codes, shared by the column path and the per-document path."""

    def __init__(self) -> None:
        self.names: list[str] = []
        self.index: dict[str, int] = {}

    def code(self, raw: str) -> int:
        name = frame_name(raw)
        k = self.index.get(name)
        if k is None:
            k = self.index[name] = len(self.names)
            self.names.append(name)
        return k


def _string_codes(path: Path, data: bytes, col: Column, rows: np.ndarray, names: _Names, what: str) -> np.ndarray:
    """Codes of the strings of ``col`` at ``rows``, decoding each distinct byte string once."""
    assert col.offsets is not None and col.lengths is not None
    off, size = col.offsets[rows], col.lengths[rows]
    width = int(size.max()) if len(size) else 0
    buf = np.frombuffer(data, dtype=np.uint8)
    if width == 0:
        raw, inverse = np.array([b""], dtype=object), np.zeros(len(rows), dtype=np.int64)
    else:
        idx = off[:, None] + np.arange(width)
        cells = np.where(np.arange(width) < size[:, None], buf[np.minimum(idx, len(buf) - 1)], 0).astype(np.uint8)
        raw, inverse = np.unique(np.ascontiguousarray(cells).view(f"S{width}").reshape(-1), return_inverse=True)
    codes = np.empty(len(raw), dtype=np.int64)
    for k, b in enumerate(raw):
        try:
            text = bytes(b).decode("utf-8")
        except UnicodeDecodeError:
            text = ""
        if not text.strip("/"):  # as the per-document path refuses it
            i = int(rows[np.argmax(inverse.reshape(-1) == k)])
            raise InvalidLog(str(path), f"document {i}, field {what}", f"expected a UTF-8 frame id, got {bytes(b)!r}")
        codes[k] = names.code(text)
    return codes[inverse.reshape(-1)]


def _field(path: Path, i: int, doc: Any, dotted: str) -> Any:
    """The value at a dotted path of a decoded document; InvalidLog names document and field."""
    value = doc
    for part in dotted.split("."):
        if not isinstance(value, dict) or part not in value:
            raise InvalidLog(str(path), f"document {i}, field {dotted}", f"expected a field {dotted!r}, got none")
        value = value[part]
    return value


def _stamp_seconds(path: Path, i: int, value: Any) -> float:
    if isinstance(value, bson.DatetimeMS):
        return int(value) / 1000.0
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if isinstance(value, dict) and {"secs", "nsecs"} <= set(value):
        parts = [value["secs"], value["nsecs"]]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in parts):
            return float(parts[0]) + float(parts[1]) * 1e-9
    raise InvalidLog(str(path), f"document {i}, field {_STAMP}",
                     f"expected a BSON date or seconds, got {value!r}")


def _decode_one(path: Path, data: bytes, i: int, start: int, size: int,
                names: _Names) -> tuple[float, int, int, list[float]]:
    """Stamp, parent and child codes and local pose of one document decoded with ``bson``."""
    try:
        doc = bson.decode(data[start:start + size], codec_options=_OPTIONS)
    except Exception as e:  # bson raises InvalidBSON and, for bad UTF-8, other errors
        raise InvalidLog(str(path), f"document {i}, byte {start}", f"expected a BSON document, got: {e}") from None
    stamp = _stamp_seconds(path, i, _field(path, i, doc, _STAMP))
    codes = []
    for dotted in (_PARENT, _CHILD):
        v = _field(path, i, doc, dotted)
        if not isinstance(v, str) or not v.strip("/"):
            raise InvalidLog(str(path), f"document {i}, field {dotted}", f"expected a frame id, got {v!r}")
        codes.append(names.code(v))
    pose = []
    for dotted in _POSE_FIELDS:
        v = _field(path, i, doc, dotted)
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            raise InvalidLog(str(path), f"document {i}, field {dotted}", f"expected a number, got {v!r}")
        pose.append(float(v))
    return stamp, codes[0], codes[1], pose


def _columns(path: Path, data: bytes, starts: np.ndarray, lengths: np.ndarray,
             names: _Names) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Stamps, parents, children, poses of the documents of the common layout, and its mask."""
    cols, ok = scan_columns(data, starts, lengths, _WANTED)
    kinds = {f: cols[f].kind if f in cols else None for f in _WANTED}  # a wanted sub-document is no column
    kinds_ok = kinds[_STAMP] in (0x01, 0x09) and kinds[_PARENT] == kinds[_CHILD] == 0x02 \
        and all(kinds[f] == 0x01 for f in _POSE_FIELDS)
    n = len(starts)
    if not kinds_ok:
        ok = np.zeros(n, dtype=bool)
    stamps, parent, child = np.zeros(n), np.zeros(n, np.int64), np.zeros(n, np.int64)
    poses = np.zeros((n, 7))
    rows = np.flatnonzero(ok)
    if len(rows):
        s = cols[_STAMP]
        assert s.values is not None
        stamps[rows] = s.values[rows] / 1000.0 if s.kind == 0x09 else s.values[rows]
        parent[rows] = _string_codes(path, data, cols[_PARENT], rows, names, _PARENT)
        child[rows] = _string_codes(path, data, cols[_CHILD], rows, names, _CHILD)
        for j, f in enumerate(_POSE_FIELDS):
            values = cols[f].values
            assert values is not None
            poses[rows, j] = values[rows]
    return stamps, parent, child, poses, ok


def read_tf(path: str | Path) -> TfFrames:
    """Read a ``tf.bson`` (mongodump of the tf collection).

    Raises
    ------
    InvalidLog
        A truncated or malformed document, a missing or mistyped field, a frame id that is
        empty, a non-finite value or a zero quaternion; the message names the document index
        and the field.
    """
    path = Path(path)
    data = path.read_bytes()
    starts, lengths, bad = document_bounds(data)
    if bad is not None:
        raise InvalidLog(str(path), f"document {bad[0]}, byte {bad[1]}", bad[2])
    names = _Names()
    enabled = gc.isenabled()
    gc.disable()  # the per-document fallback allocates many small dicts; no cycles are made
    try:
        stamps, parent, child, poses, ok = _columns(path, data, starts, lengths, names)
        for i in np.flatnonzero(~ok).tolist():
            stamps[i], parent[i], child[i], poses[i] = _decode_one(path, data, i, int(starts[i]), int(lengths[i]), names)
    finally:
        if enabled:
            gc.enable()
    _check_values(path, stamps, poses)
    poses[:, 3:] /= np.linalg.norm(poses[:, 3:], axis=1, keepdims=True)
    return TfFrames(names.names, stamps, parent, child, poses)


def _check_values(path: Path, stamps: np.ndarray, poses: np.ndarray) -> None:
    bad = ~np.isfinite(stamps) | ~np.isfinite(poses).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise InvalidLog(str(path), f"document {i}, field transform", f"expected finite numbers, got stamp "
                         f"{stamps[i]!r} and transform {poses[i].tolist()!r}")
    big = (np.abs(poses[:, :3]) > MAX_POSE_VALUE).any(axis=1)
    if big.any():
        i = int(np.argmax(big))
        raise InvalidLog(str(path), f"document {i}, field transform.translation", f"expected metres of magnitude at "
                         f"most {MAX_POSE_VALUE:.4g}, got {poses[i, :3].tolist()!r}")
    norm = np.linalg.norm(poses[:, 3:], axis=1)
    if (norm < _MIN_NORM).any():
        i = int(np.argmax(norm < _MIN_NORM))
        raise InvalidLog(str(path), f"document {i}, field transform.rotation",
                         f"expected a non-zero quaternion, got {poses[i, 3:].tolist()!r}")


def _root(frames: TfFrames) -> tuple[Optional[int], list[str]]:
    """The map frame: ``map`` if it is a root, else the root with the most frames below; and warnings."""
    children = set(np.unique(frames.child).tolist())
    roots = sorted(set(np.unique(frames.parent).tolist()) - children)
    if not roots:
        return None, (["the tf frames form no tree (every parent is also a child), so no poses are read"]
                      if len(frames.stamps) else [])
    by_name = {frames.names[r]: r for r in roots}
    if "map" in by_name:
        root = by_name["map"]
    else:
        counts = {r: int(np.count_nonzero(frames.parent == r)) for r in roots}
        root = max(roots, key=lambda r: (counts[r], -r))
    others = sorted(frames.names[r] for r in roots if r != root)
    warnings = [f"tf frames below the roots {others!r} are not connected to the map frame "
                f"{frames.names[root]!r} and are not read"] if others else []
    return root, warnings


@dataclass
class _Track:
    times: np.ndarray
    p: np.ndarray
    q: np.ndarray


class _Composer:
    """Map-frame tracks of the frames, computed parent first (memoised, cycles refused)."""

    def __init__(self, path: Path, frames: TfFrames, root: int) -> None:
        self.path, self.frames, self.root = path, frames, root
        order = np.lexsort((np.arange(len(frames.stamps)), frames.stamps, frames.child))
        self.order = order
        child = frames.child[order]
        bounds = np.flatnonzero(np.diff(child)) + 1
        self.segments = {int(child[a]): (a, b) for a, b in zip(np.r_[0, bounds], np.r_[bounds, len(child)])} \
            if len(child) else {}
        self.done: dict[int, Optional[_Track]] = {}
        self.visiting: set[int] = set()

    def track(self, frame: int) -> Optional[_Track]:
        """The frame's map poses; None for a frame not below the root."""
        if frame in self.done:
            return self.done[frame]
        if frame not in self.segments:
            return None  # a root other than the map frame
        if frame in self.visiting:
            raise InvalidLog(str(self.path), f"frame {self.frames.names[frame]!r}",
                             "expected a tree of tf frames, got a cycle through this frame")
        self.visiting.add(frame)
        a, b = self.segments[frame]
        rows = self.order[a:b]
        result = self._compose(rows)
        self.visiting.discard(frame)
        self.done[frame] = result
        return result

    def _compose(self, rows: np.ndarray) -> Optional[_Track]:
        f = self.frames
        t, local, par = f.stamps[rows], f.poses[rows], f.parent[rows]
        parents = {int(p): (None if p == self.root else self.track(int(p))) for p in np.unique(par)}
        extra = [tr.times for p, tr in parents.items() if tr is not None]
        times = np.unique(np.concatenate([t, *extra]))
        times = times[times >= t[0]]
        ic = np.searchsorted(t, times, side="right") - 1
        active = par[ic]
        parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        for p, tr in parents.items():
            sel = np.flatnonzero(active == p)
            ts, ci = times[sel], ic[sel]
            if p == self.root:
                keep = t[ci] == ts
                parts.append((ts[keep], local[ci[keep], :3], local[ci[keep], 3:]))
                continue
            if tr is None:
                continue
            ip = np.searchsorted(tr.times, ts, side="right") - 1
            keep = (ip >= 0) & ((t[ci] == ts) | (tr.times[np.maximum(ip, 0)] == ts))
            ci, ip = ci[keep], ip[keep]
            pos, quat = poses_compose(tr.p[ip], tr.q[ip], local[ci, :3], local[ci, 3:])
            parts.append((ts[keep], pos, quat))
        if not parts or not sum(len(x[0]) for x in parts):
            return None
        ts = np.concatenate([x[0] for x in parts])
        order = np.argsort(ts, kind="stable")
        return _Track(ts[order], np.concatenate([x[1] for x in parts])[order],
                      np.concatenate([x[2] for x in parts])[order])


def compose_frames(path: str | Path, frames: TfFrames) -> tuple[PoseTable, list[str]]:
    """One track per child frame, its poses in the root (map) frame; and warnings.

    Raises
    ------
    InvalidLog
        The frames form a cycle, or a composed position is beyond float32.
    """
    root, warnings = _root(frames)
    if root is None:
        return PoseTable.empty(), warnings
    composer = _Composer(Path(path), frames, root)
    tracks = {frames.names[c]: tr for c in sorted(composer.segments) if (tr := composer.track(c)) is not None}
    names = sorted(tracks)
    if not names:
        return PoseTable.empty(), warnings
    for n in names:
        if not (np.abs(tracks[n].p) <= MAX_POSE_VALUE).all():
            raise InvalidLog(str(path), f"frame {n!r}", f"expected map positions of magnitude at most "
                             f"{MAX_POSE_VALUE:.4g} metres, got {float(np.abs(tracks[n].p).max())!r} composed up the tf tree")
    counts = [len(tracks[n].times) for n in names]
    times = np.concatenate([tracks[n].times for n in names])
    poses = np.concatenate([np.hstack([tracks[n].p, tracks[n].q]) for n in names])
    return PoseTable(names, np.r_[0, np.cumsum(counts)], times, poses), warnings
