"""The fact text of one episode, computed from plain triples (no rdflib in the loop).

:mod:`queries.mirror` writes what this module computes. An episode's triples come as
:data:`Triple` tuples, either from its stored N-Triples (:func:`triples_from_ntriples`,
parsed by pyoxigraph) or from an rdflib graph (:func:`triples_from_graph`); both give the
same tuples in the same order (the order rdflib iterates a parsed file in, so that ties in
the sort below fall as they did when the facts were computed from rdflib graphs). Building
the fact text from tuples, with each IRI canonicalised and quoted once per episode, is what
makes a first open of a large memory fast: rdflib's parser and graph took ~90 % of the time.
"""
from __future__ import annotations

import re
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from typing import Any, Iterable, Optional, Union, cast

import rdflib

from kb.model import BONE_SEPARATOR
from kb.readers.eventdata import time_from_timepoint
from ontology import canonical_iri
from queries import _plterm as pt

__all__ = ["Lit", "Blank", "Node", "Triple", "triples_from_graph", "needs_map_graph", "schema_of_triples",
           "episode_facts_text", "MapPoses"]

_RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
_RDFS = "http://www.w3.org/2000/01/rdf-schema#"
_OWL = "http://www.w3.org/2002/07/owl#"
_KR = "http://knowrob.org/kb/knowrob.owl#"
_LOG = "http://knowrob.org/kb/unreal_log.owl#"
_TYPE = _RDF + "type"
_META_TYPES = {_OWL + x for x in ("NamedIndividual", "Class", "ObjectProperty", "DatatypeProperty", "AnnotationProperty",
                                  "Ontology", "TransitiveProperty", "SymmetricProperty", "FunctionalProperty",
                                  "Restriction")} | {_RDFS + "Class", _RDF + "Property"}
_PROPERTY_TYPES = {_OWL + "ObjectProperty", _OWL + "DatatypeProperty", _OWL + "AnnotationProperty", _RDF + "Property"}
_DIMS = ("depthOfObject", "widthOfObject", "heightOfObject")
_NUMERIC = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")
_LOCAL = re.compile(r"[#/]")
#: Predicates of a semantic map's object poses: an episode with one of them needs its rdflib graph.
_MAP_PREDICATES = {_KR + "pose", _KR + "eventOccursAt"}
_XSD_STRING = "http://www.w3.org/2001/XMLSchema#string"
_BOOLEAN = {"true": 1.0, "1": 1.0, "false": 0.0, "0": 0.0}


#: A literal: its lexical form and its datatype IRI (``""`` for none and for ``xsd:string``).
Lit = tuple[str, str]
#: A blank node (never mirrored): its id.
Blank = tuple[str]
#: An IRI (``str``), a literal or a blank node, as :func:`kb.sparql.ntriples_terms` gives them.
Node = Union[str, Lit, Blank]
#: Subject, predicate IRI, object.
Triple = tuple[Node, str, Node]
#: Object IRI to (map IRI or None, pose) as :func:`kb.readers.semantic_map.map_object_poses` gives it.
MapPoses = dict[str, tuple[Optional[str], list[float]]]


def triples_from_graph(graph: rdflib.Graph) -> list[Triple]:
    """The triples of an rdflib graph as tuples, in the graph's order; triples without an IRI predicate left out."""
    out: list[Triple] = []
    for s, p, o in graph:
        if isinstance(p, rdflib.URIRef):
            out.append((_node(s), str(p), _node(o)))
    return out


def _node(n: rdflib.term.Node) -> Node:
    if isinstance(n, rdflib.URIRef):
        return str(n)
    if isinstance(n, rdflib.Literal):
        dt = str(n.datatype) if n.datatype else ""
        return (str(n), "" if dt == _XSD_STRING else dt)
    return (str(n),)


def _text(n: Node) -> str:
    """What ``str()`` of the rdflib term gives: the IRI, the lexical form or the blank node's id."""
    return n if n.__class__ is str else n[0]


def needs_map_graph(triples: Iterable[Triple]) -> bool:
    """True if the triples place semantic-map objects (their poses are read from the rdflib graph)."""
    return any(p in _MAP_PREDICATES for _, p, _ in triples)


def local_name(iri: str) -> str:
    """Text after the last ``#`` or ``/``."""
    return _LOCAL.split(iri)[-1]


def schema_of_triples(triples: Iterable[Triple]) -> dict[str, list[Any]]:
    """Classes, properties and subclass/subproperty axioms the triples declare or use."""
    classes: set[str] = set()
    props: set[str] = set()
    subclass: set[tuple[str, str]] = set()
    subprop: set[tuple[str, str]] = set()
    sub_class_of, sub_property_of, owl_class = _RDFS + "subClassOf", _RDFS + "subPropertyOf", _OWL + "Class"
    for s, p, o in triples:
        props.add(canonical_iri(p))
        if not isinstance(o, str):
            continue
        if p == _TYPE:
            if o in _PROPERTY_TYPES and isinstance(s, str):
                props.add(canonical_iri(s))
            elif o == owl_class and isinstance(s, str):
                classes.add(canonical_iri(s))
            elif o not in _META_TYPES:
                classes.add(canonical_iri(o))
        elif p == sub_class_of and isinstance(s, str):
            subclass.add((canonical_iri(s), canonical_iri(o)))
        elif p == sub_property_of and isinstance(s, str):
            subprop.add((canonical_iri(s), canonical_iri(o)))
    return {"classes": sorted(classes), "properties": sorted(props),
            "subclass": sorted(map(list, subclass)), "subprop": sorted(map(list, subprop))}


