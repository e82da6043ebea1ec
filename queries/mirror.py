"""The Prolog mirror of the memory: generated, compiled fact files.

Each committed episode version gets one fact file (``ep-<id>.<version>-f<format>.pl``)
in ``<data_dir>/facts/v<format>/``; the TBox plus the schema of all episodes gets
``tbox-<hash>.pl``. The engine compiles them to ``.qlf`` in a separate ``swipl``
(``kb ingest`` does so right away) and loads the ``.qlf``. Files are written
atomically, with their triples sorted so that the order of solutions is
reproducible, and end with :data:`TRAILER`; they are derived data: a missing or
torn file is regenerated.

Code of another fact format on the same data dir keeps to its own ``v<format>``
directory. Each :class:`Mirror` holds a shared lock on ``facts/v<format>.lock``;
the directory of another format is removed only when nobody holds its lock and
nothing in it changed for :data:`STALE_FORMAT_S` seconds.

Facts (all in module ``kb_facts``, static, multifile; IRIs are canonical, see
:func:`ontology.canonical_iri`)::

    episode(EpIRI, Tag)                 event(EpIRI, Ev, Start, End)   % seconds
    environment(MapIRI, Tag)            % a semantic map ingested on its own (generation "map")
    map_object(EpIRI, MapIRI, Obj, [X,Y,Z,QX,QY,QZ,QW])                % semantic-map poses
    inst(I, Class)                      triple(S, P, O)                % O: IRI atom or literal
    timepoint(TpIRI, Seconds)           track(EpIRI, ActorIRI, Track)  % pose-store track name
    bone(EpIRI, ActorIRI, Bone, Track)  dims(Obj, Depth, Width, Height)
    name(LowerLocalName, IRI)           stat_inst(EpIRI, Class, N)
    stat_prop(EpIRI, P, N, NSubjects, NObjects)   stat_events(EpIRI, N)
    sub(C, Super)  subprop(P, Super)  is_class(C)  is_property(P)        % tbox file
"""
from __future__ import annotations

import fcntl
import hashlib
import json
import os
import re
import shutil
import time
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Optional

import rdflib
from rdflib import OWL, RDF, RDFS, Literal, URIRef

from kb.memory import EpisodeInfo, Memory
from kb.model import BONE_SEPARATOR
from kb.posestore import file_sha256
from kb.readers.eventdata import episode_event_nodes, time_from_timepoint
from kb.readers.semantic_map import map_object_poses
from ontology import canonical_iri, class_closure, load_tbox, property_closure
from queries import _plterm as pt

__all__ = ["Mirror", "episode_facts", "tbox_facts", "record_qlf", "qlf_matches", "FACTS_FORMAT", "TRAILER",
           "STALE_FORMAT_S"]

#: Bump when the fact layout changes; each format has its own directory ``facts/v<format>/``.
FACTS_FORMAT = 6
#: Last line of every generated fact file; a file without it is torn and regenerated.
TRAILER = "% end of generated facts\n"
#: Age (seconds since the last change) after which an unlocked directory of another format is removed.
STALE_FORMAT_S = 7 * 24 * 3600.0

_KR = "http://knowrob.org/kb/knowrob.owl#"
_LOG = "http://knowrob.org/kb/unreal_log.owl#"
_META_TYPES = {str(x) for x in (
    OWL.NamedIndividual, OWL.Class, OWL.ObjectProperty, OWL.DatatypeProperty, OWL.AnnotationProperty,
    OWL.Ontology, OWL.TransitiveProperty, OWL.SymmetricProperty, OWL.FunctionalProperty, RDFS.Class,
    RDF.Property, OWL.Restriction,
)}
_PROPERTY_TYPES = {str(x) for x in (OWL.ObjectProperty, OWL.DatatypeProperty, OWL.AnnotationProperty, RDF.Property)}
_DIMS = ("depthOfObject", "widthOfObject", "heightOfObject")
_NUMERIC = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def local_name(iri: str) -> str:
    """Text after the last ``#`` or ``/``."""
    return re.split(r"[#/]", iri)[-1]


