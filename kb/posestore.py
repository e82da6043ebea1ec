"""Pose stores: where an episode's pose samples live.

Two backends share one interface:

* :class:`EmbeddedPoseStore` (default) keeps each episode version's samples as
  ``.npy`` columns inside its directory under the data dir; reads memory-map them.
* :class:`MongoPoseStore` keeps them in a MongoDB collection (``KB_MONGO_URI``),
  one document per bucket of up to :data:`BUCKET` consecutive samples of one
  track, with a compound index on ``(episode, actor, t0)``; with ``KB_MONGO_URI`` the memory
  reads them bucket by bucket through a bounded cache (:mod:`kb._mongo_poses`).

Both are versioned: samples are written under a fresh version first and only
become visible when the memory's catalog commits that version, so a kill
mid-write leaves garbage that :meth:`PoseStore.collect_garbage` removes.

Every read for ``actor_pose`` goes through the sorted per-track arrays of
:class:`kb.model.PoseTable` (binary search), whatever the backend.
"""
from __future__ import annotations

import hashlib
import io
import json
import mmap
import os
import re
import threading
from pathlib import Path
from typing import Any, Callable, Literal, Mapping, Protocol

import numpy as np

from kb.errors import CorruptStore, StoreError
from kb.model import PoseTable

__all__ = ["PoseStore", "EmbeddedPoseStore", "MongoPoseStore", "BUCKET", "open_pose_store", "write_durably",
           "file_sha256"]

#: Samples per MongoDB bucket document.
BUCKET = 1000


class PoseStore(Protocol):
    """Interface of pose stores; ``version_dir`` is the episode version's directory."""

    name: str

    def write(self, episode: str, version: str, table: PoseTable, version_dir: Path) -> dict[str, str]:
        """Store ``table`` under (episode, version); invisible until committed by the catalog.

        Returns the sha256 of each file written under ``version_dir`` (path relative to it).
        """

    def read(self, episode: str, version: str, version_dir: Path) -> PoseTable:
        """The samples stored under (episode, version)."""

    def delete(self, episode: str, version: str) -> None:
        """Remove the samples of (episode, version), if any."""

    def collect_garbage(self, committed: Mapping[str, str]) -> int:
        """Remove samples of versions that ``committed`` (episode → version) does not name."""

    def close(self) -> None:
        """Release connections."""


def write_durably(path: Path, data: bytes) -> str:
    """Write ``data`` to ``path`` and fsync it; returns its sha256 (hex)."""
    return _write_hashed(path, b"", data)


def _write_hashed(path: Path, head: bytes, body: Any) -> str:
    """Write ``head`` then the buffer ``body`` to ``path``, fsync it, and return the file's sha256.

    The hash runs in a thread beside the write and fsync (hashlib releases the GIL), so it costs
    an ingest next to nothing.
    """
    digest = hashlib.sha256(head)
    hasher = threading.Thread(target=digest.update, args=(body,))
    hasher.start()
    try:
        with open(path, "wb") as f:
            f.write(head)
            f.write(body)
            f.flush()
            os.fsync(f.fileno())
    finally:
        hasher.join()
    return digest.hexdigest()


def file_sha256(path: Path) -> str:
    """The sha256 (hex) of the file at ``path``."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while chunk := f.read(1 << 22):
            h.update(chunk)
    return h.hexdigest()


def _save_npy(path: Path, arr: np.ndarray) -> str:
    """Write ``arr`` as a ``.npy`` file (as ``np.save`` does) and fsync it; returns the file's sha256."""
    arr = np.ascontiguousarray(arr)
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, np.lib.format.header_data_from_array_1_0(arr))
    return _write_hashed(path, header.getvalue(), arr.reshape(-1).view(np.uint8).data)


#: The header numpy writes for the columns (``np.lib.format.write_array_header_1_0``).
_NPY_HEADER = re.compile(r"\{'descr': '([<>|][a-z][0-9]+)', 'fortran_order': False, 'shape': \((\d+),?((?: \d+)?)\), \} *\n")


