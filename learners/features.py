"""Feature extraction: the training attempts of the robot's own episodes, found with queries.

Every ``PickingUp`` of a robot episode (generation ``"robot"``, :mod:`sim.robot.robotlog`) that names
a grasp is one fetching attempt, every ``Placing`` one delivering attempt. Delivering is read
as reverse fetching with the grasp given: a placing carries its own ``graspUsed`` or, in logs
without it, the grasp of the successful ``PickingUp`` of the same ``Transporting``; its object
pose is the placing's
``goalPose`` (where the object was to stand). A fetching attempt's object pose is the
object's logged pose at the action's start. The base pose is always the robot's logged pose
(``actor_pose/4``) at the action's start. Faces and the base position in the object's
horizontal frame come from :meth:`learners.records.Attempt.from_poses`.

The queries go through the engine's public API (``open_query``/``next_solutions``), one
query per episode. Only the engine object is used here, so :mod:`learners` does not import
:mod:`queries`. Poses are ``[x, y, z, qx, qy, qz, qw]`` in metres, map frame. Times are
seconds since the episode's start.
"""
from __future__ import annotations

import json
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple, Protocol

from learners.errors import InvalidRecord
from learners.records import Attempt, ComboKey

if TYPE_CHECKING:
    from kb.memory import Memory

__all__ = [
    "PHASES",
    "KeyCounts",
    "LoggedAttempt",
    "attempts_goal",
    "attempts_to_rows",
    "counts_by_key",
    "extract_attempts",
    "extract_logged_attempts",
    "logged_attempts_from_solutions",
    "robot_episodes",
]

#: Phases an attempt comes from: ``fetch`` (a PickingUp) and ``deliver`` (a Placing).
PHASES: tuple[str, ...] = ("fetch", "deliver")

_RDF_TYPE = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type"
#: Solutions fetched per page of an episode's query.
_PAGE = 2000

# The variables of one solution: K kind (fetch/deliver), E the action, S its start, T its
# Transporting, A arm, G grasp (unbound, so null, for a placing logged without one),
# X taskSuccess, C the object's direct class, BP the base pose at S, OP the object's pose at S
# (fetch) or the goalPose JSON (deliver).
_GOAL = (
    "occurs({ep}, E, S, _), "
    "( type(E, 'PickingUp'), K = fetch, property(E, 'graspUsed', G) "
    "; type(E, 'Placing'), K = deliver, ( property(E, 'graspUsed', G) -> true ; true ) ), "
    "property(E, 'armUsed', A), property(E, 'taskSuccess', X), "
    "property(E, 'objectActedOn', O), property(O, {rdf_type}, C), "
    "property(E, 'performedBy', R), "
    "property(P, 'subAction', E), property(T, 'subAction', P), type(T, 'Transporting'), "
    "actor_pose({ep}, R, S, BP), "
    "( K == fetch -> actor_pose({ep}, O, S, OP) ; property(E, 'goalPose', OP) )"
)


class _Engine(Protocol):
    """What is used of :class:`queries.engine.Engine`."""

    memory: Memory

    def open_query(self, text: str, limit: int, sandboxed: bool = False) -> Any: ...

    def next_solutions(self, qid: int, limit: int) -> Any: ...


@dataclass(frozen=True)
class LoggedAttempt:
    """An :class:`~learners.records.Attempt` with the phase and the logged data it was computed from.

    Attributes
    ----------
    attempt : the training record
    phase : ``"fetch"`` (a PickingUp) or ``"deliver"`` (a Placing)
    action : IRI of the PickingUp or Placing
    transporting : IRI of the Transporting it belongs to
    start : float, seconds since the episode's start, the action's start
    object_pose : tuple of 7 floats, map, metres, x-y-z-w; the object at ``start`` (fetch) or
        the placing's goal pose (deliver)
    base_pose : tuple of 7 floats, map, metres, x-y-z-w; the robot base at ``start``
    """

    attempt: Attempt
    phase: str
    action: str
    transporting: str
    start: float
    object_pose: tuple[float, ...]
    base_pose: tuple[float, ...]

    @property
    def key(self) -> ComboKey:
        """The combination of the attempt."""
        return self.attempt.key

    def to_dict(self) -> dict[str, Any]:
        """The attempt's fields and ``phase``, ``action``, ``start`` as a JSON-ready dict."""
        return {**self.attempt.to_dict(), "phase": self.phase, "action": self.action, "start": self.start}


class KeyCounts(NamedTuple):
    """Attempts of one combination: how many succeeded and how many failed."""

    successes: int
    failures: int

    @property
    def total(self) -> int:
        """All attempts."""
        return self.successes + self.failures


def _atom(text: str) -> str:
    return "'" + text.replace("\\", "\\\\").replace("'", "\\'") + "'"


def attempts_goal(episode_iri: str) -> str:
    """The query text that finds every attempt of one episode (one solution per attempt).

    Parameters
    ----------
    episode_iri : the episode's experiment IRI (``…#RobotExperiment_<tag>``)
    """
    return _GOAL.format(ep=_atom(episode_iri), rdf_type=_atom(_RDF_TYPE))


def robot_episodes(memory: Memory, episodes: Iterable[str] | None = None) -> list[tuple[str, str]]:
    """``(id, iri)`` of the robot episodes: all of them, or the given ones (ids or IRIs) in order.

    Raises
    ------
    kb.errors.EpisodeNotFound
        If a given episode is not stored.
    InvalidRecord
        If a given episode is not a robot episode.
    """
    if episodes is None:
        return [(i.id, i.iri) for i in memory.episodes() if i.generation == "robot"]
    out = []
    for name in episodes:
        info = memory.info(name)
        if info.generation != "robot":
            raise InvalidRecord("episode", "a robot episode (generation 'robot')",
                                f"{info.id} (generation {info.generation!r})")
        out.append((info.id, info.iri))
    return out


