"""Robot episodes: what the plan executive did, written as a log the memory ingests.

A :class:`EpisodeRecorder` follows one table-setting run: the action hierarchy
(``Transporting`` → ``Searching``/``Fetching``/``Delivering`` → ``Navigating``,
``Perceiving``, ``PickingUp``, ``Placing``), every parameter asked of the service
(``ParameterQuery``: name, source, the number of candidates, the rank acted on and its
value), every failure (``NavigationFailure``, ``PerceptionFailure``,
``ManipulationFailure`` with its reason), success, and timestamps; and at the start and
end of each primitive action the poses of the robot's base, its grippers' tool frames
and the objects.

:meth:`EpisodeRecorder.files` gives the legacy USemLog layout the readers know
(FORMATS.md 2.1–2.2): ``EventData_<tag>.owl`` with one ``knowrob:RobotExperiment_<tag>``
(read as generation ``"robot"``) whose ``knowrob:subAction`` lists every action, and
``RawData_<tag>.json`` with the pose samples (delta-encoded at 0.5 cm, as the VR
logger writes them). :func:`upload` posts them to ``POST /api/episodes`` with the
token, so ``occurs/4``, ``type/2``, ``property/3`` and ``actor_pose/4`` answer about the
robot's own runs. The episode names its kitchen with ``knowrob:performedInMap`` (the
environment ingested from the kitchen's semantic map) instead of carrying a map.

Times are seconds since the recorder started (wall clock); poses are
``[x, y, z, qx, qy, qz, qw]``, metres, map frame.
"""
from __future__ import annotations

import json
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import rdflib
from rdflib import RDF, XSD, Literal, URIRef

from sim.vr.vrlog import Actor, make_id, raw_data_text, timepoint
from sim.robot.robots import Robot
from sim.robot.world import World


__all__ = ["LOG", "KNOWROB", "MAP", "Action", "EpisodeRecorder", "EpisodeFiles", "upload", "experiment_graph",
           "add_failure"]

KNOWROB = "http://knowrob.org/kb/knowrob.owl#"
#: Namespace of the individuals of a log (the one the VR logs use).
LOG = "http://knowrob.org/kb/unreal_log.owl#"
#: Namespace of semantic-map individuals (``SemanticEnvironmentMap_<kitchen>``).
MAP = "http://knowrob.org/kb/u_map.owl#"

_FAILURE_CLASS = {"navigation": "NavigationFailure", "perception": "PerceptionFailure",
                  "manipulation": "ManipulationFailure"}
_ROBOT_CLASS = {"pr2": "PR2", "boxy": "Boxy"}


def experiment_graph(tag: str, name: str, task: str, end: float, robot: str
                     ) -> tuple[rdflib.Graph, URIRef, Callable[[float], URIRef]]:
    """A robot episode's graph begun: ``knowrob:RobotExperiment_<tag>`` with its experiment tag and name,
    task context, times (0 to ``end`` s) and ``performedBy`` the individual ``robot`` (a local name);
    returns the graph, the episode node and the function that makes a time point node of seconds."""
    g = rdflib.Graph()
    kr, log = rdflib.Namespace(KNOWROB), rdflib.Namespace(LOG)
    g.bind("knowrob", kr)
    g.bind("log", log)
    ep = URIRef(f"{LOG}RobotExperiment_{tag}")

    def tp(seconds: float) -> URIRef:
        node = log[timepoint(seconds)]
        g.add((node, RDF.type, kr.TimePoint))
        return node

    for p, o in [(RDF.type, kr.RobotExperiment), (kr.experiment, Literal(tag)), (kr.experimentName, Literal(name)),
                 (kr.taskContext, Literal(task)), (kr.startTime, tp(0.0)), (kr.endTime, tp(end)),
                 (kr.performedBy, log[robot])]:
        g.add((ep, p, o))
    return g, ep, tp


def add_failure(g: rdflib.Graph, action: URIRef, tag: str, action_name: str, kind: str, reason: str) -> None:
    """``action`` failed: its ``knowrob:failure``, an individual of ``kind``'s class (``navigation``,
    ``perception`` or ``manipulation``) with the ``knowrob:failureReason``."""
    kr = rdflib.Namespace(KNOWROB)
    f = URIRef(f"{LOG}{_FAILURE_CLASS[kind]}_{make_id(tag, action_name, 'failure')}")
    g.add((f, RDF.type, kr[_FAILURE_CLASS[kind]]))
    g.add((f, kr.failureReason, Literal(reason)))
    g.add((action, kr.failure, f))


