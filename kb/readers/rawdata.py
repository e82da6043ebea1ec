"""Readers of USemLog raw (subsymbolic) pose logs into a :class:`kb.model.PoseTable`.

Three layouts are read (see FORMATS.md 2.2):

* ``"legacy"`` (2017-19, ``RawData_<id>.json``): ``{timestamp, actors: [{name,
  pos{x,y,z}, rot{w,x,y,z}, bones?: [{name, pos, rot}]}]}``;
* ``"ws2020"`` (``<id>_WS.json``): ``{timestamp, entities: [{id, class?, loc,
  rot{x,y,z,w}}], skel_entities: [{id, loc, rot, bones: [{name, id?, loc, rot}]}],
  gaze?}``;
* ``"ws2022"`` (``master``): ``{timestamp, individuals: [{id, loc, quat, pose?}],
  skel_individuals: [{id, loc, quat, bones: [{idx, loc, quat}]}],
  robo_individuals?}`` plus a meta document ``{type_id: "individuals", ...}``,
  which is skipped, as are ``robo_individuals`` and ``gaze``.

A file is a stream of JSON documents (one per tick): pretty-printed or one per
line, with or without whitespace between them (``...}{...``), or one JSON array
of documents. Tracks are actors by name (or entity id) and bones as
``<actor>/<bone>`` (2022: the bone index as the bone name).
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Callable, Optional, Union

import numpy as np

from kb.errors import InvalidLog
from kb.readers._jsonstream import JsonStream, decode_text
from kb.model import BONE_SEPARATOR, CONVENTIONS, MAX_POSE_VALUE, PoseTable, time_problem
from kb.pose import MIN_QUATERNION_NORM, pose_from_unreal

__all__ = ["RAW_FORMATS", "detect_raw_format", "read_raw_log"]

#: Layouts :func:`read_raw_log` understands.
RAW_FORMATS = ("legacy", "ws2020", "ws2022")

#: How often (in characters, about bytes) the progress callback is called.
PROGRESS_STEP = 1 << 20

#: Quaternions whose norm differs from 1 by less are kept verbatim, so
#: float32 values of the file survive bit for bit.
NORM_TOLERANCE = 1e-5

_NUMBER = (float, int)
_NUMBER_SET = frozenset(_NUMBER)

# Per layout: the lists of entities, their name key, position key, rotation key,
# and the bone name key (bones are read from every entity that has "bones").
_LAYOUTS: dict[str, tuple[tuple[str, ...], str, str, str, str]] = {
    "legacy": (("actors",), "name", "pos", "rot", "name"),
    "ws2020": (("entities", "skel_entities"), "id", "loc", "rot", "name"),
    "ws2022": (("individuals", "skel_individuals"), "id", "loc", "quat", "idx"),
}
_REQUIRED_LISTS = {"legacy": ("actors",), "ws2020": (), "ws2022": ()}

PathLike = Union[str, Path]


def _layout_of(doc: Any) -> Optional[str]:
    """The layout a document belongs to, or None."""
    if not isinstance(doc, dict):
        return None
    if "actors" in doc:
        return "legacy"
    if "entities" in doc or "skel_entities" in doc:
        return "ws2020"
    if "individuals" in doc or "skel_individuals" in doc or "type_id" in doc:
        return "ws2022"
    return None


def _unknown_layout(stream: JsonStream, offset: int, doc: Any) -> InvalidLog:
    keys = sorted(doc) if isinstance(doc, dict) else type(doc).__name__
    return stream.fail(
        offset,
        "unknown raw log layout: expected a document with 'actors' (legacy), 'entities' (ws2020) "
        f"or 'individuals' (ws2022), got {keys!r}",
    )


def detect_raw_format(path: PathLike) -> str:
    """The layout of a raw log (one of :data:`RAW_FORMATS`), from its first document.

    Raises
    ------
    InvalidLog
        If the file is empty, malformed or of an unknown layout.
    """
    path = Path(path)
    # Grow the prefix until the first document decodes, so a large log is not read whole.
    size = 1 << 16
    with path.open("rb") as f:
        while True:
            f.seek(0)
            data = f.read(size)
            complete = len(data) < size
            stream = JsonStream(path, decode_text(path, data) if complete else data.decode("utf-8", "ignore"))
            try:
                first = next(iter(stream.documents(limit=1)))
            except InvalidLog:
                if complete:
                    raise
                size *= 4
                continue
            start, _, doc = first
            layout = _layout_of(doc)
            if layout is None:
                raise _unknown_layout(stream, start, doc)
            return layout


class _Collector:
    """Flat Python lists of samples; one numpy conversion happens at the end."""

    def __init__(self) -> None:
        self.names: list[str] = []
        self.ids: dict[str, int] = {}
        self.bone_ids: list[Optional[dict[Any, int]]] = []
        self.track: list[int] = []
        self.values: list[Any] = []
        self.tick_times: list[float] = []
        self.tick_counts: list[int] = []
        self.tick_starts: list[int] = []

    def new_track(self, name: str) -> int:
        k = len(self.names)
        self.names.append(name)
        self.ids[name] = k
        self.bone_ids.append(None)
        return k


def _collect(doc: dict[str, Any], layout: str, col: _Collector) -> None:
    """Append one document's samples; raises KeyError/TypeError/... on bad structure."""
    lists, name_key, pos_key, rot_key, bone_key = _LAYOUTS[layout]
    ids = col.ids
    bone_ids = col.bone_ids
    track = col.track
    values = col.values
    for list_key in lists:
        entities = doc.get(list_key)
        if entities is None:
            continue
        for a in entities:
            name = a[name_key]
            k = ids.get(name)
            if k is None:
                if not isinstance(name, str):
                    raise TypeError(name_key)
                k = col.new_track(name)
            p = a[pos_key]
            r = a[rot_key]
            track.append(k)
            values.extend((p["x"], p["y"], p["z"], r["x"], r["y"], r["z"], r["w"]))
            bones = a.get("bones")
            if bones:
                bmap = bone_ids[k]
                if bmap is None:
                    bmap = bone_ids[k] = {}
                for b in bones:
                    bname = b[bone_key]
                    bk = bmap.get(bname)
                    if bk is None:
                        if not isinstance(bname, (int, str) if bone_key == "idx" else str) or isinstance(bname, bool):
                            raise TypeError(bone_key)
                        bk = bmap[bname] = col.new_track(f"{name}{BONE_SEPARATOR}{bname}")
                    p = b[pos_key]
                    r = b[rot_key]
                    track.append(bk)
                    values.extend((p["x"], p["y"], p["z"], r["x"], r["y"], r["z"], r["w"]))