def _local(iri: str) -> str:
    return iri.rsplit("#", 1)[-1].rsplit("/", 1)[-1]


def _pose(value: Any, what: str) -> tuple[float, ...]:
    if isinstance(value, str):
        value = json.loads(value)
    if not isinstance(value, list) or len(value) != 7:
        raise InvalidRecord(what, "a pose of 7 numbers", value)
    return tuple(float(v) for v in value)


def logged_attempts_from_solutions(episode: str, solutions: Iterable[Mapping[str, Any]]) -> list[LoggedAttempt]:
    """The attempts of one episode from the solutions of :func:`attempts_goal`.

    A solution per action and direct class of its object is expected, with the variables
    ``K E S T A G X C BP OP`` of that goal. The first direct class of an
    object, by IRI, gives the object type. A placing without a grasp of its own (``G`` None)
    takes the grasp of the last successful PickingUp of its Transporting, and is left out if
    there is none. The attempts come in the order of their start.

    Parameters
    ----------
    episode : the episode id stored in each attempt
    solutions : dicts of bindings, as :meth:`queries.engine.Engine.query` returns them
    """
    by_action: dict[str, Mapping[str, Any]] = {}
    classes: dict[str, str] = {}
    for row in solutions:
        action = str(row["E"])
        cls = str(row["C"])
        if action not in by_action or cls < classes[action]:
            by_action[action], classes[action] = row, cls
    rows = sorted(by_action.values(), key=lambda r: (float(r["S"]), str(r["E"])))
    grasp_of: dict[str, str] = {}
    for row in rows:  # the last successful PickingUp of a Transporting took the object
        if row["K"] == "fetch" and row["X"] == "true":
            grasp_of[str(row["T"])] = str(row["G"])
    out = []
    for row in rows:
        phase, transporting = str(row["K"]), str(row["T"])
        if phase not in PHASES:
            raise InvalidRecord("K", f"one of {list(PHASES)!r}", phase)
        grasp = str(row["G"]) if row.get("G") is not None else grasp_of.get(transporting)
        if grasp is None:
            continue
        object_pose, base_pose = _pose(row["OP"], "object pose"), _pose(row["BP"], "base pose")
        attempt = Attempt.from_poses(_local(classes[str(row["E"])]).lower(), str(row["A"]), grasp,
                                     object_pose, base_pose, row["X"] == "true", episode)
        out.append(LoggedAttempt(attempt, phase, str(row["E"]), transporting, float(row["S"]),
                                 object_pose, base_pose))
    return out


def _solutions(engine: _Engine, text: str) -> list[dict[str, Any]]:
    page = engine.open_query(text, _PAGE)
    rows = list(page.solutions)
    while page.more:
        page = engine.next_solutions(page.id, _PAGE)
        rows.extend(page.solutions)
    return rows


def extract_logged_attempts(engine: _Engine, episodes: Iterable[str] | None = None, *,
                            phase: str | None = None) -> list[LoggedAttempt]:
    """Every fetching and delivering attempt of the robot episodes, with its phase and poses.

    Parameters
    ----------
    engine : a :class:`queries.engine.Engine` over the memory with the episodes
    episodes : ids or IRIs of robot episodes; default every robot episode, by id
    phase : ``"fetch"`` or ``"deliver"`` to keep only those attempts; default both

    Returns
    -------
    list of :class:`LoggedAttempt`, by episode and then by the action's start time. One
    query runs per episode.

    Raises
    ------
    InvalidRecord
        If ``phase`` is no phase, or a given episode is not a robot episode.
    kb.errors.EpisodeNotFound
        If a given episode is not stored.
    """
    if phase is not None and phase not in PHASES:
        raise InvalidRecord("phase", f"one of {list(PHASES)!r} or None", phase)
    out: list[LoggedAttempt] = []
    for tag, iri in robot_episodes(engine.memory, episodes):
        found = logged_attempts_from_solutions(tag, _solutions(engine, attempts_goal(iri)))
        out.extend(a for a in found if phase is None or a.phase == phase)
    return out


def extract_attempts(engine: _Engine, episodes: Iterable[str] | None = None, *,
                     phase: str | None = None) -> list[Attempt]:
    """The training records of the robot episodes: :func:`extract_logged_attempts` without the extras."""
    return [a.attempt for a in extract_logged_attempts(engine, episodes, phase=phase)]


def attempts_to_rows(attempts: Iterable[Attempt | LoggedAttempt]) -> list[dict[str, Any]]:
    """The attempts as JSON-ready dicts (a :class:`LoggedAttempt` adds ``phase``, ``action``, ``start``)."""
    return [a.to_dict() for a in attempts]


def counts_by_key(attempts: Iterable[Attempt | LoggedAttempt]) -> dict[ComboKey, KeyCounts]:
    """Successes and failures per combination, keys sorted by their text form."""
    ok: Counter[ComboKey] = Counter()
    bad: Counter[ComboKey] = Counter()
    for a in attempts:
        record = a.attempt if isinstance(a, LoggedAttempt) else a
        (ok if record.success else bad)[record.key] += 1
    keys: Sequence[ComboKey] = sorted({*ok, *bad}, key=str)
    return {k: KeyCounts(ok[k], bad[k]) for k in keys}
