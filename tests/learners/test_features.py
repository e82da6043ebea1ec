"""Tests of learners.features: the training attempts of logged robot episodes.

The integration tests run two heuristic table-setting runs of the PR2 in robot_similar
through the real app (``fastapi.testclient.TestClient``), each logged as a robot episode,
and compare the extracted attempts with what the runs report (:class:`sim.robot.executive.RunResult`)
and with poses read back through ``actor_pose/4``. The first tests need neither: they feed
hand-made query solutions to :func:`logged_attempts_from_solutions`.
"""
from __future__ import annotations

import json
import math
from collections.abc import Iterator
from typing import Any

import pytest

from kb.errors import EpisodeNotFound
from learners.errors import InvalidRecord
from learners.faces import FACES
from learners.features import (
    KeyCounts,
    LoggedAttempt,
    attempts_to_rows,
    counts_by_key,
    extract_attempts,
    extract_logged_attempts,
    logged_attempts_from_solutions,
)
from learners.records import ComboKey
from tests.robot_memory import robot_memory

TOKEN = "feature-test-token"
SEEDS = (0, 1)
LOG = "http://knowrob.org/kb/unreal_log.owl#"
KR = "http://knowrob.org/kb/knowrob.owl#"
S45 = math.sqrt(0.5)


# -- hand-made solutions ------------------------------------------------------------------------

def _row(kind: str, action: str, start: float, transporting: str, success: bool, object_pose: Any,
         base: list[float], grasp: str | None = None, cls: str = KR + "Cup") -> dict[str, Any]:
    return {"K": kind, "E": LOG + action, "S": start, "T": LOG + transporting, "A": "left", "G": grasp,
            "X": "true" if success else "false", "C": cls, "BP": base, "OP": object_pose}


CUP = [1.0, 0.0, 0.8, 0.0, 0.0, 0.0, 1.0]  # upright, +x along the map's +x
IN_FRONT = [0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]  # 0.7 m on the cup's -x side, facing it
# A placing target turned +90 degrees about z (its +x along the map's +y), the robot 0.6 m on
# the map's -y side of it facing +y: it sees the target's front, from (-0.6, 0) in its frame.
TARGET = [2.0, 1.0, 0.75, 0.0, 0.0, S45, S45]
BELOW = [2.0, 0.4, 0.0, 0.0, 0.0, S45, S45]


def test_solutions_give_fetches_and_placings_with_the_grasp_that_took_the_object() -> None:
    rows = [
        _row("deliver", "Placing_c", 3.0, "Transporting_a", True, json.dumps(TARGET), BELOW),
        _row("fetch", "PickingUp_a", 1.0, "Transporting_a", False, CUP, IN_FRONT, grasp="front"),
        _row("fetch", "PickingUp_b", 2.0, "Transporting_a", True, CUP, IN_FRONT, grasp="handle"),
        # the same action again for a second direct class of the object: kept once, first class by IRI
        _row("fetch", "PickingUp_b", 2.0, "Transporting_a", True, CUP, IN_FRONT, grasp="handle",
             cls=KR + "DrinkingMug"),
    ]
    got = logged_attempts_from_solutions("E_1", rows)
    assert [(a.phase, a.action.rsplit("#", 1)[1], a.start) for a in got] == [
        ("fetch", "PickingUp_a", 1.0), ("fetch", "PickingUp_b", 2.0), ("deliver", "Placing_c", 3.0)]
    first, second, placed = (a.attempt for a in got)
    assert (first.object_type, first.grasp, first.rff, first.sf, first.success) == (
        "cup", "front", "front", "bottom", False)
    assert (first.x, first.y, first.episode) == (pytest.approx(-0.7), pytest.approx(0.0), "E_1")
    assert (second.object_type, second.grasp, second.success) == ("cup", "handle", True)
    # reverse fetching: the grasp of the PickingUp that succeeded, the faces of the goal pose
    assert (placed.grasp, placed.arm, placed.rff, placed.sf, placed.success) == (
        "handle", "left", "front", "bottom", True)
    assert (placed.x, placed.y) == (pytest.approx(-0.6), pytest.approx(0.0, abs=1e-12))
    assert got[2].object_pose == tuple(TARGET) and got[2].base_pose == tuple(BELOW)


def test_a_placing_keeps_its_own_grasp_and_without_one_needs_a_successful_pick_up() -> None:
    rows = [_row("fetch", "PickingUp_a", 1.0, "Transporting_a", False, CUP, IN_FRONT, grasp="top"),
            _row("deliver", "Placing_b", 2.0, "Transporting_a", False, json.dumps(TARGET), BELOW),
            _row("deliver", "Placing_c", 3.0, "Transporting_a", False, json.dumps(TARGET), BELOW, grasp="front")]
    got = logged_attempts_from_solutions("E_1", rows)
    assert [(a.phase, a.attempt.grasp) for a in got] == [("fetch", "top"), ("deliver", "front")]


