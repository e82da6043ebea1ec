"""Reader of KnowRob-2 NEEMs (Narrative-Enabled Episodic Memories) in mongodump layout.

A NEEM directory holds one mongodump per collection::

    <NEEM>/triples/roslog/triples.bson       the symbolic part: {s, p, o, graph, scope, p*, o*}
    <NEEM>/tf/roslog/tf.bson                 transforms (see kb.readers._neem_tf)
    <NEEM>/annotations/roslog/annotations.bson   {s, p, v}: labels and comments
    (each with a <coll>.metadata.json beside it; a collection prefix ``<x>_tf`` is accepted)

The episode's graph is the triples (IRIs through :func:`ontology.canonical_iri`; an ``o``
string is an IRI when it starts with ``http://``, ``https://`` or ``<``, a blank node when it
starts with ``_`` or ``genid``, else a string literal, as KnowRob 2 guesses it; numbers and
booleans keep their XSD datatypes), plus the annotations as ``rdfs:label`` / ``rdfs:comment``.
KnowRob 2 relates events to the episode with DUL (``dul:includesAction`` …,
``dul:hasConstituent``) and times them with ``dul:hasTimeInterval`` → ``soma:hasIntervalBegin``
/ ``End``; the reader adds the ``knowrob:inEpisode`` / ``startTime`` / ``endTime`` triples
that ``occurs/4`` reads, with the same numbers.

Times stay as KnowRob 2 keeps them: Unix seconds (tf stamps, BSON dates in ms, become
seconds). The episode's ``knowrob:startTime`` is its first tf stamp and ``endTime`` its last,
so the catalog's ``start``/``end`` are those Unix times; seconds since the start are
``T - start``.
"""
from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any, Callable, Iterator, Optional

import bson
import rdflib
from rdflib import RDF, RDFS, XSD, BNode, Literal, URIRef

from kb.errors import InvalidLog
from kb.model import Episode, PoseTable
from kb.readers._neem_tf import compose_frames, read_tf
from kb.readers._rdfxml import bad_iri
from ontology import canonical_iri

__all__ = ["COLLECTIONS", "neem_collections", "is_neem_dir", "read_neem", "read_triples", "read_annotations"]

COLLECTIONS = ("triples", "tf", "annotations")
SOMA = "http://www.ease-crc.org/ont/SOMA.owl#"
DUL = "http://www.ontologydesignpatterns.org/ont/dul/DUL.owl#"
_KR = "http://knowrob.org/kb/knowrob.owl#"
_ID_CHARS = re.compile(r"[^A-Za-z0-9_.\-]")
#: DUL properties from the episode to what happens in it, and from an event to its parts.
_SETTING = tuple(URIRef(DUL + p) for p in ("includesAction", "includesEvent", "isSettingFor"))
_PARTS = tuple(URIRef(DUL + p) for p in ("hasConstituent", "hasPart"))
_LABELS = {"label": RDFS.label, "comment": RDFS.comment}
_BOUNDS = (URIRef(SOMA + "hasIntervalBegin"), URIRef(SOMA + "hasIntervalEnd"))
_EPISODE = URIRef(SOMA + "Episode")
#: Blank node labels N-Triples can hold (rdflib writes them ``_:label``).
_BNODE = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.\-]*")


def neem_collections(path: str | Path) -> dict[str, Optional[Path]]:
    """The ``.bson`` file of each collection of a NEEM directory (None when absent).

    Raises
    ------
    InvalidLog
        A collection directory holds several candidate files.
    """
    path = Path(path)
    found: dict[str, Optional[Path]] = {}
    for coll in COLLECTIONS:
        d = path / coll / "roslog"
        files = sorted(f for f in d.glob("*.bson") if f.name == f"{coll}.bson" or f.name.endswith(f"_{coll}.bson")) \
            if d.is_dir() else []
        if len(files) > 1:
            raise InvalidLog(str(d), "", f"expected one {coll}.bson, got {[f.name for f in files]!r}")
        found[coll] = files[0] if files else None
    return found


