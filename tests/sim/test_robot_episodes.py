"""Robot episodes end to end: a table-setting run logs itself into the service it asked.

The service is the real app served by uvicorn on a free port (a real socket), over a
memory with the first 3 LikeReal episodes and the robot_similar kitchen; the robot
reaches it with ``httpx.Client`` only. The logged episode is then asked about with
``occurs/4``, ``type/2``, ``property/3`` and ``actor_pose/4`` through ``POST /api/query``.
"""
from __future__ import annotations

import json
import math
from collections.abc import Iterator

import httpx
import pytest

from sim.robot.executive import RunResult, close_worlds, table_setting
from tests.robot_memory import robot_memory

pytestmark = [pytest.mark.sim, pytest.mark.prolog]

TOKEN = "robot-episode-test-token"
TAG = "E2E_vr_000"
LOG = "http://knowrob.org/kb/unreal_log.owl#"


@pytest.fixture(scope="module")
def service(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    from server.app import create_app
    from server.live import free_port, serving
    from sim.vr.batches import generate_batch

    root = tmp_path_factory.mktemp("robot-episodes")
    dirs = generate_batch("LikeReal", root / "logs", limit=3, jobs=1)
    port = free_port()
    settings = robot_memory(root, *dirs, api_token=TOKEN, port=port).settings
    with serving(create_app(settings, announce=lambda _msg: None), port=port) as url:
        yield url
    close_worlds()


@pytest.fixture(scope="module")
def client(service: str) -> Iterator[httpx.Client]:
    with httpx.Client(base_url=service, timeout=60) as c:
        yield c


@pytest.fixture(scope="module")
def logged_run(client: httpx.Client) -> list[RunResult]:
    return table_setting(client, "robot_similar", "pr2", "vr", 0, log_episode=TAG, token=TOKEN,
                         experiment_name="e2e")


def _query(client: httpx.Client, goal: str) -> list[dict]:
    resp = client.post("/api/query", json={"query": goal, "limit": 1000})
    assert resp.status_code == 200, resp.text
    body = resp.json()
    assert body["more"] is False
    return body["solutions"]


def test_the_run_finishes_and_names_its_episode(logged_run: list[RunResult]) -> None:
    assert [r.object_name for r in logged_run] == ["bowl", "cup", "spoon"]
    assert all(r.episode == TAG for r in logged_run)
    assert all(r.success or r.non_recoverable in ("search", "fetch", "deliver") for r in logged_run)


def test_the_episode_is_stored_as_a_robot_episode(client: httpx.Client, logged_run: list[RunResult]) -> None:
    info = client.get(f"/api/episodes/{TAG}").json()
    assert info["generation"] == "robot"
    assert info["iri"] == f"{LOG}RobotExperiment_{TAG}"
    types = info["event_types"]
    assert types["Transporting"] == 3
    asked = sum(len(r.log) for r in logged_run)
    assert types["ParameterQuery"] == asked
    navigations = sum(1 for r in logged_run for d in r.log if d.parameter.startswith("base_location")
                      for _ in d.tried)
    assert types["Navigating"] == navigations


def test_occurs_finds_each_transporting_with_its_object_and_success(client: httpx.Client,
                                                                    logged_run: list[RunResult]) -> None:
    rows = _query(client, f"occurs('{TAG}', E, S, T), type(E, 'Transporting'), "
                          "property(E, 'objectActedOn', O), type(O, C), property(E, 'taskSuccess', X)")
    got = {(row["C"].rsplit("#", 1)[1], row["X"]) for row in rows
           if row["C"].rsplit("#", 1)[1] in ("Bowl", "Cup", "Spoon")}
    want = {(r.object_name.title(), "true" if r.success else "false") for r in logged_run}
    assert got == want
    starts = sorted({(row["S"], row["T"]) for row in rows})
    assert len(starts) == 3
    assert all(s <= t for s, t in starts)
    # carried one after the other: each transporting ends before the next begins
    assert all(a[1] <= b[0] for a, b in zip(starts, starts[1:]))


def test_the_phases_are_sub_actions_within_their_transporting(client: httpx.Client,
                                                              logged_run: list[RunResult]) -> None:
    rows = _query(client, f"occurs('{TAG}', E, S, T), type(E, 'Transporting'), property(E, 'subAction', P), "
                          f"occurs('{TAG}', P, PS, PT), type(P, C)")
    phases = [row["C"].rsplit("#", 1)[1] for row in rows]
    reached = sum(3 if r.success else ("search", "fetch", "deliver").index(r.non_recoverable) + 1
                  for r in logged_run)
    assert sorted(set(phases) - {"ParkingArms", "Navigating", "Perceiving", "PickingUp", "Placing",
                                 "ParameterQuery"}) <= ["Delivering", "Fetching", "Searching"]
    assert sum(phases.count(c) for c in ("Searching", "Fetching", "Delivering")) == reached
    for row in rows:
        assert row["S"] <= row["PS"] <= row["PT"] <= row["T"]


def test_every_grasp_attempt_records_arm_grasp_and_outcome(client: httpx.Client,
                                                           logged_run: list[RunResult]) -> None:
    rows = _query(client, f"occurs('{TAG}', E, _, _), type(E, 'PickingUp'), property(E, 'armUsed', A), "
                          "property(E, 'graspUsed', G), property(E, 'taskSuccess', X)")
    fetched = [r for r in logged_run if r.non_recoverable not in ("search", "fetch")]
    assert sum(1 for row in rows if row["X"] == "true") == len(fetched)
    manipulation_in_fetch = sum(1 for r in logged_run for kind, p, _ in r.failure_reasons
                                if kind == "manipulation" and p == "grasp")
    assert sum(1 for row in rows if row["X"] == "false") == manipulation_in_fetch
    assert {row["A"] for row in rows} <= {"left", "right"}


def test_failures_carry_their_kind_and_reason(client: httpx.Client, logged_run: list[RunResult]) -> None:
    rows = _query(client, f"occurs('{TAG}', E, _, _), property(E, 'failure', F), type(F, C), "
                          "property(F, 'failureReason', Why)")
    kinds = sorted(row["C"].rsplit("#", 1)[1] for row in rows if row["C"].endswith("Failure")
                   and not row["C"].endswith("#ActionFailure"))
    want = sorted(f"{kind.title()}Failure" for r in logged_run for kind, _, _ in r.failure_reasons)
    assert kinds == want
    reasons = sorted(row["Why"] for row in rows if row["C"].endswith("Failure")
                     and not row["C"].endswith("#ActionFailure"))
    assert reasons == sorted(why for r in logged_run for _, _, why in r.failure_reasons)


def test_actor_pose_gives_the_base_where_it_navigated(client: httpx.Client, logged_run: list[RunResult]) -> None:
    rows = _query(client, f"occurs('{TAG}', E, _, T), type(E, 'Navigating'), property(E, 'taskSuccess', true), "
                          f"property(E, 'goalPose', G), property('{LOG}RobotExperiment_{TAG}', 'performedBy', R), "
                          f"actor_pose('{TAG}', R, T, P)")
    assert rows
    for row in rows:
        goal = json.loads(row["G"])
        x, y, _, qx, qy, qz, qw = row["P"]
        # the raw log writes an actor again once it moved 0.5 cm, in float32
        assert math.hypot(x - goal[0], y - goal[1]) < 0.006
        assert abs(qx) < 1e-6 and abs(qy) < 1e-6


def test_a_placed_object_ends_where_the_service_was_told(client: httpx.Client, logged_run: list[RunResult]) -> None:
    placed = [r for r in logged_run if r.success]
    rows = _query(client, f"occurs('{TAG}', E, _, _), type(E, 'Transporting'), property(E, 'objectActedOn', O), "
                          f"property(E, 'taskSuccess', true), occurs('{TAG}', _, _, End), "
                          f"\\+ (occurs('{TAG}', _, _, Later), Later > End), actor_pose('{TAG}', O, End, P)")
    assert len(rows) == len(placed)
    finals = sorted(r.final_pose[:3] for r in placed)
    logged = sorted(row["P"][:3] for row in rows)
    for want, got in zip(finals, logged):
        assert math.dist(want, got) < 0.006


def test_the_upload_needs_the_token(client: httpx.Client) -> None:
    before = {e["id"] for e in client.get("/api/episodes").json()}
    with pytest.raises(RuntimeError, match="401"):
        table_setting(client, "robot_similar", "pr2", "heuristics", 1, log_episode="E2E_no_token", token=None)
    after = {e["id"] for e in client.get("/api/episodes").json()}
    assert after == before