def _describe(value: Any) -> str:
    if isinstance(value, (dict, list)):
        return f"{type(value).__name__} {json.dumps(value)[:40]!r}"
    return repr(value)


def _explain(doc: dict[str, Any], layout: str) -> tuple[str, list[str]]:
    """What is wrong with a document the fast path rejected, and names to locate it by."""
    lists, name_key, pos_key, rot_key, bone_key = _LAYOUTS[layout]

    def number_problem(obj: Any, where: str, keys: str) -> Optional[str]:
        if not isinstance(obj, dict):
            return f"expected an object at {where}, got {_describe(obj)}"
        for key in keys:
            if key not in obj:
                return f"expected a field {key!r} in {where}, got keys {sorted(obj)!r}"
            v = obj[key]
            if type(v) not in _NUMBER:
                return f"expected a number at {where}.{key}, got {_describe(v)}"
        return None

    def entity_problem(a: Any, where: str, key: str, wanted: tuple[type, ...]) -> Optional[str]:
        if not isinstance(a, dict):
            return f"expected an object at {where}, got {_describe(a)}"
        if key not in a:
            return f"expected a field {key!r} in {where}, got keys {sorted(a)!r}"
        if not isinstance(a[key], wanted) or isinstance(a[key], bool):
            return f"expected {' or '.join(t.__name__ for t in wanted)} at {where}.{key}, got {_describe(a[key])}"
        for field, keys in ((pos_key, "xyz"), (rot_key, "xyzw")):
            if field not in a:
                return f"expected a field {field!r} in {where}, got keys {sorted(a)!r}"
            problem = number_problem(a[field], f"{where}.{field}", keys)
            if problem:
                return problem
        return None

    for list_key in lists:
        if list_key not in doc:
            if list_key in _REQUIRED_LISTS[layout]:
                return f"expected a field {list_key!r} in the tick, got keys {sorted(doc)!r}", []
            continue
        entities = doc[list_key]
        if not isinstance(entities, list):
            return f"expected a list at {list_key}, got {_describe(entities)}", []
        for i, a in enumerate(entities):
            where = f"{list_key}[{i}]"
            problem = entity_problem(a, where, name_key, (str,))
            name = a.get(name_key) if isinstance(a, dict) else None
            anchor = [json.dumps(name)] if isinstance(name, str) else []
            if problem:
                return problem, anchor
            bones = a.get("bones")
            if bones is None:
                continue
            if not isinstance(bones, list):
                return f"expected a list at {where}.bones, got {_describe(bones)}", anchor
            for j, b in enumerate(bones):
                wanted = (int, str) if bone_key == "idx" else (str,)
                problem = entity_problem(b, f"{where}.bones[{j}] of {name!r}", bone_key, wanted)
                if problem:
                    bname = b.get(bone_key) if isinstance(b, dict) else None
                    return problem, anchor + ([json.dumps(bname)] if isinstance(bname, str) else [])
    return "expected a tick document, got one that could not be read", []