def test_rows_and_counts_per_combination() -> None:
    rows = [_row("fetch", "PickingUp_a", 1.0, "Transporting_a", False, CUP, IN_FRONT, grasp="top"),
            _row("fetch", "PickingUp_b", 2.0, "Transporting_a", True, CUP, IN_FRONT, grasp="top"),
            _row("fetch", "PickingUp_c", 0.5, "Transporting_a", False, CUP, IN_FRONT, grasp="front")]
    got = logged_attempts_from_solutions("E_1", rows)
    assert counts_by_key(got) == {ComboKey("cup", "front", "front", "bottom", "left"): KeyCounts(0, 1),
                                  ComboKey("cup", "top", "front", "bottom", "left"): KeyCounts(1, 1)}
    assert counts_by_key(a.attempt for a in got) == counts_by_key(got)
    assert attempts_to_rows(got)[0] == {
        "object_type": "cup", "arm": "left", "grasp": "front", "rff": "front", "sf": "bottom",
        "x": pytest.approx(-0.7), "y": pytest.approx(0.0), "success": False, "episode": "E_1",
        "phase": "fetch", "action": LOG + "PickingUp_c", "start": 0.5}


# -- logged runs ------------------------------------------------------------------------------

class _CountingEngine:
    """The engine, counting the queries opened through it."""

    def __init__(self, engine: Any) -> None:
        self._engine = engine
        self.memory = engine.memory
        self.opened = 0

    def open_query(self, text: str, limit: int, sandboxed: bool = False) -> Any:
        self.opened += 1
        return self._engine.open_query(text, limit, sandboxed)

    def next_solutions(self, qid: int, limit: int) -> Any:
        return self._engine.next_solutions(qid, limit)


@pytest.fixture(scope="module")
def logged(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[Any, dict[str, list[Any]]]]:
    """The engine over a memory with robot_similar and two logged heuristic runs, and their results."""
    from fastapi.testclient import TestClient

    from queries.engine import Engine
    from server.app import create_app
    from sim.robot.executive import close_worlds, table_setting

    root = tmp_path_factory.mktemp("features")
    memory = robot_memory(root, api_token=TOKEN)
    settings = memory.settings
    engine = Engine(memory)
    app = create_app(settings, engine=engine, announce=lambda _msg: None)
    results = {}
    with TestClient(app) as client:
        for seed in SEEDS:
            tag = f"F_{seed:03d}"
            results[tag] = table_setting(client, "robot_similar", "pr2", "heuristics", seed, log_episode=tag,
                                         token=TOKEN)
    yield engine, results
    engine.close()
    close_worlds()


@pytest.fixture(scope="module")
def attempts(logged) -> list[LoggedAttempt]:
    engine, _ = logged
    return extract_logged_attempts(engine)


def _decisions(r: Any, parameter: str) -> list[Any]:
    return [d for d in r.log if d.parameter == parameter]


def _chosen(r: Any, parameter: str) -> Any:
    """The value of the one candidate of ``parameter`` that led to success."""
    (value,) = [d.chosen_value for d in _decisions(r, parameter) if d.chosen is not None]
    return value


def _of(attempts: list[LoggedAttempt], tag: str, r: Any, phase: str) -> list[LoggedAttempt]:
    return [a for a in attempts if a.attempt.episode == tag and a.attempt.object_type == r.object_type
            and a.phase == phase]


@pytest.mark.sim
@pytest.mark.prolog
def test_one_query_per_episode_finds_every_attempt(logged, attempts) -> None:
    engine, results = logged
    spy = _CountingEngine(engine)
    assert extract_logged_attempts(spy) == attempts
    assert spy.opened == len(SEEDS)
    assert {a.attempt.episode for a in attempts} == set(results)
    assert extract_attempts(engine) == [a.attempt for a in attempts]
    assert extract_attempts(engine, ["F_001"]) == [a.attempt for a in attempts if a.attempt.episode == "F_001"]
    assert extract_attempts(engine, phase="deliver") == [a.attempt for a in attempts if a.phase == "deliver"]