@dataclass
class Action:
    """One recorded action (or parameter query).

    Attributes
    ----------
    name : local name of its individual (``Navigating_<id>``).
    cls : KnowRob class local name.
    start, end : seconds since the recording started (``end`` None while it runs).
    parent : the enclosing action, or None for a Transporting.
    success : ``knowrob:taskSuccess`` (None: not stated, e.g. a parameter query).
    failure : (kind, reason) of a recoverable failure.
    links : (property local name, individual local name) pairs, e.g. ``("objectActedOn", "Bowl_x")``.
    values : (property local name, Python value) pairs written as typed literals.
    """

    name: str
    cls: str
    start: float
    parent: Action | None = None
    end: float | None = None
    success: bool | None = None
    failure: tuple[str, str] | None = None
    links: list[tuple[str, str]] = field(default_factory=list)
    values: list[tuple[str, Any]] = field(default_factory=list)


class EpisodeRecorder:
    """Records one robot episode in ``world`` (the robot acting and the objects moved).

    Parameters
    ----------
    tag : the episode id (``[A-Za-z0-9_.-]``), e.g. ``"Pr2VrSim_007"``.
    world, robot : the simulation being recorded.
    task : the ``knowrob:taskContext`` of the episode, e.g. ``"table setting"``.
    clock : seconds, monotonic (``time.perf_counter``); tests may pass their own.
    """

    def __init__(self, tag: str, world: World, robot: Robot, *, task: str = "table setting",
                 experiment_name: str = "", source: str = "", batch: str | None = None, seed: int = 0,
                 clock: Callable[[], float] = time.perf_counter) -> None:
        self.tag = tag
        self.world, self.robot = world, robot
        self.task, self.experiment_name = task, experiment_name
        self.source, self.batch, self.seed = source, batch, seed
        self._clock = clock
        self._t0 = clock()
        self.actions: list[Action] = []
        self._counter = 0
        self.robot_name = f"{_ROBOT_CLASS.get(robot.name, robot.name.title())}_{make_id(tag, 'robot')}"
        self.gripper_names = {arm: f"{self.robot_name.split('_')[0]}{arm.title()}Gripper_{make_id(tag, arm)}"
                              for arm in robot.arms}
        self.object_names = {name: f"{o.model.cls}_{make_id(tag, name)}" for name, o in world.objects.items()}
        self._times: list[float] = []
        self._samples: dict[str, list[list[float]]] = {n: [] for n in self._actor_names()}
        self.end_time: float | None = None
        self.sample()

    # -- recording ------------------------------------------------------------------------

    def now(self) -> float:
        """Seconds since the recording started."""
        return self._clock() - self._t0

    def _actor_names(self) -> list[str]:
        return [self.robot_name, *self.gripper_names.values(), *self.object_names.values()]

    def sample(self) -> None:
        """Store the poses of the base, the tool frames and the objects at :meth:`now`."""
        t = self.now()
        if self._times and t <= self._times[-1]:
            t = self._times[-1] + 1e-6
        self._times.append(t)
        self._samples[self.robot_name].append(list(self.robot.base_pose()))
        for arm, name in self.gripper_names.items():
            self._samples[name].append(list(self.robot.tool_pose(arm)))
        for obj, name in self.object_names.items():
            self._samples[name].append(list(self.world.object_pose(obj)))

    def begin(self, cls: str, parent: Action | None = None, *, obj: str | None = None,
              **values: Any) -> Action:
        """Start an action of KnowRob class ``cls`` under ``parent``, acting on world object ``obj``."""
        self._counter += 1
        a = Action(f"{cls}_{make_id(self.tag, cls, self._counter)}", cls, self.now(), parent)
        a.links.append(("performedBy", self.robot_name))
        if obj is not None:
            a.links.append(("objectActedOn", self.object_names[obj]))
        a.values.extend((k, v) for k, v in values.items() if v is not None)
        self.actions.append(a)
        return a

    def finish(self, a: Action, success: bool | None = None, failure: tuple[str, str] | None = None) -> None:
        """End ``a`` now, with its success and (kind, reason) of its failure."""
        a.end = max(self.now(), a.start)
        a.success = success
        a.failure = failure

    @contextmanager
    def primitive(self, cls: str, parent: Action | None, *, obj: str | None = None,
                  **values: Any) -> Iterator[Action]:
        """A primitive action: poses are sampled at its start and end. The body sets
        ``success``/``failure`` on the yielded action; it ends when the block does."""
        self.sample()
        a = self.begin(cls, parent, obj=obj, **values)
        try:
            yield a
        finally:
            self.sample()
            a.end = max(self.now(), a.start)

    def parameter_query(self, parent: Action | None, parameter: str, started: float, *, candidates: int,
                        error: str | None) -> Action:
        """A question asked of the service between ``started`` and now."""
        a = self.begin("ParameterQuery", parent, parameterName=parameter, parameterSource=self.source,
                       candidateCount=candidates)
        a.start = started
        a.end = max(self.now(), started)
        if error:
            a.values.append(("failureReason", error))
        return a

    def close(self) -> None:
        """End the episode now (open actions end too)."""
        self.sample()
        self.end_time = self.now()
        for a in self.actions:
            if a.end is None:
                a.end = self.end_time

    # -- writing ----------------------------------------------------------------------------

    @property
    def episode_iri(self) -> str:
        return f"{LOG}RobotExperiment_{self.tag}"

    def graph(self) -> rdflib.Graph:
        """The EventData triples of the episode (call :meth:`close` first)."""
        if self.end_time is None:
            raise RuntimeError("expected close() before writing the episode")
        kr, log = rdflib.Namespace(KNOWROB), rdflib.Namespace(LOG)
        g, ep, tp = experiment_graph(self.tag, self.experiment_name or self.tag, self.task, self.end_time,
                                     self.robot_name)
        g.add((ep, kr.performedInMap, URIRef(f"{MAP}SemanticEnvironmentMap_{self.world.kitchen.name}")))
        extra = {"parameterSource": self.source, "batch": self.batch, "seed": self.seed}
        for key, value in extra.items():
            if value is not None and value != "":
                g.add((ep, kr[key], _literal(value)))
        g.add((log[self.robot_name], RDF.type, kr[self.robot_name.split("_")[0]]))
        for name in self.gripper_names.values():
            g.add((log[name], RDF.type, kr.Gripper))
            g.add((log[self.robot_name], kr.hasGripper, log[name]))
        for obj, name in self.object_names.items():
            g.add((log[name], RDF.type, kr[self.world.objects[obj].model.cls]))
        for a in self.actions:
            node = log[a.name]
            g.add((ep, kr.subAction, node))
            g.add((node, RDF.type, kr[a.cls]))
            g.add((node, kr.startTime, tp(a.start)))
            g.add((node, kr.endTime, tp(a.end if a.end is not None else self.end_time)))
            if a.parent is not None:
                g.add((log[a.parent.name], kr.subAction, node))
            if a.success is not None:
                g.add((node, kr.taskSuccess, Literal(a.success)))
            for prop, target in a.links:
                g.add((node, kr[prop], log[target]))
            for prop, value in a.values:
                g.add((node, kr[prop], _literal(value)))
            if a.failure is not None:
                add_failure(g, node, self.tag, a.name, *a.failure)
        return g

    def event_data(self) -> bytes:
        """The EventData OWL file (RDF/XML)."""
        return self.graph().serialize(format="xml", encoding="utf-8")

    def raw_data(self) -> bytes:
        """The RawData JSON file (legacy layout) of the pose samples."""
        actors = [Actor(n, np.asarray(rows, dtype=float)) for n, rows in self._samples.items()]
        return raw_data_text(self._times, actors).encode()

    def files(self) -> dict[str, bytes]:
        """File name -> content of the episode's log (closes it if still open)."""
        if self.end_time is None:
            self.close()
        return {f"EventData_{self.tag}.owl": self.event_data(), f"RawData_{self.tag}.json": self.raw_data()}


def _literal(value: Any) -> Literal:
    if isinstance(value, bool):
        return Literal(value)
    if isinstance(value, int):
        return Literal(value, datatype=XSD.integer)
    if isinstance(value, float):
        return Literal(value, datatype=XSD.double)
    if isinstance(value, (list, tuple, dict)):
        return Literal(json.dumps(value))
    return Literal(str(value))


class EpisodeFiles(Protocol):
    """A robot episode ready to post: its id and its log's files (name -> content)."""

    tag: str

    def files(self) -> dict[str, bytes]: ...


def upload(client: Any, recorder: EpisodeFiles, token: str | None) -> dict[str, Any]:
    """Post the episode to ``POST /api/episodes`` with the bearer ``token``; returns the
    service's answer. Raises RuntimeError with the status and body when it is refused."""
    headers = {"Authorization": f"Bearer {token}"} if token else {}
    files = [("files", (name, data, "application/octet-stream")) for name, data in recorder.files().items()]
    resp = client.post("/api/episodes", files=files, headers=headers)
    if resp.status_code != 201:
        raise RuntimeError(f"expected 201 from POST /api/episodes for {recorder.tag!r}, got "
                           f"{resp.status_code}: {resp.text[:300]}")
    return resp.json()
