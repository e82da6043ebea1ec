"""POST /api/motions/generate and /next, GET /api/motions/models: 200 with a stored model, 422 on bad bodies."""
from __future__ import annotations

from typing import Iterator

import numpy as np
import pytest
from fastapi.testclient import TestClient

from server.app import create_app
from tests.motion_data import tiny_demo

pytestmark = pytest.mark.prolog

BOX = [0.31, 0.11, 0.76, 0.0, 0.0, 0.0, 1.0]


@pytest.fixture(scope="module")
def model_and_client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[object, TestClient]]:
    from kb.memory import Memory
    from kb.settings import Settings
    from learners.motion.model import MotionModel, TrainConfig
    from learners.motion.store import save_motion_model
    from learners.store import ModelStore
    from queries.engine import Engine

    settings = Settings(data_dir=tmp_path_factory.mktemp("api-motions") / "kb-data", api_token="t0k3n", _env_file=None)
    model = MotionModel.fit([tiny_demo()], TrainConfig(hidden=8, steps=5, stride=1), origin=(0.0, 0.0, 0.72))
    save_motion_model(ModelStore(settings.models_path), model, [tiny_demo()])
    engine = Engine(Memory(settings))
    with TestClient(create_app(settings, engine=engine)) as c:
        yield model, c
    engine.close()


def test_generate_answers_the_stored_models_motion(model_and_client: tuple[object, TestClient]) -> None:
    model, client = model_and_client
    r = client.post("/api/motions/generate", json={"box_pose": BOX, "approach": "above"})
    assert r.status_code == 200, r.text
    body = r.json()
    assert (body["method"], body["approach"], body["hz"]) == ("lstm", "above", 20)
    frames = np.array(body["frames"])
    assert frames.shape == (12, 147)
    np.testing.assert_array_equal(frames, model.generate(BOX, "above"))  # type: ignore[attr-defined]
    np.testing.assert_array_equal(frames[0, 140:], BOX)


def test_next_continues_from_the_given_frame(model_and_client: tuple[object, TestClient]) -> None:
    model, client = model_and_client
    start = tiny_demo().frames[3].tolist()
    r = client.post("/api/motions/next", json={"frame": start, "approach": "above", "steps": 2, "time": 0.15})
    assert r.status_code == 200, r.text
    want = model.generate(start[140:], "above", start=start, steps=2, time=0.15)[1:]  # type: ignore[attr-defined]
    np.testing.assert_array_equal(np.array(r.json()["frames"]), want)
    # the clock is an input: the same frame 0.15 s into the motion or at its start gives other frames
    assert not np.array_equal(want, model.generate(start[140:], "above", start=start, steps=2)[1:])  # type: ignore[attr-defined]


def test_models_lists_the_stored_one(model_and_client: tuple[object, TestClient]) -> None:
    _, client = model_and_client
    (info,) = client.get("/api/motions/models").json()["models"]
    assert (info["kind"], info["key"], info["version"], info["episodes"], info["counts"]) == (
        "motion", "lstm", 1, 1, {"above": 1})


@pytest.mark.parametrize(("body", "where"), [
    ({"box_pose": BOX[:6], "approach": "above"}, "box_pose"),
    ({"box_pose": BOX, "approach": "below"}, "approach"),
    ({"box_pose": BOX, "approach": "above", "method": "magic"}, "method"),
    ({"box_pose": BOX, "approach": "above", "colour": "red"}, "colour"),
    ({"box_pose": ["x"] * 7, "approach": "above"}, "box_pose"),
])
def test_bad_bodies_are_422_naming_the_field(model_and_client: tuple[object, TestClient], body: dict,
                                             where: str) -> None:
    _, client = model_and_client
    r = client.post("/api/motions/generate", json=body)
    assert r.status_code == 422
    assert r.headers["content-type"].startswith("application/json")
    assert where in r.text


def test_an_approach_the_model_never_saw_is_422(model_and_client: tuple[object, TestClient]) -> None:
    _, client = model_and_client
    r = client.post("/api/motions/generate", json={"box_pose": BOX, "approach": "above-left"})
    assert r.status_code == 422
    assert "expected an approach of ['above'], got 'above-left'" in r.json()["error"]["message"]