def _literal(lit: Literal) -> str:
    dt = str(lit.datatype) if lit.datatype else ""
    text = str(lit)
    if dt.endswith(("#double", "#float", "#decimal")) and _NUMERIC.match(text.strip()):
        return pt.number(float(text))
    if dt.endswith(("#integer", "#int", "#long", "#short", "#nonNegativeInteger", "#positiveInteger")):
        try:
            return pt.number(int(text))
        except ValueError:
            pass
    if dt.endswith("#boolean") and text.strip() in ("true", "false", "1", "0"):
        return "true" if text.strip() in ("true", "1") else "false"
    return pt.string(text)


def _term(node: rdflib.term.Node) -> Optional[str]:
    if isinstance(node, URIRef):
        return pt.atom(canonical_iri(str(node)))
    if isinstance(node, Literal):
        return _literal(node)
    return None  # blank nodes are not mirrored


def schema_of(graph: rdflib.Graph) -> dict[str, list]:
    """Classes, properties and subclass/subproperty axioms an episode graph declares or uses."""
    classes: set[str] = set()
    props: set[str] = set()
    subclass: set[tuple[str, str]] = set()
    subprop: set[tuple[str, str]] = set()
    for s, p, o in graph:
        if not isinstance(p, URIRef):
            continue
        props.add(canonical_iri(str(p)))
        if p == RDF.type and isinstance(o, URIRef):
            if str(o) in _PROPERTY_TYPES and isinstance(s, URIRef):
                props.add(canonical_iri(str(s)))
            elif str(o) == str(OWL.Class) and isinstance(s, URIRef):
                classes.add(canonical_iri(str(s)))
            elif str(o) not in _META_TYPES:
                classes.add(canonical_iri(str(o)))
        elif p == RDFS.subClassOf and isinstance(s, URIRef) and isinstance(o, URIRef):
            subclass.add((canonical_iri(str(s)), canonical_iri(str(o))))
        elif p == RDFS.subPropertyOf and isinstance(s, URIRef) and isinstance(o, URIRef):
            subprop.add((canonical_iri(str(s)), canonical_iri(str(o))))
    return {"classes": sorted(classes), "properties": sorted(props),
            "subclass": sorted(map(list, subclass)), "subprop": sorted(map(list, subprop))}


def episode_facts(info: EpisodeInfo, graph: rdflib.Graph, tracks: Iterable[str]) -> str:
    """Prolog source of one episode's facts."""
    ep_iri = canonical_iri(info.iri)
    ep = pt.atom(ep_iri)
    # An environment (a semantic map ingested on its own) is no episode: episode/1 skips it.
    head = "environment" if info.generation == "map" else "episode"
    out: list[str] = [f"kb_facts:{head}({ep}, {pt.atom(info.id)}).\n"]
    names: dict[str, set[str]] = defaultdict(set)
    names[info.id.lower()].add(ep_iri)
    scan = _scan_triples(graph, names)
    out += scan.lines
    events = _event_facts(ep, graph, info.iri)
    out += events
    out += _timepoint_and_dims_facts(scan)
    out += _map_object_facts(ep, graph, info.id)
    out += _track_facts(ep, graph, tracks, names)
    out += _name_facts(graph, names)
    out += _stat_facts(ep, scan, len(events))
    return "".join(out)


@dataclass
class _TripleScan:
    """What one pass over an episode's triples collects: the triple and inst facts, and counts."""

    lines: list[str] = field(default_factory=list)
    inst_count: Counter[str] = field(default_factory=Counter)
    # Per property: [triples, subjects, objects].
    prop_stats: defaultdict[str, list[Any]] = field(default_factory=lambda: defaultdict(lambda: [0, set(), set()]))
    dims: defaultdict[str, dict[str, float]] = field(default_factory=lambda: defaultdict(dict))
    timepoints: dict[str, float] = field(default_factory=dict)


