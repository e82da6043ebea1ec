"""POST /api/grasps/plan and the cloud predicates over a memory of synthetic demonstrations
(tests/learners/shape_demos.py): the 200 answers and the 422s of hostile bodies."""
from __future__ import annotations

import base64
from typing import Any, Iterator

import numpy as np
import pytest
from fastapi.testclient import TestClient
from scipy.spatial.transform import Rotation

from kb.pose import pose_compose
from server.app import create_app
from server.routers.grasps import MAX_BODY_BYTES
from tests.learners.shape_demos import COLOURS, GRASPS, UP, build_shape_memory, shape_points, view_png

pytestmark = pytest.mark.prolog
POSE = [0.4, -0.2, 0.85, *Rotation.from_euler("xyz", [2.5, 0.4, -1.0]).as_quat()]


@pytest.fixture(scope="module")
def shape_engine(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    from queries.engine import Engine

    e = Engine(build_shape_memory(tmp_path_factory.mktemp("grasps")))
    yield e
    e.close()


@pytest.fixture(scope="module")
def client(shape_engine: Any) -> Iterator[TestClient]:
    settings = shape_engine.memory.settings.model_copy(update={"api_token": "t0ken"})
    with TestClient(create_app(settings, engine=shape_engine)) as c:
        yield c


def _body(cls: str = "Hammer", **extra: Any) -> dict[str, Any]:
    local = shape_points(cls, seed=99)
    pts = Rotation.from_quat(POSE[3:]).apply(local) + POSE[:3]
    return {"points": pts.tolist(), "start": list(UP), "steps": 10, **extra}


def test_plan_with_class_and_with_views(client: TestClient) -> None:
    r = client.post("/api/grasps/plan", json=_body(**{"class": "Hammer"}))
    assert r.status_code == 200, r.text
    body = r.json()
    truth = pose_compose(POSE, GRASPS["Hammer"])
    assert body["class"] == "Hammer" and body["class_probability"] == 1.0
    assert body["episode"] in ("HammerDemo0", "HammerDemo1") and body["match_rate"] > 0.9
    assert np.linalg.norm(np.asarray(body["grasp_pose"][:3]) - truth[:3]) < 0.01
    assert len(body["trajectory"]) == 10 and len(body["trajectory"][0]) == 8
    assert len(body["preshape"]) == len(body["closure"]) == 16
    assert body["squeeze"] is None  # the hand-made demonstrations log no squeeze depth
    views = [base64.b64encode(view_png(shape_points("Cup", seed=99), COLOURS["Cup"], k)).decode() for k in range(3)]
    r = client.post("/api/grasps/plan", json=_body("Cup", images=views, registration="whole", motion="line"))
    assert r.status_code == 200, r.text
    assert r.json()["class"] == "Cup" and r.json()["episode"].startswith("CupDemo")


@pytest.mark.parametrize(("change", "match"), [
    ({"points": [[0.0, 0.0]] * 20}, "points.0"),
    ({"points": [[0.0, 0.0, 0.0]] * 20_001}, "at most 20000 items"),
    ({"start": [0, 0, 0, 0, 0, 0]}, "start"),
    ({"start": [0, 0, 0, 0, 0, 0, 0]}, "expected start with a non-zero quaternion"),
    ({"steps": 1}, "steps"),
    ({"registration": "icp"}, "registration"),
    ({"experience": "often"}, "experience"),
    ({"colour": "red"}, "colour"),
    ({"class": "Lamp"}, r"expected a class with demonstrations \(\['Cup', 'Hammer'\]\), got 'Lamp'"),
    ({"class": "../etc"}, "class"),
    ({}, "expected images to recognise the class from or a class, got neither"),
    ({"images": ["not base64!"]}, "expected images.0 as base64"),
    ({"images": [base64.b64encode(b"GIF89a....").decode()]}, "expected images.0 as a PNG: expected the PNG signature"),
])
def test_bad_bodies_are_422(client: TestClient, change: dict[str, Any], match: str) -> None:
    r = client.post("/api/grasps/plan", json={**_body(), **change})
    assert r.status_code == 422, r.text
    err = r.json()["error"]
    assert err["kind"] == "validation"
    import re

    assert re.search(match, err["message"]), err["message"]


def test_non_finite_and_oversized_bodies_are_422(client: TestClient) -> None:
    text = '{"points": [[NaN, 0, 0]' + ", [0, 0, 0]" * 20 + '], "start": [0, 0, 0, 0, 0, 0, 1], "class": "Cup"}'
    r = client.post("/api/grasps/plan", content=text, headers={"content-type": "application/json"})
    assert r.status_code == 422 and "points.0.0" in r.json()["error"]["message"]
    r = client.post("/api/grasps/plan", content=b" " * (MAX_BODY_BYTES + 1), headers={"content-type": "application/json"})
    assert r.status_code == 422 and f"at most {MAX_BODY_BYTES} bytes" in r.json()["error"]["message"]


def test_openapi_documents_the_body(client: TestClient) -> None:
    spec = client.get("/openapi.json").json()
    schema = spec["paths"]["/api/grasps/plan"]["post"]["requestBody"]["content"]["application/json"]["schema"]
    assert {"points", "images", "class", "start", "clusters", "registration", "motion", "steps", "upright",
            "experience"} <= set(schema["properties"])


def test_cloud_predicates_and_shape_grasp(client: TestClient, shape_engine: Any) -> None:
    assert shape_engine.shape_grasp.wait_ready(120)  # a query during the warm-up waits, up to its time limit
    rows = shape_engine.query("object_point_cloud('HammerDemo0', O, C), point_cloud_size(C, N), "
                              "point_cloud_points(C, Ps), length(Ps, M)")
    assert [(r["O"], r["N"], r["M"]) for r in rows] == [
        ("http://knowrob.org/kb/unreal_log.owl#Hammer_HammerDemo0", 1200, 1200)]
    r = client.post("/api/query", json={"query": "object_point_cloud(E, _, C), point_cloud_size(C, N)"})
    assert r.status_code == 200 and sorted(s["N"] for s in r.json()["solutions"]) == [1200] * 4
    [row] = shape_engine.query("shape_grasp('HammerDemo0', 'Hammer_HammerDemo0', C, P, R)")
    assert row["C"] == "http://knowrob.org/kb/knowrob.owl#Hammer" and row["R"] > 0.9
    demo = shape_engine.shape_grasp.planner().demos
    own = next(d for d in demo if d.episode == "HammerDemo0")
    truth = pose_compose(list(own.object_pose), GRASPS["Hammer"])
    assert np.linalg.norm(np.asarray(row["P"][:3]) - truth[:3]) < 0.01
    [plan] = shape_engine.query("shape_grasp_plan('HammerDemo0', 'Hammer_HammerDemo0', Plan), "
                                "forall(member(K, [class, grasp_pose, match_rate]), grasp_plan_property(Plan, K, _)), "
                                "grasp_plan_property(Plan, grasp_pose, P), grasp_plan_property(Plan, demonstration, D), "
                                "grasp_plan_property(Plan, trajectory, T), grasp_plan_property(Plan, closure, C), "
                                "grasp_plan_property(Plan, squeeze, S)")
    assert plan["P"] == row["P"]                   # the same plan as shape_grasp/5's
    others = {d.episode for d in demo if d.cls == "Hammer"} - {"HammerDemo0"}
    assert plan["D"] in {f"http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_{e}" for e in others}
    # the approach's rows [t, x, y, z, qx, qy, qz, qw] end at the grasp pose
    assert len(plan["T"]) == 50 and np.allclose(plan["T"][-1][1:], plan["P"], atol=1e-3)
    assert len(plan["C"]) == 16 and plan["S"] == []                                         # no squeeze recorded here
