"""Views of a stored episode for people and tools: its objects, its events, its scene at a time."""
from __future__ import annotations

import re
from dataclasses import asdict, dataclass, field
from typing import Any, Optional

import rdflib
from rdflib import RDF, Literal, URIRef

from kb.memory import Memory
from kb.model import BONE_SEPARATOR
from kb.readers.eventdata import episode_event_nodes, time_from_timepoint
from ontology import canonical_iri, short_name

__all__ = ["ObjectView", "EventView", "episode_objects", "episode_events", "episode_scene", "actor_kind"]

_KR = "http://knowrob.org/kb/knowrob.owl#"
_OWL_NI = "http://www.w3.org/2002/07/owl#NamedIndividual"
_EVENT_LINKS = ("objectActedOn", "inContact", "performedBy", "isSupported", "isSupporting")


def _local(iri: str) -> str:
    return re.split(r"[#/]", iri)[-1]


@dataclass
class ObjectView:
    """An individual of the episode that is not an event or a time point."""

    iri: str
    name: str
    short: str
    types: list[str]
    dimensions: Optional[list[float]] = None
    mesh: Optional[str] = None
    dynamic: Optional[bool] = None


@dataclass
class EventView:
    """One event, for a timeline."""

    iri: str
    short: str
    type: str
    start: float
    end: Optional[float]
    participants: dict[str, list[str]] = field(default_factory=dict)
    context: Optional[str] = None


def _events(graph: rdflib.Graph, iri: str) -> set[URIRef]:
    return episode_event_nodes(graph, iri)


def episode_events(graph: rdflib.Graph, iri: str) -> list[EventView]:
    """The episode's events, by start time."""
    out = []
    for ev in _events(graph, iri):
        start = next((time_from_timepoint(o) for o in graph.objects(ev, URIRef(_KR + "startTime"))), None)
        if start is None:
            continue
        end = next((time_from_timepoint(o) for o in graph.objects(ev, URIRef(_KR + "endTime"))), None)
        types = sorted(canonical_iri(str(t)) for t in graph.objects(ev, RDF.type) if str(t) != _OWL_NI)
        parts: dict[str, list[str]] = {}
        for p, o in graph.predicate_objects(ev):
            name = _local(str(p))
            if name in _EVENT_LINKS and isinstance(o, URIRef):
                parts.setdefault(name, []).append(str(o))
        ctx = next((str(o) for o in graph.objects(ev, URIRef(_KR + "taskContext")) if isinstance(o, Literal)), None)
        out.append(EventView(str(ev), short_name(str(ev)), _local(types[0]) if types else "Event", start, end,
                             {k: sorted(v) for k, v in sorted(parts.items())}, ctx))
    return sorted(out, key=lambda e: (e.start, e.iri))


def episode_objects(graph: rdflib.Graph, iri: str) -> list[ObjectView]:
    """Individuals that are not events, time points or the episode itself, by name."""
    skip = _events(graph, iri) | {URIRef(iri)}
    out = []
    for s in set(graph.subjects(RDF.type, None)):
        if not isinstance(s, URIRef) or s in skip or _local(str(s)).startswith("timepoint_"):
            continue
        types = sorted(canonical_iri(str(t)) for t in graph.objects(s, RDF.type)
                       if isinstance(t, URIRef) and not str(t).startswith("http://www.w3.org/"))
        if not types:
            continue
        dims = [graph.value(s, URIRef(_KR + p)) for p in ("depthOfObject", "widthOfObject", "heightOfObject")]
        dimensions = [float(str(d)) for d in dims] if all(d is not None for d in dims) else None
        mesh = graph.value(s, URIRef(_KR + "pathToCadModel"))
        dyn = graph.value(s, URIRef("http://knowrob.org/kb/knowrob_u.owl#dynamicEntity"))
        out.append(ObjectView(str(s), _local(str(s)), short_name(str(s)), types, dimensions,
                              str(mesh) if mesh is not None else None,
                              None if dyn is None else str(dyn).strip() in ("1", "true")))
    return sorted(out, key=lambda o: o.name)


def actor_kind(name: str, types: list[str]) -> str:
    """``hand``, ``head`` or ``object`` for drawing an actor."""
    locals_ = {_local(t) for t in types} | {name.split("_")[0]}
    if locals_ & {"LeftHand", "RightHand", "Hand"}:
        return "hand"
    if locals_ & {"CharacterCamera", "Head", "Camera"}:
        return "head"
    return "object"


def episode_scene(memory: Memory, episode: str, t: float) -> dict[str, Any]:
    """Every actor's latest pose at or before ``t`` with what is known to draw it."""
    info = memory.info(episode)
    graph = memory.graph(info.id)
    objects = {o.name: o for o in episode_objects(graph, info.iri)}
    table = memory.poses(info.id)
    actors = []
    for name in table.tracks:
        if BONE_SEPARATOR in name:
            continue
        pose = table.pose_at(name, t)
        if pose is None:
            continue
        obj = objects.get(name)
        types = obj.types if obj else []
        actors.append({
            "name": name, "iri": obj.iri if obj else None, "types": [short_name(x) for x in types],
            "kind": actor_kind(name, types), "pose": pose,
            "dimensions": obj.dimensions if obj else None, "mesh": obj.mesh if obj else None,
        })
    return {"episode": info.id, "t": t, "start": info.start, "end": info.end, "actors": actors}


def as_dict(view: Any) -> dict[str, Any]:
    """A view as a JSON-ready dict."""
    return asdict(view)
