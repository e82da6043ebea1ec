"""The 3D view's API on the real RvYS and 2016 logs: trajectories, model files, robot bodies."""
from __future__ import annotations

from typing import Iterator

import pytest
from fastapi.testclient import TestClient

from kb.settings import Settings
from server.app import create_app

pytestmark = pytest.mark.prolog


@pytest.fixture(scope="module")
def client(engine: object, real_settings: Settings) -> Iterator[TestClient]:
    with TestClient(create_app(real_settings, engine=engine)) as c:
        yield c


def _track(body: dict, name: str) -> dict:
    return next(t for t in body["tracks"] if t["name"] == name)


def test_trajectories_hold_every_sample_and_the_span_reaches_the_last(client: TestClient) -> None:
    body = client.get("/api/episodes/RvYS/trajectories").json()
    # 259 tracks, bones left out; the right hand: 6 samples in the head file, 1 in the tail file
    right = _track(body, "RightHand_uNGy")
    assert right["kind"] == "hand" and right["samples"] == 7 and len(right["t"]) == 7 and len(right["p"]) == 49
    assert right["t"][-2:] == [0.11328042298555374, 5.7426533699035645]
    assert right["p"][-7:-4] == pytest.approx([-2.92724, -1.44683, 1.06269], abs=1e-9)  # rounded to 10 µm
    assert body["end"] == 5.742653 and body["span"] == [0.0, 5.7426533699035645]
    assert body["map"] is None and body["robots"] == {}
    assert _track(body, "Bowl_4xpC")["mesh"] == "/api/models/bowl.obj"
    assert all("/" not in t["name"] for t in body["tracks"])


def test_a_window_keeps_the_sample_that_holds_at_its_start(client: TestClient) -> None:
    body = client.get("/api/episodes/RvYS/trajectories", params={"start": 0.1, "end": 1.0}).json()
    right = _track(body, "RightHand_uNGy")
    # the latest at or before 0.1 s, then the one at 0.113 s; the last (5.743 s) is past the window
    assert right["t"] == [0.09187477827072144, 0.11328042298555374]
    assert client.get("/api/episodes/RvYS/trajectories", params={"start": 2, "end": 1}).status_code == 422


def test_an_episode_without_poses_has_no_tracks(client: TestClient) -> None:
    body = client.get("/api/episodes/u_1/trajectories").json()
    assert body["tracks"] == [] and body["span"] == [0.0, 38.666645]
    assert client.get("/api/episodes/nope/trajectories").status_code == 404


def test_model_files_are_served_by_known_name_only(client: TestClient) -> None:
    r = client.get("/api/models/pr2.urdf")
    assert r.status_code == 200 and r.text.startswith('<?xml version="1.0"?>\n<robot name="pr2">')
    for bad in ("bowl_hull.obj", "..%2Fmodels%2Fbowl.obj", "make_meshes.py", "README.md"):
        r = client.get(f"/api/models/{bad}")
        assert r.status_code == 404 and r.json()["error"]["kind"] == "not_found", bad


def test_robot_bodies(client: TestClient) -> None:
    body = client.get("/api/robots/boxy").json()
    assert body["footprint"] == [0.84, 0.64] and body["reach"] == [0.5, 0.75] and body["urdf"] == "/api/models/boxy.urdf"
    assert client.get("/api/robots/..%2Fpr2").status_code == 404
