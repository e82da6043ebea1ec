"""The robot's plan executive: transporting = searching -> fetching -> delivering.

The robot asks the service for every motion parameter over HTTP only
(``GET /api/params/{parameter}``) and acts in a :class:`sim.robot.world.World` with the
primitives of :mod:`sim.robot.actions`. Each parameter comes as a ranked list of
candidates; a recoverable failure (a :class:`~sim.robot.actions.NavigationFailure`,
:class:`~sim.robot.actions.PerceptionFailure` or :class:`~sim.robot.actions.ManipulationFailure`)
takes the next candidate, at most ``max_retries`` times per asked parameter.
Running out of candidates (or retries) is the non-recoverable failure of that
phase, and the object is given up.

Poses are ``[x, y, z, qx, qy, qz, qw]``, metres, in the kitchen's map frame.
The ``client`` is any ``httpx.Client``-like object with a base URL (an
``httpx.Client(base_url=...)`` or a ``fastapi.testclient.TestClient``).
"""
from __future__ import annotations

import math
import random
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import httpx

from sim.robot import actions
from sim.robot.actions import (
    ActionFailure,
    ManipulationFailure,
    NavigationFailure,
    PerceptionFailure,
)
from sim.vr.kitchens import kitchen as kitchen_by_name
from sim.vr.objects import OBJECTS
from sim.robot.robotlog import Action, EpisodeRecorder, upload
from sim.robot.robots import Robot
from sim.robot.world import World

__all__ = ["FAILURE_KINDS", "PHASES", "TABLE_SETTING", "Decision", "RunResult",
           "ask", "close_worlds", "spawn_on_sink", "table_setting", "transporting", "use_gui"]

#: The phases of a transporting action, in order.
PHASES = ("search", "fetch", "deliver")
#: Kinds of recoverable failures counted per run.
FAILURE_KINDS = ("perception", "navigation", "manipulation")
#: Objects of a table-setting run, in the order they are carried (the bowl first: the
#: other placements are relative to it).
TABLE_SETTING = ("Bowl", "Cup", "Spoon")
#: Default retries per asked parameter (so at most ``1 + DEFAULT_RETRIES`` candidates each).
DEFAULT_RETRIES = 3
#: Depth behind the SinkArea's front edge the table-setting objects are spawned in, metres
#: (a PR2 standing at the counter reaches about this far; humans reach the whole top).
FRONT_BAND = 0.30

_PHASE_CLASS = {"search": "Searching", "fetch": "Fetching", "deliver": "Delivering"}
_KIND = {NavigationFailure: "navigation", PerceptionFailure: "perception", ManipulationFailure: "manipulation"}


@dataclass
class Decision:
    """One asked parameter: what was asked, the candidates received, which ones were tried.

    Attributes
    ----------
    parameter : e.g. ``"grasp"``.
    phase : ``"search"``, ``"fetch"`` or ``"deliver"``.
    query : the query-string options sent (poses as ``x,y,z,...`` text).
    candidates : the answer's candidates as received (``rank``, ``value``, ``score``, ``evidence``).
    tried : indices into ``candidates`` that were acted on, in order.
    chosen : index of the candidate that led to success, or None.
    error : the service's error text when it did not answer, else None.
    """

    parameter: str
    phase: str
    query: dict[str, Any]
    candidates: list[dict[str, Any]]
    tried: list[int] = field(default_factory=list)
    chosen: int | None = None
    error: str | None = None

    @property
    def chosen_value(self) -> Any:
        """The chosen candidate's value, or None."""
        return None if self.chosen is None else self.candidates[self.chosen]["value"]


