"""Reader of RobCoG/USemLog EventData OWL files, every generation.

* 2016 (knowrob_robcog samples): ``knowrob_sim:`` events, ``log:`` base;
* 2017-19 legacy USemLog: ``Episodes/EventData_<id>/EventData_<id>.owl``, ``knowrob_u:``;
* 2020 ``iros20``: ``<id>_ED.owl``, ``knowrob:`` events with ``performedBy``;
* 2021 ameva: events linked to the episode by ``knowrob:inEpisode``.

The graph is kept verbatim (the system of record); reasoning-level spellings
are unified later by :func:`ontology.canonical_iri`.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import rdflib
from rdflib import RDF, URIRef

from kb.errors import InvalidLog
from kb.model import EPISODE_ID, time_problem
from kb.readers._rdfxml import parse_rdfxml as _parse_guarded
from kb.readers._rdfxml import source_of_bytes

__all__ = ["EventLog", "read_event_log", "time_from_timepoint", "episode_event_nodes", "EXPERIMENT_CLASSES"]

_KR = "http://knowrob.org/kb/knowrob.owl#"
_KR_U = "http://knowrob.org/kb/knowrob_u.owl#"
_KR_SIM = "http://knowrob.org/kb/knowrob_sim.owl#"

#: Local names of the classes whose individual is the episode itself.
EXPERIMENT_CLASSES = ("UnrealExperiment", "AmevaExperiment", "RobotExperiment")

_TIMEPOINT = re.compile(r"timepoint_(-?[0-9]+(?:\.[0-9]*)?(?:[eE][-+]?[0-9]+)?)$")


def time_from_timepoint(term: rdflib.term.Node) -> Optional[float]:
    """Seconds of a ``timepoint_<sec>`` IRI or a numeric literal; None otherwise."""
    if isinstance(term, URIRef):
        m = _TIMEPOINT.search(str(term))
        return float(m.group(1)) if m else None
    if isinstance(term, rdflib.Literal):
        try:
            return float(term.toPython())
        except (TypeError, ValueError):
            return None
    return None


@dataclass
class EventLog:
    """The content of one EventData file.

    Attributes
    ----------
    path : str
    graph : rdflib.Graph
    episode_iri : str
    episode_id : str
        The ``knowrob:experiment`` tag, or the IRI's local name without its class prefix.
    generation : str
        ``"2016"``, ``"2017"``, ``"2020"``, ``"2021"`` or ``"robot"``.
    events : list of str
        IRIs of the episode's events.
    """

    path: str
    graph: rdflib.Graph
    episode_iri: str
    episode_id: str
    generation: str
    events: list[str] = field(default_factory=list)


def _local(iri: str) -> str:
    return re.split(r"[#/]", iri)[-1]


def episode_event_nodes(graph: rdflib.Graph, iri: str) -> set[URIRef]:
    """The events of an episode: its ``knowrob:subAction`` objects and ``knowrob:inEpisode`` subjects."""
    ep = URIRef(iri)
    events = {o for o in graph.objects(ep, URIRef(_KR + "subAction")) if isinstance(o, URIRef)}
    events |= {s for s in graph.subjects(URIRef(_KR + "inEpisode"), ep) if isinstance(s, URIRef)}
    return events


def parse_rdfxml(path: Path) -> rdflib.Graph:
    """Parse an RDF/XML file; malformed input raises :class:`InvalidLog` with line and column.

    XML bombs (nested or oversized entities, excessive nesting) are refused while reading.
    """
    data = path.read_bytes()
    if not data.strip():
        raise InvalidLog(str(path), "byte 0", "expected an RDF/XML document, got an empty file")
    return _parse_guarded(path, source_of_bytes(data, path.resolve().as_uri()), len(data), "well-formed RDF/XML")


def _experiments(g: rdflib.Graph) -> list[URIRef]:
    found = set()
    for s, o in g.subject_objects(RDF.type):
        if isinstance(s, URIRef) and isinstance(o, URIRef) and _local(str(o)) in EXPERIMENT_CLASSES:
            found.add(s)
    return sorted(found)


def _generation(g: rdflib.Graph, ep_type: str) -> str:
    if ep_type.endswith("AmevaExperiment") or any(True for _ in g.triples((None, URIRef(_KR + "inEpisode"), None))):
        return "2021"
    if ep_type.endswith("RobotExperiment"):
        return "robot"
    namespaces = {str(o) for o in g.objects(None, RDF.type)} | {str(p) for p in g.predicates()}
    if any(n.startswith(_KR_SIM) for n in namespaces):
        return "2016"
    if any(n.startswith(_KR_U) for n in namespaces):
        return "2017"
    return "2020"


def _check_times(g: rdflib.Graph, path: Path, ep: URIRef, events: set[URIRef]) -> None:
    """Every event has a start time; every time of the episode and its events is valid."""
    for ev in sorted(events):
        starts = list(g.objects(ev, URIRef(_KR + "startTime")))
        if not starts or time_from_timepoint(starts[0]) is None:
            raise InvalidLog(
                str(path), f"individual <{ev}>",
                f"expected a knowrob:startTime timepoint_<seconds> on every event, got {[str(s) for s in starts]!r}",
            )
    for node in [ep, *sorted(events)]:
        for prop in ("startTime", "endTime"):
            for term in g.objects(node, URIRef(_KR + prop)):
                t = time_from_timepoint(term)
                if t is None:
                    if node == ep:
                        continue  # the episode's own bounds are optional; only valid ones count
                    raise InvalidLog(str(path), f"individual <{node}>",
                                     f"expected a knowrob:{prop} timepoint_<seconds>, got {str(term)!r}")
                problem = time_problem(t)
                if problem:
                    raise InvalidLog(str(path), f"individual <{node}>", f"{problem} as knowrob:{prop} {str(term)!r}")


def read_event_log(path: str | Path) -> EventLog:
    """Read one EventData OWL file of any generation.

    Raises
    ------
    InvalidLog
        Bad XML or RDF, an XML bomb, an IRI N-Triples cannot hold, no or several experiment
        individuals, an invalid episode id, an event without a start time, or a time that is
        not finite or outside 0 to :data:`kb.model.MAX_TIME` seconds.
    """
    path = Path(path)
    g = parse_rdfxml(path)
    exps = _experiments(g)
    if len(exps) != 1:
        got = "none" if not exps else f"{len(exps)}: {[str(e) for e in exps]!r}"
        raise InvalidLog(
            str(path), f"individual <{exps[1]}>" if exps else "element <rdf:RDF>",
            f"expected exactly one episode individual typed {'/'.join(EXPERIMENT_CLASSES)}, found {got}",
        )
    ep = exps[0]
    ep_type = next(str(o) for o in g.objects(ep, RDF.type) if _local(str(o)) in EXPERIMENT_CLASSES)
    tag = next((str(o) for o in g.objects(ep, URIRef(_KR + "experiment")) if isinstance(o, rdflib.Literal)), None)
    if not tag:
        local = _local(str(ep))
        prefix = _local(ep_type) + "_"
        tag = local[len(prefix):] if local.startswith(prefix) and len(local) > len(prefix) else local
    if not EPISODE_ID.match(tag):
        raise InvalidLog(str(path), f"individual <{ep}>",
                         f"expected an episode id of 1-128 letters, digits, '_', '.', '-', got {tag[:140]!r}")
    events = episode_event_nodes(g, str(ep))
    _check_times(g, path, ep, events)
    return EventLog(str(path), g, str(ep), tag, _generation(g, ep_type), sorted(str(e) for e in events))
