"""The episodic memory: episodes' graphs (rdflib) and poses, persisted under the data dir.

Layout of ``data_dir``::

    catalog.json                 committed episodes: id -> version, metadata, counts
    episodes/<id>.<version>/     one directory per committed episode version
        graph.nt                 the episode's named graph (N-Triples)
        meta.json                its catalog entry and the sha256 of each file beside it
        poses/                   its pose columns (embedded store only)
        clouds/, images/         its objects' point clouds and views (kb.perception_files)
    staging/                     uploads on their way to an ingest (removed at open when unused)
    .lock                        serialises writers across processes

An ingest writes a new version directory under a temporary name, renames it
into place, then atomically replaces ``catalog.json``; only then is the
episode visible. A crash at any point leaves the previous state (the episode
absent or its earlier version) plus garbage that the next open removes.
"""
from __future__ import annotations

import contextlib
import fcntl
import json
import math
import os
import re
import shutil
import time
import uuid
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator, Optional

import numpy as np
import rdflib
from rdflib import URIRef

from kb.errors import CorruptStore, EpisodeNotFound, StoreError
from kb.model import Episode, PoseTable
from kb.perception_files import load_cloud, load_image, recorded_names, write_perception
from kb.posestore import PoseStore, open_pose_store, write_durably
from kb.readers.eventdata import episode_event_nodes, time_from_timepoint
from kb.settings import Settings
from ontology import local_name

__all__ = ["Memory", "EpisodeInfo", "graph_iri", "new_info", "read_catalog"]

_KR = "http://knowrob.org/kb/knowrob.owl#"
_ID = re.compile(r"^[A-Za-z0-9_.\-]{1,128}$")
CATALOG_FORMAT = 1


def graph_iri(episode_id: str) -> str:
    """IRI of the named graph that holds one episode."""
    return f"urn:episodic-kb:episode:{episode_id}"


@dataclass
class EpisodeInfo:
    """Catalog entry of a stored episode."""

    id: str
    iri: str
    generation: str
    version: str
    convention: Optional[str]
    start: float
    end: float
    triples: int
    events: int
    event_types: dict[str, int]
    samples: int
    tracks: int
    sources: list[str] = field(default_factory=list)
    ingested_at: float = 0.0

    @property
    def duration(self) -> float:
        """Seconds from the episode's start to its end."""
        return self.end - self.start

    @property
    def dirname(self) -> str:
        """Name of the version directory under ``episodes/``."""
        return f"{self.id}.{self.version}"


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def summarise(graph: rdflib.Graph, iri: str) -> tuple[float, float, int, dict[str, int]]:
    """Start, end (seconds), event count and events per type local name of an episode graph."""
    ep = URIRef(iri)
    events = episode_event_nodes(graph, iri)
    times: list[float] = []
    types: dict[str, int] = {}
    for ev in events:
        for p in ("startTime", "endTime"):
            for o in graph.objects(ev, URIRef(_KR + p)):
                t = time_from_timepoint(o)
                if t is not None:
                    times.append(t)
        for c in graph.objects(ev, rdflib.RDF.type):
            local = local_name(str(c))
            if local != "NamedIndividual":
                types[local] = types.get(local, 0) + 1
    bounds = []
    for p in ("startTime", "endTime"):
        for o in graph.objects(ep, URIRef(_KR + p)):
            t = time_from_timepoint(o)
            if t is not None:
                bounds.append(t)
    start = min(bounds + times) if (bounds or times) else 0.0
    end = max(bounds + times) if (bounds or times) else 0.0
    return start, end, len(events), dict(sorted(types.items()))


def new_info(episode: Episode) -> EpisodeInfo:
    """The catalog entry of ``episode`` under a fresh version; ValueError for a bad id or times."""
    if not _ID.match(episode.id):
        raise ValueError(f"expected an episode id of letters, digits, '_', '.', '-', got {episode.id!r}")
    start, end, n_events, types = summarise(episode.graph, episode.iri)
    if not (math.isfinite(start) and math.isfinite(end)):  # the catalog is JSON: no Infinity or NaN
        raise ValueError(f"expected finite episode times, got start {start!r} and end {end!r}")
    return EpisodeInfo(
        id=episode.id, iri=episode.iri, generation=episode.generation, version=uuid.uuid4().hex[:12],
        convention=episode.convention, start=start, end=end, triples=len(episode.graph),
        events=n_events, event_types=types, samples=len(episode.poses), tracks=len(episode.poses.tracks),
        sources=list(episode.sources), ingested_at=time.time(),
    )