def _read_npy(path: Path, mapped: bool) -> np.ndarray:
    """A ``.npy`` column: memory-mapped (read-only) or read into RAM.

    The header is matched against the form this module writes, which spares numpy's
    general parser (``ast.literal_eval``, about 1 ms a file; a memory of 900 episodes opens
    1,800 columns); any other header goes through :func:`numpy.load`. A mapped column is
    read ahead by the kernel (``posix_fadvise`` WILLNEED), so that lookups soon after the
    open find its pages in the page cache rather than on disk.
    """
    with open(path, "rb") as f:
        head = f.read(10)
        m = None
        if len(head) == 10 and head[:8] == b"\x93NUMPY\x01\x00":
            size = 10 + int.from_bytes(head[8:10], "little")
            m = _NPY_HEADER.fullmatch(f.read(size - 10).decode("latin1"))
        if m is None:
            return np.load(path, mmap_mode="r" if mapped else None)
        shape = (int(m.group(2)),) + ((int(m.group(3)),) if m.group(3) else ())
        dtype = np.dtype(m.group(1))
        count = shape[0] * (shape[1] if len(shape) > 1 else 1)
        if os.fstat(f.fileno()).st_size != size + count * dtype.itemsize:
            raise ValueError(f"expected {size + count * dtype.itemsize} bytes for shape {shape}, "
                             f"got {os.fstat(f.fileno()).st_size}")
        if not mapped or count == 0:
            return np.frombuffer(f.read(), dtype, count).reshape(shape).copy()
        if hasattr(os, "posix_fadvise"):
            os.posix_fadvise(f.fileno(), 0, 0, os.POSIX_FADV_WILLNEED)
        buf = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
    return np.frombuffer(buf, dtype, count, size).reshape(shape)


def _check_columns(d: Path, table: PoseTable) -> PoseTable:
    """``table`` if its offsets cover exactly its samples, else :class:`CorruptStore`."""
    if int(table.offsets[-1]) != len(table.times) or int(table.offsets[0]) != 0:
        raise CorruptStore(str(d / "offsets.npy"), f"expected offsets from 0 to {len(table.times)} samples, "
                                                   f"got {int(table.offsets[0])} to {int(table.offsets[-1])}")
    return table


class EmbeddedPoseStore:
    """Pose samples as memory-mapped ``.npy`` columns inside the episode's version directory."""

    name = "embedded"

    def write(self, episode: str, version: str, table: PoseTable, version_dir: Path) -> dict[str, str]:
        d = version_dir / "poses"
        d.mkdir(parents=True, exist_ok=True)
        sums = {f"poses/{name}.npy": _save_npy(d / f"{name}.npy", arr)
                for name, arr in (("times", table.times), ("poses", table.poses), ("offsets", table.offsets))}
        sums["poses/tracks.json"] = write_durably(d / "tracks.json", json.dumps(table.tracks).encode())
        return sums

    def read(self, episode: str, version: str, version_dir: Path) -> PoseTable:
        d = version_dir / "poses"
        if not d.exists():
            return PoseTable.empty()
        columns: dict[str, Any] = {}
        for name, mapped in (("offsets", False), ("times", True), ("poses", True)):
            try:
                columns[name] = _read_npy(d / f"{name}.npy", mapped)
            except (OSError, ValueError, EOFError) as e:
                raise CorruptStore(str(d / f"{name}.npy"), f"expected a readable pose column, got: {e}") from None
        try:
            tracks = json.loads((d / "tracks.json").read_text())
        except (OSError, ValueError) as e:
            raise CorruptStore(str(d / "tracks.json"), f"expected a JSON list of track names, got: {e}") from None
        try:
            table = PoseTable(tracks, columns["offsets"], columns["times"], columns["poses"])
        except (TypeError, ValueError, IndexError) as e:
            raise CorruptStore(str(d), f"expected consistent pose columns, got: {e}") from None
        return _check_columns(d, table)

    def delete(self, episode: str, version: str) -> None:
        # The files go with the version directory, which the memory removes.
        return None

    def collect_garbage(self, committed: Mapping[str, str]) -> int:
        return 0

    def close(self) -> None:
        """Nothing to release."""