def _locate(text: str, start: int, end: int, needles: list[str]) -> int:
    """Offset of the last of ``needles`` found one after another in ``text[start:end]``."""
    at = start
    for needle in needles:
        i = text.find(needle, at, end)
        if i < 0:
            break
        at = i
    return at


def read_raw_log(
    path: PathLike,
    *,
    convention: str = "ros",
    progress: Optional[Callable[[int, int], None]] = None,
) -> PoseTable:
    """Read a raw pose log of any layout in :data:`RAW_FORMATS` into a pose table.

    Parameters
    ----------
    path : file of concatenated JSON tick documents (or a JSON array of them)
    convention : ``"ros"`` if the values are already metres, right-handed (legacy
        USemLog output and converted world-state logs); ``"unreal"`` if they are raw
        Unreal centimetres, left-handed, and must be converted (:func:`kb.pose.pose_from_unreal`).
    progress : called as ``progress(bytes_done, bytes_total)`` about every MB and at the end.

    Returns
    -------
    PoseTable
        One sample per actor or bone per tick it appears in; times in seconds as
        written, poses in metres, map frame, quaternion x-y-z-w. Samples are sorted
        by time within each track (ticks need not be in order). Quaternions whose
        norm is off by more than 1e-5 are normalised.

    Raises
    ------
    ValueError
        If ``convention`` is not one of :data:`kb.model.CONVENTIONS`.
    InvalidLog
        For an empty file, malformed or truncated JSON, NaN/Infinity, an integer of more
        than 4300 digits, a missing or non-numeric field, a timestamp that is not finite
        or outside 0 to :data:`kb.model.MAX_TIME` seconds, a zero quaternion or an
        unknown layout; the position is "line L, column C".
    """
    if convention not in CONVENTIONS:
        raise ValueError(f"expected a convention in {CONVENTIONS!r}, got {convention!r}")
    path = Path(path)
    data = path.read_bytes()
    total = len(data)
    stream = JsonStream(path, decode_text(path, data))
    del data
    col = _Collector()
    _read_ticks(stream, col, total, progress)
    if progress is not None:
        progress(total, total)
    return _table(stream, col, convention)


def _read_ticks(
    stream: JsonStream, col: _Collector, total: int, progress: Optional[Callable[[int, int], None]]
) -> None:
    """Collect every tick of the stream; the first document decides the layout."""
    scale = total / max(len(stream.text), 1)
    layout: Optional[str] = None
    next_report = PROGRESS_STEP
    for start, end, doc in stream.documents():
        if progress is not None and end >= next_report:
            progress(int(end * scale), total)
            next_report = end + PROGRESS_STEP
        if layout is None:
            layout = _layout_of(doc)
            if layout is None:
                raise _unknown_layout(stream, start, doc)
        if not isinstance(doc, dict):
            raise stream.fail(start, f"expected a JSON object per tick, got {_describe(doc)}")
        if layout == "ws2022" and "type_id" in doc:
            continue
        _add_tick(stream, col, layout, start, end, doc)