def _atom(text: str) -> str:
    """:func:`queries._plterm.atom`, with a short way for the usual text that needs no escapes."""
    if text.isprintable() and "'" not in text and "\\" not in text:
        return "'" + text + "'"
    return pt.atom(text)


def _literal(lit: Lit) -> str:
    text, dt = lit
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


def _seconds(node: Node) -> Optional[float]:
    """As :func:`kb.readers.eventdata.time_from_timepoint`: a ``timepoint_<sec>`` IRI or a numeric literal."""
    if isinstance(node, str):
        if "timepoint_" not in node:  # what time_from_timepoint's pattern needs, without building a URIRef
            return None
        return time_from_timepoint(rdflib.URIRef(node))
    if len(node) == 2:
        lex, dt = node
        if dt.endswith("#boolean"):
            return _BOOLEAN.get(lex)
        try:
            return float(lex)
        except ValueError:
            return None
    return None


class _Iris:
    """Each IRI of one episode canonicalised and quoted once."""

    def __init__(self) -> None:
        self.canon: dict[str, str] = {}
        self.quoted: dict[str, str] = {}

    def c(self, iri: str) -> str:
        """The canonical IRI."""
        got = self.canon.get(iri)
        if got is None:
            got = self.canon[iri] = canonical_iri(iri)
        return got

    def q(self, iri: str) -> str:
        """The canonical IRI as a quoted atom."""
        got = self.quoted.get(iri)
        if got is None:
            got = self.quoted[iri] = _atom(self.c(iri))
        return got


@dataclass
class _Scan:
    """What one pass over an episode's triples collects: the triple and inst facts, and counts."""

    lines: list[str] = field(default_factory=list)
    inst_count: Counter[str] = field(default_factory=Counter)
    # Per property: [triples, subjects, objects].
    prop_stats: defaultdict[str, list[Any]] = field(default_factory=lambda: defaultdict(lambda: [0, set(), set()]))
    dims: defaultdict[str, dict[str, float]] = field(default_factory=lambda: defaultdict(dict))
    timepoints: dict[str, float] = field(default_factory=dict)


def _scan(triples: list[Triple], iris: _Iris, names: dict[str, set[str]]) -> _Scan:
    """The ``triple/3`` and ``inst/2`` facts, and the names, stats, dims and timepoints seen."""
    scan = _Scan()
    out = scan.lines
    prop_stats = scan.prop_stats
    lit_text: dict[Lit, str] = {}
    seen: set[str] = set()  # raw IRIs of the mirrored triples' subjects, properties and IRI objects
    objects: set[str] = set()
    q, c = iris.q, iris.c
    # Sorted as rdflib's str() of the terms sorts, so that the facts (and the order of solutions) are reproducible.
    for s, p, o in sorted(triples, key=lambda t: (_text(t[0]), t[1], _text(t[2]))):
        if s.__class__ is not str:
            continue
        if o.__class__ is str:
            ot = q(o)
            objects.add(o)
        elif len(o) == 2:
            lit = cast(Lit, o)
            ot = lit_text.get(lit) or lit_text.setdefault(lit, _literal(lit))
        else:
            continue
        st = q(s)
        out.append(f"kb_facts:triple({st}, {q(p)}, {ot}).\n")
        seen.add(s)
        seen.add(p)
        stat = prop_stats[c(p)]
        stat[0] += 1
        stat[1].add(c(s))
        stat[2].add(ot)
        if o.__class__ is str:
            if p == _TYPE and o not in _META_TYPES:
                out.append(f"kb_facts:inst({st}, {ot}).\n")
                scan.inst_count[c(o)] += 1
        elif local_name(c(p)) in _DIMS:
            try:
                scan.dims[c(s)][local_name(c(p))] = float(o[0])
            except ValueError:
                pass
    for iri in seen | objects:
        local = local_name(c(iri))
        names[local.lower()].add(c(iri))
        if iri in objects and local.startswith("timepoint_"):
            t = _seconds(iri)
            if t is not None:
                scan.timepoints[c(iri)] = t
    return scan


