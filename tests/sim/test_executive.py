"""The plan executive: a table-setting run of the PR2 in robot_similar, asking the service over HTTP.

The memory holds the first 6 LikeReal episodes and the robot_similar semantic map; the
service is the real FastAPI app over a real Prolog engine, reached through
``fastapi.testclient.TestClient`` (an ``httpx.Client``).
"""
from __future__ import annotations

import math
import time
from collections.abc import Iterator

import httpx
import pytest

from sim.robot.executive import (
    FAILURE_KINDS,
    PHASES,
    RunResult,
    close_worlds,
    table_setting,
    transporting,
)
from tests.robot_memory import robot_memory

pytestmark = [pytest.mark.sim]

#: The parameters each phase asks, in the order first asked.
PHASE_PARAMETERS = {
    "search": ["object_likely_location", "base_location_for_perceiving"],
    "fetch": ["arm", "grasp", "base_location_for_grasping"],
    "deliver": ["object_placement_location", "base_location_for_placing"],
}
RETRIES = 3


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[object]:
    from fastapi.testclient import TestClient

    from queries.engine import Engine
    from server.app import create_app
    from sim.vr.batches import generate_batch

    root = tmp_path_factory.mktemp("executive")
    dirs = generate_batch("LikeReal", root / "logs", limit=6, jobs=2)
    memory = robot_memory(root, *dirs)
    settings = memory.settings
    engine = Engine(memory)
    app = create_app(settings, engine=engine, announce=lambda _msg: None)
    with TestClient(app) as c:
        yield c
    engine.close()
    close_worlds()


@pytest.fixture(scope="module")
def run(client) -> tuple[list[RunResult], float]:
    """One table-setting run with source vr, seed 0, and its wall time."""
    t0 = time.perf_counter()
    results = table_setting(client, "robot_similar", "pr2", "vr", 0, max_retries=RETRIES)
    return results, time.perf_counter() - t0


def _phases_reached(r: RunResult) -> list[str]:
    return list(PHASES) if r.success else list(PHASES[:PHASES.index(r.non_recoverable) + 1])


@pytest.mark.prolog
def test_table_setting_run_completes_and_reports_per_object(run, record_property) -> None:
    results, wall = run
    record_property("wall_time_s", round(wall, 3))
    for r in results:
        record_property(r.object_name, r.summary())
        print(r.summary())
    print(f"table setting wall time {wall:.2f} s")
    assert [r.object_name for r in results] == ["bowl", "cup", "spoon"]
    assert wall < 60, wall
    assert sum(r.wall_time for r in results) <= wall
    for r in results:
        assert r.success == (r.non_recoverable is None), r.summary()
        assert r.non_recoverable in (None, *PHASES)
        assert (r.reason is None) == r.success
        assert set(r.failures) == set(FAILURE_KINDS)
        assert set(r.phase_times) == set(_phases_reached(r))


@pytest.mark.prolog
def test_every_reached_phase_asks_its_parameters_and_logs_the_candidates(run) -> None:
    results, _ = run
    for r in results:
        asked = r.asked()
        expected = [p for ph in _phases_reached(r) for p in PHASE_PARAMETERS[ph]]
        # first asks in order; the bases per location/placement may be asked again
        assert list(dict.fromkeys(asked)) == expected, (r.object_name, asked)
        for d in r.log:
            assert d.error is None, d.error
            assert d.query["source"] == "vr" and d.query["robot"] == "pr2"
            assert d.query["environment"] == "robot_similar" and d.query["object_type"] == r.object_name
            assert [c["rank"] for c in d.candidates] == sorted(c["rank"] for c in d.candidates)
            assert len(d.tried) <= RETRIES + 1
            assert all(0 <= i < len(d.candidates) for i in d.tried)
            assert d.chosen is None or d.chosen in d.tried
        if r.success:  # the last decision for every parameter names what worked
            last = {d.parameter: d for d in r.log}
            assert all(d.chosen is not None for d in last.values()), r.object_name


