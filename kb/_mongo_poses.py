"""Pose samples read from MongoDB bucket by bucket, through a cache of bounded size.

With ``KB_MONGO_URI`` an episode's :class:`LazyPoseTable` holds its track names and sample
counts only. ``actor_pose/4`` asks one track for the latest sample at or before a time: the
bucket that holds it is found among the cached ones, or read with one index range query
(:meth:`kb.posestore.MongoPoseStore.bucket_at`), and kept in a least-recently-used cache of
at most ``KB_MONGO_POSE_CACHE_MB``; a process's memory so does not grow with the number of
samples stored. Each bucket document records its number ``k`` in the track and ``tn``, the
first time of the next bucket, so a cached bucket knows the times it answers: ``[t0, tn)``.

The columns ``table.times`` and ``table.poses`` index like the embedded arrays for the
slices the pose lookups take (one track's ``[a, b)``): the slice is a :class:`TrackSpan`
with ``searchsorted`` and item access that read only the buckets they need.
"""
from __future__ import annotations

import bisect
import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any, Optional, Sequence

import numpy as np

from kb.model import PoseTable
from kb.posestore import BUCKET, MongoPoseStore

__all__ = ["BucketCache", "LazyPoseTable", "TrackSpan"]


@dataclass(frozen=True)
class _Bucket:
    k: int
    t0: float
    tn: float  # first time of the next bucket; inf for the last
    times: np.ndarray  # (n,) float64, seconds
    poses: np.ndarray  # (n, 7) float32

    @classmethod
    def from_doc(cls, doc: dict[str, Any]) -> "_Bucket":
        tn = doc.get("tn")
        return cls(int(doc["k"]), float(doc["t0"]), float("inf") if tn is None else float(tn),
                   np.frombuffer(doc["times"], dtype="<f8"), np.frombuffer(doc["poses"], dtype="<f4").reshape(-1, 7))

    @property
    def nbytes(self) -> int:
        return int(self.times.nbytes + self.poses.nbytes) + 200


class BucketCache:
    """Least-recently-used pose buckets of all episodes, at most ``max_bytes`` of samples.

    Thread-safe: the Prolog thread and the server's threads read through it.
    """

    def __init__(self, max_bytes: int) -> None:
        self.max_bytes = int(max_bytes)
        self.bytes = 0
        self.hits = 0
        self.misses = 0
        self._lock = threading.Lock()
        self._lru: OrderedDict[tuple[str, str, str, int], _Bucket] = OrderedDict()
        # Per track (episode, version, actor): the cached buckets' first times and numbers, sorted.
        self._starts: dict[tuple[str, str, str], list[tuple[float, int]]] = {}

    def __len__(self) -> int:
        return len(self._lru)

    def get(self, track: tuple[str, str, str], k: int) -> Optional[_Bucket]:
        """Bucket ``k`` of ``track`` if cached."""
        with self._lock:
            b = self._lru.get((*track, k))
            if b is not None:
                self._lru.move_to_end((*track, k))
                self.hits += 1
            return b

    def find(self, track: tuple[str, str, str], t: float, strict: bool) -> Optional[_Bucket]:
        """The cached bucket that answers time ``t``: ``t0 <= t < tn`` (``t0 < t <= tn`` if ``strict``)."""
        with self._lock:
            starts = self._starts.get(track)
            if not starts:
                return None
            i = (bisect.bisect_left(starts, (t, -1)) if strict else bisect.bisect_right(starts, (t, 1 << 62))) - 1
            if i < 0:
                return None
            b = self._lru[(*track, starts[i][1])]
            if (t <= b.tn) if strict else (t < b.tn):
                self._lru.move_to_end((*track, b.k))
                self.hits += 1
                return b
            return None

    def put(self, track: tuple[str, str, str], b: _Bucket) -> None:
        """Keep ``b``, dropping the least recently used buckets beyond the budget."""
        with self._lock:
            self.misses += 1
            key = (*track, b.k)
            if key in self._lru:
                return
            self._lru[key] = b
            bisect.insort(self._starts.setdefault(track, []), (b.t0, b.k))
            self.bytes += b.nbytes
            while self.bytes > self.max_bytes and len(self._lru) > 1:
                (ep, ver, actor, k), old = self._lru.popitem(last=False)
                self.bytes -= old.nbytes
                starts = self._starts[(ep, ver, actor)]
                starts.remove((old.t0, k))
                if not starts:
                    del self._starts[(ep, ver, actor)]

    def forget(self, episode: str, version: str) -> None:
        """Drop the buckets of one episode version (it was replaced or deleted)."""
        with self._lock:
            for key in [k for k in self._lru if k[0] == episode and k[1] == version]:
                self.bytes -= self._lru.pop(key).nbytes
            for track in [t for t in self._starts if t[0] == episode and t[1] == version]:
                del self._starts[track]