@dataclass
class RunResult:
    """The outcome of transporting one object.

    Attributes
    ----------
    object_name, object_type : the world's name (``"bowl"``) and the type asked for (``"bowl"``).
    success : the object stands at its chosen placement.
    failures : recoverable failures by kind (``perception``, ``navigation``, ``manipulation``).
    failure_reasons : ``(kind, parameter, reason)`` of every recoverable failure, in order.
    non_recoverable : the phase that ran out of candidates (``search``/``fetch``/``deliver``), or None.
    reason : one sentence on why that phase failed, else None.
    retries : recoverable failures that were followed by another attempt (a next
        candidate or combination); equals the failure count on success, and is one
        less when the phase gave up right after a failure.
    wall_time : seconds of wall-clock time of the run.
    log : every asked parameter (:class:`Decision`), in order.
    final_pose : the object's pose at the end, metres, map.
    support : name of the furniture it stands on at the end, or None.
    phase_times : seconds per phase reached.
    warnings : things that went wrong after success (arms not parked).
    episode : the robot episode the run was logged in, or None.
    """

    object_name: str
    object_type: str
    success: bool = False
    failures: dict[str, int] = field(default_factory=lambda: dict.fromkeys(FAILURE_KINDS, 0))
    failure_reasons: list[tuple[str, str, str]] = field(default_factory=list)
    non_recoverable: str | None = None
    reason: str | None = None
    retries: int = 0
    wall_time: float = 0.0
    log: list[Decision] = field(default_factory=list)
    final_pose: list[float] | None = None
    support: str | None = None
    phase_times: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    episode: str | None = None

    @property
    def failure_count(self) -> int:
        """All recoverable failures."""
        return sum(self.failures.values())

    def asked(self) -> list[str]:
        """The parameters asked, in order (with repeats)."""
        return [d.parameter for d in self.log]

    def summary(self) -> dict[str, Any]:
        """A JSON-friendly digest (no candidate lists)."""
        return {"object": self.object_name, "success": self.success, "failures": dict(self.failures),
                "non_recoverable": self.non_recoverable, "reason": self.reason, "retries": self.retries,
                "wall_time": round(self.wall_time, 3), "asked": len(self.log), "support": self.support}


class _PhaseFailed(Exception):
    def __init__(self, phase: str, reason: str) -> None:
        super().__init__(reason)
        self.phase, self.reason = phase, reason


def _pose_text(pose: Sequence[float]) -> str:
    return ",".join(repr(float(v)) for v in pose)


def ask(client: Any, parameter: str, *, object_type: str, environment: str, robot: str, source: str,
        batch: str | None = None, seed: int = 0, object_pose: Sequence[float] | None = None,
        target_pose: Sequence[float] | None = None, reference_pose: Sequence[float] | None = None,
        base_pose: Sequence[float] | None = None, arm: str | None = None, grasp: str | None = None,
        phase: str = "") -> Decision:
    """Ask the service for one motion parameter; returns the :class:`Decision` with its candidates.

    ``base_pose`` (where the robot stands), ``arm`` and ``grasp`` are sent for the learned
    models, which condition on them.

    An HTTP error or a malformed answer gives a Decision with no candidates and ``error`` set
    (the caller treats it as "no candidates").
    """
    query: dict[str, Any] = {"object_type": object_type, "environment": environment, "robot": robot,
                             "source": source, "seed": seed}
    if batch is not None:
        query["batch"] = batch
    for key, pose in (("object_pose", object_pose), ("target_pose", target_pose), ("reference_pose", reference_pose),
                      ("base_pose", base_pose)):
        if pose is not None:
            query[key] = _pose_text(pose)
    for key, name in (("arm", arm), ("grasp", grasp)):
        if name is not None:
            query[key] = name
    try:
        resp = client.get(f"/api/params/{parameter}", params=query)
    except httpx.HTTPError as e:  # transport errors: the robot cannot get the parameter
        return Decision(parameter, phase, query, [], error=f"{type(e).__name__}: {e}")
    if resp.status_code != 200:
        return Decision(parameter, phase, query, [], error=f"HTTP {resp.status_code}: {resp.text[:300]}")
    try:
        cands = resp.json()["candidates"]
        if not isinstance(cands, list):
            raise TypeError("candidates is not a list")
    except (ValueError, KeyError, TypeError) as e:
        return Decision(parameter, phase, query, [], error=f"malformed answer: {e}")
    return Decision(parameter, phase, query, cands)