def _scan_triples(graph: rdflib.Graph, names: dict[str, set[str]]) -> _TripleScan:
    """The ``triple/3`` and ``inst/2`` facts, and the names, stats, dims and timepoints seen."""
    scan = _TripleScan()
    out = scan.lines
    prop_stats = scan.prop_stats
    # Sorted, so that the facts (and so the order of solutions) do not depend on hashing.
    for s, p, o in sorted(graph, key=lambda t: (str(t[0]), str(t[1]), str(t[2]))):
        if not isinstance(s, URIRef) or not isinstance(p, URIRef):
            continue
        st, ot = _term(s), _term(o)
        if ot is None:
            continue
        s_c, p_c = canonical_iri(str(s)), canonical_iri(str(p))
        out.append(f"kb_facts:triple({st}, {pt.atom(p_c)}, {ot}).\n")
        stat = prop_stats[p_c]
        stat[0] += 1
        stat[1].add(s_c)
        stat[2].add(ot)
        names[local_name(s_c).lower()].add(s_c)
        if isinstance(o, URIRef):
            o_c = canonical_iri(str(o))
            names[local_name(o_c).lower()].add(o_c)
            t = time_from_timepoint(o)
            if t is not None and local_name(o_c).startswith("timepoint_"):
                scan.timepoints[o_c] = t
            if p == RDF.type and str(o) not in _META_TYPES:
                out.append(f"kb_facts:inst({st}, {pt.atom(o_c)}).\n")
                scan.inst_count[o_c] += 1
        elif isinstance(o, Literal) and local_name(p_c) in _DIMS:
            try:
                scan.dims[s_c][local_name(p_c)] = float(o)
            except ValueError:
                pass
        names[local_name(p_c).lower()].add(p_c)
    return scan


def _event_facts(ep: str, graph: rdflib.Graph, episode_iri: str) -> list[str]:
    """``event/4`` facts: subAction of the episode or inEpisode links, with numeric times."""
    out = []
    events = episode_event_nodes(graph, episode_iri)
    for ev in sorted(e for e in events if isinstance(e, URIRef)):
        start = next((time_from_timepoint(x) for x in graph.objects(ev, URIRef(_KR + "startTime"))), None)
        if start is None:
            continue
        end = next((time_from_timepoint(x) for x in graph.objects(ev, URIRef(_KR + "endTime"))), None)
        end = float("inf") if end is None else end
        out.append(f"kb_facts:event({ep}, {pt.atom(canonical_iri(str(ev)))}, {pt.number(start)}, {pt.number(end)}).\n")
    return out


def _timepoint_and_dims_facts(scan: _TripleScan) -> list[str]:
    """``timepoint/2`` facts, then ``dims/4`` for objects with all three dimensions."""
    out = [f"kb_facts:timepoint({pt.atom(tp)}, {pt.number(t)}).\n" for tp, t in sorted(scan.timepoints.items())]
    for obj, d in sorted(scan.dims.items()):
        if len(d) == 3:
            out.append(f"kb_facts:dims({pt.atom(obj)}, {pt.number(d['depthOfObject'])}, "
                       f"{pt.number(d['widthOfObject'])}, {pt.number(d['heightOfObject'])}).\n")
    return out


def _map_object_facts(ep: str, graph: rdflib.Graph, episode_id: str) -> list[str]:
    """Objects a semantic map places, with their pose at the map's perception (t = 0)."""
    return [
        f"kb_facts:map_object({ep}, {pt.atom(canonical_iri(in_map))}, {pt.atom(canonical_iri(obj))}, "
        f"[{', '.join(pt.number(v) for v in pose)}]).\n"
        for obj, (in_map, pose) in map_object_poses(graph, episode_id).items()
        if in_map is not None
    ]


def _track_facts(ep: str, graph: rdflib.Graph, tracks: Iterable[str], names: dict[str, set[str]]) -> list[str]:
    """``track/3`` and ``bone/4`` facts; an actor's track is keyed by the individual's local name."""
    by_local: dict[str, str] = {}
    for s in sorted(set(graph.subjects(RDF.type, None)), key=str):
        if isinstance(s, URIRef):
            by_local.setdefault(local_name(str(s)), canonical_iri(str(s)))
    out = []
    for track in tracks:
        actor, _, bone = track.partition(BONE_SEPARATOR)
        iri = by_local.get(actor) or _LOG + actor
        names[actor.lower()].add(iri)
        if bone:
            out.append(f"kb_facts:bone({ep}, {pt.atom(iri)}, {pt.atom(bone)}, {pt.atom(track)}).\n")
        else:
            out.append(f"kb_facts:track({ep}, {pt.atom(iri)}, {pt.atom(track)}).\n")
    return out


