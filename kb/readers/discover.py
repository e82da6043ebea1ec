"""Finding episodes among files and directories, and assembling them.

An episode is found from its EventData OWL file; its raw pose log and
semantic map are found beside it by the layouts the loggers write:

* legacy USemLog: ``<LogDir>/Episodes/EventData_<id>/EventData_<id>.owl``,
  ``<LogDir>/Episodes/RawData_<id>.json``, ``<LogDir>/SemanticMap.owl``;
* 2020: ``<id>_ED.owl``, ``<id>_WS.json``, ``<id>_SM.owl`` / ``SemanticMap.owl``;
* flat folders (the shared fixtures): all of them in one directory;
* KnowRob-2 NEEMs: a directory with ``tf/roslog/`` or ``triples/roslog/`` mongodumps
  (:mod:`kb.readers.neem`); the files inside one are not searched for OWL or JSON logs.

A raw log may be split into parts ``RawData_<id>.<part>.json`` (e.g. the head
and tail excerpts of RvYS); the parts are merged by time.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Optional

from kb.errors import InvalidLog
from kb.model import CONVENTIONS, Episode, PoseTable
from kb.readers.eventdata import read_event_log
from kb.readers.exported import is_exported_graph, read_exported
from kb.readers.neem import is_neem_dir, neem_collections, read_neem
from kb.readers.perception import read_perception
from kb.readers.rawdata import read_raw_log
from kb.readers.semantic_map import read_semantic_map

__all__ = ["EpisodeSource", "discover", "read_episode", "read_environment"]

_MAP_NAMES = ("SemanticMap.owl",)
_ENV_ID = re.compile(r"^[A-Za-z0-9_.\-]{1,128}$")


@dataclass
class EpisodeSource:
    """The files of one episode."""

    event_file: Path
    raw_files: list[Path] = field(default_factory=list)
    map_file: Optional[Path] = None
    #: True for a semantic map given on its own: an environment (e.g. the robot's kitchen),
    #: stored with generation ``"map"``; ``event_file`` is then the map file.
    environment: bool = False
    #: True for a KnowRob-2 NEEM directory; ``event_file`` is then that directory.
    neem: bool = False

    @property
    def files(self) -> list[Path]:
        """All files of the episode."""
        if self.neem:
            return [f for f in neem_collections(self.event_file).values() if f is not None]
        if self.environment:
            return [self.event_file]
        return [self.event_file, *self.raw_files] + ([self.map_file] if self.map_file else [])


def _is_map(p: Path) -> bool:
    return p.name in _MAP_NAMES or p.name.endswith("_SM.owl") or p.name.startswith("SemanticMap")


def _episode_hint(p: Path) -> Optional[str]:
    """The episode id a file name suggests (``EventData_<id>.owl``, ``<id>_ED.owl``)."""
    n = p.name
    if n.startswith("EventData_") and n.endswith(".owl"):
        return n[len("EventData_"):-4]
    if n.endswith("_ED.owl"):
        return n[:-7]
    return None


def _raw_candidates(ep_id: str, near: Path) -> list[Path]:
    dirs = [near.parent, near.parent.parent, near.parent.parent / "Episodes"]
    found: list[Path] = []
    for d in dirs:
        if not d.is_dir():
            continue
        for pattern in (f"RawData_{ep_id}.json", f"RawData_{ep_id}.*.json", f"{ep_id}_WS.json", f"{ep_id}_WS.*.json"):
            found.extend(sorted(d.glob(pattern)))
        if found:
            break
    return list(dict.fromkeys(found))


def _map_near(event_file: Path, ep_id: str, explicit: list[Path]) -> Optional[Path]:
    """The semantic map in the event file's folder or up to three folders above it, else
    the one map given explicitly (``explicit`` is non-empty only for a single event file)."""
    d = event_file.parent
    for _ in range(4):
        for name in (f"{ep_id}_SM.owl", *_MAP_NAMES):
            if (d / name).is_file():
                return d / name
        if d.parent == d:
            break
        d = d.parent
    return explicit[0] if len(explicit) == 1 else None


def discover(paths: Iterable[str | Path]) -> list[EpisodeSource]:
    """The episodes among ``paths`` (files or directories, searched recursively).

    Raises
    ------
    InvalidLog
        A path does not exist, or no EventData file is among the paths.
    """
    paths = list(paths)
    files: list[Path] = []
    neems: list[Path] = []
    for given in paths:
        p = Path(given)
        if not p.exists():
            raise InvalidLog(str(p), "", "expected an existing file or directory, got a missing path")
        found = _neem_dirs(p)
        neems.extend(found)
        files.extend(sorted(x for x in p.rglob("*") if x.is_file() and not _inside(x, found)) if p.is_dir() else [p])
    exported = [EpisodeSource(f) for f in files if is_exported_graph(f)]  # `kb export` directories
    owl = [f for f in files if f.suffix.lower() == ".owl"]
    maps = [f for f in owl if _is_map(f)]
    events = [f for f in owl if not _is_map(f)]
    given_raw = [f for f in files if f.suffix.lower() == ".json"]
    if not events and not maps and not neems:
        if exported:
            return exported
        what = ", ".join(str(f) for f in files[:5]) or "no files"
        raise InvalidLog(str(paths[0]) if paths else "", "", f"expected at least one EventData or SemanticMap .owl file or a NEEM directory, got {what}")
    sources = []
    for ev in events:
        hint = _episode_hint(ev)
        raw: list[Path] = []
        if hint:
            raw = _raw_candidates(hint, ev)
        elif len(events) == 1 and given_raw:
            raw = given_raw
        sources.append(EpisodeSource(ev, raw, _map_near(ev, hint or "", maps if len(events) == 1 else [])))
    used = {s.map_file.resolve() for s in sources if s.map_file is not None}
    # A semantic map no episode uses is an environment of its own (the robot's kitchen).
    sources.extend(EpisodeSource(m, environment=True) for m in maps if m.resolve() not in used)
    sources.extend(EpisodeSource(d, neem=True) for d in dict.fromkeys(neems))
    return sources + exported


def _neem_dirs(path: Path) -> list[Path]:
    """NEEM directories at or below ``path`` (not searched inside a NEEM)."""
    if not path.is_dir():
        return []
    if is_neem_dir(path):
        return [path]
    return [d for sub in sorted(x for x in path.iterdir() if x.is_dir()) for d in _neem_dirs(sub)]


def _inside(f: Path, dirs: list[Path]) -> bool:
    return any(d in f.parents for d in dirs)


def read_episode(
    source: EpisodeSource,
    *,
    convention: str = "ros",
    progress: Optional[Callable[[int, int], None]] = None,
) -> Episode:
    """Read the files of one episode into an :class:`kb.model.Episode`.

    ``convention`` says how the raw pose values are written: ``"ros"``
    (metres, right-handed, as legacy USemLog writes them) or ``"unreal"``
    (centimetres, left-handed); the episode records it.
    """
    if convention not in CONVENTIONS:
        raise ValueError(f"expected a convention among {CONVENTIONS!r}, got {convention!r}")
    if source.neem:
        return read_neem(source.event_file, progress=progress)
    if source.environment:
        return read_environment(source.event_file)
    if is_exported_graph(source.event_file):
        return read_exported(source.event_file)
    log = read_event_log(source.event_file)
    graph = log.graph
    tables: list[PoseTable] = []
    raw_files = [f for f in source.raw_files if _raw_matches(f, log.episode_id)] or source.raw_files
    for f in raw_files:
        tables.append(read_raw_log(f, convention=convention, progress=progress))
    poses = PoseTable.concat(tables)
    recorded = convention if tables else None
    if source.map_file is not None:
        smap = read_semantic_map(source.map_file)
        if not tables and len(smap.initial_poses):
            recorded = smap.convention  # "unreal" for a 2021 map, else None as before
        for t in smap.graph:
            graph.add(t)
        missing = [n for n in smap.initial_poses.tracks if poses.track_index(n) is None]
        if missing:
            names, times, rows = [], [], []
            for n in missing:
                ts, ps = smap.initial_poses.samples(n)
                names.extend([n] * len(ts))
                times.extend(ts.tolist())
                rows.extend(ps.tolist())
            poses = PoseTable.concat([poses, PoseTable.from_samples(names, times, rows)])
    seen = read_perception(source.event_file, graph, log.episode_id)
    return Episode(
        id=log.episode_id, iri=log.episode_iri, generation=log.generation, graph=graph, poses=poses,
        convention=recorded, sources=[str(f) for f in [source.event_file, *raw_files] +
                                      ([source.map_file] if source.map_file else [])],
        warnings=seen.warnings, clouds=seen.clouds, images=seen.images,
    )


_MAP_PREFIX = "SemanticEnvironmentMap_"


def read_environment(path: Path) -> Episode:
    """A semantic map on its own as an environment (generation ``"map"``).

    Its id is the map individual's local name without ``SemanticEnvironmentMap_``
    (``SemanticEnvironmentMap_robot_similar`` is the environment ``robot_similar``);
    its poses are the map's object poses at t = 0.

    Raises
    ------
    InvalidLog
        The file declares no ``knowrob:SemanticEnvironmentMap`` or its id is not a
        valid episode id.
    """
    smap = read_semantic_map(path)
    if smap.map_iri is None:
        raise InvalidLog(str(path), "", "expected a knowrob:SemanticEnvironmentMap individual, got none")
    local = smap.map_iri.rsplit("#", 1)[-1]
    env_id = local[len(_MAP_PREFIX):] if local.startswith(_MAP_PREFIX) and len(local) > len(_MAP_PREFIX) else local
    if not _ENV_ID.match(env_id):
        raise InvalidLog(str(path), f"element <{local}>", f"expected a map id of letters, digits, '_', '.', '-', got {env_id!r}")
    return Episode(id=env_id, iri=smap.map_iri, generation="map", graph=smap.graph, poses=smap.initial_poses,
                   convention=smap.convention, sources=[str(path)])


def _raw_matches(f: Path, ep_id: str) -> bool:
    return f.name.startswith(f"RawData_{ep_id}.") or f.name.startswith(f"{ep_id}_WS.")