class _Run:
    """State of one transporting action."""

    def __init__(self, client: Any, world: World, robot: Robot, object_name: str, object_type: str, *,
                 environment: str, source: str, batch: str | None, seed: int, max_retries: int,
                 reference_pose: Sequence[float] | None, recorder: EpisodeRecorder | None = None,
                 arm: str | None = None, target_pose: Sequence[float] | None = None,
                 location: Sequence[float] | None = None) -> None:
        self.client, self.world, self.robot = client, world, robot
        self.fixed_arm, self.fixed_target, self.fixed_location = arm, target_pose, location
        self.rec = recorder
        self.top: Action | None = None  # the recorded Transporting
        self.phase: Action | None = None  # the recorded phase running now
        self.queries: list[tuple[Decision, Action]] = []
        self.name = object_name
        self.opts = {"object_type": object_type, "environment": environment, "robot": robot.name,
                     "source": source, "batch": batch, "seed": seed}
        self.limit = max_retries + 1
        self.reference_pose = reference_pose
        self.result = RunResult(object_name, object_type)
        self.pending = False  # a recoverable failure not yet followed by another attempt

    # -- bookkeeping ------------------------------------------------------------------------

    def ask(self, parameter: str, phase: str, **poses: Any) -> Decision:
        started = self.rec.now() if self.rec is not None else 0.0
        d = ask(self.client, parameter, phase=phase, **{**self.opts, **poses})
        self.result.log.append(d)
        if self.rec is not None:
            a = self.rec.parameter_query(self.phase, parameter, started, candidates=len(d.candidates), error=d.error)
            self.queries.append((d, a))
        return d

    def do(self, cls: str, call: Callable[[], Any], *, obj: str | None = None, **values: Any) -> Any:
        """Run one primitive action (``call``), recorded as a ``cls`` action when recording."""
        if self.rec is None:
            return call()
        with self.rec.primitive(cls, self.phase, obj=obj, **values) as a:
            out = call()
            a.success = bool(out)
            if isinstance(out, ActionFailure):
                a.failure = (_KIND[type(out)], out.reason)
        return out

    def navigate(self, base: Any) -> Any:
        return self.do("Navigating", lambda: actions.navigate(self.robot, self.world, base), goalPose=list(base))

    def tries(self, d: Decision):
        """Indices and values of the candidates to try (at most ``max_retries + 1``)."""
        for i in range(min(len(d.candidates), self.limit)):
            d.tried.append(i)
            yield i, d.candidates[i]["value"]

    def attempt(self) -> None:
        """An action sequence starts: a retry if it follows a recoverable failure."""
        if self.pending:
            self.result.retries += 1
            self.pending = False

    def failed(self, f: ActionFailure, parameter: str) -> None:
        kind = _KIND[type(f)]
        self.result.failures[kind] += 1
        self.result.failure_reasons.append((kind, parameter, f.reason))
        self.pending = True

    @staticmethod
    def exhausted(d: Decision) -> str:
        if d.error:
            return f"{d.parameter} unavailable ({d.error})"
        if not d.candidates:
            return f"no candidates for {d.parameter}"
        return f"{d.parameter}: {len(d.tried)} candidate(s) of {len(d.candidates)} failed"

    def at_each_base(self, bases: Decision, act: Callable[[], Any], parameter: str,
                     on_failure: Callable[[ActionFailure], None] | None = None) -> Any:
        """Navigate to each base candidate in turn and run ``act`` there: the first success, or None.

        A failed navigation counts against ``bases``, a failed ``act`` against ``parameter``
        (then ``on_failure`` may end the phase).
        """
        for _, base in self.tries(bases):
            self.attempt()
            moved = self.navigate(base)
            if not moved:
                self.failed(moved, bases.parameter)
                continue
            done = act()
            if not done:
                self.failed(done, parameter)
                if on_failure is not None:
                    on_failure(done)
                continue
            bases.chosen = bases.tried[-1]
            return done
        return None

    # -- phases -----------------------------------------------------------------------------

    def search(self) -> list[float]:
        """Find the object: likely location -> base to perceive from -> navigate -> perceive."""
        locs: Decision | None = None
        if self.fixed_location is not None:
            candidates: Any = [(0, list(self.fixed_location))]
        else:
            locs = self.ask("object_likely_location", "search")
            candidates = self.tries(locs)
        last = None
        for _, loc in candidates:
            bases = self.ask("base_location_for_perceiving", "search", object_pose=loc)
            last = bases
            seen = self.at_each_base(
                bases, lambda: self.do("Perceiving", lambda: actions.perceive(self.robot, self.world, self.name),
                                       obj=self.name), bases.parameter)
            if seen is not None:
                if locs is not None:
                    locs.chosen = locs.tried[-1]
                return seen
        if last is None:
            raise _PhaseFailed("search", self.exhausted(locs) if locs is not None else "no location")
        n = len(locs.tried) if locs is not None else 1
        raise _PhaseFailed("search", f"the {self.name} was not perceived from any base for "
                                     f"{n} likely location(s) ({self.exhausted(last)})")

    def fetch(self, perceived: Sequence[float]) -> tuple[str, str]:
        """Take the object: arm -> grasp -> base for grasping with them -> navigate -> pick up.

        The arm and the grasp are asked where the robot stands (the learned models rank
        them by the robot's pose relative to the object), the bases for each (arm, grasp)
        tried. Returns the (arm, grasp) that took the object.
        """
        here = self.robot.base_pose()
        if self.fixed_arm is not None:
            arm_values = [(0, self.fixed_arm)]
            arms = None
        else:
            arms = self.ask("arm", "fetch", object_pose=perceived, base_pose=here)
            if not arms.candidates:
                raise _PhaseFailed("fetch", self.exhausted(arms))
            arm_values = [(i, c["value"]) for i, c in enumerate(arms.candidates[:self.limit])]
        tried = 0
        last: Decision | None = None
        for ai, arm in arm_values:
            if arms is not None and ai not in arms.tried:
                arms.tried.append(ai)
            if arm not in self.robot.arms:
                missing = ManipulationFailure(f"the robot has no {arm!r} arm")
                self.failed(self.do("PickingUp", lambda m=missing: m, obj=self.name, armUsed=arm), "arm")
                continue
            grasps = self.ask("grasp", "fetch", object_pose=perceived, base_pose=here, arm=arm)
            last = grasps
            for gi, g in self.tries(grasps):
                bases = self.ask("base_location_for_grasping", "fetch", object_pose=perceived, base_pose=here,
                                 arm=arm, grasp=g)
                last = bases
                for _, base in self.tries(bases):
                    tried += 1
                    self.attempt()
                    moved = self.navigate(base)
                    if not moved:
                        self.failed(moved, bases.parameter)
                        continue
                    got = self.do("PickingUp", lambda g=g, arm=arm: actions.grasp(self.robot, self.world, self.name,
                                                                                  g, arm),
                                  obj=self.name, armUsed=arm, graspUsed=g)
                    if not got:
                        self.failed(got, grasps.parameter)
                        continue
                    bases.chosen, grasps.chosen = bases.tried[-1], gi
                    if arms is not None:
                        arms.chosen = ai
                    return arm, g
        if tried == 0 and last is not None:
            raise _PhaseFailed("fetch", self.exhausted(last))
        raise _PhaseFailed("fetch", f"no (arm, grasp, base) of {len(arm_values)} arm(s) took the {self.name} "
                                    f"in {tried} attempt(s)")

    def deliver(self, arm: str, grasp: str) -> list[float]:
        """Put the object down: placement -> base for placing (with the arm and grasp held) ->
        navigate -> place."""
        places: Decision | None = None
        if self.fixed_target is not None:
            targets: Any = [(0, list(self.fixed_target))]
        else:
            ref = None if self.opts["object_type"] == "bowl" else self.reference_pose
            places = self.ask("object_placement_location", "deliver", reference_pose=ref)
            targets = self.tries(places)
        last = None
        count = 0
        for i, target in targets:
            count += 1
            bases = self.ask("base_location_for_placing", "deliver", target_pose=target,
                             base_pose=self.robot.base_pose(), arm=arm, grasp=grasp)
            last = bases

            def dropped(f: ActionFailure) -> None:
                if arm not in self.robot.held:  # let go and fell: nothing left to retry with
                    raise _PhaseFailed("deliver", f"{self.name} dropped: {f.reason}")

            rest = self.at_each_base(
                bases, lambda target=target: self.do(
                    "Placing", lambda: actions.place(self.robot, self.world, self.name, target, arm),
                    obj=self.name, armUsed=arm, graspUsed=grasp, goalPose=list(target)),
                "object_placement_location", on_failure=dropped)
            if rest is not None:
                if places is not None:
                    places.chosen = i
                return rest
        if last is None:
            raise _PhaseFailed("deliver", self.exhausted(places) if places is not None else "no placement")
        raise _PhaseFailed("deliver", f"the {self.name} was not placed at any of {count} "
                                      f"placement(s) ({self.exhausted(last)})")

    def enter(self, phase: str) -> None:
        """A phase starts: its recorded action opens under the Transporting."""
        if self.rec is not None:
            self.phase = self.rec.begin(_PHASE_CLASS[phase], self.top, obj=self.name)

    def leave(self, success: bool, reason: str | None = None) -> None:
        if self.rec is not None and self.phase is not None:
            if reason:
                self.phase.values.append(("failureReason", reason))
            self.rec.finish(self.phase, success)
            self.phase = None

    def run(self) -> RunResult:
        r = self.result
        if self.rec is not None:
            self.top = self.rec.begin("Transporting", None, obj=self.name, objectType=self.opts["object_type"])
        t0 = time.perf_counter()
        phase_start = t0
        phase = "search"
        arm: str | None = None
        try:
            self.enter("search")
            perceived = self.search()
            self.leave(True)
            r.phase_times["search"] = time.perf_counter() - phase_start
            phase, phase_start = "fetch", time.perf_counter()
            self.enter("fetch")
            arm, grasp = self.fetch(perceived)
            self.leave(True)
            r.phase_times["fetch"] = time.perf_counter() - phase_start
            phase, phase_start = "deliver", time.perf_counter()
            self.enter("deliver")
            self.deliver(arm, grasp)
            self.leave(True)
            r.phase_times["deliver"] = time.perf_counter() - phase_start
            r.success = True
            parked = self.do("ParkingArms", lambda: actions.park_arms(self.robot, self.world))
            if not parked:  # the object is placed; a blocked parking is noted, not counted
                r.warnings.append(f"park_arms: {parked.reason}")
        except _PhaseFailed as e:
            self.leave(False, e.reason)
            r.phase_times[phase] = time.perf_counter() - phase_start
            r.non_recoverable, r.reason = e.phase, e.reason
            if arm is not None and arm in self.robot.held:  # give the object up where the robot stands
                self.robot.release(arm)
                self.world.settle()
        r.final_pose = self.world.object_pose(self.name)
        piece = self.world.supports(self.name)
        r.support = piece.name if piece is not None else None
        r.wall_time = time.perf_counter() - t0
        if self.rec is not None and self.top is not None:
            for d, a in self.queries:  # what was acted on is known only now
                a.values += [("triedCount", len(d.tried)), ("chosenRank", -1 if d.chosen is None else d.chosen)]
                if d.chosen is not None:
                    a.values.append(("chosenValue", d.chosen_value))
            if r.reason:
                self.top.values.append(("failureReason", r.reason))
            self.rec.sample()
            self.rec.finish(self.top, r.success)
            r.episode = self.rec.tag
        return r