def _tick_time(stream: JsonStream, start: int, doc: dict[str, Any]) -> float:
    """The tick's finite numeric ``timestamp``."""
    t: Any = doc.get("timestamp")
    if type(t) not in _NUMBER:
        if "timestamp" not in doc:
            raise stream.fail(start, f"expected a field 'timestamp' in the tick, got keys {sorted(doc)!r}")
        raise stream.fail(start, f"expected a number as 'timestamp', got {_describe(t)}")
    problem = time_problem(t)
    if problem:
        raise stream.fail(start, f"{problem} as 'timestamp'")
    return t


def _add_tick(stream: JsonStream, col: _Collector, layout: str, start: int, end: int, doc: dict[str, Any]) -> None:
    """Append one tick's samples, or raise what is wrong with it at its position."""
    t = _tick_time(stream, start, doc)
    values = col.values
    before_track = len(col.track)
    before_values = len(values)
    try:
        if layout == "legacy" and "actors" not in doc:
            raise KeyError("actors")
        _collect(doc, layout, col)
        # map(type) runs in C; it catches strings, null and booleans that a
        # numpy conversion would otherwise accept silently.
        ok = _NUMBER_SET.issuperset(map(type, values[before_values:]))
    except (KeyError, TypeError, AttributeError, IndexError):
        ok = False
    if not ok:
        message, anchors = _explain(doc, layout)
        raise stream.fail(_locate(stream.text, start, end, anchors), f"{message} (tick at t={t!r})")
    col.tick_times.append(t)
    col.tick_counts.append(len(col.track) - before_track)
    col.tick_starts.append(start)



def _table(stream: JsonStream, col: _Collector, convention: str) -> PoseTable:
    """Validate the collected samples numerically and build the sorted table."""
    n = len(col.track)
    if n == 0:
        return PoseTable.empty()
    try:
        poses = np.array(col.values, dtype=np.float64).reshape(n, 7)
    except OverflowError:
        poses = np.array([float(v) if abs(v) < 1e308 else np.inf for v in col.values]).reshape(n, 7)
    counts = np.asarray(col.tick_counts, dtype=np.int64)
    times = np.repeat(np.asarray(col.tick_times, dtype=np.float64), counts)
    track = np.asarray(col.track, dtype=np.int64)
    ends = np.cumsum(counts)

    def fail_at(i: int, message: str) -> InvalidLog:
        tick = int(np.searchsorted(ends, i, side="right"))
        start = col.tick_starts[tick]
        name = col.names[int(track[i])]
        needles = [json.dumps(part) for part in name.split(BONE_SEPARATOR)]
        offset = _locate(stream.text, start, len(stream.text), needles)
        return stream.fail(offset, f"{message} for {name!r} at t={float(times[i])!r}")

    # NaN compares false: one test catches NaN, infinities and what float32 cannot hold.
    bad = ~(np.abs(poses) <= MAX_POSE_VALUE).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise fail_at(i, f"expected finite numbers, got pose {poses[i].tolist()!r} "
                         f"(a pose value must be at most {MAX_POSE_VALUE:.4g} in magnitude)")
    if convention == "unreal":
        poses = pose_from_unreal(poses)
    norms = np.linalg.norm(poses[:, 3:], axis=1)
    bad = norms < MIN_QUATERNION_NORM
    if bad.any():
        i = int(np.argmax(bad))
        raise fail_at(i, f"expected a non-zero quaternion, got {poses[i, 3:].tolist()!r}")
    off = np.abs(norms - 1.0) > NORM_TOLERANCE
    if off.any():
        poses[off, 3:] /= norms[off, None]

    # Tracks are named in sorted order, as PoseTable.from_samples does.
    order_names = sorted(range(len(col.names)), key=col.names.__getitem__)
    rank = np.empty(len(order_names), dtype=np.int64)
    rank[order_names] = np.arange(len(order_names))
    track = rank[track]
    order = np.argsort(track, kind="stable")
    sorted_track = track[order]
    sorted_times = times[order]
    same = sorted_track[1:] == sorted_track[:-1]
    if np.any(np.diff(sorted_times)[same] < 0):
        # Ticks out of order: sort by time too, keeping the input order of ties.
        order = np.lexsort((np.arange(n), times, track))
        sorted_times = times[order]
    offsets = np.zeros(len(order_names) + 1, dtype=np.int64)
    np.cumsum(np.bincount(track, minlength=len(order_names)), out=offsets[1:])
    return PoseTable([col.names[k] for k in order_names], offsets, sorted_times, poses[order])
