"""Writers of legacy (2017-19) USemLog logs: EventData OWL, RawData JSON, SemanticMap OWL.

The layout is the one the real ``RobCoG@7e7009f`` episode RvYS has (see
FORMATS.md 2.1, 2.2 and ``tests/data/robcog-rvys``):

* EventData: RDF/XML with a DOCTYPE entity block, ``xml:base`` u_map.owl,
  ``knowrob_u:TouchingSituation``/``knowrob_u:inContact`` for contacts and
  ``knowrob:`` for the rest, timepoints ``log:timepoint_<sec>`` (≈6 decimals,
  trailing zeros dropped, ``0.0`` at the start), one ``log:UnrealExperiment_<tag>``;
* RawData: one pretty-printed (tab-indented) JSON document per tick, concatenated
  with no separator; ``timestamp`` in seconds from 0; ``actors[] {name, pos{x,y,z},
  rot{w,x,y,z}, bones?}``; values are float32 printed ``%.17g``; positions are
  metres, map frame right-handed, Z up (already converted, as the legacy logger
  writes them); the first tick lists every entity, later ticks only the actors
  that moved more than :data:`DISTANCE_THRESHOLD` since their last write;
* SemanticMap: per entity its class, depth/width/height (m), a CAD model path, a
  ``dynamicEntity`` flag, ``describedInMap`` and a ``SemanticMapPerception`` whose
  ``Transformation`` carries ``knowrob:translation`` "x y z" and
  ``knowrob:quaternion`` "w x y z".

Poses given to these writers are ``[x, y, z, qx, qy, qz, qw]`` (metres, map).
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from typing import Iterable, Sequence
from xml.sax.saxutils import escape

import numpy as np

__all__ = [
    "DISTANCE_THRESHOLD", "MapEntity", "Event", "Actor", "semantic_map_text", "event_data_text",
    "raw_data_text", "timepoint", "f32", "make_id",
]

#: Minimum displacement (metres) for an actor to be written again (legacy default 0.5 cm).
DISTANCE_THRESHOLD = 0.005

_ALPHABET = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"


def make_id(*parts: object, length: int = 8) -> str:
    """A deterministic base-62 id from ``parts`` (8 characters: unique across thousands of episodes)."""
    digest = int.from_bytes(hashlib.sha256("|".join(map(str, parts)).encode()).digest(), "big")
    out = []
    for _ in range(length):
        digest, r = divmod(digest, 62)
        out.append(_ALPHABET[r])
    return "".join(out)


_DOCTYPE = """<?xml version="1.0" encoding="utf-8"?>

<!DOCTYPE rdf:RDF[
\t<!ENTITY rdf "http://www.w3.org/1999/02/22-rdf-syntax-ns">
\t<!ENTITY rdfs "http://www.w3.org/2000/01/rdf-schema">
\t<!ENTITY owl "http://www.w3.org/2002/07/owl">
\t<!ENTITY xsd "http://www.w3.org/2001/XMLSchema#">
\t<!ENTITY knowrob "http://knowrob.org/kb/knowrob.owl#">
\t<!ENTITY knowrob_u "http://knowrob.org/kb/knowrob_u.owl#">
\t<!ENTITY log "http://knowrob.org/kb/unreal_log.owl#">
\t<!ENTITY u-map "http://knowrob.org/kb/u_map.owl#">
]>

<rdf:RDF 
\txmlns:computable="http://knowrob.org/kb/computable.owl#"
\txmlns:swrl="http://www.w3.org/2003/11/swrl#"
\txmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"
\txmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#"
\txmlns:owl="http://www.w3.org/2002/07/owl#"
\txmlns:knowrob="http://knowrob.org/kb/knowrob.owl#"
\txmlns:knowrob_u="http://knowrob.org/kb/knowrob_u.owl#"
\txmlns:u-map="http://knowrob.org/kb/u_map.owl#"
\txml:base="http://knowrob.org/kb/u_map.owl#"
>