def transporting(client: Any, world: World, robot: Robot, object_type: str, *, environment: str, source: str,
                 batch: str | None = None, seed: int = 0, max_retries: int = DEFAULT_RETRIES,
                 object_name: str | None = None, reference_pose: Sequence[float] | None = None,
                 recorder: EpisodeRecorder | None = None, arm: str | None = None,
                 target_pose: Sequence[float] | None = None,
                 location: Sequence[float] | None = None) -> RunResult:
    """Transport one object: searching -> fetching -> delivering.

    Parameters
    ----------
    client : httpx.Client-like with a base URL of the service.
    world, robot : the simulation the robot acts in (the robot belongs to ``world``).
    object_type : the type asked for (``"bowl"``, ``"Cup"`` …; sent lower-case).
    environment : the robot's semantic map id in the memory, e.g. ``"robot_similar"``.
    source : ``vr``, ``heuristics``, ``learned`` or ``auto``.
    batch : only VR episodes of this batch.
    seed : the heuristics' sampling seed, passed with every query.
    max_retries : next candidates taken per asked parameter after a failure (>= 0).
    object_name : the world object to act on; default the single object of that class.
    reference_pose : where the bowl was put (for the other objects' placements).
    recorder : records the actions into this robot episode (:mod:`sim.robot.robotlog`).
    arm : use this arm (the arm is then not asked).
    target_pose : put the object here (the placement is then not asked), metres, map.
    location : look for the object here (the likely location is then not asked).

    Returns the :class:`RunResult`; raises ValueError for misuse (no such object).
    """
    if max_retries < 0:
        raise ValueError(f"expected max_retries >= 0, got {max_retries!r}")
    cls = next((c for c in OBJECTS if c.lower() == object_type.lower()), None)
    if object_name is None:
        names = [n for n, o in world.objects.items() if cls is not None and o.model.cls == cls]
        if len(names) != 1:
            raise ValueError(f"expected one {object_type} in the world (or an object_name), got {names!r}")
        object_name = names[0]
    world.object(object_name)
    run = _Run(client, world, robot, object_name, object_type.lower(), environment=environment, source=source,
               batch=batch, seed=seed, max_retries=max_retries, reference_pose=reference_pose, recorder=recorder,
               arm=arm, target_pose=target_pose, location=location)
    return run.run()


