"""The memory with MongoDB as its system of record (``KB_MONGO_URI``).

Collections of the database ``KB_MONGO_DB``:

* ``catalog`` — one document per committed episode, ``_id`` the episode id: its catalog entry
  (:class:`kb.memory.EpisodeInfo`), its tracks ``[[name, samples, first time], ...]`` and the
  sha256 of its files. Writing this document is the commit: readers see only the versions it names.
* ``triples`` — the episodes' triples, one document per triple with its graph (:mod:`kb._mongo_docs`).
* ``poses`` — pose buckets (:class:`kb.posestore.MongoPoseStore`), read through a bounded cache.
* ``files`` — point clouds and views, in chunks.
* ``locks`` — one document per episode being written (``_id`` the episode id; a second writer gets
  :class:`kb.errors.EpisodeBusy`); renewed while the write runs, taken over after :data:`LEASE_S`.
* ``meta`` — ``{_id: "seq", n}``, increased after every commit: what other processes poll.

The data dir holds caches only: the Prolog mirror's fact files, and each episode version's
``graph.nt``, ``meta.json`` and files, written from the database when first asked for
(:meth:`MongoMemory.episode_dir`). A process started without it rebuilds them.

An ingest writes the new version's triples, buckets and files, then the catalog document
(the commit), then increases ``seq`` and removes the previous version. A writer that dies
leaves documents of a version no catalog document names; the next open collects them
once the writer's lock has lapsed.
"""
from __future__ import annotations

import json
import shutil
import tempfile
import threading
import time
import uuid
from dataclasses import asdict, fields
from pathlib import Path
from typing import Any, Optional

from kb._mongo_docs import doc_from_triple, file_docs, graph_from_docs, join_chunks
from kb._mongo_poses import BucketCache, LazyPoseTable
from kb.errors import CorruptStore, EpisodeBusy, StoreError
from kb.memory import EpisodeInfo, Memory, graph_iri, new_info
from kb.model import Episode, PoseTable
from kb.perception_files import write_perception
from kb.posestore import MongoPoseStore, PoseStore
from kb.settings import Settings

__all__ = ["MongoMemory", "LEASE_S", "connect"]

#: Seconds a writer's lock stays valid without renewal; a writer renews it at every batch.
LEASE_S = 60.0
#: Seconds between two reads of ``seq`` by :meth:`MongoMemory.refresh` (the watcher reads it too).
REFRESH_S = 0.25
_BATCH = 1000
_INFO_FIELDS = {f.name for f in fields(EpisodeInfo)}


def connect(uri: str) -> Any:
    """A pymongo client of ``uri``; :class:`StoreError` naming the server if it does not answer."""
    try:
        import pymongo
    except ImportError:  # pragma: no cover - pymongo is a dependency
        raise StoreError("KB_MONGO_URI is set but pymongo is not installed: pip install pymongo") from None
    client: Any = pymongo.MongoClient(uri, serverSelectionTimeoutMS=5000)
    try:
        client.admin.command("ping")
    except pymongo.errors.PyMongoError as e:
        client.close()
        raise StoreError(f"expected a MongoDB server at {uri!r}, got: {e}") from None
    return client


def _duplicate_key() -> type[Exception]:
    import pymongo

    return pymongo.errors.DuplicateKeyError


def _tracks_of(table: PoseTable) -> list[list[Any]]:
    """``[name, samples, first time]`` of each track of ``table``."""
    out: list[list[Any]] = []
    for k, name in enumerate(table.tracks):
        a, b = int(table.offsets[k]), int(table.offsets[k + 1])
        out.append([name, b - a, float(table.times[a]) if b > a else 0.0])
    return out