def read_catalog(path: Path) -> dict[str, EpisodeInfo]:
    """The entries of the catalog at ``path``; :class:`CorruptStore` if it is torn or tampered with."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as e:
        raise CorruptStore(str(path), f"expected a JSON catalog, got: {e}") from None
    if not isinstance(data, dict) or data.get("format") != CATALOG_FORMAT:
        got = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise CorruptStore(str(path), f"expected catalog format {CATALOG_FORMAT}, got {got!r}")
    try:
        return {k: EpisodeInfo(**v) for k, v in data["episodes"].items()}
    except (KeyError, TypeError, AttributeError) as e:
        raise CorruptStore(str(path), f"expected catalog entries of the episode fields, got: {e!r}") from None


class Memory:
    """The episodic memory rooted at ``settings.data_dir``.

    Graphs are parsed lazily on first use, so reopening a large memory costs
    only reading the catalog; pose columns are memory-mapped.
    """

    def __new__(cls, settings: Settings, pose_store: Optional[PoseStore] = None) -> "Memory":
        # With KB_MONGO_URI, MongoDB is the system of record: Memory(settings) is a MongoMemory.
        if cls is Memory and settings.mongo_uri:
            from kb.mongo import MongoMemory

            return super().__new__(MongoMemory)
        return super().__new__(cls)

    def __init__(self, settings: Settings, pose_store: Optional[PoseStore] = None) -> None:
        self.settings = settings
        self.root = Path(settings.data_dir)
        self.root.mkdir(parents=True, exist_ok=True)
        (self.root / "episodes").mkdir(exist_ok=True)
        (self.root / "staging").mkdir(exist_ok=True)
        self.pose_store = pose_store or open_pose_store(settings.mongo_uri, settings.mongo_db)
        self._graphs: dict[str, rdflib.Graph] = {}
        self._poses: dict[str, PoseTable] = {}
        self._listeners: list[Callable[[str, EpisodeInfo], None]] = []
        self._stamp: Optional[tuple[int, int, int]] = None
        #: Increases whenever the catalog this object sees changes (own commits or others').
        self.generation = 0
        with self._write_lock():
            self._catalog = self._read_catalog()
            self._collect_garbage()
            if self._stamp is None:
                # An (empty) catalog exists before any episode directory is renamed into
                # place, so a directory without a catalog can only mean hand-made damage.
                self._write_catalog({})

    # -- catalog -----------------------------------------------------------------------------
    @property
    def catalog_path(self) -> Path:
        return self.root / "catalog.json"

    def _catalog_stamp(self) -> Optional[tuple[int, int, int]]:
        try:
            st = os.stat(self.catalog_path)
        except FileNotFoundError:
            return None
        return (st.st_ino, st.st_mtime_ns, st.st_size)

    def _read_catalog(self) -> dict[str, EpisodeInfo]:
        self._stamp = self._catalog_stamp()
        if self._stamp is None:
            return {}
        return read_catalog(self.catalog_path)

    def _write_catalog(self, catalog: dict[str, EpisodeInfo],
                       commit_hook: Optional[Callable[[], None]] = None) -> None:
        """Replace the catalog atomically; ``commit_hook`` runs right after the rename (the commit point)."""
        tmp = self.root / f".catalog.{uuid.uuid4().hex}.tmp"
        payload = {"format": CATALOG_FORMAT, "episodes": {k: asdict(v) for k, v in sorted(catalog.items())}}
        with open(tmp, "w") as f:
            json.dump(payload, f, indent=1)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.catalog_path)
        if commit_hook is not None:
            commit_hook()
        self._stamp = self._catalog_stamp()
        _fsync_dir(self.root)

    def refresh(self) -> bool:
        """Re-read the catalog (another process may have ingested); True if it changed.

        Cheap when nothing changed: the catalog is replaced by rename on every
        commit, so its inode, time and size say whether to read it again.
        """
        if self._catalog_stamp() == self._stamp:
            return False
        new = self._read_catalog()
        changed = {k: v.version for k, v in new.items()} != {k: v.version for k, v in self._catalog.items()}
        if changed:
            for k in list(self._graphs):
                if k not in new or new[k].version != self._catalog[k].version:
                    self._graphs.pop(k, None)
                    self._poses.pop(k, None)
            self._catalog = new
            self.generation += 1
        return changed

    def change_token(self) -> Any:
        """A value that changes whenever any process commits to the memory (cheap; safe from any thread).

        Here the catalog file's inode, time and size: every commit replaces it by rename.
        """
        return self._catalog_stamp()

    @contextlib.contextmanager
    def _write_lock(self) -> Iterator[None]:
        with open(self.root / ".lock", "a+") as f:
            fcntl.flock(f.fileno(), fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(f.fileno(), fcntl.LOCK_UN)

    def _collect_garbage(self) -> None:
        keep = {info.dirname for info in self._catalog.values()}
        orphans = [d.name for d in (self.root / "episodes").iterdir()
                   if d.name not in keep and not d.name.startswith(".tmp-")]
        if self._catalog_stamp() is None and orphans:
            # Never commit-less: a catalog exists once anything was committed. Its absence
            # with episode directories present means it was removed by hand; keep the data.
            raise StoreError(f"expected {str(self.catalog_path)!r} beside {len(orphans)} episode "
                             f"directories, got none; restore it or remove {str(self.root / 'episodes')!r}")
        for d in (self.root / "episodes").iterdir():
            if d.name not in keep:
                shutil.rmtree(d, ignore_errors=True)
        for tmp in self.root.glob(".catalog.*.tmp"):
            tmp.unlink(missing_ok=True)
        self._collect_staging()
        self.pose_store.collect_garbage({k: v.version for k, v in self._catalog.items()})

    def _collect_staging(self) -> None:
        """Remove leftover staging directories, unless some process is staging right now."""
        with open(self.root / "staging" / ".lock", "a+") as f:
            try:
                fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                return  # an upload is under way; the next open collects
            for d in (self.root / "staging").iterdir():
                if d.is_dir():
                    shutil.rmtree(d, ignore_errors=True)

    @contextlib.contextmanager
    def staging(self) -> Iterator[Path]:
        """A fresh directory inside the data dir for files on their way to an ingest, removed on exit.

        A kill leaves it behind; the next open of the memory removes it (a shared lock on
        ``staging/.lock`` keeps a live one from being collected).
        """
        with open(self.root / "staging" / ".lock", "a+") as f:
            fcntl.flock(f.fileno(), fcntl.LOCK_SH)
            d = self.root / "staging" / uuid.uuid4().hex
            d.mkdir()
            try:
                yield d
            finally:
                shutil.rmtree(d, ignore_errors=True)

    # -- reading -----------------------------------------------------------------------------
    def episodes(self) -> list[EpisodeInfo]:
        """Committed episodes, sorted by id."""
        return [self._catalog[k] for k in sorted(self._catalog)]

    def info(self, episode: str) -> EpisodeInfo:
        """Catalog entry of an episode given by id or experiment IRI."""
        if episode in self._catalog:
            return self._catalog[episode]
        for info in self._catalog.values():
            if info.iri == episode:
                return info
        raise EpisodeNotFound(episode)

    def episode_dir(self, episode: str) -> Path:
        """Directory of the committed version of an episode."""
        return self.root / "episodes" / self.info(episode).dirname

    def graph(self, episode: str) -> rdflib.Graph:
        """The episode's graph, read on first use and checked against its catalog entry."""
        info = self.info(episode)
        g = self._graphs.get(info.id)
        if g is None:
            g, where = self._read_graph(info)
            if len(g) != info.triples:
                raise CorruptStore(where, f"expected {info.triples} triples as ingested, got {len(g)}")
            self._graphs[info.id] = g
        return g

    def _read_graph(self, info: EpisodeInfo) -> tuple[rdflib.Graph, str]:
        """The episode's graph as stored, and where it was read from (for errors)."""
        path = self.episode_dir(info.id) / "graph.nt"
        g = rdflib.Graph(identifier=URIRef(graph_iri(info.id)))
        try:
            g.parse(path, format="nt")
        except Exception as e:  # rdflib's parsers raise many types; the message says which
            raise CorruptStore(str(path), f"expected N-Triples, got: {e}") from None
        return g, str(path)

    def poses(self, episode: str) -> PoseTable:
        """The episode's pose samples, opened on first use and checked against its catalog entry."""
        info = self.info(episode)
        t = self._poses.get(info.id)
        if t is None:
            t, where = self._read_poses(info)
            if len(t) != info.samples:
                raise CorruptStore(where, f"expected {info.samples} pose samples as ingested, got {len(t)}")
            self._poses[info.id] = t
        return t

    def _read_poses(self, info: EpisodeInfo) -> tuple[PoseTable, str]:
        """The episode's pose table (memory-mapped for the embedded store), and where it is (for errors)."""
        folder = self.episode_dir(info.id)
        return self.pose_store.read(info.id, info.version, folder), str(folder / "poses")

    def point_clouds(self, episode: str) -> dict[str, np.ndarray]:
        """The episode's object point clouds by object local name: shape (N, 3), float32, metres, map, t = 0."""
        d = self.episode_dir(episode)
        return {name: load_cloud(d, name) for name in recorded_names(d, "clouds")}

    def point_cloud(self, episode: str, obj: str) -> np.ndarray:
        """One object's cloud (``obj`` a local name or IRI); KeyError naming the stored ones if absent."""
        d = self.episode_dir(episode)
        names = recorded_names(d, "clouds")
        name = local_name(obj)
        if name not in names:
            raise KeyError(f"expected an object with a stored cloud in episode {episode!r} ({names!r}), got {obj!r}")
        return load_cloud(d, name)

    def images(self, episode: str) -> dict[str, bytes]:
        """The episode's object views by ``<Object>_<k>``: PNG bytes."""
        d = self.episode_dir(episode)
        return {name: load_image(d, name) for name in recorded_names(d, "images")}

    def dataset(self) -> rdflib.Dataset:
        """All episodes as one rdflib Dataset, one named graph per episode."""
        ds = rdflib.Dataset()
        for info in self.episodes():
            g = ds.graph(URIRef(graph_iri(info.id)))
            for triple in self.graph(info.id):
                g.add(triple)
        return ds

    # -- writing -----------------------------------------------------------------------------
    def add_listener(self, callback: Callable[[str, EpisodeInfo], None]) -> None:
        """Call ``callback(kind, info)`` after each commit; kind is ``"ingest"`` or ``"delete"``."""
        self._listeners.append(callback)

    def ingest(self, episode: Episode) -> EpisodeInfo:
        """Store an episode atomically, replacing an earlier one with the same id.

        Returns the committed catalog entry (with counts).
        """
        info = new_info(episode)
        version = info.version
        staging = self.root / "episodes" / f".tmp-{info.dirname}"
        final = self.root / "episodes" / info.dirname
        with self._write_lock():
            self.refresh()
            old = self._catalog.get(episode.id)
            clash = [i.id for i in self._catalog.values() if i.iri == episode.iri and i.id != episode.id]
            if clash:
                raise StoreError(f"expected a new experiment IRI for episode {episode.id!r}, "
                                 f"got {episode.iri!r}, which episode {clash[0]!r} already has")
            committed = False
            try:
                staging.mkdir(parents=True)
                sums = {"graph.nt": write_durably(staging / "graph.nt",
                                                  episode.graph.serialize(format="nt", encoding="utf-8"))}
                sums.update(self.pose_store.write(info.id, version, episode.poses, staging))
                sums.update(write_perception(episode, staging))
                write_durably(staging / "meta.json", json.dumps({**asdict(info), "sha256": sums}).encode())
                os.rename(staging, final)
                _fsync_dir(final.parent)
                catalog = dict(self._catalog)
                catalog[episode.id] = info

                def commit() -> None:
                    nonlocal committed
                    committed = True
                    self._catalog = catalog
                    self.generation += 1

                self._write_catalog(catalog, commit_hook=commit)
            except BaseException:
                if not committed:  # past the commit point nothing is undone
                    shutil.rmtree(staging, ignore_errors=True)
                    shutil.rmtree(final, ignore_errors=True)
                    self.pose_store.delete(info.id, version)
                raise
            self._graphs.pop(episode.id, None)
            self._poses.pop(episode.id, None)
            if old is not None:
                shutil.rmtree(self.root / "episodes" / old.dirname, ignore_errors=True)
                self.pose_store.delete(old.id, old.version)
        for cb in self._listeners:
            cb("ingest", info)
        return info

    def delete(self, episode: str) -> EpisodeInfo:
        """Remove an episode; raises :class:`EpisodeNotFound` if it is not stored."""
        with self._write_lock():
            self.refresh()
            info = self.info(episode)
            catalog = dict(self._catalog)
            del catalog[info.id]
            self._write_catalog(catalog)
            self._catalog = catalog
            self.generation += 1
            self._graphs.pop(info.id, None)
            self._poses.pop(info.id, None)
            shutil.rmtree(self.root / "episodes" / info.dirname, ignore_errors=True)
            self.pose_store.delete(info.id, info.version)
        for cb in self._listeners:
            cb("delete", info)
        return info

    def close(self) -> None:
        """Release the pose store's connections."""
        self.pose_store.close()

    def __contains__(self, episode: Any) -> bool:
        try:
            self.info(str(episode))
            return True
        except EpisodeNotFound:
            return False