def _name_facts(graph: rdflib.Graph, names: dict[str, set[str]]) -> list[str]:
    """``name/2`` facts for the episode's individuals (classes and properties are named in the TBox file)."""
    schema = schema_of(graph)
    terms = set(schema["classes"]) | set(schema["properties"])
    return [
        f"kb_facts:name({pt.atom(lc)}, {pt.atom(iri)}).\n"
        for lc, iris in sorted(names.items())
        for iri in sorted(iris - terms)
    ]


def _stat_facts(ep: str, scan: _TripleScan, n_events: int) -> list[str]:
    """``stat_inst/3``, ``stat_prop/5`` and ``stat_events/2`` facts."""
    out = [f"kb_facts:stat_inst({ep}, {pt.atom(cls)}, {n}).\n" for cls, n in sorted(scan.inst_count.items())]
    for prop, (n, subj, obj) in sorted(scan.prop_stats.items()):
        out.append(f"kb_facts:stat_prop({ep}, {pt.atom(prop)}, {n}, {len(subj)}, {len(obj)}).\n")
    out.append(f"kb_facts:stat_events({ep}, {n_events}).\n")
    return out


def tbox_facts(schemas: Iterable[dict[str, list]]) -> str:
    """Prolog source of the class and property closures over the TBox and the episodes' schemas."""
    g = rdflib.Graph()
    for t in load_tbox():
        g.add(t)
    extra_classes: set[str] = set()
    extra_props: set[str] = set()
    for sch in schemas:
        extra_classes.update(sch["classes"])
        extra_props.update(sch["properties"])
        for a, b in sch["subclass"]:
            g.add((URIRef(a), RDFS.subClassOf, URIRef(b)))
        for a, b in sch["subprop"]:
            g.add((URIRef(a), RDFS.subPropertyOf, URIRef(b)))
    for c in extra_classes:
        g.add((URIRef(c), RDF.type, OWL.Class))
    for p in extra_props:
        g.add((URIRef(p), RDF.type, RDF.Property))
    classes = class_closure(g)
    props = property_closure(g)
    for p in extra_props:
        props.setdefault(p, frozenset({p}))
    for c in extra_classes:
        classes.setdefault(c, frozenset({c}))
    out: list[str] = []
    names: dict[str, set[str]] = defaultdict(set)
    for c in sorted(classes):
        out.append(f"kb_facts:is_class({pt.atom(c)}).\n")
        names[local_name(c).lower()].add(c)
        for sup in sorted(classes[c]):
            out.append(f"kb_facts:sub({pt.atom(c)}, {pt.atom(sup)}).\n")
    for p in sorted(props):
        out.append(f"kb_facts:is_property({pt.atom(p)}).\n")
        names[local_name(p).lower()].add(p)
        for sup in sorted(props[p]):
            out.append(f"kb_facts:subprop({pt.atom(p)}, {pt.atom(sup)}).\n")
    for lc, iris in sorted(names.items()):
        for iri in sorted(iris):
            out.append(f"kb_facts:name({pt.atom(lc)}, {pt.atom(iri)}).\n")
    return "".join(out)


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
        if path.suffix == ".pl":
            f.write(TRAILER)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _is_whole(pl: Path) -> bool:
    """True if the fact file ``pl`` exists and ends with :data:`TRAILER`."""
    end = TRAILER.encode()
    try:
        with open(pl, "rb") as f:
            f.seek(0, os.SEEK_END)
            if f.tell() < len(end):
                return False
            f.seek(-len(end), os.SEEK_END)
            return f.read() == end
    except FileNotFoundError:
        return False


def record_qlf(source: Path, qlf: Path) -> None:
    """Record the sha256 of ``qlf``, compiled from ``source``, beside it (``<stem>.qlfsum``).

    Call before renaming ``qlf`` into place, so a kill leaves a mismatch (a recompile), never a match.
    """
    _atomic_write(source.with_suffix(".qlfsum"), file_sha256(qlf))