class MongoMemory(Memory):
    """The episodic memory in a MongoDB database; ``settings.data_dir`` is this process's cache."""

    def __init__(self, settings: Settings, pose_store: Optional[PoseStore] = None) -> None:
        if not settings.mongo_uri:
            raise StoreError("expected KB_MONGO_URI for a MongoDB memory, got none")
        self.settings = settings
        self.root = Path(settings.data_dir)
        for d in (self.root, self.root / "episodes", self.root / "staging"):
            d.mkdir(parents=True, exist_ok=True)
        self.client = connect(settings.mongo_uri)
        db = self.client[settings.mongo_db]
        self.db = db
        store = pose_store if isinstance(pose_store, MongoPoseStore) else MongoPoseStore(db["poses"])
        self.pose_store: MongoPoseStore = store
        self.cache = BucketCache(int(settings.mongo_pose_cache_mb) << 20)
        self._coll = {name: db[name] for name in ("catalog", "triples", "files", "locks", "meta")}
        try:
            self._coll["triples"].create_index([("episode", 1), ("version", 1)], name="episode_version")
            self._coll["triples"].create_index([("s", 1), ("p", 1)], name="subject_property")
            self._coll["files"].create_index([("episode", 1), ("version", 1), ("name", 1), ("n", 1)],
                                             name="episode_version_name")
        except Exception as e:  # pymongo raises many types; the message says which
            raise StoreError(f"expected a writable MongoDB database {settings.mongo_db!r}, got: {e}") from None
        self._graphs: dict[str, Any] = {}
        self._poses: dict[str, PoseTable] = {}
        self._listeners: list[Any] = []
        self._extra: dict[str, dict[str, Any]] = {}
        self._lock = threading.RLock()
        self.generation = 0
        self._seq = -1
        self._seen = -1
        self._checked = 0.0
        self._catalog = self._read_catalog()
        self._collect_garbage()

    # -- catalog -----------------------------------------------------------------------------
    def change_token(self) -> Any:
        """The commit counter ``seq`` of the database (one read; safe from any thread)."""
        doc = self._coll["meta"].find_one({"_id": "seq"})
        self._seen = int(doc["n"]) if doc else 0
        return self._seen

    def _read_catalog(self) -> dict[str, EpisodeInfo]:
        self._seq = self.change_token()
        self._checked = time.monotonic()
        catalog: dict[str, EpisodeInfo] = {}
        extra: dict[str, dict[str, Any]] = {}
        for doc in self._coll["catalog"].find({}):
            try:
                catalog[doc["_id"]] = EpisodeInfo(**{k: v for k, v in doc.items() if k in _INFO_FIELDS})
            except TypeError as e:
                raise CorruptStore(f"catalog/{doc.get('_id')}", f"expected the episode fields, got: {e}") from None
            extra[doc["_id"]] = {"tracks": doc.get("track_list", []), "sha256": doc.get("sha256", {})}
        self._extra = extra
        return catalog

    def refresh(self, force: bool = False) -> bool:
        """Re-read the catalog if some process committed since; True if it changed.

        Reads ``seq`` at most every :data:`REFRESH_S` unless ``force`` (or :meth:`change_token`
        saw a newer one).
        """
        with self._lock:
            now = time.monotonic()
            if not force and self._seen == self._seq and now - self._checked < REFRESH_S:
                return False
            if self.change_token() == self._seq:
                self._checked = now
                return False
            old = self._catalog
            new = self._read_catalog()
            changed = {k: v.version for k, v in new.items()} != {k: v.version for k, v in old.items()}
            if changed:
                for k, info in old.items():
                    if k not in new or new[k].version != info.version:
                        self._forget(info)
                self._catalog = new
                self.generation += 1
            return changed

    def _forget(self, info: EpisodeInfo) -> None:
        """Drop what this process caches of one episode version."""
        self._graphs.pop(info.id, None)
        self._poses.pop(info.id, None)
        self.cache.forget(info.id, info.version)
        shutil.rmtree(self.root / "episodes" / info.dirname, ignore_errors=True)

    def _collect_garbage(self) -> None:
        """Remove documents of versions that no catalog entry names and no live writer holds.

        The stored versions are listed first, the locks and the catalog read after: a writer
        inserts its lock before its first document and removes it after its commit, so a
        version being written or just committed is always in one of the two.
        """
        locks = self._coll["locks"]
        locks.delete_many({"at": {"$lt": time.time() - LEASE_S}})
        colls = [self._coll["triples"], self._coll["files"], self.pose_store.collection]
        stored = [(c, c.distinct("version")) for c in colls]
        keep = {str(d.get("version")) for d in locks.find({})}
        keep |= {str(d.get("version")) for d in self._coll["catalog"].find({}, {"version": 1})}
        for coll, versions in stored:
            for ver in versions:
                if ver not in keep:
                    coll.delete_many({"version": ver})
        wanted = {i.dirname for i in self._catalog.values()}
        for d in (self.root / "episodes").iterdir():
            if d.name not in wanted and not d.name.startswith(".tmp-"):
                shutil.rmtree(d, ignore_errors=True)
        self._collect_staging()

    # -- reading -----------------------------------------------------------------------------
    def _read_graph(self, info: EpisodeInfo) -> tuple[Any, str]:
        """The episode's graph, from its documents in the ``triples`` collection."""
        docs = self._coll["triples"].find({"episode": info.id, "version": info.version}, {"_id": 0})
        return graph_from_docs(docs, graph_iri(info.id)), f"triples/{info.id}.{info.version}"

    def _read_poses(self, info: EpisodeInfo) -> tuple[PoseTable, str]:
        """The episode's pose table: track names in RAM, samples read from MongoDB when asked for."""
        tracks = self._extra.get(info.id, {}).get("tracks", [])
        return LazyPoseTable(self.pose_store, self.cache, info.id, info.version, tracks), f"catalog/{info.id}"

    def episode_dir(self, episode: str) -> Path:
        """The local copy of the version directory (``graph.nt``, ``meta.json``, files), written on first use."""
        info = self.info(episode)
        final = self.root / "episodes" / info.dirname
        if (final / "meta.json").exists():
            return final
        tmp = Path(tempfile.mkdtemp(prefix=f".tmp-{info.dirname}-", dir=self.root / "episodes"))
        try:
            (tmp / "graph.nt").write_bytes(self.graph(info.id).serialize(format="nt", encoding="utf-8"))
            chunks = self._coll["files"].find({"episode": info.id, "version": info.version})
            for name, data in join_chunks(chunks).items():
                (tmp / name).parent.mkdir(parents=True, exist_ok=True)
                (tmp / name).write_bytes(data)
            meta = {**asdict(info), "sha256": self._extra.get(info.id, {}).get("sha256", {})}
            (tmp / "meta.json").write_text(json.dumps(meta))
            try:
                tmp.rename(final)
            except OSError:  # another process of this data dir wrote it first
                pass
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        return final

    # -- writing -----------------------------------------------------------------------------
    def _take_lock(self, episode: str, version: str) -> str:
        owner = uuid.uuid4().hex
        locks = self._coll["locks"]
        locks.delete_many({"_id": episode, "at": {"$lt": time.time() - LEASE_S}})
        try:
            locks.insert_one({"_id": episode, "version": version, "owner": owner, "at": time.time()})
        except _duplicate_key():
            raise EpisodeBusy(episode) from None
        return owner

    def _renew(self, episode: str, owner: str) -> None:
        self._coll["locks"].update_one({"_id": episode, "owner": owner}, {"$set": {"at": time.time()}})

    def _bump(self) -> None:
        self._coll["meta"].update_one({"_id": "seq"}, {"$inc": {"n": 1}}, upsert=True)

    def _remove_version(self, episode: str, version: str) -> None:
        for name in ("triples", "files"):
            self._coll[name].delete_many({"episode": episode, "version": version})
        self.pose_store.delete(episode, version)

    def _write_version(self, episode: Episode, info: EpisodeInfo, owner: str) -> dict[str, str]:
        """Write the version's triples, files and buckets (not yet visible); the files' sha256."""
        g_iri = graph_iri(info.id)
        batch: list[dict[str, Any]] = []
        for triple in episode.graph:
            batch.append(doc_from_triple(triple, g_iri, info.id, info.version))
            if len(batch) >= _BATCH:
                self._coll["triples"].insert_many(batch, ordered=False)
                self._renew(info.id, owner)
                batch = []
        if batch:
            self._coll["triples"].insert_many(batch, ordered=False)
        with self.staging() as d:
            sums = write_perception(episode, d)
            for doc in file_docs(d, info.id, info.version):
                self._coll["files"].insert_one(doc)
                self._renew(info.id, owner)
        self.pose_store.write(info.id, info.version, episode.poses, self.root,
                              progress=lambda: self._renew(info.id, owner))
        return sums

    def ingest(self, episode: Episode) -> EpisodeInfo:
        """Store an episode, replacing an earlier one with the same id; all or nothing across processes.

        :class:`EpisodeBusy` if another process writes the same episode at this moment.
        """
        info = new_info(episode)
        owner = self._take_lock(info.id, info.version)
        committed = False
        try:
            self.refresh(force=True)
            clash = self._coll["catalog"].find_one({"iri": episode.iri, "_id": {"$ne": info.id}})
            if clash is not None:
                raise StoreError(f"expected a new experiment IRI for episode {info.id!r}, "
                                 f"got {episode.iri!r}, which episode {clash['_id']!r} already has")
            old = self._coll["catalog"].find_one({"_id": info.id}, {"version": 1})
            sums = self._write_version(episode, info, owner)
            # The sha256 of the files only: the local graph.nt is a cache written from the triples.
            doc = {**asdict(info), "track_list": _tracks_of(episode.poses), "sha256": sums}
            self._coll["catalog"].update_one({"_id": info.id}, {"$set": doc}, upsert=True)  # the commit
            committed = True
        except BaseException:
            if not committed:
                self._remove_version(info.id, info.version)
            raise
        finally:
            self._coll["locks"].delete_one({"_id": info.id, "owner": owner})
        self._bump()
        if old is not None and old.get("version") != info.version:
            self._remove_version(info.id, str(old["version"]))
        self.refresh(force=True)
        for cb in self._listeners:
            cb("ingest", info)
        return info

    def delete(self, episode: str) -> EpisodeInfo:
        """Remove an episode; :class:`EpisodeNotFound` if it is not stored, :class:`EpisodeBusy` if being written."""
        self.refresh(force=True)  # another process may have just committed it
        info = self.info(episode)
        owner = self._take_lock(info.id, info.version)
        try:
            gone = self._coll["catalog"].delete_one({"_id": info.id, "version": info.version}).deleted_count
        finally:
            self._coll["locks"].delete_one({"_id": info.id, "owner": owner})
        if gone:
            self._bump()
            self._remove_version(info.id, info.version)
        self.refresh(force=True)
        for cb in self._listeners:
            cb("delete", info)
        return info

    def close(self) -> None:
        """Close the database connection."""
        self.client.close()
