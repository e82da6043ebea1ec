"""The robot's own grasp outcomes, read back from its episodes in the memory.

A robot episode (generation ``"robot"``) that grasped with a carried demonstration holds a
``knowrob:GraspingSomething`` action with ``knowrob:demonstrationUsed`` the demonstration's episode id
(the plan's ``episode``) and ``knowrob:taskSuccess`` whether the object was held. :class:`Experience`
counts, per demonstration, how often its carried grasp held and how often it failed; only robot
episodes whose catalog entry lists a ``GraspingSomething`` are read (a table-setting run has none),
each stored version once.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import rdflib
from rdflib import RDF, Literal, URIRef

from kb.memory import Memory

__all__ = ["Record", "Experience", "grasp_outcomes"]

_KR = "http://knowrob.org/kb/knowrob.owl#"


@dataclass(frozen=True)
class Record:
    """How often the robot's grasps carried from one demonstration held and failed."""

    held: int = 0
    failed: int = 0

    @property
    def failing(self) -> bool:
        """The grasp failed more often than it held."""
        return self.failed > self.held


def grasp_outcomes(graph: rdflib.Graph) -> list[tuple[str, bool]]:
    """(demonstration episode id, held) of every grasping action of ``graph`` that names both."""
    out = []
    used, success = URIRef(_KR + "demonstrationUsed"), URIRef(_KR + "taskSuccess")
    for action in sorted(graph.subjects(RDF.type, URIRef(_KR + "GraspingSomething")), key=str):
        demos = [str(o) for o in graph.objects(action, used) if isinstance(o, Literal)]
        held = [o.toPython() for o in graph.objects(action, success) if isinstance(o, Literal)]
        if len(demos) == 1 and len(held) == 1 and isinstance(held[0], bool):
            out.append((demos[0], held[0]))
    return out


@dataclass
class Experience:
    """The grasp records of ``memory``'s robot episodes, kept in step with its catalog."""

    memory: Memory
    _seen: dict[tuple[str, str], list[tuple[str, bool]]] = field(default_factory=dict)
    records: dict[str, Record] = field(default_factory=dict)

    def refresh(self) -> None:
        """Re-count when robot episodes came, went or changed (a version is read once)."""
        current = {(i.id, i.version) for i in self.memory.episodes()
                   if i.generation == "robot" and i.event_types.get("GraspingSomething")}
        if current == set(self._seen):
            return
        self._seen = {key: self._seen[key] if key in self._seen else grasp_outcomes(self.memory.graph(key[0]))
                      for key in sorted(current)}
        held: dict[str, int] = {}
        failed: dict[str, int] = {}
        for outcomes in self._seen.values():
            for demo, ok in outcomes:
                bucket = held if ok else failed
                bucket[demo] = bucket.get(demo, 0) + 1
        self.records = {d: Record(held.get(d, 0), failed.get(d, 0)) for d in sorted(set(held) | set(failed))}

    def of(self, demonstration: str) -> Record:
        """The record of a demonstration's episode id (no grasps: 0 held, 0 failed)."""
        return self.records.get(demonstration, Record())