def is_neem_dir(path: str | Path) -> bool:
    """True for a directory with a ``tf/roslog`` or ``triples/roslog`` dump directory."""
    p = Path(path)
    return p.is_dir() and any((p / coll / "roslog").is_dir() for coll in ("tf", "triples"))


def _documents(path: Path) -> Iterator[tuple[int, dict[str, Any]]]:
    """The documents of a small BSON file with their index; malformed input raises InvalidLog."""
    i = 0
    with open(path, "rb") as f:
        it = bson.decode_file_iter(f)
        while True:
            try:
                doc = next(it)
            except StopIteration:
                return
            except Exception as e:  # bson raises InvalidBSON and, for bad UTF-8, other errors
                raise InvalidLog(str(path), f"document {i}", f"expected a BSON document, got: {e}") from None
            yield i, doc
            i += 1


def _string(path: Path, i: int, doc: dict[str, Any], key: str) -> str:
    v = doc.get(key)
    if not isinstance(v, str) or not v:
        raise InvalidLog(str(path), f"document {i}, field {key}", f"expected a non-empty string, got {v!r}")
    return v


def _resource(text: str) -> URIRef | BNode | None:
    """An IRI or blank node, or None for a literal (KnowRob 2's guess for an ``o`` string)."""
    if text.startswith("<") and text.endswith(">"):
        return URIRef(canonical_iri(text[1:-1]))
    if text.startswith(("http://", "https://")):
        return URIRef(canonical_iri(text))
    if text.startswith(("_", "genid")):
        return BNode(text[2:] if text.startswith("_:") else text)
    return None


def _checked(path: Path, i: int, key: str, text: str, node: URIRef | BNode | None) -> URIRef | BNode | None:
    """``node`` when N-Triples can hold it; InvalidLog naming document and field otherwise."""
    problem = bad_iri(str(node)) if isinstance(node, URIRef) else None
    if problem is None and isinstance(node, BNode) and not _BNODE.fullmatch(node):
        problem = "expected a blank node label of letters, digits, '_', '-', '.'"
    if problem:
        raise InvalidLog(str(path), f"document {i}, field {key}", f"{problem}: {text[:120]!r}")
    return node


def _object(path: Path, i: int, o: Any) -> rdflib.term.Node:
    if isinstance(o, bool):
        return Literal(o, datatype=XSD.boolean)
    if isinstance(o, bson.Int64):
        return Literal(int(o), datatype=XSD.long)
    if isinstance(o, int):
        return Literal(o, datatype=XSD.integer)
    if isinstance(o, float):
        return Literal(o, datatype=XSD.double)
    if isinstance(o, str):
        return _checked(path, i, "o", o, _resource(o)) or Literal(o)
    raise InvalidLog(str(path), f"document {i}, field o", f"expected a string, number or boolean, got {o!r}")


def read_triples(path: str | Path) -> rdflib.Graph:
    """The triples of a ``triples.bson``: ``s``, ``p`` (strings) and ``o`` of each document.

    Raises
    ------
    InvalidLog
        A malformed document, a missing or mistyped ``s``, ``p`` or ``o``, an IRI N-Triples
        cannot hold, an interval bound that is not a finite number, or a second
        ``soma:Episode`` individual (document index and field).
    """
    path = Path(path)
    g = rdflib.Graph()
    episode: Optional[URIRef] = None
    for i, doc in _documents(path):
        s_text, p_text = _string(path, i, doc, "s"), _string(path, i, doc, "p")
        s, p = _checked(path, i, "s", s_text, _resource(s_text)), _checked(path, i, "p", p_text, _resource(p_text))
        if s is None or not isinstance(p, URIRef):
            bad, value = ("s", s_text) if s is None else ("p", p_text)
            raise InvalidLog(str(path), f"document {i}, field {bad}", f"expected an IRI, got {value!r}")
        if "o" not in doc:
            raise InvalidLog(str(path), f"document {i}, field o", "expected a field 'o', got none")
        o = _object(path, i, doc["o"])
        if p in _BOUNDS and isinstance(o, Literal) and _numeric(o) and not math.isfinite(float(o.toPython())):
            raise InvalidLog(str(path), f"document {i}, field o", f"expected a finite time in seconds, got {doc['o']!r}")
        if p == RDF.type and o == _EPISODE and isinstance(s, URIRef) and s != episode:
            if episode is not None:
                raise InvalidLog(str(path), f"document {i}, field s", "expected at most one soma:Episode "
                                 f"individual, got {str(episode)!r} and {str(s)!r}")
            episode = s
        g.add((s, p, o))
    return g


