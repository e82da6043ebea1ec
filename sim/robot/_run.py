"""One transporting action in progress: its phases, retries and recorded actions.

:class:`Run` asks the service for each parameter (:func:`sim.robot.decisions.ask`), acts
with :mod:`sim.robot.actions` and takes the next candidate after a recoverable failure, at
most ``max_retries`` times per asked parameter; running out is the non-recoverable failure
(:class:`PhaseFailed`) of that phase. Poses are ``[x, y, z, qx, qy, qz, qw]``, metres, map.
"""
from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any

from sim.robot import actions
from sim.robot.actions import Failure, Outcome
from sim.robot.decisions import Decision, RunResult, ask
from sim.robot.robotlog import Action, EpisodeRecorder
from sim.robot.robots import Robot
from sim.robot.world import World

__all__ = ["PhaseFailed", "Run"]

_PHASE_CLASS = {"search": "Searching", "fetch": "Fetching", "deliver": "Delivering"}


class PhaseFailed(Exception):
    """A phase gives up: it carries the phase and why."""

    def __init__(self, phase: str, reason: str) -> None:
        super().__init__(reason)
        self.phase, self.reason = phase, reason


class Run:
    """State of one transporting action."""

    def __init__(self, client: Any, world: World, robot: Robot, object_name: str, object_type: str, *,
                 environment: str, source: str, batch: str | None, seed: int, max_retries: int,
                 fit: str = "robot",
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
                     "source": source, "fit": fit, "batch": batch, "seed": seed}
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

    def do(self, cls: str, call: Callable[[], Outcome], *, obj: str | None = None, **values: Any) -> Outcome:
        """Run one primitive action (``call``), recorded as a ``cls`` action when recording."""
        if self.rec is None:
            return call()
        with self.rec.primitive(cls, self.phase, obj=obj, **values) as a:
            out = call()
            a.success = out.ok
            if out.failure is not None:
                a.failure = (out.failure.kind, out.failure.reason)
        return out

    def navigate(self, base: Any) -> Outcome:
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

    def failed(self, f: Failure | None, parameter: str) -> None:
        """Count the recoverable failure ``f`` of an action that ``parameter`` chose."""
        assert f is not None
        self.result.failures[f.kind] += 1
        self.result.failure_reasons.append((f.kind, parameter, f.reason))
        self.pending = True

    @staticmethod
    def exhausted(d: Decision) -> str:
        if d.error:
            return f"{d.parameter} unavailable ({d.error})"
        if not d.candidates:
            return f"no candidates for {d.parameter}"
        return f"{d.parameter}: {len(d.tried)} candidate(s) of {len(d.candidates)} failed"

    def at_each_base(self, bases: Decision, act: Callable[[], Outcome], parameter: str,
                     on_failure: Callable[[Failure], None] | None = None) -> list[float] | None:
        """Navigate to each base candidate in turn and run ``act`` there: the first success's value, or None.

        A failed navigation counts against ``bases``, a failed ``act`` against ``parameter``
        (then ``on_failure`` may end the phase).
        """
        for _, base in self.tries(bases):
            self.attempt()
            moved = self.navigate(base)
            if not moved.ok:
                self.failed(moved.failure, bases.parameter)
                continue
            done = act()
            if not done.ok:
                self.failed(done.failure, parameter)
                if on_failure is not None and done.failure is not None:
                    on_failure(done.failure)
                continue
            bases.chosen = bases.tried[-1]
            return done.value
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
            raise PhaseFailed("search", self.exhausted(locs) if locs is not None else "no location")
        n = len(locs.tried) if locs is not None else 1
        raise PhaseFailed("search", f"the {self.name} was not perceived from any base for "
                                     f"{n} likely location(s) ({self.exhausted(last)})")

    def fetch(self, perceived: Sequence[float]) -> tuple[str, str]:
        """Take the object: arm -> grasp -> base for grasping with them -> navigate -> pick up.

        The arm and the grasp are asked where the robot stands (the learned models rank
        them by the robot's pose relative to the object), the bases for each (arm, grasp)
        tried. Returns the (arm, grasp) that took the object.
        """
        here = self.robot.base_pose()
        arms, arm_values = self.arms(perceived, here)
        tried = 0
        last: Decision | None = None
        for ai, arm in arm_values:
            if arms is not None and ai not in arms.tried:
                arms.tried.append(ai)
            if arm not in self.robot.arms:
                missing = Outcome.failed("manipulation", f"the robot has no {arm!r} arm")
                self.failed(self.do("PickingUp", lambda: missing, obj=self.name, armUsed=arm).failure, "arm")
                continue
            grasps = self.ask("grasp", "fetch", object_pose=perceived, base_pose=here, arm=arm)
            last = grasps
            for gi, g in self.tries(grasps):
                bases = self.ask("base_location_for_grasping", "fetch", object_pose=perceived, base_pose=here,
                                 arm=arm, grasp=g)
                last = bases
                attempts, took = self.pick_up(bases, grasps, arm, g)
                tried += attempts
                if took:
                    grasps.chosen = gi
                    if arms is not None:
                        arms.chosen = ai
                    return arm, g
        if tried == 0 and last is not None:
            raise PhaseFailed("fetch", self.exhausted(last))
        raise PhaseFailed("fetch", f"no (arm, grasp, base) of {len(arm_values)} arm(s) took the {self.name} "
                                   f"in {tried} attempt(s)")

    def arms(self, perceived: Sequence[float], here: Sequence[float]) -> tuple[Decision | None, list[tuple[int, str]]]:
        """The arm decision (None for a fixed arm) and the (rank, arm) pairs to try."""
        if self.fixed_arm is not None:
            return None, [(0, self.fixed_arm)]
        arms = self.ask("arm", "fetch", object_pose=perceived, base_pose=here)
        if not arms.candidates:
            raise PhaseFailed("fetch", self.exhausted(arms))
        return arms, [(i, c["value"]) for i, c in enumerate(arms.candidates[:self.limit])]

    def pick_up(self, bases: Decision, grasps: Decision, arm: str, grasp: str) -> tuple[int, bool]:
        """Navigate to each base for ``(arm, grasp)`` in turn and pick the object up there;
        returns the attempts made and whether one took it."""
        tried = 0
        for _, base in self.tries(bases):
            tried += 1
            self.attempt()
            moved = self.navigate(base)
            if not moved.ok:
                self.failed(moved.failure, bases.parameter)
                continue
            got = self.do("PickingUp", lambda: actions.grasp(self.robot, self.world, self.name, grasp, arm),
                          obj=self.name, armUsed=arm, graspUsed=grasp)
            if not got.ok:
                self.failed(got.failure, grasps.parameter)
                continue
            bases.chosen = bases.tried[-1]
            return tried, True
        return tried, False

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

            def dropped(f: Failure) -> None:
                if arm not in self.robot.held:  # let go and fell: nothing left to retry with
                    raise PhaseFailed("deliver", f"{self.name} dropped: {f.reason}")

            rest = self.at_each_base(
                bases, lambda: self.do(
                    "Placing", lambda: actions.place(self.robot, self.world, self.name, target, arm),
                    obj=self.name, armUsed=arm, graspUsed=grasp, goalPose=list(target)),
                "object_placement_location", on_failure=dropped)
            if rest is not None:
                if places is not None:
                    places.chosen = i
                return rest
        if last is None:
            raise PhaseFailed("deliver", self.exhausted(places) if places is not None else "no placement")
        raise PhaseFailed("deliver", f"the {self.name} was not placed at any of {count} "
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
            if parked.failure is not None:  # the object is placed; a blocked parking is noted, not counted
                r.warnings.append(f"park_arms: {parked.failure.reason}")
        except PhaseFailed as e:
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