class _Track:
    """One track of one episode version in the MongoDB store."""

    def __init__(self, store: MongoPoseStore, cache: BucketCache, key: tuple[str, str, str], count: int,
                 first: float) -> None:
        self.store, self.cache, self.key, self.count, self.first = store, cache, key, count, first

    def bucket(self, k: int) -> _Bucket:
        b = self.cache.get(self.key, k)
        if b is None:
            doc = self.store.bucket(*self.key, k)
            if doc is None:
                raise LookupError(f"expected bucket {k} of track {self.key!r} in the MongoDB pose store, got none")
            b = _Bucket.from_doc(doc)
            self.cache.put(self.key, b)
        return b

    def index(self, t: float, side: str) -> int:
        """As ``numpy.searchsorted(times, t, side)`` over the whole track."""
        strict = side == "left"
        if self.count == 0 or (t <= self.first if strict else t < self.first):
            return 0
        b = self.cache.find(self.key, t, strict)
        if b is None:
            doc = self.store.bucket_at(*self.key, t, strict)
            if doc is None:
                return 0
            b = _Bucket.from_doc(doc)
            self.cache.put(self.key, b)
        j = int(b.times.searchsorted(t, side="left" if strict else "right"))
        return b.k * BUCKET + j

    def rows(self, a: int, b: int, column: str) -> np.ndarray:
        """Samples ``[a, b)`` of the track: times (n,) or poses (n, 7)."""
        if b <= a:
            return np.zeros((0,) if column == "times" else (0, 7), dtype="<f8" if column == "times" else "<f4")
        k0, k1 = a // BUCKET, (b - 1) // BUCKET
        missing = [k for k in range(k0, k1 + 1) if self.cache.get(self.key, k) is None]
        if len(missing) > 1:
            for doc in self.store.buckets(*self.key, missing[0], missing[-1]):
                self.cache.put(self.key, _Bucket.from_doc(doc))
        parts = []
        for k in range(k0, k1 + 1):
            bk = self.bucket(k)
            arr = bk.times if column == "times" else bk.poses
            lo, hi = max(a - k * BUCKET, 0), min(b - k * BUCKET, len(arr))
            parts.append(arr[lo:hi])
        return np.concatenate(parts)


class TrackSpan:
    """Samples ``[a, b)`` of one track, one column (``"times"`` or ``"poses"``), read on demand."""

    def __init__(self, track: _Track, a: int, b: int, column: str) -> None:
        self.track, self.a, self.b, self.column = track, a, b, column

    def __len__(self) -> int:
        return self.b - self.a

    def searchsorted(self, t: float, side: str = "left") -> int:
        """As ``ndarray.searchsorted`` over the span's times (seconds)."""
        i = self.track.index(float(t), side)
        return min(max(i, self.a), self.b) - self.a

    def __getitem__(self, item: Any) -> np.ndarray:
        if isinstance(item, slice):
            lo, hi, step = item.indices(len(self))
            if step != 1:
                raise IndexError(f"expected a slice with step 1 of pose samples, got step {step}")
            return self.track.rows(self.a + lo, self.a + max(hi, lo), self.column)
        i = int(item)
        if i < 0:
            i += len(self)
        if not 0 <= i < len(self):
            raise IndexError(f"expected a sample index below {len(self)}, got {item!r}")
        k = (self.a + i) // BUCKET
        arr = self.track.bucket(k).times if self.column == "times" else self.track.bucket(k).poses
        out: np.ndarray = arr[self.a + i - k * BUCKET]
        return out

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        arr = self.track.rows(self.a, self.b, self.column)
        return arr if dtype is None else arr.astype(dtype)