@pytest.mark.prolog
def test_poses_are_passed_between_the_questions(run) -> None:
    results, _ = run
    bowl = results[0]
    for r in results:
        for i, d in enumerate(r.log):
            if d.parameter == "base_location_for_perceiving":
                loc = next(x for x in reversed(r.log[:i]) if x.parameter == "object_likely_location")
                sent = [float(v) for v in d.query["object_pose"].split(",")]
                assert sent == pytest.approx(loc.candidates[loc.tried[-1]]["value"])
            if d.parameter == "base_location_for_grasping":
                assert len(d.query["object_pose"].split(",")) == 7
            if d.parameter == "base_location_for_placing":
                # the k-th base query of a delivery is about the k-th placement tried
                place = next(x for x in reversed(r.log[:i]) if x.parameter == "object_placement_location")
                k = sum(1 for x in r.log[r.log.index(place):i] if x.parameter == "base_location_for_placing")
                sent = [float(v) for v in d.query["target_pose"].split(",")]
                assert sent == pytest.approx(place.candidates[place.tried[k]]["value"])
            if d.parameter in ("grasp", "base_location_for_grasping"):
                assert d.query["arm"] in ("left", "right") and len(d.query["base_pose"].split(",")) == 7
            if d.parameter == "base_location_for_grasping":
                grasp = next(x for x in reversed(r.log[:i]) if x.parameter == "grasp")
                assert d.query["grasp"] in [c["value"] for c in grasp.candidates]
            if d.parameter == "object_placement_location":
                if r.object_name == "bowl" or not bowl.success:
                    assert "reference_pose" not in d.query
                else:
                    sent = [float(v) for v in d.query["reference_pose"].split(",")]
                    assert sent == pytest.approx(bowl.final_pose)


@pytest.mark.prolog
def test_failures_and_retries_are_counted_consistently(run) -> None:
    results, _ = run
    for r in results:
        assert r.failure_count == len(r.failure_reasons)
        for kind in FAILURE_KINDS:
            assert r.failures[kind] == sum(1 for k, _, _ in r.failure_reasons if k == kind)
        if r.success:
            assert r.retries == r.failure_count
        else:
            assert r.failure_count - 1 <= r.retries <= r.failure_count


@pytest.mark.prolog
def test_a_delivered_object_stands_on_the_dining_table_at_its_placement(run) -> None:
    results, _ = run
    for r in results:
        if r.success:
            assert r.support is not None and r.support.startswith("DiningTable"), r.summary()
            place = [d for d in r.log if d.parameter == "object_placement_location"][-1]
            assert math.dist(r.final_pose[:3], place.chosen_value[:3]) < 0.03
        else:
            assert r.support is None or not r.support.startswith("DiningTable")
            if r.non_recoverable in ("search", "fetch"):  # never taken: still on the counter
                assert r.support is not None and r.support.startswith("SinkArea"), r.summary()


@pytest.mark.prolog
def test_the_same_seed_gives_the_same_run_in_the_reused_world(client, run) -> None:
    results, _ = run
    again = table_setting(client, "robot_similar", "pr2", "vr", 0, max_retries=RETRIES)

    def digest(rs):
        return [(r.success, r.failures, r.non_recoverable, r.retries, [(d.parameter, d.tried, d.chosen) for d in r.log])
                for r in rs]

    assert digest(again) == digest(results)


@pytest.mark.prolog
def test_no_retries_tries_one_candidate_per_question(client) -> None:
    results = table_setting(client, "robot_similar", "pr2", "vr", 1, max_retries=0)
    for r in results:
        assert all(len(d.tried) <= 1 for d in r.log)


def test_an_unavailable_service_fails_the_search_without_acting() -> None:
    from sim.vr.kitchens import kitchen
    from sim.robot.robots import Robot
    from sim.robot.world import World

    def down(request: httpx.Request) -> httpx.Response:
        return httpx.Response(503, json={"error": "unavailable"})

    with World(kitchen("robot_similar")) as w, httpx.Client(base_url="http://kb.test",
                                                            transport=httpx.MockTransport(down)) as c:
        w.spawn("Bowl", w.pose_on("SinkArea", "Bowl", 0.15, 0.0))
        w.settle()
        robot = Robot(w, "pr2")
        start = robot.base_pose()
        r = transporting(c, w, robot, "bowl", environment="robot_similar", source="vr")
    assert not r.success and r.non_recoverable == "search"
    assert r.asked() == ["object_likely_location"] and "HTTP 503" in r.log[0].error
    assert r.failure_count == 0 and r.retries == 0
    assert r.support is not None and r.support.startswith("SinkArea")
    assert robot.base_pose() == start