def read_annotations(path: str | Path, graph: rdflib.Graph) -> int:
    """Add the annotations of an ``annotations.bson`` (``{s, p, v}``) to ``graph``; returns how many.

    ``p`` ``label`` / ``comment`` (bare, ``rdfs:``-prefixed or the full IRI) become
    ``rdfs:label`` / ``rdfs:comment``; any other IRI is kept as the property.
    """
    path = Path(path)
    n = 0
    for i, doc in _documents(path):
        s_text = _string(path, i, doc, "s")
        s = _checked(path, i, "s", s_text, _resource(s_text))
        p_text = _string(path, i, doc, "p")
        v = doc.get("v")
        if s is None:
            raise InvalidLog(str(path), f"document {i}, field s", f"expected an IRI, got {doc['s']!r}")
        if not isinstance(v, str):
            raise InvalidLog(str(path), f"document {i}, field v", f"expected a string, got {v!r}")
        local = re.split(r"[#/:]", p_text)[-1]
        p = _LABELS.get(local) if local in _LABELS else _checked(path, i, "p", p_text, _resource(p_text))
        if not isinstance(p, URIRef):
            raise InvalidLog(str(path), f"document {i}, field p", f"expected label, comment or an IRI, got {p_text!r}")
        graph.add((s, p, Literal(v)))
        n += 1
    return n


def _interval(graph: rdflib.Graph, node: rdflib.term.Node) -> tuple[Optional[float], Optional[float]]:
    """Begin and end (seconds) of an entity's ``dul:hasTimeInterval``."""
    for ti in graph.objects(node, URIRef(DUL + "hasTimeInterval")):
        ends = []
        for prop in ("hasIntervalBegin", "hasIntervalEnd"):
            v = next(iter(graph.objects(ti, URIRef(SOMA + prop))), None)
            ends.append(float(v.toPython()) if isinstance(v, Literal) and _numeric(v) else None)
        if ends[0] is not None:
            return ends[0], ends[1]
    return None, None


def _numeric(v: Literal) -> bool:
    return isinstance(v.toPython(), (int, float)) and not isinstance(v.toPython(), bool)


def bridge_events(graph: rdflib.Graph, episode: URIRef) -> int:
    """Add ``knowrob:inEpisode`` and ``startTime``/``endTime`` for the timed events of the episode.

    Events are what the episode includes (``dul:includesAction``, ``includesEvent``,
    ``isSettingFor``) and their parts (``dul:hasConstituent``, ``hasPart``), transitively;
    those with a ``dul:hasTimeInterval`` begin are linked. Returns how many.
    """
    todo = [o for p in _SETTING for o in graph.objects(episode, p)]
    seen: set[rdflib.term.Node] = set()
    n = 0
    while todo:
        ev = todo.pop()
        if ev in seen or ev == episode:
            continue
        seen.add(ev)
        todo.extend(o for p in _PARTS for o in graph.objects(ev, p))
        begin, end = _interval(graph, ev)
        if begin is None or not isinstance(ev, URIRef):
            continue
        graph.add((ev, URIRef(_KR + "inEpisode"), episode))
        graph.add((ev, URIRef(_KR + "startTime"), Literal(begin, datatype=XSD.double)))
        if end is not None:
            graph.add((ev, URIRef(_KR + "endTime"), Literal(end, datatype=XSD.double)))
        n += 1
    return n