class _Column:
    """``table.times`` or ``table.poses`` of a :class:`LazyPoseTable`: slices of one track are spans."""

    def __init__(self, table: "LazyPoseTable", column: str) -> None:
        self.table, self.column = table, column

    def __len__(self) -> int:
        return int(self.table.offsets[-1])

    def __getitem__(self, item: Any) -> Any:
        if not isinstance(item, slice):
            return TrackSpan(*self.table._locate(int(item), int(item) + 1), self.column)[0]
        lo, hi, _ = item.indices(len(self))
        return TrackSpan(*self.table._locate(lo, hi), self.column)

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        """Every sample of the column (all tracks): unbounded, for exports only."""
        parts = [np.asarray(self[int(self.table.offsets[k]):int(self.table.offsets[k + 1])])
                 for k in range(len(self.table.tracks))]
        if not parts:
            return np.zeros((0,) if self.column == "times" else (0, 7))
        arr = np.concatenate(parts)
        return arr if dtype is None else arr.astype(dtype)


class LazyPoseTable(PoseTable):
    """An episode version's pose table in MongoDB: track names and counts in RAM, samples on demand.

    Parameters
    ----------
    store, cache : where the buckets are read from, and the process's bucket cache
    episode, version : the episode version
    tracks : ``[name, count, first time (seconds)]`` per track, in the stored order
    """

    def __init__(self, store: MongoPoseStore, cache: BucketCache, episode: str, version: str,
                 tracks: Sequence[Sequence[Any]]) -> None:
        # Not PoseTable.__init__: it would convert the columns to arrays (read every sample).
        self.tracks = [str(t[0]) for t in tracks]
        self.offsets = np.concatenate([[0], np.cumsum([int(t[1]) for t in tracks], dtype=np.int64)]).astype(np.int64)
        self._index = {name: k for k, name in enumerate(self.tracks)}
        self._tracks = [_Track(store, cache, (episode, version, str(t[0])), int(t[1]), float(t[2])) for t in tracks]
        # The columns stand in for arrays where the pose lookups index them (see the module docstring).
        self.times = _Column(self, "times")  # type: ignore[assignment]
        self.poses = _Column(self, "poses")  # type: ignore[assignment]

    def __len__(self) -> int:
        return int(self.offsets[-1])

    def _locate(self, lo: int, hi: int) -> tuple[_Track, int, int]:
        """The track holding global samples ``[lo, hi)`` and the range within it."""
        k = int(np.searchsorted(self.offsets, lo, side="right")) - 1
        k = min(max(k, 0), len(self._tracks) - 1)
        a = int(self.offsets[k])
        if hi > int(self.offsets[k + 1]) and hi > lo:
            raise IndexError(f"expected samples of one track, got {lo}:{hi} across track {self.tracks[k]!r}")
        return self._tracks[k], lo - a, max(hi, lo) - a

    def read_all(self) -> PoseTable:
        """Every sample in RAM as a plain :class:`PoseTable` (for exports: unbounded)."""
        if not self.tracks:
            return PoseTable.empty()
        parts = [(tr.rows(0, tr.count, "times"), tr.rows(0, tr.count, "poses")) for tr in self._tracks]
        return PoseTable(list(self.tracks), self.offsets, np.concatenate([t for t, _ in parts]),
                         np.concatenate([p for _, p in parts]))

    def samples(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Times (n,) and poses (n, 7) of one track (read whole); empty arrays if unknown."""
        k = self._index.get(name)
        if k is None:
            return np.zeros(0), np.zeros((0, 7), np.float32)
        tr = self._tracks[k]
        return tr.rows(0, tr.count, "times"), tr.rows(0, tr.count, "poses")

    def pose_at(self, name: str, t: float) -> Optional[list[float]]:
        """The latest pose of ``name`` at or before ``t`` (seconds), or None; reads one bucket at most."""
        k = self._index.get(name)
        if k is None:
            return None
        span = TrackSpan(self._tracks[k], 0, self._tracks[k].count, "poses")
        i = span.searchsorted(t, side="right") - 1
        if i < 0:
            return None
        return [float(v) for v in span[i]]