def _event_facts(ep: str, triples: list[Triple], episode_iri: str) -> list[str]:
    """``event/4`` facts: subAction of the episode or inEpisode links, with numeric times."""
    sub_action, in_episode = _KR + "subAction", _KR + "inEpisode"
    start_p, end_p = _KR + "startTime", _KR + "endTime"
    events: set[str] = set()
    starts: dict[Node, Node] = {}
    ends: dict[Node, Node] = {}
    for s, p, o in triples:
        if p == sub_action:
            if s == episode_iri and o.__class__ is str:
                events.add(o)
        elif p == in_episode:
            if o == episode_iri and s.__class__ is str:
                events.add(s)
        elif p == start_p:
            starts.setdefault(s, o)  # the first, as rdflib's graph.objects() gives it
        elif p == end_p:
            ends.setdefault(s, o)
    out = []
    for ev in sorted(events):
        start = _seconds(starts[ev]) if ev in starts else None
        if start is None:
            continue
        end = _seconds(ends[ev]) if ev in ends else None
        end = float("inf") if end is None else end
        out.append(f"kb_facts:event({ep}, {_atom(canonical_iri(ev))}, {pt.number(start)}, {pt.number(end)}).\n")
    return out


def _timepoint_and_dims_facts(scan: _Scan) -> list[str]:
    """``timepoint/2`` facts, then ``dims/4`` for objects with all three dimensions."""
    out = [f"kb_facts:timepoint({_atom(tp)}, {pt.number(t)}).\n" for tp, t in sorted(scan.timepoints.items())]
    for obj, d in sorted(scan.dims.items()):
        if len(d) == 3:
            out.append(f"kb_facts:dims({_atom(obj)}, {pt.number(d['depthOfObject'])}, "
                       f"{pt.number(d['widthOfObject'])}, {pt.number(d['heightOfObject'])}).\n")
    return out


def _map_object_facts(ep: str, poses: MapPoses) -> list[str]:
    """Objects a semantic map places, with their pose at the map's perception (t = 0)."""
    return [
        f"kb_facts:map_object({ep}, {_atom(canonical_iri(in_map))}, {_atom(canonical_iri(obj))}, "
        f"[{', '.join(pt.number(v) for v in pose)}]).\n"
        for obj, (in_map, pose) in poses.items()
        if in_map is not None
    ]


def _track_facts(ep: str, triples: list[Triple], tracks: Iterable[str], names: dict[str, set[str]]) -> list[str]:
    """``track/3`` and ``bone/4`` facts; an actor's track is keyed by the individual's local name."""
    by_local: dict[str, str] = {}
    for s in sorted({s for s, p, _ in triples if p == _TYPE and s.__class__ is str}):
        by_local.setdefault(local_name(s), canonical_iri(s))
    out = []
    for track in tracks:
        actor, _, bone = track.partition(BONE_SEPARATOR)
        iri = by_local.get(actor) or _LOG + actor
        names[actor.lower()].add(iri)
        if bone:
            out.append(f"kb_facts:bone({ep}, {_atom(iri)}, {_atom(bone)}, {_atom(track)}).\n")
        else:
            out.append(f"kb_facts:track({ep}, {_atom(iri)}, {_atom(track)}).\n")
    return out


def _name_facts(schema: dict[str, list[Any]], names: dict[str, set[str]]) -> list[str]:
    """``name/2`` facts for the episode's individuals (classes and properties are named in the TBox file)."""
    terms = set(schema["classes"]) | set(schema["properties"])
    return [
        f"kb_facts:name({_atom(lc)}, {_atom(iri)}).\n"
        for lc, iris in sorted(names.items())
        for iri in sorted(iris - terms)
    ]


def _stat_facts(ep: str, scan: _Scan, n_events: int) -> list[str]:
    """``stat_inst/3``, ``stat_prop/5`` and ``stat_events/2`` facts."""
    out = [f"kb_facts:stat_inst({ep}, {_atom(cls)}, {n}).\n" for cls, n in sorted(scan.inst_count.items())]
    for prop, (n, subj, obj) in sorted(scan.prop_stats.items()):
        out.append(f"kb_facts:stat_prop({ep}, {_atom(prop)}, {n}, {len(subj)}, {len(obj)}).\n")
    out.append(f"kb_facts:stat_events({ep}, {n_events}).\n")
    return out


def episode_facts_text(episode_id: str, episode_iri: str, generation: str, triples: list[Triple],
                       tracks: Iterable[str], map_poses: MapPoses,
                       schema: Optional[dict[str, list[Any]]] = None) -> str:
    """Prolog source of one episode's facts (``schema``: :func:`schema_of_triples` of ``triples``, if known)."""
    ep_iri = canonical_iri(episode_iri)
    ep = _atom(ep_iri)
    # An environment (a semantic map ingested on its own) is no episode: episode/1 skips it.
    head = "environment" if generation == "map" else "episode"
    out: list[str] = [f"kb_facts:{head}({ep}, {_atom(episode_id)}).\n"]
    names: dict[str, set[str]] = defaultdict(set)
    names[episode_id.lower()].add(ep_iri)
    scan = _scan(triples, _Iris(), names)
    out += scan.lines
    events = _event_facts(ep, triples, episode_iri)
    out += events
    out += _timepoint_and_dims_facts(scan)
    out += _map_object_facts(ep, map_poses)
    out += _track_facts(ep, triples, tracks, names)
    out += _name_facts(schema if schema is not None else schema_of_triples(triples), names)
    out += _stat_facts(ep, scan, len(events))
    return "".join(out)