def qlf_matches(source: Path) -> bool:
    """True if ``source``'s ``.qlf`` has the sha256 recorded when it was compiled.

    SWI-Prolog aborts the whole process on a torn ``.qlf`` and loads an empty one as
    nothing, so the engine loads only a ``.qlf`` that passes this check.
    """
    try:
        return source.with_suffix(".qlfsum").read_text() == file_sha256(source.with_suffix(".qlf"))
    except (FileNotFoundError, UnicodeDecodeError):
        return False


def _collect_other_formats(facts: Path, fmt: int, now: float) -> None:
    """Remove the directories of other fact formats that nobody uses and nothing changed lately."""
    for d in facts.glob("v*"):
        if not d.is_dir() or d.name == f"v{fmt}":
            continue
        with open(facts / f"{d.name}.lock", "a+") as lock:
            try:
                fcntl.flock(lock.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                continue  # a process of that format runs
            newest = max((f.stat().st_mtime for f in d.iterdir()), default=d.stat().st_mtime)
            if now - newest > STALE_FORMAT_S:
                shutil.rmtree(d, ignore_errors=True)


class Mirror:
    """Keeps the generated fact files of a memory up to date.

    ``files()`` returns the files the engine must have loaded: one per
    committed episode plus the TBox file; stale files are removed.
    ``fmt`` is the fact format (its directory); other formats' files are left alone.
    """

    def __init__(self, memory: Memory, fmt: int = FACTS_FORMAT) -> None:
        self.memory = memory
        self.format = fmt
        facts = Path(memory.root) / "facts"
        facts.mkdir(exist_ok=True)
        # Held for the mirror's life: tells mirrors of other formats that this directory is in use.
        self._lock = open(facts / f"v{fmt}.lock", "a+")
        fcntl.flock(self._lock.fileno(), fcntl.LOCK_SH)
        self.dir = facts / f"v{fmt}"
        self.dir.mkdir(exist_ok=True)
        _collect_other_formats(facts, fmt, time.time())

    def close(self) -> None:
        """Release the lock on this format's directory."""
        self._lock.close()

    def __del__(self) -> None:
        lock = getattr(self, "_lock", None)
        if lock is not None:
            lock.close()

    def _stem(self, info: EpisodeInfo) -> str:
        return f"ep-{info.dirname}-f{self.format}"

    def episode_file(self, info: EpisodeInfo) -> Path:
        """The fact file of one episode version, generated if missing or torn."""
        pl = self.dir / f"{self._stem(info)}.pl"
        schema = self.dir / f"{self._stem(info)}.schema.json"
        if not _is_whole(pl) or not schema.exists():
            graph = self.memory.graph(info.id)
            tracks = self.memory.poses(info.id).tracks
            _atomic_write(schema, json.dumps(schema_of(graph)))
            _atomic_write(pl, episode_facts(info, graph, tracks))
        return pl

    def _schema(self, info: EpisodeInfo) -> dict[str, list]:
        path = self.dir / f"{self._stem(info)}.schema.json"
        try:
            return json.loads(path.read_text())
        except ValueError:  # torn: regenerate it with the fact file
            path.unlink(missing_ok=True)
            self.episode_file(info)
            return json.loads(path.read_text())

    def tbox_file(self, infos: list[EpisodeInfo]) -> Path:
        """The TBox fact file for the given episodes' schemas, generated if missing or torn."""
        schemas = []
        for info in infos:
            self.episode_file(info)
            schemas.append(self._schema(info))
        key = hashlib.sha256(json.dumps([self.format, schemas], sort_keys=True).encode()).hexdigest()[:16]
        pl = self.dir / f"tbox-{key}.pl"
        if not _is_whole(pl):
            _atomic_write(pl, tbox_facts(schemas))
        return pl

    def files(self) -> list[Path]:
        """Fact files of the current catalog (TBox first); removes files of gone versions."""
        infos = self.memory.episodes()
        wanted = [self.tbox_file(infos)] + [self.episode_file(i) for i in infos]
        keep = {p.stem for p in wanted} | {f"{self._stem(i)}.schema" for i in infos}
        for f in self.dir.iterdir():
            if f.name.startswith("."):
                continue  # a temporary file another writer may still be renaming into place
            if f.name.rsplit(".", 1)[0] not in keep:
                f.unlink(missing_ok=True)
        return wanted