# -- table setting ---------------------------------------------------------------------------

_WORLDS: dict[str, World] = {}
_GUI = {"on": False}


def use_gui(on: bool = True) -> None:
    """Build the worlds :func:`table_setting` makes from now on with PyBullet's GUI (needs a
    display; one GUI per process) instead of DIRECT."""
    _GUI["on"] = on


def _world(kitchen_name: str) -> World:
    """The process's world of a kitchen, built once and reused."""
    w = _WORLDS.get(kitchen_name)
    if w is None or w.client is None or w.client < 0:
        w = _WORLDS[kitchen_name] = World(kitchen_by_name(kitchen_name), gui=_GUI["on"])
    return w


def close_worlds() -> None:
    """Disconnect the worlds :func:`table_setting` built and forget them."""
    while _WORLDS:
        _WORLDS.popitem()[1].close()


def spawn_on_sink(world: World, seed: int, classes: Sequence[str] = TABLE_SETTING,
                  front_band: float | None = FRONT_BAND) -> dict[str, list[float]]:
    """Put one object of each class at a random (seeded) resting pose on the SinkArea top,
    apart from each other, +x away from the counter's front within 25 degrees. Earlier
    objects of those classes are removed. Returns name -> spawn pose.

    ``front_band`` (metres) keeps the objects' centres within that depth behind the
    counter's front edge (where a robot arm reaches); None uses the whole top.
    """
    for name in [n for n, o in world.objects.items() if o.model.cls in classes]:
        world.remove(name)
    rng = random.Random(seed)
    sink = world.piece("SinkArea")
    spots: list[tuple[float, float, float]] = []
    out: dict[str, list[float]] = {}
    for cls in classes:
        r = OBJECTS[cls].radius
        mu, mv = sink.size[0] / 2 - r - 0.05, sink.size[1] / 2 - r - 0.05
        lo = -mu if front_band is None else max(-mu, min(mu, sink.size[0] / 2 - front_band))
        for _ in range(500):
            u, v = rng.uniform(lo, mu), rng.uniform(-mv, mv)
            if all(math.hypot(u - a, v - b) >= r + rb + 0.04 for a, b, rb in spots):
                break
        else:
            raise RuntimeError(f"expected room for a {cls} on {sink.name}")
        spots.append((u, v, r))
        pose = world.pose_on(sink, cls, u, v, math.pi + rng.uniform(-1, 1) * math.radians(25))
        world.spawn(cls, pose, name=cls.lower())
        out[cls.lower()] = pose
    world.settle()
    for name in out:  # reset() returns to the settled pose
        obj = world.objects[name]
        obj.spawn_pose = world.object_pose(name)
    return out