class MongoPoseStore:
    """Pose samples in a MongoDB collection reached through pymongo.

    Parameters
    ----------
    collection : pymongo.collection.Collection
        Any pymongo-API collection (MongoDB, a wire-compatible server, mongomock).
    """

    name = "mongo"

    def __init__(self, collection: Any, client: Any = None) -> None:
        self.collection = collection
        self.client = client
        try:
            collection.create_index([("episode", 1), ("actor", 1), ("t0", 1)], name="episode_actor_time")
            collection.create_index([("episode", 1), ("version", 1)], name="episode_version")
        except Exception as e:  # pymongo raises many types; the message says which
            raise StoreError(f"expected a reachable MongoDB collection, got: {e}") from None

    def write(self, episode: str, version: str, table: PoseTable, version_dir: Path,
              progress: Callable[[], None] | None = None) -> dict[str, str]:
        """Insert the buckets of ``table``; ``progress()`` runs after each batch (the writer renews its lock)."""
        docs = []
        for k, track in enumerate(table.tracks):
            a, b = int(table.offsets[k]), int(table.offsets[k + 1])
            for s in range(a, b, BUCKET):
                e = min(s + BUCKET, b)
                t = np.ascontiguousarray(table.times[s:e], dtype="<f8")
                p = np.ascontiguousarray(table.poses[s:e], dtype="<f4")
                # k: the bucket's number in its track; tn: the next bucket's first time (None
                # for the last), so a cached bucket tells which times it answers (kb._mongo_poses).
                tn = float(table.times[e]) if e < b else None
                docs.append({
                    "episode": episode, "version": version, "actor": track,
                    "t0": float(t[0]), "t1": float(t[-1]), "n": int(e - s), "k": (s - a) // BUCKET, "tn": tn,
                    "times": t.tobytes(), "poses": p.tobytes(),
                })
                if len(docs) >= 500:
                    self.collection.insert_many(docs, ordered=False)
                    docs = []
                    if progress is not None:
                        progress()
        if docs:
            self.collection.insert_many(docs, ordered=False)
        if progress is not None:
            progress()
        return {}

    def read(self, episode: str, version: str, version_dir: Path) -> PoseTable:
        cursor = self.collection.find({"episode": episode, "version": version}).sort([("actor", 1), ("t0", 1)])
        tracks: list[str] = []
        counts: list[int] = []
        times: list[np.ndarray] = []
        poses: list[np.ndarray] = []
        for doc in cursor:
            if not tracks or tracks[-1] != doc["actor"]:
                tracks.append(doc["actor"])
                counts.append(0)
            counts[-1] += int(doc["n"])
            times.append(np.frombuffer(doc["times"], dtype="<f8"))
            poses.append(np.frombuffer(doc["poses"], dtype="<f4").reshape(-1, 7))
        if not tracks:
            return PoseTable.empty()
        offsets = np.concatenate([[0], np.cumsum(counts)])
        return PoseTable(tracks, offsets, np.concatenate(times), np.concatenate(poses))

    def delete(self, episode: str, version: str) -> None:
        self.collection.delete_many({"episode": episode, "version": version})

    def close(self) -> None:
        """Close the client this store opened, if any."""
        if self.client is not None:
            self.client.close()
            self.client = None

    def collect_garbage(self, committed: Mapping[str, str]) -> int:
        # Versions are unique across episodes, so the distinct versions name every stored one
        # (distinct, not an $group aggregation, which some wire-compatible servers do not evaluate).
        keep = set(committed.values())
        removed = 0
        for ver in self.collection.distinct("version"):
            if ver not in keep:
                removed += self.collection.delete_many({"version": ver}).deleted_count
        return removed

    def bucket(self, episode: str, version: str, actor: str, k: int) -> dict[str, Any] | None:
        """Bucket number ``k`` of one track, or None."""
        doc: dict[str, Any] | None = self.collection.find_one(
            {"episode": episode, "actor": actor, "version": version, "k": int(k)})
        return doc

    def bucket_at(self, episode: str, version: str, actor: str, t: float, strict: bool) -> dict[str, Any] | None:
        """The track's last bucket whose first time is at or before ``t`` (before it, if ``strict``), or None.

        An index range query on ``(episode, actor, t0)``: it reads one document.
        """
        op = "$lt" if strict else "$lte"
        doc: dict[str, Any] | None = self.collection.find_one(
            {"episode": episode, "actor": actor, "t0": {op: float(t)}, "version": version}, sort=[("t0", -1), ("k", -1)])
        return doc

    def buckets(self, episode: str, version: str, actor: str, k0: int, k1: int) -> list[dict[str, Any]]:
        """Buckets ``k0`` to ``k1`` (inclusive) of one track, in order."""
        return list(self.collection.find({"episode": episode, "actor": actor, "version": version,
                                          "k": {"$gte": int(k0), "$lte": int(k1)}}).sort([("k", 1)]))


def open_pose_store(mongo_uri: str | None, mongo_db: str) -> PoseStore:
    """The embedded store, or the MongoDB store when ``mongo_uri`` is given."""
    if not mongo_uri:
        return EmbeddedPoseStore()
    try:
        import pymongo
    except ImportError:  # pragma: no cover - pymongo is a dependency
        raise StoreError("KB_MONGO_URI is set but pymongo is not installed: pip install pymongo") from None
    client: Any = pymongo.MongoClient(mongo_uri, serverSelectionTimeoutMS=5000)
    try:
        return MongoPoseStore(client[mongo_db]["poses"], client)
    except BaseException:
        client.close()
        raise