\t<!-- Ontologies -->
\t<owl:Ontology rdf:about="http://knowrob.org/kb/u_map.owl">
\t\t<owl:imports rdf:resource="package://knowrob_common/owl/knowrob.owl"/>
\t\t<owl:imports rdf:resource="package://knowrob_robcog/owl/knowrob_u.owl"/>
\t</owl:Ontology>
"""


def f32(value: float) -> float:
    """``value`` rounded to the nearest float32 (what the logger stores)."""
    return float(np.float32(value))


def _num(value: float) -> str:
    """A float32 as the legacy logger prints it (``%.17g``; ``0``/``-0`` for zeros)."""
    return "%.17g" % float(np.float32(value))


def _short(value: float) -> str:
    """A number as the semantic map writes it (≈6 significant decimals, at least one decimal)."""
    s = f"{float(value):.6f}".rstrip("0")
    s = s + "0" if s.endswith(".") else s
    return "0.0" if s in ("-0.0",) else s


def timepoint(seconds: float) -> str:
    """Local name of a timepoint individual: ``timepoint_<sec>`` with ≈6 decimals (``timepoint_0.0``)."""
    return f"timepoint_{_short(seconds)}"


@dataclass(frozen=True)
class MapEntity:
    """An entity of a semantic map.

    Attributes
    ----------
    name : ``<Class>_<id>``; cls : KnowRob class local name;
    pose : (x, y, z, qx, qy, qz, qw) at the episode's start, metres, map;
    size : (depth, width, height), metres; dynamic : ``knowrob_u:dynamicEntity``;
    skeletal : the entity has a skeletal mesh (hands).
    """

    name: str
    cls: str
    pose: tuple[float, ...]
    size: tuple[float, float, float]
    dynamic: bool
    skeletal: bool = False


def _declarations(kind: str, terms: str) -> str:
    """OWL declarations of one kind (``ObjectProperty`` …) of the space-separated ``prefix;Local`` terms."""
    return "".join(f'\t<owl:{kind} rdf:about="&{t}"/>\n' for t in terms.split())


#: The semantic map's header: the property, datatype and class declarations.
_MAP_HEADER = (
    "\n\t<!-- Property Definitions -->\n"
    + _declarations("ObjectProperty", "knowrob;describedInMap knowrob_u;dynamicEntity knowrob_u;attachedChild "
                    "knowrob_u;attachedParent knowrob_u;pathToSkeletalMesh")
    + "\n\t<!-- Datatype Definitions -->\n"
    + _declarations("DatatypeProperty", "knowrob;depthOfObject knowrob;heightOfObject knowrob;widthOfObject "
                    "knowrob;vectorX knowrob;vectorY knowrob;vectorZ knowrob;pathToCadModel")
    + "\n\t<!-- Class Definitions -->\n"
    + _declarations("Class", "knowrob;SemanticEnvironmentMap knowrob;SLMapPerception knowrob;TimePoint knowrob;Vector")
    + "\n\t<!-- Semantic Environment Map -->\n"
)


def _map_entity(e: MapEntity, map_id: str, map_name: str) -> str:
    """The individuals of one entity: itself, its perception at time 0 and its transformation."""
    perception = f"SemanticMapPerception_{make_id(map_id, e.name, 'perception')}"
    transform = f"Transformation_{make_id(map_id, e.name, 'transformation')}"
    x, y, z, qx, qy, qz, qw = (float(v) for v in e.pose)
    skel = (f'\t\t<knowrob_u:pathToSkeletalMesh rdf:datatype="&xsd;string">package://robcog/{e.cls}/'
            '</knowrob_u:pathToSkeletalMesh>\n') if e.skeletal else ""
    return (
        f"\n\t<!-- Object {e.name} -->\n"
        f'\t<owl:NamedIndividual rdf:about="&log;{e.name}">\n'
        f'\t\t<rdf:type rdf:resource="&knowrob;{e.cls}"/>\n'
        f'\t\t<knowrob:depthOfObject rdf:datatype="&xsd;double">{_short(e.size[0])}</knowrob:depthOfObject>\n'
        f'\t\t<knowrob:widthOfObject rdf:datatype="&xsd;double">{_short(e.size[1])}</knowrob:widthOfObject>\n'
        f'\t\t<knowrob:heightOfObject rdf:datatype="&xsd;double">{_short(e.size[2])}</knowrob:heightOfObject>\n'
        f'\t\t<knowrob:pathToCadModel rdf:datatype="&xsd;string">package://robcog/{e.cls}.dae</knowrob:pathToCadModel>\n'
        f"{skel}"
        f'\t\t<knowrob_u:dynamicEntity rdf:datatype="&xsd;boolean">{1 if e.dynamic else 0}</knowrob_u:dynamicEntity>\n'
        f'\t\t<knowrob:describedInMap rdf:resource="&u-map;{map_name}"/>\n'
        "\t</owl:NamedIndividual>\n"
        f'\t<owl:NamedIndividual rdf:about="&u-map;{perception}">\n'
        '\t\t<rdf:type rdf:resource="&knowrob;SemanticMapPerception"/>\n'
        f'\t\t<knowrob:eventOccursAt rdf:resource="&u-map;{transform}"/>\n'
        '\t\t<knowrob:startTime rdf:resource="&u-map;timepoint_0"/>\n'
        f'\t\t<knowrob:objectActedOn rdf:resource="&log;{e.name}"/>\n'
        "\t</owl:NamedIndividual>\n"
        f'\t<owl:NamedIndividual rdf:about="&u-map;{transform}">\n'
        '\t\t<rdf:type rdf:resource="&knowrob;Transformation"/>\n'
        f'\t\t<knowrob:quaternion rdf:datatype="&xsd;string">{_short(qw)} {_short(qx)} {_short(qy)} {_short(qz)}</knowrob:quaternion>\n'
        f'\t\t<knowrob:translation rdf:datatype="&xsd;string">{_short(x)} {_short(y)} {_short(z)}</knowrob:translation>\n'
        "\t</owl:NamedIndividual>\n")


def semantic_map_text(entities: Iterable[MapEntity], map_id: str) -> str:
    """SemanticMap.owl text for ``entities``; map individual ``u-map:SemanticEnvironmentMap_<map_id>``."""
    map_name = f"SemanticEnvironmentMap_{map_id}"
    out = [_DOCTYPE, _MAP_HEADER,
           f'\t<owl:NamedIndividual rdf:about="&u-map;{map_name}">\n'
           '\t\t<rdf:type rdf:resource="&knowrob;SemanticEnvironmentMap"/>\n\t</owl:NamedIndividual>\n']
    out += [_map_entity(e, map_id, map_name) for e in entities]
    out.append("\n</rdf:RDF>\n")
    return "".join(out)


@dataclass(frozen=True)
class Event:
    """An event individual of an EventData file.

    Attributes
    ----------
    name : local name (``TouchingSituation_<id>``); cls : qualified class (``knowrob_u:TouchingSituation``);
    task_context : the ``knowrob:taskContext`` string; start, end : seconds from the episode's start;
    links : (qualified property, local name of a ``log:`` individual) pairs, e.g.
        ``("knowrob:objectActedOn", "Bowl_x1")``;
    strings : (qualified property, text) pairs written as ``xsd:string`` literals (their
        properties declared as datatype properties), e.g. ``("knowrob:squeezeDepth", "0 1 0.5")``.
    """

    name: str
    cls: str
    task_context: str
    start: float
    end: float
    links: tuple[tuple[str, str], ...] = ()
    strings: tuple[tuple[str, str], ...] = ()


_EVENT_PROPERTIES = ("&knowrob;taskContext", "&knowrob;taskSuccess", "&knowrob;startTime", "&knowrob;endTime",
                     "&knowrob;experiment", "&knowrob;experimentName", "&knowrob;subAction",
                     "&knowrob;objectActedOn", "&knowrob;performedBy", "&knowrob_u;inContact",
                     "&knowrob_u;semanticMap")
_EVENT_CLASSES = ("&knowrob;GraspingSomething", "&knowrob;PickUpSituation", "&knowrob;PutDownSituation",
                  "&knowrob_u;UnrealExperiment", "&knowrob_u;TouchingSituation", "&knowrob_u;KitchenEpisode",
                  "&knowrob_u;FurnitureStateClosed", "&knowrob_u;FurnitureStateHalfClosed",
                  "&knowrob_u;FurnitureStateOpened", "&knowrob_u;FurnitureStateHalfOpened",
                  "&knowrob_u;HandManipulation")


def _entity(qname: str) -> str:
    prefix, local = qname.split(":", 1)
    return f"&{prefix};{local}"


def event_data_text(tag: str, events: Sequence[Event], individuals: Sequence[tuple[str, str]], end: float,
                    task_context: str, experiment_name: str, persons: int = 1, hands: int = 1) -> str:
    """EventData OWL text of one episode (legacy USemLog layout).

    Parameters
    ----------
    tag : the episode id; the experiment individual is ``log:UnrealExperiment_<tag>``.
    events : the events, written in this order (and listed as subActions in this order).
    individuals : (local name, KnowRob class local name) of every object the events mention.
    end : seconds, the episode's end time.
    """
    out = [_DOCTYPE, "\n\t<!-- Property Definitions -->\n"]
    out += [f'\t<owl:ObjectProperty rdf:about="{p}"/>\n' for p in _EVENT_PROPERTIES]
    strings = dict.fromkeys(prop for e in events for prop, _ in e.strings)
    out += [f'\t<owl:DatatypeProperty rdf:about="{_entity(p)}"/>\n' for p in strings]
    out.append("\n\t<!-- Class Definitions -->\n")
    out += [f'\t<owl:Class rdf:about="{c}"/>\n' for c in _EVENT_CLASSES]
    out.append("\n\t<!-- Event Individuals -->\n")
    times = {0.0: timepoint(0.0), end: timepoint(end)}
    for e in events:
        times.setdefault(e.start, timepoint(e.start))
        times.setdefault(e.end, timepoint(e.end))
        out.append(f'\t<owl:NamedIndividual rdf:about="&log;{e.name}">\n'
                   f'\t\t<rdf:type rdf:resource="{_entity(e.cls)}"/>\n'
                   f'\t\t<knowrob:taskContext rdf:datatype="&xsd;string">{e.task_context}</knowrob:taskContext>\n')
        out += [f'\t\t<{prop} rdf:resource="&log;{obj}"/>\n' for prop, obj in e.links]
        out += [f'\t\t<{prop} rdf:datatype="&xsd;string">{escape(text)}</{prop}>\n' for prop, text in e.strings]
        out.append(f'\t\t<knowrob:startTime rdf:resource="&log;{times[e.start]}"/>\n'
                   f'\t\t<knowrob:endTime rdf:resource="&log;{times[e.end]}"/>\n'
                   "\t</owl:NamedIndividual>\n")
    out.append("\n\t<!-- Object Individuals -->\n")
    for name, cls in individuals:
        out.append(f'\t<owl:NamedIndividual rdf:about="&log;{name}">\n'
                   f'\t\t<rdf:type rdf:resource="&knowrob;{cls}"/>\n\t</owl:NamedIndividual>\n')
    out.append("\n\t<!-- Time Individuals -->\n")
    for name in dict.fromkeys(times[t] for t in sorted(times)):
        out.append(f'\t<owl:NamedIndividual rdf:about="&log;{name}">\n'
                   '\t\t<rdf:type rdf:resource="&knowrob;TimePoint"/>\n\t</owl:NamedIndividual>\n')
    out.append("\n\t<!-- Metadata Individual -->\n"
               f'\t<owl:NamedIndividual rdf:about="&log;UnrealExperiment_{tag}">\n'
               '\t\t<rdf:type rdf:resource="&knowrob;UnrealExperiment"/>\n'
               f'\t\t<knowrob:experiment rdf:datatype="&xsd;string">{tag}</knowrob:experiment>\n'
               f'\t\t<knowrob:experimentName rdf:datatype="&xsd;string">{experiment_name}</knowrob:experimentName>\n'
               f'\t\t<knowrob:startTime rdf:resource="&log;{times[0.0]}"/>\n'
               f'\t\t<knowrob:taskContext rdf:datatype="&xsd;string">{task_context}</knowrob:taskContext>\n'
               f'\t\t<knowrob:numberOfPersons rdf:datatype="&xsd;integer">{persons}</knowrob:numberOfPersons>\n'
               f'\t\t<knowrob:numberOfHands rdf:datatype="&xsd;integer">{hands}</knowrob:numberOfHands>\n')
    out += [f'\t\t<knowrob:subAction rdf:resource="&log;{e.name}"/>\n' for e in events]
    out.append(f'\t\t<knowrob:endTime rdf:resource="&log;{times[end]}"/>\n\t</owl:NamedIndividual>\n\n</rdf:RDF>\n')
    return "".join(out)


@dataclass
class Actor:
    """A raw-log actor.

    Attributes
    ----------
    name : ``<Class>_<id>``.
    poses : shape (T, 7), ``[x, y, z, qx, qy, qz, qw]`` per tick, metres, map; shape (1, 7) for a static actor.
    bones : (bone name, poses of shape (T, 7)) of a skeletal actor, world coordinates.
    static : written in the first tick only.
    moved_by_bones : written also when a bone moved more than the threshold (a body whose root
        stands still while its limbs move, like a seated humanoid); by default only the actor's
        own position counts, as the legacy logger does for hands.
    """

    name: str
    poses: np.ndarray
    bones: list[tuple[str, np.ndarray]] = field(default_factory=list)
    static: bool = False
    moved_by_bones: bool = False


def _pose_lines(indent: str, pose: Sequence[str]) -> str:
    x, y, z, qx, qy, qz, qw = pose
    return (f'{indent}"pos":\n{indent}{{\n{indent}\t"x": {x},\n{indent}\t"y": {y},\n{indent}\t"z": {z}\n{indent}}},\n'
            f'{indent}"rot":\n{indent}{{\n{indent}\t"w": {qw},\n{indent}\t"x": {qx},\n{indent}\t"y": {qy},\n'
            f'{indent}\t"z": {qz}\n{indent}}}')


def _formatted(poses: np.ndarray) -> list[list[str]]:
    """Every value of a (T, 7) array as the logger prints it."""
    flat = np.asarray(poses, dtype=np.float32).astype(np.float64)
    return [["%.17g" % v for v in row] for row in flat.tolist()]


def raw_data_text(times: Sequence[float] | np.ndarray, actors: Sequence[Actor], threshold: float = DISTANCE_THRESHOLD) -> str:
    """RawData JSON text: one tick document per time in ``times`` (seconds from 0, shape (T,)).

    The first tick lists every actor; a later tick lists the dynamic actors whose
    position moved more than ``threshold`` metres since they were last written (a
    rotation alone is not written), and ticks where nothing moved are left out. The
    last tick lists every dynamic actor, so the log ends with the final poses.
    """
    n = len(times)
    dynamic = [a for a in actors if not a.static]
    pos32 = [np.asarray(np.hstack([a.poses[:, :3], *(bp[:, :3] for _, bp in a.bones if a.moved_by_bones)]),
                        dtype=np.float32).astype(np.float64) for a in dynamic]
    written = np.zeros((n, len(dynamic)), dtype=bool)
    for j, p in enumerate(pos32):
        last = p[0]
        col = written[:, j]
        col[0] = col[n - 1] = True
        # Sequential by nature: the reference is the last written position.
        for i in range(1, n):
            d = p[i] - last
            if len(d) > 3:  # bones count too: the largest displacement of any of them
                d = d.reshape(-1, 3)[int(np.argmax(np.einsum("ij,ij->i", d.reshape(-1, 3), d.reshape(-1, 3))))]
            if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > threshold * threshold:
                col[i] = True
                last = p[i]
    text_of: list[dict[int, str]] = []
    for j, a in enumerate(dynamic):
        rows = np.flatnonzero(written[:, j])
        body = _formatted(a.poses[rows])
        bones = [(b, _formatted(bp[rows])) for b, bp in a.bones]
        entries = {}
        for k, i in enumerate(rows.tolist()):
            entries[i] = _actor_text(a.name, body[k], [(b, v[k]) for b, v in bones])
        text_of.append(entries)
    static_text = [_actor_text(a.name, _formatted(a.poses[:1])[0], [(b, _formatted(bp[:1])[0]) for b, bp in a.bones])
                   for a in actors if a.static]
    stamps = np.asarray(times, dtype=np.float32).astype(np.float64).tolist()
    out = []
    for i in range(n):
        parts = static_text if i == 0 else []
        parts = parts + [t[i] for t in text_of if i in t]
        if not parts:
            continue
        out.append('{\n\t"timestamp": %s,\n\t"actors": [\n%s\n\t]\n}' % ("%.17g" % stamps[i], ",\n".join(parts)))
    return "".join(out)


def _actor_text(name: str, pose: Sequence[str], bones: Sequence[tuple[str, Sequence[str]]]) -> str:
    text = f'\t\t{{\n\t\t\t"name": "{name}",\n{_pose_lines(chr(9) * 3, pose)}'
    if bones:
        items = [f'\t\t\t\t{{\n\t\t\t\t\t"name": "{b}",\n{_pose_lines(chr(9) * 5, p)}\n\t\t\t\t}}' for b, p in bones]
        text += ',\n\t\t\t"bones": [\n' + ",\n".join(items) + "\n\t\t\t]"
    return text + "\n\t\t}"