@pytest.mark.sim
@pytest.mark.prolog
def test_fetch_attempts_are_the_grasps_tried_in_order(logged, attempts) -> None:
    _, results = logged
    for tag, runs in results.items():
        for r in runs:
            fetches = _of(attempts, tag, r, "fetch")
            got = [(a.attempt.arm, a.attempt.grasp) for a in fetches]
            if r.non_recoverable == "search":
                assert got == []
                continue
            grasp_failures = sum(1 for kind, p, _ in r.failure_reasons if kind == "manipulation" and p == "grasp")
            fetched = r.non_recoverable != "fetch"
            assert len(got) == grasp_failures + fetched, (tag, r.object_name)
            # the (arm, grasp) candidates acted on, as the decisions' tried indices say
            (arms,) = _decisions(r, "arm")
            tried_arms = {arms.candidates[i]["value"] for i in arms.tried}
            tried = {(d.query["arm"], d.candidates[i]["value"]) for d in _decisions(r, "grasp") for i in d.tried}
            assert {arm for arm, _ in tried} <= tried_arms
            # each base tried for an (arm, grasp) is a PickingUp with them unless navigating there failed
            events = iter([kind for kind, p, _ in r.failure_reasons if p in ("base_location_for_grasping", "grasp")])
            expected = []
            for d in _decisions(r, "base_location_for_grasping"):
                assert (d.query["arm"], d.query["grasp"]) in tried
                for _ in d.tried:
                    if next(events, "success") != "navigation":
                        expected.append((d.query["arm"], d.query["grasp"]))
            assert next(events, None) is None
            assert got == expected, (tag, r.object_name)
            assert [a.attempt.success for a in fetches] == [False] * (len(got) - fetched) + [True] * fetched
            if fetched:
                assert got[-1] == (_chosen(r, "arm"), _chosen(r, "grasp"))


@pytest.mark.sim
@pytest.mark.prolog
def test_delivery_attempts_carry_the_grasp_and_the_tried_placements(logged, attempts) -> None:
    _, results = logged
    placings = 0
    for tag, runs in results.items():
        for r in runs:
            got = _of(attempts, tag, r, "deliver")
            if r.non_recoverable in ("search", "fetch"):
                assert got == []
                continue
            placing_failures = sum(1 for kind, p, _ in r.failure_reasons
                                   if kind == "manipulation" and p == "object_placement_location")
            assert len(got) == placing_failures + r.success, (tag, r.object_name)
            assert {(a.attempt.arm, a.attempt.grasp) for a in got} == {(_chosen(r, "arm"), _chosen(r, "grasp"))}
            (places,) = _decisions(r, "object_placement_location")
            assert {a.object_pose for a in got} <= {tuple(places.candidates[i]["value"]) for i in places.tried}
            assert [a.attempt.success for a in got] == [False] * (len(got) - r.success) + [True] * r.success
            placings += len(got)
    assert placings > 0


@pytest.mark.sim
@pytest.mark.prolog
def test_faces_are_face_names_and_types_the_objects_classes(attempts) -> None:
    assert {a.attempt.rff for a in attempts} <= set(FACES)
    assert {a.attempt.sf for a in attempts} <= set(FACES)
    assert {a.attempt.object_type for a in attempts} == {"bowl", "cup", "spoon"}
    assert {a.attempt.arm for a in attempts} <= {"left", "right"}


@pytest.mark.sim
@pytest.mark.prolog
def test_the_relative_position_recomputed_from_actor_pose(logged, attempts) -> None:
    engine, _ = logged
    first = next(a for a in attempts if a.phase == "fetch" and a.attempt.success)
    ep, act = f"{LOG}RobotExperiment_{first.attempt.episode}", first.action
    (row,) = engine.query(f"occurs('{ep}', '{act}', S, _), property('{act}', 'performedBy', R), "
                          f"property('{act}', 'objectActedOn', O), "
                          f"actor_pose('{ep}', R, S, B), actor_pose('{ep}', O, S, P)")
    assert row["S"] == first.start
    bx, by, _, bqx, bqy, bqz, bqw = row["B"]
    ox, oy, _, oqx, oqy, oqz, oqw = row["P"]
    # both stand upright, so their frames differ from the map's by a yaw only
    assert max(abs(bqx), abs(bqy), abs(oqx), abs(oqy)) < 0.02
    base_yaw = 2 * math.atan2(bqz, bqw)
    obj_yaw = math.atan2(2 * (oqw * oqz + oqx * oqy), 1 - 2 * (oqy ** 2 + oqz ** 2))
    dx, dy = bx - ox, by - oy
    x = math.cos(obj_yaw) * dx + math.sin(obj_yaw) * dy
    y = -math.sin(obj_yaw) * dx + math.cos(obj_yaw) * dy
    assert (first.attempt.x, first.attempt.y) == (pytest.approx(x, abs=1e-4), pytest.approx(y, abs=1e-4))
    # the face whose normal points against the robot's +x, in the object frame
    ux, uy = -math.cos(base_yaw - obj_yaw), -math.sin(base_yaw - obj_yaw)
    if abs(ux) >= abs(uy):
        face = "back" if ux > 0 else "front"
    else:
        face = "left-side" if uy > 0 else "right-side"
    assert (first.attempt.rff, first.attempt.sf) == (face, "bottom")


@pytest.mark.sim
@pytest.mark.prolog
def test_episodes_must_be_stored_robot_episodes(logged) -> None:
    engine, _ = logged
    with pytest.raises(InvalidRecord, match=r"expected episode to be a robot episode .*robot_similar"):
        extract_attempts(engine, ["robot_similar"])
    with pytest.raises(EpisodeNotFound):
        extract_attempts(engine, ["F_999"])
    with pytest.raises(InvalidRecord, match="expected phase to be one of"):
        extract_attempts(engine, phase="search")