def _episode_iri(path: Path, graph: rdflib.Graph, episode_id: str) -> URIRef:
    """The one ``soma:Episode`` individual, or a new ``soma:Episode_<id>`` typed so."""
    found = sorted({s for s in graph.subjects(RDF.type, URIRef(SOMA + "Episode")) if isinstance(s, URIRef)})
    if len(found) > 1:
        raise InvalidLog(str(path), "", f"expected at most one soma:Episode individual, got {[str(x) for x in found]!r}")
    if found:
        return found[0]
    iri = URIRef(f"{SOMA}Episode_{episode_id}")
    graph.add((iri, RDF.type, URIRef(SOMA + "Episode")))
    return iri


def neem_id(path: Path) -> str:
    """The episode id of a NEEM: its directory name, other characters than ``[A-Za-z0-9_.-]`` as ``_``."""
    return _ID_CHARS.sub("_", path.resolve().name)[:128] or "neem"


def read_neem(path: str | Path, progress: Optional[Callable[[int, int], None]] = None) -> Episode:
    """Read a NEEM directory into an :class:`kb.model.Episode` (generation ``"neem"``).

    A NEEM without a triples (or tf) collection is read without it, and the episode's
    ``warnings`` say so.

    Raises
    ------
    InvalidLog
        No tf and no triples collection, or a malformed document (file, document index, field).
    """
    path = Path(path)
    colls = neem_collections(path)
    if colls["tf"] is None and colls["triples"] is None:
        raise InvalidLog(str(path), "", "expected a NEEM directory with tf/roslog/tf.bson or "
                         "triples/roslog/triples.bson, got neither")
    episode_id, warnings = neem_id(path), []
    total = sum(f.stat().st_size for f in colls.values() if f is not None)
    graph = rdflib.Graph()
    if colls["triples"] is not None:
        graph = read_triples(colls["triples"])
    else:
        warnings.append(f"{episode_id}: no triples collection ({path / 'triples' / 'roslog' / 'triples.bson'}); "
                        "the episode has poses only")
    if colls["annotations"] is not None:
        read_annotations(colls["annotations"], graph)
    poses = PoseTable.empty()
    if colls["tf"] is not None:
        poses, tf_warnings = compose_frames(colls["tf"], read_tf(colls["tf"]))
        warnings += [f"{episode_id}: {w}" for w in tf_warnings]
    else:
        warnings.append(f"{episode_id}: no tf collection ({path / 'tf' / 'roslog' / 'tf.bson'}); the episode has no poses")
    if progress is not None:
        progress(total, total)
    iri = _episode_iri(path, graph, episode_id)
    bridge_events(graph, iri)
    _add_bounds(graph, iri, poses)
    return Episode(id=episode_id, iri=str(iri), generation="neem", graph=graph, poses=poses,
                   convention="ros" if len(poses) else None,
                   sources=[str(f) for f in colls.values() if f is not None], warnings=warnings)


def _add_bounds(graph: rdflib.Graph, iri: URIRef, poses: PoseTable) -> None:
    """The episode's start and end: its first and last tf stamp, else its own time interval."""
    begin: Optional[float]
    end: Optional[float]
    if len(poses):
        begin, end = float(poses.times.min()), float(poses.times.max())
    else:
        begin, end = _interval(graph, iri)
    if begin is not None:
        graph.set((iri, URIRef(_KR + "startTime"), Literal(begin, datatype=XSD.double)))
    if end is not None:
        graph.set((iri, URIRef(_KR + "endTime"), Literal(end, datatype=XSD.double)))