def table_setting(client: Any, kitchen_name: str, robot_name: str, source: str, seed: int,
                  batch: str | None = None, *, max_retries: int = DEFAULT_RETRIES,
                  world: World | None = None, front_band: float | None = FRONT_BAND,
                  log_episode: str | None = None, token: str | None = None,
                  experiment_name: str = "") -> list[RunResult]:
    """Set the breakfast table: bowl, cup and spoon from the SinkArea to the DiningTable.

    The world of ``kitchen_name`` is built once per process and reused (or ``world`` is
    used); the objects are respawned at poses drawn with ``seed``, the robot is reset.
    The bowl goes first, the cup and spoon are placed relative to where it was put.
    Returns one :class:`RunResult` per object, in carrying order.

    With ``log_episode`` (an episode id) the run is recorded as a robot episode of that
    id (:mod:`sim.robot.robotlog`) and posted to ``POST /api/episodes`` with ``token``; a
    refused upload raises RuntimeError.
    """
    w = world if world is not None else _world(kitchen_name)
    robot = Robot.in_world(w, robot_name)
    spawn_on_sink(w, seed, front_band=front_band)
    w.reset()
    rec = None
    if log_episode is not None:
        rec = EpisodeRecorder(log_episode, w, robot, task="table setting", experiment_name=experiment_name,
                              source=source, batch=batch, seed=seed)
    results: list[RunResult] = []
    bowl_pose: list[float] | None = None
    for cls in TABLE_SETTING:
        res = transporting(client, w, robot, cls.lower(), environment=kitchen_name, source=source, batch=batch,
                           seed=seed, max_retries=max_retries, object_name=cls.lower(), reference_pose=bowl_pose,
                           recorder=rec)
        if cls == "Bowl" and res.success:
            bowl_pose = res.final_pose
        results.append(res)
    if rec is not None:
        rec.close()
        upload(client, rec, token)
    return results
