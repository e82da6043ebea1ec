"""GET /api/params/{parameter} on the hand-made kitchen (values computed in tests/queries/test_params.py)."""
from __future__ import annotations

import math
from typing import Iterator

import pytest
from fastapi.testclient import TestClient

from server.app import create_app
from tests.queries.handmade_kitchen import robot_kitchen, vr_episode

pytestmark = pytest.mark.prolog
S45 = math.sin(math.pi / 4)


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    from kb.memory import Memory
    from kb.settings import Settings
    from queries.engine import Engine

    settings = Settings(data_dir=tmp_path_factory.mktemp("api-params") / "kb-data", api_token="t0k3n", _env_file=None)
    memory = Memory(settings)
    memory.ingest(vr_episode())
    memory.ingest(robot_kitchen())
    engine = Engine(memory)
    with TestClient(create_app(settings, engine=engine)) as c:
        yield c
    engine.close()


def test_lists_the_parameters(client: TestClient) -> None:
    body = client.get("/api/params").json()
    assert body["parameters"][0] == "object_likely_location" and len(body["parameters"]) == 7
    assert body["sources"] == ["vr", "heuristics", "learned", "auto"]
    assert body["fits"] == ["robot", "none"]


def test_likely_location_in_the_robot_map(client: TestClient) -> None:
    r = client.get("/api/params/object_likely_location", params={"object_type": "bowl", "environment": "rk"})
    assert r.status_code == 200
    body = r.json()
    assert body["source"] == "vr" and body["robot"] == "pr2"
    (c,) = body["candidates"]
    assert c["rank"] == 1 and c["evidence"] == "hv1" and c["score"] == 1.0
    assert c["value"] == pytest.approx([-1.6, 0.6, 0.955, 0.0, 0.0, S45, S45], abs=1e-6)


def test_object_pose_and_robot_arguments(client: TestClient) -> None:
    r = client.get("/api/params/base_location_for_grasping",
                   params={"object_type": "bowl", "environment": "rk", "robot": "pr2",
                           "object_pose": "-1.0,0.55,0.955,0,0,0,1"})
    # the head's projection 1.0 m from the bowl, moved into the PR2's arm reach (0.70 m)
    assert r.json()["candidates"][0]["value"] == pytest.approx([-1.0, -0.15, 0.0, 0.0, 0.0, S45, S45], abs=1e-6)
    r = client.get("/api/params/base_location_for_grasping",
                   params={"object_type": "bowl", "environment": "rk", "robot": "pr2", "arm": "left",
                           "grasp": "top", "base_pose": "0,0,0,0,0,0,1", "object_pose": "-1.0,0.55,0.955,0,0,0,1"})
    # with the left arm the PR2 stands its arm_shift (0.1 m) to the right, along its -y: (-0.9, -0.15)
    assert r.status_code == 200
    assert r.json()["candidates"][0]["value"] == pytest.approx([-0.9, -0.15, 0.0, 0.0, 0.0, S45, S45], abs=1e-6)
    r = client.get("/api/params/base_location_for_grasping",
                   params={"object_type": "bowl", "environment": "rk", "robot": "pr2", "arm": "left", "fit": "none",
                           "object_pose": "-1.0,0.55,0.955,0,0,0,1"})
    # unfitted: where the head's projection puts it, 1.0 m from the bowl, no arm shift
    assert r.json()["fit"] == "none"
    assert r.json()["candidates"][0]["value"] == pytest.approx([-1.0, -0.45, 0.0, 0.0, 0.0, S45, S45], abs=1e-6)
    r = client.get("/api/params/grasp", params={"object_type": "bowl", "environment": "rk", "fit": "loose"})
    assert r.status_code == 422 and "expected fit among robot, none, got 'loose'" in r.text
    for bad in ({"arm": "middle"}, {"grasp": "teleport"}, {"base_pose": "1,2"}):
        r = client.get("/api/params/grasp", params={"object_type": "bowl", "environment": "rk", **bad})
        assert r.status_code == 422 and next(iter(bad)) in r.json()["error"]["message"]
    r = client.get("/api/params/grasp", params={"object_type": "bowl", "environment": "rk"})
    assert r.json()["candidates"] == [{"rank": 1, "value": "top", "score": 1.0, "evidence": {"demonstrations": 1}}]
    r = client.get("/api/params/arm", params={"object_type": "bowl", "environment": "rk", "source": "heuristics",
                                               "seed": 3})
    assert sorted(c["value"] for c in r.json()["candidates"]) == ["left", "right"]


def test_errors(client: TestClient) -> None:
    r = client.get("/api/params/teleport", params={"object_type": "bowl", "environment": "rk"})
    assert r.status_code == 422 and "parameter" in r.json()["error"]["message"]
    r = client.get("/api/params/grasp", params={"object_type": "bowl", "environment": "atlantis"})
    assert r.status_code == 400 and "environment" in r.json()["error"]["message"]
    r = client.get("/api/params/grasp", params={"object_type": "bowl", "environment": "rk", "object_pose": "1,2,x"})
    assert r.status_code == 422 and "object_pose" in r.json()["error"]["message"]
    r = client.get("/api/params/grasp", params={"environment": "rk"})
    assert r.status_code == 422 and r.json()["error"]["kind"] == "validation"
    r = client.get("/api/params/grasp", params={"object_type": "bowl", "environment": "rk", "source": "oracle"})
    assert r.status_code == 422 and "source" in r.json()["error"]["message"]


def test_same_answers_through_the_query_api(client: TestClient) -> None:
    r = client.post("/api/query", json={"query": "object_likely_location(bowl, rk, Cs)"})
    (sol,) = r.json()["solutions"]
    assert sol["Cs"][0]["args"][0] == pytest.approx([-1.6, 0.6, 0.955, 0.0, 0.0, S45, S45], abs=1e-6)


def test_upload_a_robot_kitchen_as_environment(client: TestClient, tmp_path) -> None:
    from sim.vr.kitchens import KITCHENS, write_kitchen_map

    path = write_kitchen_map(KITCHENS["robot_modified"], tmp_path)
    with open(path, "rb") as f:
        r = client.post("/api/episodes", files={"files": ("SemanticMap.owl", f)},
                        headers={"Authorization": "Bearer t0k3n"})
    assert r.status_code == 201, r.text
    (info,) = r.json()["ingested"]
    assert info["id"] == "robot_modified" and info["generation"] == "map" and info["events"] == 0
    # the robot's sink counter in that kitchen now receives the VR bowl location
    sink = KITCHENS["robot_modified"].surface("SinkArea")
    r = client.get("/api/params/object_likely_location", params={"object_type": "bowl", "environment": "robot_modified"})
    (c,) = r.json()["candidates"]
    assert abs(c["value"][2] - (sink.top_z + 0.035)) < 1e-6
